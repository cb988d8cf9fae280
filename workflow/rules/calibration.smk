# The calibration check: Mohr-Coulomb line through the direct-shear peaks against the soil target.


rule calibration_check:
    input:
        curves=direct_shear_curves(),
        summaries=scene_summaries(direct_shear_curves()),
        package=script_package("calibration_check"),
    output:
        peaks=f"{RESULTS}/calibration/peaks.csv",
        check=f"{RESULTS}/calibration/mohr_coulomb.json",
        figure=report(f"{RESULTS}/figures/fig05_direct_shear_envelope.png",
                      caption="../report/fig05_direct_shear_envelope.rst", category="Calibration"),
    params:
        cohesion_kpa=config["soil"]["cohesion_kpa"],
        friction_angle_deg=config["soil"]["friction_angle_deg"],
        peak_window_mm=config["calibration"]["peak_window_mm"],
        cohesion_tolerance=config["calibration"]["cohesion_tolerance"],
        friction_angle_tolerance_deg=config["calibration"]["friction_angle_tolerance_deg"],
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/calibration_check.log",
    script:
        "../scripts/calibration_check.py"
