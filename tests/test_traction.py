"""Tests of dpnc.traction: static (eq. 3) and dynamic (eq. 4, section 4.3) traction."""

import math
from functools import partial

import numpy as np
import pandas as pd
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy import integrate

from dpnc import traction
from dpnc.laws import janosi_hanamoto, magic_formula, wong_hump, wong_peak
from dpnc.vehicle import Vehicle

# Kunlong 500 (docs/model.md section 1) and the Coulomb strength at its ground pressure.
LENGTH = 2.75
WIDTH = 1.5
SPACING = 0.21
TAU_MAX = 4554.0
AREA = LENGTH * WIDTH

JANOSI = partial(janosi_hanamoto, tau_max=TAU_MAX, K=0.02)
LAWS = {
    "janosi_hanamoto": JANOSI,
    "wong_peak": partial(wong_peak, tau_max=TAU_MAX, Kw=0.03),
    "wong_hump": partial(wong_hump, tau_max=TAU_MAX, Kw=0.02, Kr=0.6),
    "magic_formula": partial(magic_formula, tau_max=TAU_MAX, C=1.6, D=80.0, E=-0.5),
}
SLIPS = np.array([0.0, 1e-9, 1e-4, 0.02, 0.1, 0.3, 0.8, 1.0])


def janosi_closed_form(slip, K):
    """docs/model.md section 3: Fs = A tau_max [1 - K/(i L) (1 - exp(-i L / K))]."""
    u = slip * LENGTH / K
    return AREA * TAU_MAX * (1.0 + np.expm1(-u) / u)


def wong_peak_closed_form(slip, Kw):
    """docs/model.md section 3: Fs = A tau_max (e Kw / (i L)) [1 - (1 + U) exp(-U)]."""
    u = slip * LENGTH / Kw
    return AREA * TAU_MAX * (math.e / u) * (-np.expm1(-u) - u * np.exp(-u))


def reference_dynamic_traction(law, slip, phase, length, width, spacing):
    """Eq. 4 with docs/model.md section 4's convention, one grouser at a time."""
    first = phase % spacing
    force = 0.0
    position = first
    while position < length:
        segment = min(position + spacing, length) - position
        force += width * segment * float(law(np.array(slip * position)))
        position += spacing
    return force


def period_mean_closed_form(law, slip, length, width, spacing):
    """Period mean of eq. 4: every x carries weight min(b, L - x) / b (any b; for b >= L a
    single grouser, in contact for the part L / b of the period)."""

    def weighted_stress(x):
        return min(spacing, length - x) * float(law(np.array(slip * x)))

    knee = [length - spacing] if spacing < length else None
    value, _ = integrate.quad(weighted_stress, 0.0, length, points=knee, limit=200, epsabs=0.0, epsrel=1e-11)
    return width * value / spacing


# --- static traction, eq. 3 ------------------------------------------------------------


@pytest.mark.parametrize("K", [1e-4, 2e-3, 0.02, 0.5, 50.0])
@pytest.mark.parametrize("slip", [1e-3, 0.02, 0.1, 0.5, 1.0])
def test_static_janosi_hanamoto_matches_closed_form(K, slip):
    law = partial(janosi_hanamoto, tau_max=TAU_MAX, K=K)
    computed = traction.static_traction(law, slip, LENGTH, WIDTH)
    assert computed == pytest.approx(janosi_closed_form(slip, K), rel=1e-6)


@pytest.mark.parametrize("Kw", [1e-4, 5e-3, 0.03, 1.0, 30.0])
@pytest.mark.parametrize("slip", [1e-3, 0.05, 0.3, 1.0])
def test_static_wong_peak_matches_closed_form(Kw, slip):
    law = partial(wong_peak, tau_max=TAU_MAX, Kw=Kw)
    computed = traction.static_traction(law, slip, LENGTH, WIDTH)
    assert computed == pytest.approx(wong_peak_closed_form(slip, Kw), rel=1e-6)


