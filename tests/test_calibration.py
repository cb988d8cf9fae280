"""Peaks and the Mohr-Coulomb check."""

import numpy as np
import pytest

from dpnc.calibration import CalibrationCheck, fit_mohr_coulomb
from dpnc.curves import curve_features, displacement_at_curve_peak, moving_average, peak_shear_stress


def test_moving_average_of_a_line_is_the_line_inside():
    x = np.linspace(0, 1, 101)
    smooth = moving_average(x, 3 * x + 1, 0.1)
    assert np.allclose(smooth[10:-10], 3 * x[10:-10] + 1)


def test_moving_average_zero_window_is_identity():
    x = np.linspace(0, 1, 11)
    y = np.sin(7 * x)
    assert np.allclose(moving_average(x, y, 0.0), y)


def test_peak_ignores_a_single_spike():
    j = np.linspace(0, 10e-3, 201)
    tau = 5e3 * (1 - np.exp(-j / 1e-3))
    tau[50] = 50e3
    raw_peak, _ = peak_shear_stress(j, tau, 0.0)
    smooth_peak, _ = peak_shear_stress(j, tau, 0.6e-3)
    assert raw_peak == pytest.approx(50e3)
    assert smooth_peak < 10e3


def test_an_early_brittle_peak_is_found_where_it_is_and_a_one_record_spike_does_not_move_it():
    """The grouser scene's curve: a linear rise to a brittle peak at 0.12 mm, a drop to a residual
    plateau, recorded every 0.01 mm. The moving average over 0.6 mm, cut short at the start, has
    its maximum at the first record; the curve's own peak is at 0.12 mm, and a single record's
    spike later on the plateau leaves it there."""
    j = np.arange(1, 501) * 1e-5
    tau = np.where(j <= 1.2e-4, 6e3 * j / 1.2e-4, 2.4e3 + 3.6e3 * np.exp(-(j - 1.2e-4) / 3e-5))
    tau[300] = 9e3
    assert peak_shear_stress(j, tau, 0.6e-3)[1] == pytest.approx(j[0])
    assert displacement_at_curve_peak(j, tau) == pytest.approx(1.2e-4, abs=1.5e-5)
    assert displacement_at_curve_peak(j, tau, records=1) == pytest.approx(j[300])
    # a later, rounded peak (the direct shear's) is found where it is too
    rounded = 5e3 * (j / 4e-4) * np.exp(1 - j / 4e-4)
    assert displacement_at_curve_peak(j, rounded) == pytest.approx(4e-4, abs=1.5e-5)


@pytest.mark.parametrize("records", [0, -1])
def test_a_curve_peak_needs_a_record_at_least(records):
    with pytest.raises(ValueError, match="records"):
        displacement_at_curve_peak(np.arange(3.0), np.ones(3), records=records)


@pytest.mark.parametrize("x", [np.array([0.0, 0.0, 1.0]), np.array([])])
def test_moving_average_refuses_bad_abscissa(x):
    with pytest.raises(ValueError):
        moving_average(x, np.ones_like(x), 0.1)


def test_mohr_coulomb_recovers_a_line():
    sigma = np.array([25e3, 50e3, 75e3, 100e3])
    tau = 4.32e3 + sigma * np.tan(np.radians(3.76))
    fit = fit_mohr_coulomb(sigma, tau)
    assert fit.cohesion == pytest.approx(4.32e3)
    assert fit.friction_angle_deg == pytest.approx(3.76)
    assert fit.r2 == pytest.approx(1.0)


def test_mohr_coulomb_standard_errors_measure_the_scatter_of_the_fit():
    """Over many sets of noisy peaks (8 peaks at 4 stresses, as a calibration trial), the spread
    of the fitted c and phi is what a single fit's standard errors say it is."""
    rng = np.random.default_rng(7)
    sigma = np.repeat([25e3, 50e3, 75e3, 100e3], 2)
    fits = [
        fit_mohr_coulomb(sigma, 4.32e3 + sigma * np.tan(np.radians(3.76)) + rng.normal(0, 600.0, sigma.size))
        for _ in range(4000)
    ]
    cohesions = np.array([fit.cohesion for fit in fits])
    angles = np.array([fit.friction_angle_deg for fit in fits])

    # a single fit's errors scatter (6 degrees of freedom); their root mean square does not
    def rms(values):
        return np.sqrt(np.mean(np.square(values)))

    assert rms([fit.cohesion_standard_error for fit in fits]) == pytest.approx(cohesions.std(), rel=0.05)
    assert rms([fit.friction_angle_standard_error_deg for fit in fits]) == pytest.approx(
        angles.std(), rel=0.05
    )
    exact = fit_mohr_coulomb(sigma, 4.32e3 + sigma * np.tan(np.radians(3.76)))
    assert exact.cohesion_standard_error == pytest.approx(0.0, abs=1e-6)
    assert np.isnan(fit_mohr_coulomb([25e3, 100e3], [6e3, 11e3]).cohesion_standard_error)


