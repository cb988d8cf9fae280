"""The smoke scale of the fast test tier: the smallest scenes that still exercise each template
and each code path (a few hundred discs, a millimetre of shear).

The figures these scenes give are not the study's: they test the code. The scientific checks
at the study's draft sizes are the validations (``validation/``, ``make validate``).
"""

from __future__ import annotations

import copy

# draft's discs (radii x 2, about 300 to 450 in a scene) over the schema's shortest shear
SMOKE_PRESET = {
    "radius_scale": 2.0,
    "shear_speed_m_s": 0.2,
    "shear_distance_mm": 1.0,
    "record_interval_mm": 0.05,
}
# a coarser preset below it, for the fidelity study's preset comparison
COARSE_PRESET = {
    "radius_scale": 3.0,
    "shear_speed_m_s": 0.2,
    "shear_distance_mm": 1.0,
    "record_interval_mm": 0.05,
}
SMOKE = "smoke"


def smoke_config(study_config: dict) -> dict:
    """The study at smoke scale, a new copy: two normal stresses on one seed in a 30 x 10 mm
    box; lambda 0.4 and 1.4 with 4 mm grousers on a 40 x 12 mm bed (a 10 mm bed lets the track
    check's normal stress drift past its 5 %); a 40 x 10 mm influence box with snapshots at 0.5
    and 1 mm; a track check of one case (lambda 1.4, slip 0.2, 7 shoes, 2 steady periods) in two
    jobs; a fidelity study of two knobs and two presets; a scale transfer of lambda 1.4 at 1 and
    1.5 times the grouser and an operating strength at the grouser stress and 10 kPa, on one seed."""
    config = copy.deepcopy(study_config)
    config["fidelity_presets"][SMOKE] = dict(SMOKE_PRESET)
    config["fidelity_presets"]["coarse"] = dict(COARSE_PRESET)
    config["fidelity"] = SMOKE
    config["direct_shear"].update(
        normal_stresses_kpa=[25, 75], packing_seeds=[1], box_length_mm=30.0, box_height_mm=10.0
    )
    # two packing seeds: the per-lambda intervals and the recommendation over seeds run for real
    config["grouser"].update(
        lambdas=[0.4, 1.4], packing_seeds=[1, 2], model_height_mm=4.0, bed_length_mm=60.0, bed_depth_mm=12.0
    )
    config["influence_range"].update(
        box_length_mm=40.0, box_height_mm=10.0, snapshot_displacements_mm=[0.5, 1.0]
    )
    # the track check in two jobs (periods 0-4 and 5-8), the second going on from the first's state
    config["track_check"].update(
        lambdas=[1.4], slips=[0.2], steady_periods=2, contact_length_mm=20.0, periods_per_job=5
    )
    # the scale transfer and the operating strength at the smoke preset's own knobs
    shear_knobs = {
        "fidelity": SMOKE,
        "shear_speed_m_s": None,
        "shear_local_damping": None,
        "shear_ramp_mm": None,
    }
    config["scale_transfer"].update(
        grouser_lambda=1.4,
        grouser_scales=[1.0, 1.5],
        deep_bed_factor=1.5,
        packing_seeds=[1],
        record_interval_mm=None,
        **shear_knobs,
    )
    config["operating_strength"].update(normal_stresses_kpa=[None, 10], packing_seeds=[1], **shear_knobs)
    config["fidelity_study"].update(
        base_preset=SMOKE,
        ladders={"radius_scale": [3.0, 2.0], "timestep_safety": [0.8, 0.5]},
        packing_seeds=[1, 2],
        presets=["coarse", SMOKE],
    )
    return config