def test_static_janosi_hanamoto_limits():
    # Fs -> A tau_max as i L / K -> inf; Fs ~ A tau_max i L / (2 K) as i -> 0.
    far = traction.static_traction(partial(janosi_hanamoto, tau_max=TAU_MAX, K=1e-6), 1.0, LENGTH, WIDTH)
    assert far == pytest.approx(AREA * TAU_MAX, rel=1e-5)
    slip = 1e-7
    near = traction.static_traction(JANOSI, slip, LENGTH, WIDTH)
    assert near == pytest.approx(AREA * TAU_MAX * slip * LENGTH / (2 * 0.02), rel=1e-4)


@pytest.mark.parametrize("name", sorted(LAWS))
def test_static_traction_lies_between_zero_and_a_tau_max(name):
    forces = traction.static_traction(LAWS[name], SLIPS, LENGTH, WIDTH)
    assert np.all(forces >= 0.0)
    assert np.all(forces <= AREA * TAU_MAX * (1 + 1e-12))


@pytest.mark.parametrize("name", sorted(LAWS))
def test_static_traction_is_zero_at_zero_slip(name):
    assert traction.static_traction(LAWS[name], 0.0, LENGTH, WIDTH) == 0.0


def test_static_traction_rises_with_slip_for_janosi_hanamoto():
    forces = traction.static_traction(JANOSI, np.linspace(0.0, 1.0, 101), LENGTH, WIDTH)
    assert np.all(np.diff(forces) > 0.0)


def test_static_traction_keeps_the_shape_of_slip():
    scalar = traction.static_traction(JANOSI, 0.1, LENGTH, WIDTH)
    assert np.ndim(scalar) == 0
    grid = np.array([[0.0, 0.1, 0.2], [0.3, 0.4, 0.5]])
    forces = traction.static_traction(JANOSI, grid, LENGTH, WIDTH)
    assert forces.shape == grid.shape
    assert forces[0, 1] == pytest.approx(scalar, rel=1e-14)


def test_mean_shear_stress_at_zero_displacement_is_the_stress_at_zero():
    law = lambda j: 7.0 + j  # noqa: E731 (a tiny law with tau(0) != 0)
    assert traction.mean_shear_stress(law, 0.0) == pytest.approx(7.0)
    assert traction.mean_shear_stress(law, 2.0) == pytest.approx(8.0)


# --- dynamic traction, eq. 4 -----------------------------------------------------------


@pytest.mark.parametrize("name", sorted(LAWS))
@pytest.mark.parametrize("phase", [0.0, 0.013, 0.1, 0.2099])
def test_dynamic_traction_matches_grouser_by_grouser_sum(name, phase):
    law = LAWS[name]
    slip = 0.17
    computed = traction.dynamic_traction_at(law, slip, phase, LENGTH, WIDTH, SPACING)
    expected = reference_dynamic_traction(law, slip, phase, LENGTH, WIDTH, SPACING)
    assert computed == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("name", sorted(LAWS))
def test_dynamic_traction_is_periodic_in_the_grouser_spacing(name):
    phase = np.linspace(0.0, SPACING, 37, endpoint=False)
    base = traction.dynamic_traction_at(LAWS[name], 0.2, phase, LENGTH, WIDTH, SPACING)
    for periods in (1, 3, -2):
        shifted = traction.dynamic_traction_at(
            LAWS[name], 0.2, phase + periods * SPACING, LENGTH, WIDTH, SPACING
        )
        np.testing.assert_allclose(shifted, base, rtol=1e-9)


@pytest.mark.parametrize("name", sorted(LAWS))
@pytest.mark.parametrize("slip", [0.02, 0.3])
def test_period_mean_matches_its_integral_form(name, slip):
    law = LAWS[name]
    result = traction.dynamic_traction(law, slip, LENGTH, WIDTH, SPACING, phases=4096)
    expected = period_mean_closed_form(law, slip, LENGTH, WIDTH, SPACING)
    assert result.mean == pytest.approx(expected, rel=1e-6)


