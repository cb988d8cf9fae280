"""The stability suite (issue 8, point 2): the pipeline at the edges of its range.

Every case ends in a stable, plausible result or in a named refusal (a config error naming the
key and its range, a scene failure with its DPNC-FAILURE reason, a ValueError saying why), never
in a silent garbage curve:

* grouser ratio lambda = 0.2, 0.4, 1.4 and 2.0 (the grouser scene on the draft bed) and, from
  each curve's fitted law, the vehicle's traction at slip 0, 1e-4 and 1;
* normal stress 5 and 200 kPa (the direct-shear scene);
* the time step at 0.9 of the critical one, and beyond the scene's stability limit;
* long double against double (the direct-shear scene);
* fits on degenerate curves.

Everything here is marked ``stability`` (``pytest -m "not stability"`` skips the suite); the cases
that run YADE are also marked ``dem``, so ``-m "not dem"`` keeps only the fast ones. Scenes run
at draft fidelity. A curve reaches a test only if the scene's health monitor passed it (no NaN,
no escaped disc, no runaway kinetic energy, the normal stress held); the tests then check that it
is plausible. The measurements behind the tolerances are in the README ("Stability suite").
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from dpnc.config import (ConfigError, direct_shear_parameters, grouser_shear_parameters, soil_strength,
                         validate_config)
from dpnc.curves import peak_shear_stress, read_curve
from dpnc.fitting import fit_law
from dpnc.laws import LAWS
from dpnc.runner import FAILURE_REASONS, SceneFailed
from dpnc.traction import coulomb_shear_strength, dynamic_traction, full_scale_law
from dpnc.vehicle import Vehicle
from draft_scenes import run_in, scene_outputs

pytestmark = [pytest.mark.stability, pytest.mark.wall_minutes(16)]

GROUSER_RATIOS = (0.2, 0.4, 1.4, 2.0)
NORMAL_STRESSES_KPA = (5.0, 200.0)
SLIPS = (0.0, 1e-4, 1.0)
REFERENCE_STRESS_KPA = 50.0           # the direct-shear case the time step and precision vary
NEAR_CRITICAL_SAFETY = 0.9            # of GlobalStiffnessTimeStepper's critical time step
# The draft direct-shear scene (bonds of 19 kPa) ran at 2.0 x the stepper's estimate (a
# Gershgorin bound, sqrt(2 m / K), so the true limit lies above it) and blew up from 2.4 on.
BEYOND_LIMIT_SAFETY = 2.5
GROUSER_SHEAR_DISTANCE_M = 2e-3       # the stability of the grouser scene shows within 2 mm
TRACTION_LAW = "magic_formula"        # the study's law (paper eq. 8)

# Plausibility. Draft peaks (moving average over calibration.peak_window_mm) measured between
# 0.78 and 1.14 of the target's c + sigma tan(phi) (bonds of 19 and of 20 kPa), and every record
# of every case at most 1.3 x strength_limit_pa (the grouser curves' first record, the plate's
# start-up impact, reached 1.03 at lambda 1.4): the floor and the factor leave room for a
# recalibration but not for a dead sample (no bonds) or a blow-up.
PEAK_FLOOR = 0.5
STRENGTH_FACTOR = 2.0
# Replicates of the reference case (packing seeds 1-4, double, bonds of 19 kPa): peaks
# 7.28-7.84 kPa (sd 0.25 kPa), bonds installed 2,482-2,506, consolidated heights 19.16-19.22 mm. A change of time step or of
# precision must not move a result by more than a change of packing does: the peak within 3 sd of
# the difference of two replicates (15 %), bonds within 2 %, the height within 0.5 %.
PEAK_REPLICATE_TOLERANCE = 0.15
BONDS_REPLICATE_TOLERANCE = 0.02
HEIGHT_REPLICATE_TOLERANCE = 0.005

HEALTH_REASONS = set(FAILURE_REASONS.values())


# --- what a plausible curve is ---------------------------------------------------------------


def coulomb_strength_pa(config: dict, normal_stress_pa: float) -> float:
    """c + sigma tan(phi) of the target soil, Pa (MODEL.md section 2)."""
    return coulomb_shear_strength(*soil_strength(config["soil"]), normal_stress_pa)


def strength_limit_pa(config: dict, normal_stress_pa: float, grouser_ratio: float = 0.0) -> float:
    """The most shear stress the target soil resists on the plate, Pa.

    The Coulomb strength on the shear plane plus, for a grouser plate, Rankine's passive
    resistance on the grouser faces, lambda (Kp sigma + 2 c sqrt(Kp)) per unit plate area with
    Kp = tan^2(45 deg + phi / 2): a plate with more grouser face per length pushes more soil.
    """
    cohesion, friction_angle = soil_strength(config["soil"])
    passive = math.tan(math.pi / 4 + friction_angle / 2) ** 2
    face_resistance = passive * normal_stress_pa + 2 * cohesion * math.sqrt(passive)
    return coulomb_shear_strength(cohesion, friction_angle, normal_stress_pa) + grouser_ratio * face_resistance


def assert_plausible(curve, parameters: dict, config: dict, grouser_ratio: float = 0.0) -> float:
    """Normal stress held, full shear distance, tau bounded and positive; returns the peak, Pa."""
    target = parameters["normal_stress_pa"]
    assert np.all(np.isfinite(curve.shear_stress))
    assert np.all(np.abs(curve.normal_stress - target) <= parameters["normal_stress_tolerance"] * target)
    assert curve.shear_displacement[-1] == pytest.approx(parameters["shear_distance_m"], rel=0.02)
    window = 1e-3 * config["calibration"]["peak_window_mm"]
    peak, _ = peak_shear_stress(curve.shear_displacement, curve.shear_stress, window)
    assert peak >= PEAK_FLOOR * coulomb_strength_pa(config, target)
    limit = strength_limit_pa(config, target, grouser_ratio)
    assert np.max(np.abs(curve.shear_stress)) <= STRENGTH_FACTOR * limit
    assert curve.shear_stress.mean() > 0.0
    return peak


def peak_of(curve, config: dict) -> float:
    window = 1e-3 * config["calibration"]["peak_window_mm"]
    return peak_shear_stress(curve.shear_displacement, curve.shear_stress, window)[0]


# --- the config accepts the suite's values and refuses what is beyond ------------------------


def test_the_suite_values_are_accepted_by_the_config(config):
    config["grouser"]["lambdas"] = list(GROUSER_RATIOS)
    config["track_check"]["lambdas"] = list(GROUSER_RATIOS)  # a check's lambdas are the sweep's
    config["track_check"]["steady_periods"] = 8
    config["direct_shear"]["normal_stresses_kpa"] = list(NORMAL_STRESSES_KPA)
    config["traction"]["slips"] = list(SLIPS)
    config["dem_soil"]["timestep_safety"] = NEAR_CRITICAL_SAFETY
    validate_config(config)


@pytest.mark.parametrize("safety", [1.01, BEYOND_LIMIT_SAFETY])
def test_a_time_step_beyond_critical_is_refused_by_the_config(config, safety):
    config["dem_soil"]["timestep_safety"] = safety
    with pytest.raises(ConfigError, match=r"'dem_soil\.timestep_safety'.*<= 1\.0"):
        validate_config(config)


# --- direct shear: normal stress, time step, precision ---------------------------------------


def run_direct_shear(folder, parameters: dict, precision: str = "double"):
    outputs = run_in(folder, "direct_shear.py.j2", parameters, precision=precision, timeout_s=1800)
    return read_curve(outputs["curve.csv"]), json.loads(outputs["summary.json"].read_text())


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory, study_config):
    """The draft direct shear at 50 kPa as configured (double, time step 0.5 of critical)."""
    parameters = direct_shear_parameters(study_config, REFERENCE_STRESS_KPA, "draft")
    return run_direct_shear(tmp_path_factory.mktemp("reference"), parameters)


def assert_within_replicate_scatter(run, reference, config):
    (curve, summary), (reference_curve, reference_summary) = run, reference
    assert peak_of(curve, config) == pytest.approx(peak_of(reference_curve, config),
                                                   rel=PEAK_REPLICATE_TOLERANCE)
    assert summary["bonds_installed"] == pytest.approx(reference_summary["bonds_installed"],
                                                       rel=BONDS_REPLICATE_TOLERANCE)
    assert summary["sample_height_m"] == pytest.approx(reference_summary["sample_height_m"],
                                                       rel=HEIGHT_REPLICATE_TOLERANCE)


@pytest.mark.dem
@pytest.mark.parametrize("normal_stress_kpa", NORMAL_STRESSES_KPA)
def test_direct_shear_at_extreme_normal_stress_is_plausible(tmp_path, study_config,
                                                            normal_stress_kpa):
    parameters = direct_shear_parameters(study_config, normal_stress_kpa, "draft")
    curve, summary = run_direct_shear(tmp_path, parameters)
    assert_plausible(curve, parameters, study_config)
    assert summary["bonds_installed"] > summary["particles"]


@pytest.mark.dem
def test_the_reference_run_is_plausible(reference_run, study_config):
    curve, _ = reference_run
    assert_plausible(curve, direct_shear_parameters(study_config, REFERENCE_STRESS_KPA, "draft"),
                     study_config)


@pytest.mark.dem
def test_a_time_step_near_critical_agrees_with_the_default(tmp_path, study_config, reference_run):
    parameters = direct_shear_parameters(study_config, REFERENCE_STRESS_KPA, "draft")
    parameters["timestep_safety"] = NEAR_CRITICAL_SAFETY
    run = run_direct_shear(tmp_path, parameters)
    assert_plausible(run[0], parameters, study_config)
    assert run[1]["timestep_s"] > reference_run[1]["timestep_s"]
    assert_within_replicate_scatter(run, reference_run, study_config)


@pytest.mark.dem
def test_a_time_step_beyond_the_stability_limit_is_a_named_failure(tmp_path, study_config):
    parameters = direct_shear_parameters(study_config, REFERENCE_STRESS_KPA, "draft")
    parameters["timestep_safety"] = BEYOND_LIMIT_SAFETY
    with pytest.raises(SceneFailed) as raised:
        run_direct_shear(tmp_path, parameters)
    assert raised.value.reason in HEALTH_REASONS
    assert f"DPNC-FAILURE {raised.value.reason}" in raised.value.detail
    assert not any(path.exists() for path in scene_outputs(parameters, tmp_path).values())


@pytest.mark.dem
def test_long_double_agrees_with_double(tmp_path, study_config, reference_run):
    parameters = direct_shear_parameters(study_config, REFERENCE_STRESS_KPA, "draft")
    run = run_direct_shear(tmp_path, parameters, precision="longdouble")
    assert_plausible(run[0], parameters, study_config)
    assert_within_replicate_scatter(run, reference_run, study_config)


# --- grouser shear at the extreme grouser ratios, and the traction it gives -----------------


@pytest.fixture(scope="module", params=GROUSER_RATIOS, ids=lambda ratio: f"lambda{ratio:g}")
def grouser_run(request, tmp_path_factory, study_config, grouser_bed):
    """(parameters, curve, summary) of a 2 mm grouser shear on the draft bed, per lambda."""
    bed_state, _ = grouser_bed
    parameters = grouser_shear_parameters(study_config, request.param, str(bed_state), "draft")
    parameters["shear_distance_m"] = GROUSER_SHEAR_DISTANCE_M
    outputs = run_in(tmp_path_factory.mktemp(f"grouser_lambda{request.param:g}"),
                     "grouser_shear.py.j2", parameters)
    return parameters, read_curve(outputs["curve.csv"]), json.loads(outputs["summary.json"].read_text())


@pytest.mark.dem
def test_grouser_shear_is_plausible(grouser_run, study_config):
    parameters, curve, summary = grouser_run
    ratio = parameters["grouser_ratio"]
    assert_plausible(curve, parameters, study_config, grouser_ratio=ratio)
    assert summary["grouser_height_m"] / summary["grouser_spacing_m"] == pytest.approx(ratio)
    assert summary["grouser_count"] * summary["grouser_spacing_m"] == pytest.approx(
        1e-3 * study_config["grouser"]["bed_length_mm"])
    assert summary["bonds_installed"] > 0
    # the plate neither sinks through the bed nor lifts off it by a grouser height
    assert np.max(np.abs(curve.columns["sinkage_m"])) < summary["grouser_height_m"]


@pytest.mark.dem
def test_the_traction_of_the_fitted_law_is_sound_at_slip_0_1e4_and_1(grouser_run, study_config):
    parameters, curve, summary = grouser_run
    fit = fit_law(TRACTION_LAW, curve.shear_displacement, curve.shear_stress)
    assert_sane_fit(fit, curve.shear_displacement, curve.shear_stress)
    vehicle = Vehicle.from_config(study_config["vehicle"]).with_grouser_ratio(
        parameters["grouser_ratio"])
    law = full_scale_law(fit.evaluate, summary["grouser_height_m"], vehicle.grouser_height)
    result = dynamic_traction(law, SLIPS, vehicle.track_length, vehicle.total_width,
                              vehicle.grouser_spacing, study_config["traction"]["phases_per_period"])
    for name in ("force", "mean", "min", "max", "static", "ratio", "fluctuation"):
        assert np.all(np.isfinite(getattr(result, name))), name
    at_rest, moving = SLIPS.index(0.0), [index for index, slip in enumerate(SLIPS) if slip > 0]
    assert result.static[at_rest] == 0.0 and np.all(result.force[at_rest] == 0.0)
    assert 0.0 < result.ratio[at_rest] <= 1.0  # the small-slip limit, not 0 / 0
    # MODEL.md section 3: no law with tau <= tau_max gives more than A tau_max
    area = vehicle.track_length * vehicle.total_width
    bound = area * fit.params["tau_max"] * (1 + 1e-9)
    assert np.all((result.static[moving] > 0.0) & (result.static[moving] <= bound))
    assert np.all((result.mean[moving] > 0.0) & (result.max[moving] <= bound))


# --- fits on degenerate curves ---------------------------------------------------------------

J_M = np.linspace(0.0, 5e-3, 101)                        # DEM-like: 0.05 mm records over 5 mm
RISE = 4e3 * -np.expm1(-J_M / 5e-4)                      # a Janosi-Hanamoto rise, Pa
SPIKE = np.where(np.arange(J_M.size) == 40, 5e3, 0.0)    # one record, nothing else

REFUSED_CURVES = {
    "constant": (J_M, np.full(J_M.size, 4e3), "flat"),
    "all zero": (J_M, np.zeros(J_M.size), "flat"),
    "single point": (J_M[:1], RISE[:1], "at least"),
    "NaN in the data": (J_M, np.where(J_M > 2e-3, np.nan, RISE), "finite"),
    "stress out of double's range": (J_M, 1e120 * RISE, r"outside \[1e-100, 1e\+100\] Pa"),
}
FITTED_CURVES = {
    "monotone linear": 1e6 * J_M,
    "pure spike": SPIKE,
    "spike on a rise": RISE + 10 * SPIKE,
    "constant but for round-off": np.full(J_M.size, 4e3) + 1e-9 * np.sin(np.arange(J_M.size)),
}


def assert_sane_fit(fit, j, tau):
    """Finite parameters in their physical ranges and search bounds, finite quality figures,
    and a fitted law within the data's stress scale (the tau_max search reaches 3 max |tau|)."""
    for parameter in fit.spec.parameters:
        value = fit.params[parameter.name]
        assert parameter.contains(value), (parameter.name, value)
        low, high = fit.search_bounds[parameter.name]
        assert low <= value <= high, (parameter.name, value)
    assert all(math.isfinite(value) for value in (fit.r2, fit.rmse, fit.aic, fit.bic))
    assert fit.r2 <= 1.0
    assert not np.any(np.isnan(fit.covariance))
    fitted = fit.evaluate(j)
    assert np.all(np.isfinite(fitted))
    assert np.max(np.abs(fitted)) <= 3.0 * np.max(np.abs(tau))


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize("case", sorted(REFUSED_CURVES))
def test_a_curve_that_cannot_be_fitted_is_refused_by_name(law, case):
    j, tau, message = REFUSED_CURVES[case]
    with pytest.raises(ValueError, match=message):
        fit_law(law, j, tau)


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize("case", sorted(FITTED_CURVES))
def test_a_degenerate_curve_that_can_be_fitted_gets_sane_parameters(law, case):
    tau = FITTED_CURVES[case]
    fit = fit_law(law, J_M, tau)
    assert_sane_fit(fit, J_M, tau)
    if case == "monotone linear":
        assert fit.r2 > 0.98


