"""The shear laws of dpnc.laws: values, limits, range checks and the registry."""

import inspect
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from dpnc import laws
from dpnc.laws import LAWS, get_law, janosi_hanamoto, magic_formula, wong_hump, wong_peak

tau_maxes = st.floats(min_value=1.0, max_value=1e6)
lengths = st.floats(min_value=1e-5, max_value=1.0)  # m
residual_ratios = st.floats(min_value=0.01, max_value=1.0)
peaked_shapes = st.floats(min_value=1.01, max_value=1.99)
stiffnesses = st.floats(min_value=1.0, max_value=1e5)  # 1/m
curvatures = st.floats(min_value=-10.0, max_value=0.999)

# The Kr at which Wong's hump has its maximum exactly at j = Kw (zero slope there).
KR_PEAK_AT_KW = math.e * (math.e - 2.0) / (math.e - 1.0) ** 2


def test_janosi_hanamoto_reaches_63_percent_at_K():
    assert janosi_hanamoto(0.002, 4000.0, 0.002) == pytest.approx(4000.0 * (1 - math.exp(-1)))
    assert janosi_hanamoto(0.0, 4000.0, 0.002) == 0.0


def test_wong_peak_value_and_decay():
    assert wong_peak(0.003, 5000.0, 0.003) == pytest.approx(5000.0)
    assert wong_peak(0.006, 5000.0, 0.003) == pytest.approx(5000.0 * 2 * math.exp(-1))


def test_magic_formula_starts_at_zero_with_slope_tau_max_C_D():
    tau_max, C, D, E = 5000.0, 1.6, 800.0, 0.3
    small_j = 1e-9
    assert magic_formula(0.0, tau_max, C, D, E) == 0.0
    slope = magic_formula(small_j, tau_max, C, D, E) / small_j
    assert slope == pytest.approx(tau_max * C * D, rel=1e-6)


@pytest.mark.parametrize("name", sorted(LAWS))
def test_laws_are_vectorised_and_keep_shape(name):
    spec = LAWS[name]
    params = {"tau_max": 4000.0, "K": 0.001, "Kw": 0.002, "Kr": 0.5, "C": 1.5, "D": 500.0, "E": 0.2}
    law_params = {key: params[key] for key in spec.parameter_names}
    j = np.linspace(0.0, 0.01, 12).reshape(3, 4)
    tau = spec.evaluate(j, law_params)
    assert tau.shape == (3, 4)
    element_by_element = [spec.evaluate(float(value), law_params) for value in j.ravel()]
    np.testing.assert_allclose(tau.ravel(), element_by_element, rtol=1e-14)


@pytest.mark.parametrize(
    ("function", "args", "parameter", "range_text"),
    [
        (janosi_hanamoto, (4000.0, 0.0), "K", "(0, inf)"),
        (janosi_hanamoto, (4000.0, -1e-3), "K", "(0, inf)"),
        (janosi_hanamoto, (-1.0, 1e-3), "tau_max", "[0, inf)"),
        (wong_peak, (4000.0, 0.0), "Kw", "(0, inf)"),
        (wong_hump, (4000.0, 1e-3, 0.0), "Kr", "(0, 1]"),
        (wong_hump, (4000.0, 1e-3, 1.2), "Kr", "(0, 1]"),
        (wong_hump, (4000.0, -1e-3, 0.5), "Kw", "(0, inf)"),
        (magic_formula, (4000.0, 0.99, 500.0, 0.0), "C", "[1, 2]"),
        (magic_formula, (4000.0, 2.01, 500.0, 0.0), "C", "[1, 2]"),
        (magic_formula, (4000.0, 1.5, 0.0, 0.0), "D", "(0, inf)"),
        (magic_formula, (4000.0, 1.5, 500.0, 1.0), "E", "(-inf, 1)"),
        (magic_formula, (4000.0, 1.5, 500.0, math.nan), "E", "(-inf, 1)"),
        (magic_formula, (math.inf, 1.5, 500.0, 0.0), "tau_max", "[0, inf)"),
    ],
)
def test_parameters_outside_physical_range_are_rejected(function, args, parameter, range_text):
    with pytest.raises(ValueError, match=rf"^{parameter} .*{re.escape(range_text)}"):
        function(np.array([0.0, 0.001]), *args)


def test_registry_names_functions_and_parameters():
    assert set(LAWS) == {"janosi_hanamoto", "wong_peak", "wong_hump", "magic_formula"}
    for name, spec in LAWS.items():
        assert spec.name == name == spec.function.__name__
        signature_names = tuple(inspect.signature(spec.function).parameters)[1:]
        assert spec.parameter_names == signature_names
        assert spec.n_parameters == len(signature_names)
        assert set(spec.bounds()) == set(signature_names)
        assert getattr(laws, name) is spec.function
    assert LAWS["magic_formula"].bounds()["C"] == (1.0, 2.0)


def test_registry_evaluate_checks_parameter_names():
    spec = get_law("wong_peak")
    assert spec.evaluate(0.002, {"tau_max": 10.0, "Kw": 0.002}) == pytest.approx(10.0)
    with pytest.raises(ValueError, match="missing \\['Kw'\\], unknown \\['K'\\]"):
        spec.evaluate(0.002, {"tau_max": 10.0, "K": 0.002})