def test_phases_cover_one_period():
    result = traction.dynamic_traction(JANOSI, 0.1, LENGTH, WIDTH, SPACING, phases=64)
    assert result.phase.shape == (64,)
    assert result.phase[0] == 0.0
    assert np.all(np.diff(result.phase) > 0.0)
    assert result.phase[-1] < SPACING
    assert result.phase[-1] + SPACING / 64 == pytest.approx(SPACING)


@pytest.mark.parametrize("name", sorted(LAWS))
def test_period_statistics_are_consistent(name):
    result = traction.dynamic_traction(LAWS[name], SLIPS, LENGTH, WIDTH, SPACING)
    assert np.all(result.min <= result.q1)
    assert np.all(result.q1 <= result.median)
    assert np.all(result.median <= result.q3)
    assert np.all(result.q3 <= result.max)
    assert np.all((result.min <= result.mean) & (result.mean <= result.max))
    moving = SLIPS > 0
    np.testing.assert_allclose(
        result.fluctuation[moving],
        (result.max - result.min)[moving] / result.mean[moving],
        rtol=1e-12,
    )
    np.testing.assert_allclose(result.ratio[moving], result.mean[moving] / result.static[moving], rtol=1e-12)
    np.testing.assert_allclose(result.static, traction.static_traction(LAWS[name], SLIPS, LENGTH, WIDTH))


def test_dynamic_traction_broadcasts_over_slip():
    slips = np.array([[0.05, 0.1, 0.2], [0.3, 0.5, 0.9]])
    result = traction.dynamic_traction(JANOSI, slips, LENGTH, WIDTH, SPACING, phases=32)
    assert result.force.shape == (2, 3, 32)
    for attribute in ("mean", "min", "max", "q1", "median", "q3", "fluctuation", "static", "ratio"):
        assert getattr(result, attribute).shape == (2, 3)
    single = traction.dynamic_traction(JANOSI, 0.5, LENGTH, WIDTH, SPACING, phases=32)
    np.testing.assert_allclose(result.force[1, 1], single.force, rtol=1e-14)
    assert np.ndim(single.mean) == 0


def test_dynamic_traction_at_broadcasts_slip_against_phase():
    slips = np.array([0.1, 0.4])[:, None]
    phases = np.array([0.0, 0.05, 0.15])
    forces = traction.dynamic_traction_at(JANOSI, slips, phases, LENGTH, WIDTH, SPACING)
    assert forces.shape == (2, 3)
    assert forces[1, 2] == pytest.approx(
        reference_dynamic_traction(JANOSI, 0.4, 0.15, LENGTH, WIDTH, SPACING), rel=1e-12
    )


@pytest.mark.parametrize("name", ["janosi_hanamoto", "wong_hump", "magic_formula"])
def test_kunlong_dynamic_traction_is_below_static_by_order_b_over_l(name):
    # The mean gap is the rear segment's share, about b tau(i L) / (2 int tau dx): of order
    # b / L for laws that keep a residual strength (Wong's peak law decays to 0 and does not).
    vehicle = Vehicle("Kunlong 500", 9500.0, 8000.0, 2.75, 0.75, 2, 0.13, 0.21)
    slips = np.array([0.02, 0.05, 0.1, 0.2, 0.5, 0.8])
    law = LAWS[name]
    if True:
        result = traction.dynamic_traction(
            law, slips, vehicle.track_length, vehicle.total_width, vehicle.grouser_spacing
        )
        gap = 1.0 - result.ratio
        b_over_l = vehicle.grouser_spacing / vehicle.track_length
        assert np.all(result.ratio < 1.0)
        assert np.all(gap > 0.2 * b_over_l)
        assert np.all(gap < 1.5 * b_over_l)


def test_dynamic_traction_tends_to_static_as_spacing_vanishes():
    gaps = []
    for spacing in (0.21, 0.05, 0.01, 0.002):
        result = traction.dynamic_traction(JANOSI, 0.1, LENGTH, WIDTH, spacing, phases=64)
        gaps.append(abs(1.0 - result.ratio))
        assert result.fluctuation < 2.0 * spacing / LENGTH + 1e-12
    assert all(later < earlier for earlier, later in zip(gaps, gaps[1:]))
    assert gaps[-1] < 0.002 / LENGTH


