"""What a plausible result at the edges of the pipeline's range is (issue 8, point 2), shared by
the stability suite's fast part (tests/test_stability.py) and its DEM extremes at the study's
draft size (validation/test_stability_extremes.py). The measurements behind the tolerances are
in docs/stability.md."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dpnc.config import soil_strength
from dpnc.curves import peak_shear_stress
from dpnc.runner import FAILURE_REASONS
from dpnc.traction import coulomb_shear_strength

GROUSER_RATIOS = (0.2, 0.4, 1.4, 2.0)
NORMAL_STRESSES_KPA = (5.0, 200.0)
SLIPS = (0.0, 1e-4, 1.0)
REFERENCE_STRESS_KPA = 50.0  # the direct-shear case the time step and precision vary
NEAR_CRITICAL_SAFETY = 0.9  # of GlobalStiffnessTimeStepper's critical time step
# The draft direct-shear scene (bonds of 19 kPa) ran at 2.0 x the stepper's estimate (a
# Gershgorin bound, sqrt(2 m / K), so the true limit lies above it) and blew up from 2.4 on.
BEYOND_LIMIT_SAFETY = 2.5
GROUSER_SHEAR_DISTANCE_M = 2e-3  # the stability of the grouser scene shows within 2 mm
TRACTION_LAW = "magic_formula"  # the study's law (paper eq. 8)

# Plausibility. Draft peaks (moving average over calibration.peak_window_mm) measured between
# 0.78 and 1.14 of the target's c + sigma tan(phi) (bonds of 19 and of 20 kPa), and every record
# of every case at most 1.3 x strength_limit_pa (the grouser curves' first record, the plate's
# start-up impact, reached 1.03 at lambda 1.4): the floor and the factor leave room for a
# recalibration but not for a dead sample (no bonds) or a blow-up.
PEAK_FLOOR = 0.5
STRENGTH_FACTOR = 2.0
# Replicates of the reference case (packing seeds 1-4, double, bonds of 19 kPa): peaks 7.28-7.84
# kPa (sd 0.25 kPa), bonds installed 2,482-2,506, consolidated heights 19.16-19.22 mm. A change of
# time step or of precision must not move a result by more than a change of packing does: the peak
# within 3 sd of the difference of two replicates (15 %), bonds within 2 %, the height within
# 0.5 %.
PEAK_REPLICATE_TOLERANCE = 0.15
BONDS_REPLICATE_TOLERANCE = 0.02
HEIGHT_REPLICATE_TOLERANCE = 0.005

HEALTH_REASONS = set(FAILURE_REASONS.values())


# --- what a plausible curve is ---------------------------------------------------------------


def coulomb_strength_pa(config: dict, normal_stress_pa: float) -> float:
    """c + sigma tan(phi) of the target soil, Pa (docs/model.md section 2)."""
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
    return (
        coulomb_shear_strength(cohesion, friction_angle, normal_stress_pa) + grouser_ratio * face_resistance
    )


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