def test_unknown_law_lists_the_known_ones():
    with pytest.raises(ValueError, match="known laws: .*magic_formula"):
        get_law("bekker")


@settings(max_examples=200, deadline=None)
@given(tau_max=tau_maxes, C=peaked_shapes, D=stiffnesses, E=curvatures)
def test_magic_formula_peaks_at_tau_max_then_settles_at_tau_max_sin_C_pi_over_2(tau_max, C, D, E):
    # sin(C arctan x) = 1 where x = tan(pi / (2 C)); x(j) = D j - E (D j - arctan(D j)) rises.
    argument_at_peak = math.tan(math.pi / (2.0 * C))

    def argument_gap(j):
        scaled_j = D * j
        return scaled_j - E * (scaled_j - math.atan(scaled_j)) - argument_at_peak

    # D j >= 1e6 gives x >= 1e6 (1 - E) >= 1e3 > tan(pi / 2.02): the root is bracketed.
    j_peak = optimize.brentq(argument_gap, 0.0, 1e6 / D, xtol=1e-14 / D, rtol=1e-14)
    assert magic_formula(j_peak, tau_max, C, D, E) == pytest.approx(tau_max, rel=1e-9)
    # Past the peak the curve only falls, towards the residual.
    beyond_peak = j_peak * np.geomspace(1.0, 1e6, 400)
    assert np.all(np.diff(magic_formula(beyond_peak, tau_max, C, D, E)) <= 1e-12 * tau_max)
    # Far out the arctan argument is ~ D j (1 - E) >= 1e9, so arctan is pi/2 to 1e-9.
    j_far = 1e12 / D
    residual = magic_formula(j_far, tau_max, C, D, E)
    assert residual == pytest.approx(tau_max * math.sin(C * math.pi / 2.0), abs=1e-7 * tau_max)


@settings(max_examples=100, deadline=None)
@given(tau_max=tau_maxes, D=stiffnesses, E=curvatures)
def test_magic_formula_with_C_1_rises_without_a_peak(tau_max, D, E):
    tau = magic_formula(np.linspace(0.0, 1e3 / D, 500), tau_max, 1.0, D, E)
    assert np.all(np.diff(tau) >= -1e-12 * tau_max)
    assert np.all(tau < tau_max)


@settings(max_examples=200, deadline=None)
@given(tau_max=tau_maxes, Kw=lengths, Kr=residual_ratios)
def test_wong_hump_is_tau_max_at_Kw_and_tends_to_Kr_tau_max(tau_max, Kw, Kr):
    assert wong_hump(Kw, tau_max, Kw, Kr) == pytest.approx(tau_max, rel=1e-12)
    assert wong_hump(60.0 * Kw, tau_max, Kw, Kr) == pytest.approx(Kr * tau_max, rel=1e-12)
    grid = np.linspace(0.0, 10.0 * Kw, 4001)
    assert wong_hump(grid, tau_max, Kw, Kr).max() >= tau_max * (1 - 1e-12)


@settings(max_examples=50, deadline=None)
@given(tau_max=tau_maxes, Kw=lengths)
def test_wong_hump_maximum_is_exactly_at_Kw_for_the_special_Kr(tau_max, Kw):
    # Only at this Kr is j = Kw a stationary point; elsewhere the maximum sits nearby.
    grid = Kw * np.linspace(0.5, 1.5, 100001)
    tau = wong_hump(grid, tau_max, Kw, KR_PEAK_AT_KW)
    assert grid[np.argmax(tau)] == pytest.approx(Kw, rel=1e-4)
    assert tau.max() == pytest.approx(tau_max, rel=1e-12)


@settings(max_examples=200, deadline=None)
@given(tau_max=tau_maxes, Kw=lengths)
def test_wong_peak_maximum_is_tau_max_at_Kw(tau_max, Kw):
    grid = Kw * np.linspace(0.0, 20.0, 20001)
    tau = wong_peak(grid, tau_max, Kw)
    assert grid[np.argmax(tau)] == pytest.approx(Kw, rel=1e-3)
    assert tau.max() == pytest.approx(tau_max, rel=1e-12)
    assert wong_peak(0.5 * Kw, tau_max, Kw) < tau_max
    assert wong_peak(2.0 * Kw, tau_max, Kw) < tau_max


@settings(max_examples=200, deadline=None)
@given(
    tau_max=tau_maxes,
    K=lengths,
    j=st.lists(st.floats(min_value=0.0, max_value=100.0), min_size=2, max_size=50),
)
def test_janosi_hanamoto_rises_monotonically_and_stays_below_tau_max(tau_max, K, j):
    j_sorted = np.sort(np.array(j)) * K  # displacements up to 100 K
    tau = janosi_hanamoto(j_sorted, tau_max, K)
    assert np.all(np.diff(tau) >= 0.0)
    assert np.all((tau >= 0.0) & (tau <= tau_max))
    # Strictly below until 1 - exp(-j/K) rounds to 1 in double precision.
    short = j_sorted < 30.0 * K
    assert np.all(tau[short] < tau_max)