@pytest.mark.parametrize("spacing", [0.21, 0.275, 0.7, 2.75 / 4, 2.75, 4.0])
def test_non_integer_counts_and_long_spacing_give_finite_results(spacing):
    result = traction.dynamic_traction(JANOSI, SLIPS, LENGTH, WIDTH, spacing, phases=128)
    for attribute in ("force", "mean", "min", "max", "fluctuation", "static", "ratio"):
        assert np.all(np.isfinite(getattr(result, attribute))), attribute
    assert np.all(result.force >= 0.0)


def test_single_grouser_when_spacing_exceeds_track_length():
    spacing = 2.0 * LENGTH
    phase = np.array([0.3, 1.7, 2.6, 2.75, 3.0, 5.4])
    forces = traction.dynamic_traction_at(JANOSI, 0.2, phase, LENGTH, WIDTH, spacing)
    # S_1 = [u, L) while u < L; no grouser in contact afterwards.
    in_contact = phase < LENGTH
    expected = np.where(in_contact, WIDTH * (LENGTH - phase) * JANOSI(0.2 * phase), 0.0)
    np.testing.assert_allclose(forces, expected, rtol=1e-12, atol=1e-9)


def test_zero_slip_gives_zero_force_and_the_small_slip_limits():
    result = traction.dynamic_traction(JANOSI, np.array([0.0, 1e-8]), LENGTH, WIDTH, SPACING)
    assert np.all(result.force[0] == 0.0)
    assert result.static[0] == 0.0 and result.mean[0] == 0.0
    assert np.all(np.isfinite([result.ratio, result.fluctuation]))
    assert result.ratio[0] == pytest.approx(result.ratio[1], rel=1e-6)
    assert result.fluctuation[0] == pytest.approx(result.fluctuation[1], rel=1e-5)
    # Linear law: mean / static = 1 - b/L + b^2 / (3 L^2) (section 4 weights).
    b_over_l = SPACING / LENGTH
    assert result.ratio[0] == pytest.approx(1.0 - b_over_l + b_over_l**2 / 3.0, rel=1e-4)


def test_zero_force_law_gives_zero_statistics():
    result = traction.dynamic_traction(lambda j: 0.0 * j, 0.3, LENGTH, WIDTH, SPACING)
    assert result.mean == 0.0
    assert result.fluctuation == 0.0
    assert result.ratio == 0.0


# --- the analytic edges: b >= L, b -> 0, slip -> 0, non-integer grouser counts -----------

STATISTICS = ("mean", "min", "max", "q1", "median", "q3", "fluctuation", "ratio")


def assert_statistics_close(result, other):
    """Equal to a millionth: forces of A tau_max, ratios of 1 (a step of a grouser's force or
    of a whole segment would be a thousand times more)."""
    for name in STATISTICS:
        scale = 1.0 if name in ("fluctuation", "ratio") else AREA * TAU_MAX
        np.testing.assert_allclose(
            getattr(result, name), getattr(other, name), rtol=1e-6, atol=1e-6 * scale, err_msg=name
        )


@pytest.mark.parametrize("pitches_per_track", [1.0, 0.75, 0.5, 0.1])
def test_a_pitch_at_or_beyond_the_track_length_gives_one_grouser_and_its_period_mean(pitches_per_track):
    spacing, phases = LENGTH / pitches_per_track, 2048
    result = traction.dynamic_traction(JANOSI, 0.2, LENGTH, WIDTH, spacing, phases=phases)
    expected = period_mean_closed_form(JANOSI, 0.2, LENGTH, WIDTH, spacing)
    # a sampled period mean errs by about 5 / n^2 with n phases in contact
    in_contact = phases * pitches_per_track
    assert result.mean == pytest.approx(expected, rel=10.0 / in_contact**2)
    assert result.min == 0.0  # a phase whose one grouser shears nothing (at x = 0, or gone)
    assert 0.0 < result.max <= AREA * TAU_MAX
    assert 0.0 < result.ratio < 1.0