def test_mohr_coulomb_needs_two_stresses():
    with pytest.raises(ValueError, match="two or more"):
        fit_mohr_coulomb([50e3, 50e3], [7e3, 8e3])


@pytest.mark.parametrize(
    "cohesion, friction, inside",
    [
        (4.32e3, 3.76, True),
        (4.32e3 * 1.14, 3.76 + 0.9, True),
        (4.32e3 * 1.2, 3.76, False),
        (4.32e3, 3.76 - 1.2, False),
    ],
)
def test_tolerances(cohesion, friction, inside):
    sigma = np.array([25e3, 100e3])
    fit = fit_mohr_coulomb(sigma, cohesion + sigma * np.tan(np.radians(friction)))
    check = CalibrationCheck(fit, 4.32e3, 3.76, 0.15, 1.0)
    assert check.within_tolerance is inside
    assert check.as_dict()["within_tolerance"] is inside


def test_curve_features_of_a_hump():
    j = np.linspace(0, 20e-3, 401)
    tau = 8e3 * (j / 2e-3) * np.exp(1 - j / 2e-3) + 3e3 * (1 - np.exp(-j / 1e-3))
    features = curve_features(j, tau, 0.2e-3, residual_fraction=0.2)
    assert features.displacement_at_peak == pytest.approx(2.3e-3, abs=0.4e-3)
    assert features.peak_shear_stress == pytest.approx(tau.max(), rel=0.01)
    assert features.residual_shear_stress == pytest.approx(tau[j >= 16e-3].mean())
    assert features.residual_shear_stress < features.peak_shear_stress


def test_curve_features_refuse_a_bad_fraction():
    with pytest.raises(ValueError, match="residual_fraction"):
        curve_features(np.linspace(0, 1, 10), np.ones(10), 0.1, residual_fraction=0)


def test_robust_standard_errors_hold_where_runs_crowd_the_stress_that_scatters_least():
    """A resolve step's design: 160 runs at 3.6 kPa (peaks scattering by 0.86 kPa), 9 at 100 kPa
    (1.36) and 2 at each of 25-75 (1.1). The least squares' own slope error pools the scatter,
    mostly 3.6 kPa's, and understates phi's error; the robust one (HC3) does not. With every
    stress alike (2 runs each, one scatter), the two agree."""
    rng = np.random.default_rng(7)

    def spread(stresses_kpa, scatter_kpa, robust):
        slopes, errors = [], []
        for _ in range(400):
            peaks = 4.3e3 + 66.0 * np.asarray(stresses_kpa) + rng.normal(0.0, 1e3 * np.asarray(scatter_kpa))
            fit = fit_mohr_coulomb(1e3 * np.asarray(stresses_kpa), peaks, robust=robust)
            slopes.append(fit.friction_angle_deg)
            errors.append(fit.friction_angle_standard_error_deg)
        return np.std(slopes), np.mean(errors)

    crowded = [3.567] * 160 + [25.0] * 2 + [50.0] * 2 + [75.0] * 2 + [100.0] * 9
    scatter = [0.86] * 160 + [1.1] * 6 + [1.36] * 9
    actual, least_squares = spread(crowded, scatter, robust=False)
    assert least_squares < 0.8 * actual
    actual, robust = spread(crowded, scatter, robust=True)
    assert robust == pytest.approx(actual, rel=0.15)
    alike = [3.567, 3.567, 25.0, 25.0, 50.0, 50.0, 75.0, 75.0, 100.0, 100.0]
    _, least_squares = spread(alike, [1.0] * 10, robust=False)
    actual, robust = spread(alike, [1.0] * 10, robust=True)
    assert least_squares == pytest.approx(actual, rel=0.15) and robust == pytest.approx(actual, rel=0.3)
