"""The stability suite's DEM extremes (issue 8, point 2) at the study's draft size: the pipeline
at the edges of its range, each case a stable, plausible result or a named failure:

* grouser ratio lambda = 0.2, 0.4, 1.4 and 2.0 (the grouser scene on the draft bed) and, from
  each curve's fitted law, the vehicle's traction at slip 0, 1e-4 and 1;
* normal stress 5 and 200 kPa (the direct-shear scene);
* the time step at 0.9 of the critical one, and beyond the scene's stability limit;
* long double against double (the direct-shear scene).

A curve reaches a test only if the scene's health monitor passed it (no NaN, no escaped disc,
no runaway kinetic energy, the normal stress held); the tests then check that it is plausible
(tests/stability_criteria.py). The fast part of the suite is tests/test_stability.py.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from draft_scenes import run_in, scene_outputs
from stability_criteria import (
    BEYOND_LIMIT_SAFETY,
    BONDS_REPLICATE_TOLERANCE,
    GROUSER_RATIOS,
    GROUSER_SHEAR_DISTANCE_M,
    HEALTH_REASONS,
    HEIGHT_REPLICATE_TOLERANCE,
    NEAR_CRITICAL_SAFETY,
    NORMAL_STRESSES_KPA,
    PEAK_REPLICATE_TOLERANCE,
    REFERENCE_STRESS_KPA,
    SLIPS,
    TRACTION_LAW,
    assert_plausible,
    assert_sane_fit,
    coulomb_strength_pa,
    peak_of,
    strength_limit_pa,
)

from dpnc.curves import read_curve
from dpnc.fitting import fit_law
from dpnc.runner import SceneFailed
from dpnc.scenes.direct_shear import direct_shear_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters
from dpnc.scenes.shared import SceneFidelity
from dpnc.traction import dynamic_traction, full_scale_law
from dpnc.vehicle import Vehicle

pytestmark = [pytest.mark.stability, pytest.mark.dem, pytest.mark.wall_minutes(16)]


# --- direct shear: normal stress, time step, precision ---------------------------------------


def draft_direct_shear(config: dict, normal_stress_kpa: float) -> dict:
    """The direct-shear scene's parameters at draft fidelity."""
    return direct_shear_parameters(config, normal_stress_kpa, SceneFidelity.from_preset(config, "draft"))


def run_direct_shear(folder, parameters: dict, precision: str = "double"):
    outputs = run_in(folder, "direct_shear.py.j2", parameters, precision=precision, timeout_s=1800)
    return read_curve(outputs["curve.csv"]), json.loads(outputs["summary.json"].read_text())


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory, study_config):
    """The draft direct shear at 50 kPa as configured (double, time step 0.5 of critical)."""
    parameters = draft_direct_shear(study_config, REFERENCE_STRESS_KPA)
    return run_direct_shear(tmp_path_factory.mktemp("reference"), parameters)


def run_figures(run, parameters: dict, config: dict, grouser_ratio: float = 0.0) -> dict:
    """What a validation record keeps of a run: its peak and largest |tau| against the target
    soil's strength and limit, the packing's bonds and height, its time step and CPU time."""
    curve, summary = run
    target = parameters["normal_stress_pa"]
    return {
        "normal_stress_pa": target,
        "peak_pa": peak_of(curve, config),
        "peak_over_coulomb_strength": peak_of(curve, config) / coulomb_strength_pa(config, target),
        "max_abs_tau_over_strength_limit": float(np.max(np.abs(curve.shear_stress)))
        / strength_limit_pa(config, target, grouser_ratio),
        "normal_stress_largest_drift": float(np.max(np.abs(curve.normal_stress - target)) / target),
        **{
            key: summary.get(key)
            for key in ("particles", "bonds_installed", "sample_height_m", "timestep_s", "cpu_time_s")
        },
    }


def draft_config(config: dict) -> dict:
    return dict(config, fidelity="draft")