def test_traction_is_continuous_as_the_pitch_crosses_the_track_length():
    below, above = (
        traction.dynamic_traction(JANOSI, SLIPS, LENGTH, WIDTH, LENGTH * factor)
        for factor in (1.0 - 1e-9, 1.0 + 1e-9)
    )
    assert_statistics_close(below, above)


def test_a_pitch_that_leaves_too_few_phases_in_contact_is_refused_by_name():
    spacing = 100 * LENGTH
    with pytest.raises(ValueError, match=r"only 1 of 64 phases .* use phases >= 800"):
        traction.dynamic_traction(JANOSI, 0.2, LENGTH, WIDTH, spacing, phases=64)
    enough = traction.dynamic_traction(JANOSI, 0.2, LENGTH, WIDTH, spacing, phases=800)
    expected = period_mean_closed_form(JANOSI, 0.2, LENGTH, WIDTH, spacing)
    assert enough.mean == pytest.approx(expected, rel=0.1)  # 8 phases in contact: about 5 / 8^2


def test_many_grousers_converge_to_static_traction_at_the_rate_b_over_l():
    spacings = LENGTH / np.array([1e2, 1e3, 1e4, 1e5])
    gaps = np.array(
        [
            1.0 - traction.dynamic_traction(JANOSI, 0.2, LENGTH, WIDTH, spacing, phases=64).ratio
            for spacing in spacings
        ]
    )
    assert np.all(gaps > 0.0)
    rate = gaps / (spacings / LENGTH)  # 1 - Fd / Fs = rate * b / L, rate settling as b -> 0
    assert rate[-1] == pytest.approx(rate[-2], rel=0.01)
    assert 0.1 < rate[-1] < 1.0


def test_many_grousers_keep_memory_bounded():
    import tracemalloc

    spacing = LENGTH / 2e5  # 2e5 grousers x 256 phases: 400 MB per array if built at once
    tracemalloc.start()
    try:
        result = traction.dynamic_traction(JANOSI, 0.2, LENGTH, WIDTH, spacing)
        _, peak_bytes = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak_bytes < 50e6
    assert result.ratio == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("spacing", [LENGTH / 2e6, 1e-300])
def test_more_grousers_than_a_million_are_refused_naming_static_traction(spacing):
    with pytest.raises(ValueError, match="more than 1e[+]06.*use static_traction"):
        traction.dynamic_traction_at(JANOSI, 0.2, 0.0, LENGTH, WIDTH, spacing)


@settings(max_examples=40, deadline=None)
@given(slip=st.floats(min_value=0.0, max_value=1e-6, allow_subnormal=True))
@example(slip=5e-324)  # the smallest float: i x rounds to a few multiples of it
@example(slip=1e-310)
def test_small_slips_tend_to_zero_force_and_the_zero_slip_limits(slip):
    limit = traction.dynamic_traction(JANOSI, 0.0, LENGTH, WIDTH, SPACING, phases=64)
    with np.errstate(divide="raise", invalid="raise", over="raise"):
        result = traction.dynamic_traction(JANOSI, slip, LENGTH, WIDTH, SPACING, phases=64)
    for name in STATISTICS + ("static",):
        assert np.isfinite(getattr(result, name)), name
    assert 0.0 <= result.mean <= result.static
    # Fs ~ A tau_max i L / (2 K) as i -> 0 (docs/model.md section 3), Fd follows it
    assert result.static <= AREA * TAU_MAX * slip * LENGTH / (2 * 0.02) * (1 + 1e-9) + 1e-300
    assert result.ratio == pytest.approx(limit.ratio, rel=1e-3)
    assert result.fluctuation == pytest.approx(limit.fluctuation, rel=1e-2)


