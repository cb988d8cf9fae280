# Static and dynamic traction of the vehicle for every lambda's fitted law and every slip.


rule traction_study:
    input:
        fits=f"{RESULTS}/fits/grouser_shear_fits.csv",
        package=script_package("traction_study"),
    output:
        table=f"{RESULTS}/traction/traction.csv",
        intervals=f"{RESULTS}/traction/traction_intervals.csv",
        series=f"{RESULTS}/traction/dynamic_traction_series.csv",
        recommendation=f"{RESULTS}/traction/recommendation.json",
        fig_static_dynamic=report(f"{RESULTS}/figures/fig11_static_and_dynamic_traction.png",
                                  caption="../report/fig11_static_and_dynamic_traction.rst", category="Traction"),
        fig_periodicity=report(f"{RESULTS}/figures/fig12_dynamic_traction_periods.png",
                               caption="../report/fig12_dynamic_traction_periods.rst", category="Traction"),
        fig_fluctuation=report(f"{RESULTS}/figures/fig13_dynamic_traction_boxes.png",
                               caption="../report/fig13_dynamic_traction_boxes.rst", category="Traction"),
        fig_traction_slip=report(f"{RESULTS}/figures/traction_slip.png",
                                 caption="../report/traction_slip.rst", category="Traction"),
    params:
        vehicle=config["vehicle"],
        slips=config["traction"]["slips"],
        phases=config["traction"]["phases_per_period"],
        fluctuation_limit=config["traction"]["fluctuation_limit"],
        law=TRACTION_LAW,
        displacement_exponent=config["traction"].get("displacement_scale_exponent", 1.0),
    resources:
        **ANALYSIS_RESOURCES,
    log:
        f"{RESULTS}/logs/traction_study.log",
    script:
        "../scripts/traction_study.py"
