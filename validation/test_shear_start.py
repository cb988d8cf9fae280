"""How a boundary starts to shear (issue 27, point 1), measured on the same packings: the draft
direct shear at the grouser scenes' normal stress and at 25 kPa, and the draft grouser scene at
Kunlong 500's lambda (0.62), each with the committed start (local damping 0.2 while shearing,
full speed at once) against a ramped start, no damping while shearing, and both.

Every case must run without a health failure (a shear with no local damping included); the
record keeps what the knobs change: the peak (a moving average over calibration.peak_window_mm),
the first record (the start-up impact), the residual (the last fifth's mean), the moving side's
reading above the stationary side's, and the wall time."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from draft_scenes import run_in

from dpnc.curves import peak_shear_stress, read_curve
from dpnc.runner import SceneFailed
from dpnc.scenes.direct_shear import direct_shear_parameters
from dpnc.scenes.geometry import grouser_normal_stress
from dpnc.scenes.grouser_shear import grouser_shear_parameters

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(10)]

FIDELITY = "draft"
STARTS = {  # name: (dem_soil.shear_local_damping, dem_soil.shear_ramp_mm)
    "committed": (0.2, 0.0),
    "ramped": (0.2, 0.5),
    "undamped": (0.0, 0.0),
    "undamped_ramped": (0.0, 0.5),
}
GROUSER_RATIO = 0.62
SCENES = ("direct_shear_grouser_stress", "direct_shear_25kpa", "grouser_shear_lambda0.62")


def start_config(study_config: dict, start: str) -> dict:
    config = copy.deepcopy(study_config)
    config["fidelity"] = FIDELITY
    damping, ramp = STARTS[start]
    config["dem_soil"].update(shear_local_damping=damping, shear_ramp_mm=ramp)
    return config


def scene_parameters(config: dict, scene: str, bed_state: str) -> tuple[str, dict]:
    if scene == "direct_shear_grouser_stress":
        return "direct_shear.py.j2", direct_shear_parameters(config, 1e-3 * grouser_normal_stress(config))
    if scene == "direct_shear_25kpa":
        return "direct_shear.py.j2", direct_shear_parameters(config, 25)
    return "grouser_shear.py.j2", grouser_shear_parameters(config, GROUSER_RATIO, bed_state)


@pytest.mark.parametrize("start", sorted(STARTS))
@pytest.mark.parametrize("scene", SCENES)
def test_the_scene_shears_healthy_from_each_start(
    tmp_path, study_config, grouser_bed, scene, start, validation_record
):
    config = start_config(study_config, start)
    template, parameters = scene_parameters(config, scene, str(grouser_bed[0]))
    base_figures = {
        "scene": scene,
        "start": start,
        "shear_local_damping": STARTS[start][0],
        "shear_ramp_mm": STARTS[start][1],
        "normal_stress_pa": parameters["normal_stress_pa"],
    }
    try:
        outputs = run_in(tmp_path, template, parameters)
    except SceneFailed as failure:
        validation_record(
            config, {**base_figures, "failure": failure.reason, "detail": failure.detail.splitlines()[-1]}
        )
        pytest.fail(f"{scene} from the {start} start: {failure}")
    curve = read_curve(outputs["curve.csv"])
    summary = json.loads(outputs["summary.json"].read_text())
    window = 1e-3 * config["calibration"]["peak_window_mm"]
    peak, at = peak_shear_stress(curve.shear_displacement, curve.shear_stress, window)
    tail = curve.shear_stress[int(0.8 * curve.shear_stress.size) :]
    validation_record(
        config,
        {
            **base_figures,
            "tau_max_pa": peak,
            "tau_max_at_m": at,
            "tau_res_pa": float(tail.mean()),
            "first_record_pa": float(curve.shear_stress[0]),
            "moving_minus_stationary_mean_pa": summary["moving_minus_stationary_mean_pa"],
            "moving_minus_stationary_max_pa": summary["moving_minus_stationary_max_pa"],
            "normal_stress_largest_drift": float(
                np.max(np.abs(curve.normal_stress - parameters["normal_stress_pa"]))
                / parameters["normal_stress_pa"]
            ),
            "wall_time_s": summary["wall_time_s"],
            "particles": summary["particles"],
        },
    )
    assert summary["shear_local_damping"] == STARTS[start][0]
    assert curve.shear_displacement[-1] == pytest.approx(parameters["shear_distance_m"], rel=0.02)
    assert np.all(np.isfinite(curve.shear_stress)) and peak > 0