@settings(max_examples=30, deadline=None)
@given(pitches_per_track=st.floats(min_value=0.4, max_value=40.0), name=st.sampled_from(sorted(LAWS)))
def test_any_grouser_count_gives_the_period_mean_of_its_weights(pitches_per_track, name):
    spacing = LENGTH / pitches_per_track  # L / b not a whole number, in general
    result = traction.dynamic_traction(LAWS[name], 0.1, LENGTH, WIDTH, spacing, phases=1024)
    expected = period_mean_closed_form(LAWS[name], 0.1, LENGTH, WIDTH, spacing)
    assert result.mean == pytest.approx(expected, rel=1e-3)
    assert 0.0 <= result.min <= result.mean <= result.max


@pytest.mark.parametrize("name", sorted(LAWS))
@pytest.mark.parametrize("pitches_per_track", [1, 2, 3, 13, 14])
def test_statistics_do_not_jump_where_the_grouser_count_changes(name, pitches_per_track):
    spacing = LENGTH / pitches_per_track  # one more grouser fits just below this spacing
    below, above = (
        traction.dynamic_traction(LAWS[name], SLIPS, LENGTH, WIDTH, spacing * factor)
        for factor in (1.0 - 1e-9, 1.0 + 1e-9)
    )
    assert_statistics_close(below, above)


# --- shear influence range, section 4.3 ------------------------------------------------


def reference_influence_traction(law, slip, phase, length, width, spacing, influence):
    """Section 4.3 by adaptive quadrature, one grouser at a time."""
    force = 0.0
    position = phase % spacing
    while position < length:
        end = min(position + spacing, length)
        displacement = slip * position
        decay = min(float(influence(np.array(displacement))), spacing)

        def stress(x, position=position, displacement=displacement, decay=decay):
            sheared = displacement * max(0.0, 1.0 - (x - position) / decay)
            return float(law(np.array(sheared)))

        breaks = [position + decay] if position + decay < end else None
        value, _ = integrate.quad(stress, position, end, points=breaks, limit=200, epsabs=0.0, epsrel=1e-11)
        force += width * value
        position += spacing
    return force


def saturating_influence(j):
    """l(j) growing with j and saturating at 0.15 m."""
    return 0.15 * (1.0 - np.exp(-np.asarray(j) / 0.01)) + 0.02


@pytest.mark.parametrize("name", sorted(LAWS))
@pytest.mark.parametrize("phase", [0.0, 0.07, 0.2])
def test_influence_range_matches_adaptive_quadrature(name, phase):
    law = LAWS[name]
    computed = traction.dynamic_traction_at(
        law, 0.1, phase, LENGTH, WIDTH, SPACING, influence_length=saturating_influence
    )
    expected = reference_influence_traction(law, 0.1, phase, LENGTH, WIDTH, SPACING, saturating_influence)
    assert computed == pytest.approx(expected, rel=1e-6)


def test_influence_range_with_linear_law_matches_closed_form():
    stiffness = 1e5  # Pa/m
    decay = 0.12
    slip, phase = 0.3, 0.05
    forces = traction.dynamic_traction_at(
        lambda j: stiffness * j,
        slip,
        phase,
        LENGTH,
        WIDTH,
        SPACING,
        influence_length=lambda j: np.full_like(j, decay),
    )
    expected = 0.0
    for position in np.arange(phase, LENGTH, SPACING):
        sheared = min(decay, LENGTH - position)
        expected += WIDTH * stiffness * slip * position * (sheared - sheared**2 / (2 * decay))
    assert forces == pytest.approx(expected, rel=1e-9)


def test_influence_longer_than_spacing_is_capped_at_the_spacing():
    long = traction.dynamic_traction(
        JANOSI, 0.2, LENGTH, WIDTH, SPACING, phases=32, influence_length=lambda j: np.full_like(j, 10.0)
    )
    capped = traction.dynamic_traction(
        JANOSI, 0.2, LENGTH, WIDTH, SPACING, phases=32, influence_length=lambda j: np.full_like(j, SPACING)
    )
    np.testing.assert_allclose(long.force, capped.force, rtol=1e-12)


