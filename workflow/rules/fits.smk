# Fit the shear laws (Janosi-Hanamoto, Wong peak and hump, Magic Formula) to every DEM curve.


rule fit_direct_shear_laws:
    input:
        curves=direct_shear_curves(),
        package=package_sources("laws", "fitting", "curves", "fit_figures", "io"),
    output:
        table=f"{RESULTS}/fits/direct_shear_fits.csv",
        fig_classical=f"{RESULTS}/figures/fig08_direct_shear_classical_laws.png",
        fig_magic=f"{RESULTS}/figures/fig09_direct_shear_magic_formula.png",
    params:
        seed=0,
    log:
        f"{RESULTS}/logs/fit_direct_shear_laws.log",
    script:
        "../scripts/fit_laws.py"