def assert_within_replicate_scatter(run, reference, config):
    (curve, summary), (reference_curve, reference_summary) = run, reference
    assert peak_of(curve, config) == pytest.approx(
        peak_of(reference_curve, config), rel=PEAK_REPLICATE_TOLERANCE
    )
    assert summary["bonds_installed"] == pytest.approx(
        reference_summary["bonds_installed"], rel=BONDS_REPLICATE_TOLERANCE
    )
    assert summary["sample_height_m"] == pytest.approx(
        reference_summary["sample_height_m"], rel=HEIGHT_REPLICATE_TOLERANCE
    )


@pytest.mark.dem
@pytest.mark.parametrize("normal_stress_kpa", NORMAL_STRESSES_KPA)
def test_direct_shear_at_extreme_normal_stress_is_plausible(
    tmp_path, study_config, normal_stress_kpa, validation_record
):
    parameters = draft_direct_shear(study_config, normal_stress_kpa)
    curve, summary = run_direct_shear(tmp_path, parameters)
    validation_record(draft_config(study_config), run_figures((curve, summary), parameters, study_config))
    assert_plausible(curve, parameters, study_config)
    assert summary["bonds_installed"] > summary["particles"]


@pytest.mark.dem
def test_the_reference_run_is_plausible(reference_run, study_config, validation_record):
    curve, _ = reference_run
    parameters = draft_direct_shear(study_config, REFERENCE_STRESS_KPA)
    validation_record(draft_config(study_config), run_figures(reference_run, parameters, study_config))
    assert_plausible(curve, parameters, study_config)


@pytest.mark.dem
def test_a_time_step_near_critical_agrees_with_the_default(
    tmp_path, study_config, reference_run, validation_record
):
    parameters = draft_direct_shear(study_config, REFERENCE_STRESS_KPA)
    parameters["timestep_safety"] = NEAR_CRITICAL_SAFETY
    run = run_direct_shear(tmp_path, parameters)
    validation_record(
        draft_config(study_config),
        {
            "timestep_safety": NEAR_CRITICAL_SAFETY,
            **run_figures(run, parameters, study_config),
            "reference_peak_pa": peak_of(reference_run[0], study_config),
            "reference_bonds_installed": reference_run[1]["bonds_installed"],
            "reference_sample_height_m": reference_run[1]["sample_height_m"],
        },
    )
    assert_plausible(run[0], parameters, study_config)
    assert run[1]["timestep_s"] > reference_run[1]["timestep_s"]
    assert_within_replicate_scatter(run, reference_run, study_config)


@pytest.mark.dem
def test_a_time_step_beyond_the_stability_limit_is_a_named_failure(tmp_path, study_config, validation_record):
    parameters = draft_direct_shear(study_config, REFERENCE_STRESS_KPA)
    parameters["timestep_safety"] = BEYOND_LIMIT_SAFETY
    with pytest.raises(SceneFailed) as raised:
        run_direct_shear(tmp_path, parameters)
    validation_record(
        draft_config(study_config),
        {
            "timestep_safety": BEYOND_LIMIT_SAFETY,
            "reason": raised.value.reason,
            "detail": raised.value.detail.splitlines()[-1],
        },
    )
    assert raised.value.reason in HEALTH_REASONS
    assert f"DPNC-FAILURE {raised.value.reason}" in raised.value.detail
    assert not any(path.exists() for path in scene_outputs(parameters, tmp_path).values())


@pytest.mark.dem
def test_long_double_agrees_with_double(tmp_path, study_config, reference_run, validation_record):
    parameters = draft_direct_shear(study_config, REFERENCE_STRESS_KPA)
    run = run_direct_shear(tmp_path, parameters, precision="longdouble")
    validation_record(
        draft_config(study_config),
        {
            "precision": "longdouble",
            **run_figures(run, parameters, study_config),
            "reference_peak_pa": peak_of(reference_run[0], study_config),
            "reference_cpu_time_s": reference_run[1].get("cpu_time_s"),
        },
    )
    assert_plausible(run[0], parameters, study_config)
    assert_within_replicate_scatter(run, reference_run, study_config)


# --- grouser shear at the extreme grouser ratios, and the traction it gives -----------------


