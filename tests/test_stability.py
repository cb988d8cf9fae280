"""The stability suite (issue 8, point 2), its fast part: the config at the edges of its range
and fits on degenerate curves. The DEM cases (grouser ratios 0.2-2.0, normal stresses 5 and
200 kPa, the time step near and beyond critical, long double) run at the study's draft size as
a validation: validation/test_stability_extremes.py (make validate TARGETS=stability_extremes).

Every case ends in a stable, plausible result or in a named refusal (a config error naming the
key and its range, a ValueError saying why), never in a silent garbage result. Everything here
is marked ``stability``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from stability_criteria import (
    BEYOND_LIMIT_SAFETY,
    GROUSER_RATIOS,
    NEAR_CRITICAL_SAFETY,
    NORMAL_STRESSES_KPA,
    SLIPS,
    assert_sane_fit,
)

from dpnc.config import ConfigError, validate_config
from dpnc.fitting import fit_law
from dpnc.laws import LAWS

pytestmark = pytest.mark.stability


# --- the config accepts the suite's values and refuses what is beyond ------------------------


def test_the_suite_values_are_accepted_by_the_config(config):
    config["fidelity"] = "draft"  # the suite's DEM cases run at draft (validation/test_stability_extremes.py)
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


# --- fits on degenerate curves ---------------------------------------------------------------

J_M = np.linspace(0.0, 5e-3, 101)  # DEM-like: 0.05 mm records over 5 mm
RISE = 4e3 * -np.expm1(-J_M / 5e-4)  # a Janosi-Hanamoto rise, Pa
SPIKE = np.where(np.arange(J_M.size) == 40, 5e3, 0.0)  # one record, nothing else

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
    shape=hnp.arrays(
        np.float64, st.integers(1, 30), elements=st.floats(-1.0, 1.0) | st.sampled_from([0.0, 1.0])
    ),
    decade=st.integers(-120, 120),
)
def test_any_curve_gets_a_sane_fit_or_a_named_refusal(law, shape, decade):
    j = np.linspace(0.0, 5e-3, shape.size)
    tau = shape * 10.0**decade
    try:
        fit = fit_law(law, j, tau)
    except ValueError as error:
        assert str(error).startswith("curve: ")  # says which input and why
        return
    assert_sane_fit(fit, j, tau)
