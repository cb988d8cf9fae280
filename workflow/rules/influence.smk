# The shear influence range (paper section 4.3, Fig. 14-16; docs/model.md section 5.3): the
# direct-shear scene in the long influence_range box writes the particles' displacement fields;
# l(j) is measured from them, fitted, and modifies the dynamic traction of every lambda.
from dpnc.scenes.direct_shear import influence_range_parameters, influence_snapshot_displacements

# the snapshots the fidelity's shear distance reaches, as the scene names them (mm)
INFLUENCE_SNAPSHOTS_MM = [format_wildcard(1e3 * j) for j in influence_snapshot_displacements(config)]
INFLUENCE_FIELDS = {f"field{index}": f"{RESULTS}/dem/influence_range/displacement_{j}mm.vtk"
                    for index, j in enumerate(INFLUENCE_SNAPSHOTS_MM)}
INFLUENCE_FIT = f"{RESULTS}/influence/influence_fit.json"

# a rendering, like every rendering (direct_shear.smk): no cluster job
localrules: render_influence_range


use rule render_direct_shear as render_influence_range with:
    output:
        scene=f"{RESULTS}/scenes/influence_range.py",
    params:
        parameters=influence_range_parameters(config),
    log:
        f"{RESULTS}/logs/render_influence_range.log",


use rule run_direct_shear as run_influence_range with:
    input:
        scene=rules.render_influence_range.output.scene,
    output:
        curve=f"{RESULTS}/dem/influence_range.csv",
        summary=f"{RESULTS}/dem/influence_range.json",
        **INFLUENCE_FIELDS,
    params:
        outputs={"curve.csv": "curve", "summary.json": "summary",
                 **{Path(path).name: name for name, path in INFLUENCE_FIELDS.items()}},
    log:
        f"{RESULTS}/logs/run_influence_range.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_influence_range.tsv"


rule influence_range:
    input:
        summary=rules.run_influence_range.output.summary,
        fields=list(INFLUENCE_FIELDS.values()),
        package=script_package("influence_range"),
    output:
        lengths=f"{RESULTS}/influence/influence_lengths.csv",
        fit=INFLUENCE_FIT,
        fig_fields=report(f"{RESULTS}/figures/fig15_displacement_fields.png",
                          caption="../report/fig15_displacement_fields.rst", category="Influence range"),
        fig_length=report(f"{RESULTS}/figures/fig16_influence_length.png",
                          caption="../report/fig16_influence_length.rst", category="Influence range"),
    params:
        threshold=config["influence_range"]["threshold"],
        bin_width_mm=config["influence_range"]["bin_width_mm"],
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/influence_range.log",
    script:
        "../scripts/influence_range.py"


rule influence_traction:
    input:
        fits=f"{RESULTS}/fits/grouser_shear_fits.csv",
        influence_fit=INFLUENCE_FIT,
        package=script_package("influence_traction"),
    output:
        table=f"{RESULTS}/influence/traction_influence.csv",
        figure=report(f"{RESULTS}/figures/traction_influence_range.png",
                      caption="../report/traction_influence_range.rst", category="Influence range"),
    params:
        vehicle=config["vehicle"],
        slips=config["traction"]["slips"],
        phases=config["traction"]["phases_per_period"],
        model_grouser_height_mm=config["grouser"]["model_height_mm"],
        law=TRACTION_LAW,
        displacement_exponent=config["traction"].get("displacement_scale_exponent", 1.0),
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/influence_traction.log",
    script:
        "../scripts/influence_traction.py"