@pytest.fixture(scope="module", params=GROUSER_RATIOS, ids=lambda ratio: f"lambda{ratio:g}")
def grouser_run(request, tmp_path_factory, study_config, grouser_bed):
    """(parameters, curve, summary) of a 2 mm grouser shear on the draft bed, per lambda."""
    bed_state, _ = grouser_bed
    parameters = grouser_shear_parameters(
        study_config, request.param, str(bed_state), SceneFidelity.from_preset(study_config, "draft")
    )
    parameters["shear_distance_m"] = GROUSER_SHEAR_DISTANCE_M
    outputs = run_in(
        tmp_path_factory.mktemp(f"grouser_lambda{request.param:g}"), "grouser_shear.py.j2", parameters
    )
    return parameters, read_curve(outputs["curve.csv"]), json.loads(outputs["summary.json"].read_text())


@pytest.mark.dem
def test_grouser_shear_is_plausible(grouser_run, study_config, validation_record):
    parameters, curve, summary = grouser_run
    ratio = parameters["grouser_ratio"]
    validation_record(
        draft_config(study_config),
        {
            "grouser_ratio": ratio,
            **run_figures((curve, summary), parameters, study_config, grouser_ratio=ratio),
            "largest_sinkage_over_grouser_height": float(np.max(np.abs(curve.columns["sinkage_m"])))
            / summary["grouser_height_m"],
        },
    )
    assert_plausible(curve, parameters, study_config, grouser_ratio=ratio)
    assert summary["grouser_height_m"] / summary["grouser_spacing_m"] == pytest.approx(ratio)
    assert summary["grouser_count"] * summary["grouser_spacing_m"] == pytest.approx(
        1e-3 * study_config["grouser"]["bed_length_mm"]
    )
    assert summary["bonds_installed"] > 0
    # the plate neither sinks through the bed nor lifts off it by a grouser height
    assert np.max(np.abs(curve.columns["sinkage_m"])) < summary["grouser_height_m"]


@pytest.mark.dem
def test_the_traction_of_the_fitted_law_is_sound_at_slip_0_1e4_and_1(
    grouser_run, study_config, validation_record
):
    parameters, curve, summary = grouser_run
    fit = fit_law(TRACTION_LAW, curve.shear_displacement, curve.shear_stress)
    assert_sane_fit(fit, curve.shear_displacement, curve.shear_stress)
    vehicle = Vehicle.from_config(study_config["vehicle"]).with_grouser_ratio(parameters["grouser_ratio"])
    law = full_scale_law(fit.evaluate, summary["grouser_height_m"], vehicle.grouser_height)
    result = dynamic_traction(
        law,
        SLIPS,
        vehicle.track_length,
        vehicle.total_width,
        vehicle.grouser_spacing,
        study_config["traction"]["phases_per_period"],
    )
    for name in ("force", "mean", "min", "max", "static", "ratio", "fluctuation"):
        assert np.all(np.isfinite(getattr(result, name))), name
    at_rest, moving = SLIPS.index(0.0), [index for index, slip in enumerate(SLIPS) if slip > 0]
    assert result.static[at_rest] == 0.0 and np.all(result.force[at_rest] == 0.0)
    assert 0.0 < result.ratio[at_rest] <= 1.0  # the small-slip limit, not 0 / 0
    # docs/model.md section 3: no law with tau <= tau_max gives more than A tau_max
    area = vehicle.track_length * vehicle.total_width
    bound = area * fit.params["tau_max"] * (1 + 1e-9)
    validation_record(
        draft_config(study_config),
        {
            "grouser_ratio": parameters["grouser_ratio"],
            "slips": list(SLIPS),
            "tau_max_pa": fit.params["tau_max"],
            "static_n": result.static.tolist(),
            "mean_n": result.mean.tolist(),
            "max_n": result.max.tolist(),
            "ratio_fd_fs": result.ratio.tolist(),
            "bound_area_tau_max_n": bound,
        },
    )
    assert np.all((result.static[moving] > 0.0) & (result.static[moving] <= bound))
    assert np.all((result.mean[moving] > 0.0) & (result.max[moving] <= bound))
