# The grouser sweep (docs/model.md section 5.2): one periodic bed per packing seed, on each the
# grouser plate at every lambda; the four shear laws fitted to every curve (fit_laws, the
# direct-shear curves' too: kind direct_shear) and the lambda trend (Fig. 7).
from dpnc.scenes.grouser_bed import grouser_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters


# renderings, like the soil study's: no cluster job
localrules: render_grouser_bed, render_grouser_shear


use rule render_direct_shear as render_grouser_bed with:
    input:
        **scene_sources("grouser_bed.py.j2"),
    output:
        scene=f"{RESULTS}/scenes/grouser_bed_seed{{seed}}.py",
    params:
        template="grouser_bed.py.j2",
        parameters=lambda wildcards: grouser_bed_parameters(config, packing_seed=int(wildcards.seed)),
    log:
        f"{RESULTS}/logs/render_grouser_bed_seed{{seed}}.log",


use rule render_direct_shear as render_grouser_shear with:
    input:
        **scene_sources("grouser_shear.py.j2"),
    output:
        scene=f"{RESULTS}/scenes/grouser_shear_lambda{{ratio}}_seed{{seed}}.py",
    params:
        template="grouser_shear.py.j2",
        # the scene loads its seed's bed by its absolute path (a script runnable by hand)
        parameters=lambda wildcards: grouser_shear_parameters(
            config,
            GROUSER_RATIOS[wildcards.ratio],
            str(Path(grouser_bed_state(wildcards.seed)).resolve()),
            packing_seed=int(wildcards.seed),
        ),
    log:
        f"{RESULTS}/logs/render_grouser_shear_lambda{{ratio}}_seed{{seed}}.log",


use rule run_direct_shear as run_grouser_bed with:
    input:
        scene=rules.render_grouser_bed.output.scene,
    output:
        state=grouser_bed_state("{seed}"),
        summary=f"{RESULTS}/dem/grouser_bed_seed{{seed}}.json",
    params:
        outputs={"bed.yade.gz": "state", "summary.json": "summary"},
    log:
        f"{RESULTS}/logs/run_grouser_bed_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_grouser_bed_seed{{seed}}.tsv"


use rule run_direct_shear as run_grouser_shear with:
    input:
        scene=rules.render_grouser_shear.output.scene,
        bed=grouser_bed_state("{seed}"),
    output:
        curve=f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}_seed{{seed}}.csv",
        summary=f"{RESULTS}/dem/grouser_shear_lambda{{ratio}}_seed{{seed}}.json",
    params:
        outputs={"curve.csv": "curve", "summary.json": "summary"},
    log:
        f"{RESULTS}/logs/run_grouser_shear_lambda{{ratio}}_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run_grouser_shear_lambda{{ratio}}_seed{{seed}}.tsv"


# The shear laws (Janosi-Hanamoto, Wong peak and hump, Magic Formula) fitted to every DEM curve:
# kind "direct_shear" (one curve per normal stress) or "grouser_shear" (one per lambda).
CURVES_OF_KIND = {"direct_shear": direct_shear_curves, "grouser_shear": grouser_shear_curves}


wildcard_constraints:
    kind="|".join(CURVES_OF_KIND),


rule fit_laws:
    input:
        curves=lambda wildcards: CURVES_OF_KIND[wildcards.kind](),
        # each curve's scene summary (what the scene was), written beside it by its run
        summaries=lambda wildcards: scene_summaries(CURVES_OF_KIND[wildcards.kind]()),
        package=script_package("fit_laws"),
    output:
        table=f"{RESULTS}/fits/{{kind}}_fits.csv",
        fig_classical=report(f"{RESULTS}/figures/fig08_{{kind}}_classical_laws.png",
                             caption="../report/fig08_classical_laws.rst", category="Shear-law fits",
                             subcategory="{kind}"),
        fig_magic=report(f"{RESULTS}/figures/fig09_{{kind}}_magic_formula.png",
                         caption="../report/fig09_magic_formula.rst", category="Shear-law fits",
                         subcategory="{kind}"),
    params:
        seed=0,
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/fit_laws_{{kind}}.log",
    script:
        "../scripts/fit_laws.py"


rule grouser_trend:
    input:
        curves=grouser_shear_curves(),
        fits=f"{RESULTS}/fits/grouser_shear_fits.csv",
        summaries=scene_summaries(grouser_shear_curves()),
        package=script_package("grouser_trend"),
    output:
        table=f"{RESULTS}/fits/grouser_trend.csv",
        intervals=f"{RESULTS}/fits/grouser_trend_intervals.csv",
        figure=report(f"{RESULTS}/figures/fig07_grouser_shear_trend.png",
                      caption="../report/fig07_grouser_shear_trend.rst", category="Shear-law fits",
                      subcategory="grouser_shear"),
    params:
        peak_window_mm=config["calibration"]["peak_window_mm"],
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/grouser_trend.log",
    script:
        "../scripts/grouser_trend.py"