def test_influence_range_lowers_traction_of_a_rising_law_and_vanishes_with_zero_range():
    plain = traction.dynamic_traction(JANOSI, SLIPS, LENGTH, WIDTH, SPACING, phases=32)
    decayed = traction.dynamic_traction(
        JANOSI, SLIPS, LENGTH, WIDTH, SPACING, phases=32, influence_length=saturating_influence
    )
    assert np.all(decayed.force <= plain.force * (1 + 1e-12))
    assert np.all(decayed.mean[SLIPS > 0] < plain.mean[SLIPS > 0])
    assert np.all(np.isfinite([decayed.ratio, decayed.fluctuation]))
    none = traction.dynamic_traction(
        JANOSI, 0.3, LENGTH, WIDTH, SPACING, phases=32, influence_length=lambda j: np.zeros_like(j)
    )
    assert np.all(none.force == 0.0)
    assert none.ratio == 0.0 and none.fluctuation == 0.0


# --- validation ------------------------------------------------------------------------


@pytest.mark.parametrize("slip", [-0.1, 1.5, float("nan")])
def test_slip_outside_zero_one_is_rejected(slip):
    with pytest.raises(ValueError, match=r"slip must be in \[0, 1\]"):
        traction.static_traction(JANOSI, slip, LENGTH, WIDTH)
    with pytest.raises(ValueError, match=r"slip must be in \[0, 1\]"):
        traction.dynamic_traction(JANOSI, [0.1, slip], LENGTH, WIDTH, SPACING)


@pytest.mark.parametrize("name", ["length", "width", "spacing"])
@pytest.mark.parametrize("bad", [0.0, -1.0, float("inf")])
def test_non_positive_geometry_is_rejected_by_name(name, bad):
    geometry = {"length": LENGTH, "width": WIDTH, "spacing": SPACING, name: bad}
    with pytest.raises(ValueError, match=rf"{name} must be in \(0, inf\) m"):
        traction.dynamic_traction(JANOSI, 0.1, **geometry)


def test_non_finite_phase_is_rejected():
    with pytest.raises(ValueError, match="phase must be finite"):
        traction.dynamic_traction_at(JANOSI, 0.1, [0.0, np.inf], LENGTH, WIDTH, SPACING)


@pytest.mark.parametrize("phases", [0, -3, 2.5, True])
def test_phase_count_must_be_a_positive_integer(phases):
    with pytest.raises(ValueError, match="phases must be an integer >= 1"):
        traction.dynamic_traction(JANOSI, 0.1, LENGTH, WIDTH, SPACING, phases=phases)


def test_non_finite_law_values_are_reported():
    def broken(j):
        return np.where(j > 0.1, np.nan, j)

    with pytest.raises(ValueError, match="non-finite stress at slip 0.2"):
        traction.dynamic_traction(broken, 0.2, LENGTH, WIDTH, SPACING)
    with pytest.raises(ValueError, match="non-finite mean shear stress"):
        traction.static_traction(broken, 0.2, LENGTH, WIDTH)


def test_negative_influence_length_is_rejected():
    with pytest.raises(ValueError, match="influence_length"):
        traction.dynamic_traction(
            JANOSI, 0.1, LENGTH, WIDTH, SPACING, influence_length=lambda j: -np.ones_like(j)
        )


def test_coulomb_strength_at_kunlong_ground_pressure():
    strength = traction.coulomb_shear_strength(4320.0, math.radians(3.76), 14715.0 / 4.125)
    assert strength == pytest.approx(4554.0, abs=1.0)


# --- grouser-ratio study -----------------------------------------------------------------


@pytest.fixture
def kunlong():
    return Vehicle("Kunlong 500", 9500.0, 8000.0, 2.75, 0.75, 2, 0.13, 0.21)


