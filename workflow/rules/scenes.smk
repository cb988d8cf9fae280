# Render the DEM scenes from templates/ into standalone YADE scripts.
from dpnc.config import direct_shear_parameters


rule render_direct_shear:
    input:
        templates=template_sources("direct_shear.py.j2"),
        package=package_sources("config", "scenes", "io"),
    output:
        scene=f"{RESULTS}/scenes/direct_shear_{{sigma}}kpa.py",
    params:
        template="direct_shear.py.j2",
        parameters=lambda wildcards: direct_shear_parameters(config, NORMAL_STRESSES_KPA[wildcards.sigma]),
    log:
        f"{RESULTS}/logs/render_direct_shear_{{sigma}}kpa.log",
    script:
        "../scripts/render_scene.py"