@pytest.mark.parametrize("law", sorted(LAWS))
def test_the_fit_is_the_same_at_the_ends_of_the_stress_range(law):
    scale = 1e90  # 1e-90 and 1e90 Pa: in range; sums of squares in Pa^2 would overflow
    reference = fit_law(law, J_M, RISE)
    for factor in (1.0 / scale, scale):
        fit = fit_law(law, J_M, factor * RISE)
        assert_sane_fit(fit, J_M, factor * RISE)
        assert fit.r2 == pytest.approx(reference.r2, abs=1e-9)
        assert fit.params["tau_max"] == pytest.approx(factor * reference.params["tau_max"], rel=1e-6)
        assert np.all(np.isfinite(fit.covariance)) == np.all(np.isfinite(reference.covariance))


@settings(max_examples=12, deadline=None)
@given(
    law=st.sampled_from(sorted(LAWS)),
    shape=hnp.arrays(np.float64, st.integers(1, 30),
                     elements=st.floats(-1.0, 1.0) | st.sampled_from([0.0, 1.0])),
    decade=st.integers(-120, 120),
)
def test_any_curve_gets_a_sane_fit_or_a_named_refusal(law, shape, decade):
    j = np.linspace(0.0, 5e-3, shape.size)
    tau = shape * 10.0 ** decade
    try:
        fit = fit_law(law, j, tau)
    except ValueError as error:
        assert str(error).startswith("curve: ")  # says which input and why
        return
    assert_sane_fit(fit, j, tau)