def test_grouser_ratio_study_tables(kunlong):
    curves = {"lambda_0.4": (0.4, JANOSI), "lambda_1.2": (1.2, LAWS["magic_formula"])}
    slips = [0.05, 0.2]
    cases = traction.grouser_ratio_study(curves, kunlong, slips, phases=16)
    assert [case.curve for case in cases] == list(curves)
    assert cases[0].vehicle.grouser_spacing == pytest.approx(0.13 / 0.4)

    table = traction.traction_table(cases)
    assert len(table) == 4
    assert list(table.columns[:4]) == ["curve", "grouser_ratio", "grouser_spacing_m", "slip"]
    row = table[(table.curve == "lambda_1.2") & (table.slip == 0.2)].iloc[0]
    direct = traction.dynamic_traction(LAWS["magic_formula"], 0.2, 2.75, 1.5, 0.13 / 1.2, phases=16)
    assert row.mean_n == pytest.approx(direct.mean)
    assert row.q3_n == pytest.approx(direct.q3)
    assert row.ratio == pytest.approx(direct.ratio)

    series = traction.traction_series(cases)
    assert len(series) == 2 * 2 * 16
    one = series[(series.curve == "lambda_1.2") & (series.slip == 0.2)]
    np.testing.assert_allclose(one.force_n, direct.force)
    assert one.period_fraction.min() == 0.0 and one.period_fraction.max() < 1.0


def _table(rows):
    return pd.DataFrame(
        rows, columns=["curve", "grouser_ratio", "grouser_spacing_m", "slip", "mean_n", "fluctuation"]
    )


def test_recommendation_is_the_strongest_curve_within_the_fluctuation_limit():
    table = _table(
        [
            ("a", 0.4, 0.325, 0.1, 30.0, 0.30),  # strongest but too unsteady
            ("a", 0.4, 0.325, 0.2, 32.0, 0.05),
            ("b", 0.8, 0.1625, 0.1, 20.0, 0.08),
            ("b", 0.8, 0.1625, 0.2, 24.0, 0.09),
            ("c", 1.2, 0.108, 0.1, 21.0, 0.02),
            ("c", 1.2, 0.108, 0.2, 21.0, 0.03),
        ]
    )
    result = traction.recommend_grouser_ratio(table, 0.10)
    assert result["recommended"]["curve"] == "b"
    assert result["recommended"]["mean_traction_n"] == pytest.approx(22.0)
    assert [c["meets_limit"] for c in result["candidates"]] == [False, True, True]
    assert result["slips"] == [0.1, 0.2]


def test_no_recommendation_when_every_curve_fluctuates_too_much():
    table = _table([("a", 0.4, 0.325, 0.1, 30.0, 0.30), ("b", 0.8, 0.1625, 0.1, 20.0, 0.2)])
    result = traction.recommend_grouser_ratio(table, 0.10)
    assert result["recommended"] is None
    with pytest.raises(ValueError, match="fluctuation_limit"):
        traction.recommend_grouser_ratio(table, 0.0)


@pytest.mark.parametrize("exponent", [1.0, 0.5, 0.0])
def test_the_full_scale_law_stretches_displacements_by_the_height_ratio_to_the_exponent(exponent):
    """A Janosi-Hanamoto law tau_max (1 - exp(-j / K)) at model scale is the same law with
    K (h_full / h_model)^a at full scale; stresses carry over as they are."""
    model = partial(janosi_hanamoto, tau_max=4e3, K=2e-4)
    full = traction.full_scale_law(model, 0.008, 0.13, exponent)
    stretched = partial(janosi_hanamoto, tau_max=4e3, K=2e-4 * (0.13 / 0.008) ** exponent)
    j = np.linspace(0.0, 0.05, 50)
    assert np.allclose(full(j), stretched(j))
    assert float(full(np.array(1.0))) == pytest.approx(4e3, rel=1e-6)


def test_an_exponent_outside_its_range_is_refused():
    with pytest.raises(ValueError, match="displacement_exponent must be in"):
        traction.full_scale_law(partial(janosi_hanamoto, tau_max=4e3, K=2e-4), 0.008, 0.13, 2.5)
