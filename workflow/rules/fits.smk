# Fit the shear laws (Janosi-Hanamoto, Wong peak and hump, Magic Formula) to every DEM curve:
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
