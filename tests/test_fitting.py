"""Fitting the shear laws: recovery of known parameters, model choice, seeds, bad input."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dpnc.fit_figures import plot_classical_fits, plot_fits, plot_magic_formula_fits
from dpnc.fitting import (
    FitResult,
    best_fit,
    fit_all_laws,
    fit_curves,
    fit_law,
    fit_law_joint,
    fits_table,
    law_params_from_row,
)
from dpnc.laws import LAWS

# DEM-like sampling: 0.05 mm steps over 10 mm of shear.
J_M = np.linspace(0.0, 0.010, 201)
NOISE_FRACTION = 0.02  # of tau_max, Gaussian

TRUE_PARAMS = {
    "janosi_hanamoto": {"tau_max": 4500.0, "K": 1.5e-3},
    "wong_peak": {"tau_max": 5000.0, "Kw": 3.0e-3},
    "wong_hump": {"tau_max": 6000.0, "Kw": 2.0e-3, "Kr": 0.6},
    "magic_formula": {"tau_max": 5000.0, "C": 1.6, "D": 800.0, "E": 0.3},
}
# Relative tolerances, except E, an offset of order 1 (absolute).
TOLERANCE = {"tau_max": 0.03, "K": 0.05, "Kw": 0.05, "Kr": 0.05, "C": 0.03, "D": 0.05}
E_ABSOLUTE_TOLERANCE = 0.15


def noisy_curve(law, params, noise_seed=1, noise_fraction=NOISE_FRACTION):
    rng = np.random.default_rng(noise_seed)
    clean = LAWS[law].evaluate(J_M, params)
    return clean + rng.normal(0.0, noise_fraction * params["tau_max"], J_M.size)


@pytest.fixture(scope="module")
def all_fits():
    """Every law fitted to the noisy curve of every law: {generating law: {law: FitResult}}."""
    return {law: fit_all_laws(J_M, noisy_curve(law, params)) for law, params in TRUE_PARAMS.items()}


@pytest.mark.parametrize("law", sorted(TRUE_PARAMS))
def test_fit_recovers_known_parameters_from_noisy_curve(all_fits, law):
    fit = all_fits[law][law]
    assert set(fit.params) == set(LAWS[law].parameter_names)
    standard_errors = fit.standard_errors
    for name, true_value in TRUE_PARAMS[law].items():
        fitted = fit.params[name]
        if name == "E":
            assert fitted == pytest.approx(true_value, abs=E_ABSOLUTE_TOLERANCE)
        else:
            assert fitted == pytest.approx(true_value, rel=TOLERANCE[name])
        # The reported uncertainty is honest: the truth lies within a few standard errors.
        assert abs(fitted - true_value) < 4.0 * standard_errors[name], name
        low, high = fit.confidence_intervals[name]
        assert low < fitted < high
    # Residuals are the noise: rmse ~ its standard deviation.
    assert fit.rmse == pytest.approx(NOISE_FRACTION * TRUE_PARAMS[law]["tau_max"], rel=0.15)
    assert 0.95 < fit.r2 < 1.0
    assert fit.n_samples == J_M.size
    assert fit.at_bound == ()


@pytest.mark.parametrize("law", sorted(TRUE_PARAMS))
def test_the_generating_law_fits_best_by_aic(all_fits, law):
    fits = all_fits[law]
    assert best_fit(fits, "aic").law == law
    assert best_fit(fits, "bic").law == law


def test_information_criteria_and_metrics_follow_their_definitions(all_fits):
    tau = noisy_curve("wong_hump", TRUE_PARAMS["wong_hump"])
    fit = all_fits["wong_hump"]["wong_hump"]
    residuals = fit.evaluate(J_M) - tau
    n, k = tau.size, 3
    sum_squares = float(residuals @ residuals)
    assert fit.rmse == pytest.approx(math.sqrt(sum_squares / n))
    assert fit.r2 == pytest.approx(1 - sum_squares / float(np.sum((tau - tau.mean()) ** 2)))
    assert fit.aic == pytest.approx(n * math.log(sum_squares / n) + 2 * k)
    assert fit.bic == pytest.approx(n * math.log(sum_squares / n) + k * math.log(n))


def test_fit_result_is_a_frozen_record_that_evaluates_the_law(all_fits):
    fit = all_fits["magic_formula"]["magic_formula"]
    assert isinstance(fit, FitResult)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.r2 = 0.0
    expected = LAWS["magic_formula"].function(J_M, *fit.params.values())
    np.testing.assert_array_equal(fit.evaluate(J_M), expected)
    np.testing.assert_array_equal(fit(J_M), expected)
    assert fit.covariance.shape == (4, 4)
    row = fit.as_row()
    assert row["law"] == "magic_formula" and row["n_samples"] == J_M.size
    assert row["tau_max_pa"] == fit.params["tau_max"] and row["D_per_m"] == fit.params["D"]
    assert law_params_from_row(row) == ("magic_formula", fit.params)


def test_fits_table_has_one_row_per_curve_and_law_with_unit_columns(all_fits):
    table = fits_table(all_fits)
    assert len(table) == len(all_fits) * len(LAWS)
    assert list(table.columns[:2]) == ["curve", "law"]
    assert {"tau_max_pa", "K_m", "Kw_m", "Kr", "C", "D_per_m", "E"} <= set(table.columns)
    assert {"r2", "rmse_pa", "aic", "bic", "n_samples"} <= set(table.columns)
    hump = table[(table.curve == "wong_hump") & (table.law == "wong_hump")].iloc[0]
    assert hump["Kr"] == all_fits["wong_hump"]["wong_hump"].params["Kr"]
    assert np.isnan(hump["C"])  # not a parameter of this law
    law, params = law_params_from_row(hump)
    assert law == "wong_hump" and params == all_fits["wong_hump"]["wong_hump"].params


def test_fit_curves_names_the_curve_that_cannot_be_fitted():
    good = (J_M, noisy_curve("wong_peak", TRUE_PARAMS["wong_peak"]))
    flat = (J_M, np.full(J_M.size, 1e3))
    with pytest.raises(ValueError, match="curve 'lambda_0.4': .*flat"):
        fit_curves({"lambda_1.2": good, "lambda_0.4": flat}, laws=["wong_peak"])


def test_a_seed_reproduces_the_fit_exactly():
    tau = noisy_curve("magic_formula", TRUE_PARAMS["magic_formula"], noise_seed=5)
    first = fit_law("magic_formula", J_M, tau, seed=3)
    second = fit_law("magic_formula", J_M, tau, seed=3)
    assert first.params == second.params
    assert (first.r2, first.aic, first.bic) == (second.r2, second.aic, second.bic)
    np.testing.assert_array_equal(first.covariance, second.covariance)


def test_other_seeds_find_the_same_optimum():
    tau = noisy_curve("magic_formula", TRUE_PARAMS["magic_formula"], noise_seed=5)
    fits = [fit_law("magic_formula", J_M, tau, seed=seed) for seed in (0, 1, 2)]
    for fit in fits[1:]:
        assert fit.aic == pytest.approx(fits[0].aic, abs=1e-6)
        for name, value in fits[0].params.items():
            assert fit.params[name] == pytest.approx(value, rel=1e-5)


def test_stick_slip_curve_does_not_trap_the_global_search_on_a_flat_ridge():
    # DEM-like: a fast rise, stick-slip oscillation and noise, sampled every 0.05 mm. With
    # lengths far below a sampling step allowed, some seeds ended at Kw << step, where the hump
    # law is a constant (R^2 = 0) instead of the rise it can follow (R^2 ~ 0.2).
    j = np.linspace(5e-5, 5e-3, 100)
    rng = np.random.default_rng(3)
    rise = LAWS["janosi_hanamoto"].evaluate(j, {"tau_max": 12e3, "K": 3e-4})
    tau = rise + 3e3 * np.sin(2 * np.pi * j / 1.7e-3) + rng.normal(0.0, 1.5e3, j.size)
    fits = [fit_law("wong_hump", j, tau, seed=seed) for seed in range(6)]
    assert min(fit.r2 for fit in fits) > 0.1
    for fit in fits[1:]:
        assert fit.r2 == pytest.approx(fits[0].r2, abs=1e-9)
    assert all(fit.params["Kw"] >= 0.5 * 5e-5 for fit in fits)


def test_exact_data_gives_exact_parameters_and_finite_criteria():
    params = TRUE_PARAMS["wong_hump"]
    fit = fit_law("wong_hump", J_M, LAWS["wong_hump"].evaluate(J_M, params))
    for name, value in params.items():
        assert fit.params[name] == pytest.approx(value, rel=1e-8)
    assert fit.r2 == pytest.approx(1.0, abs=1e-12)
    assert math.isfinite(fit.aic) and math.isfinite(fit.bic)


def test_data_scale_does_not_change_the_shape_parameters():
    tau = noisy_curve("magic_formula", TRUE_PARAMS["magic_formula"], noise_seed=4)
    in_pa = fit_law("magic_formula", J_M, tau)
    in_mpa_level = fit_law("magic_formula", J_M, 1e3 * tau)
    assert in_mpa_level.params["tau_max"] == pytest.approx(1e3 * in_pa.params["tau_max"], rel=1e-6)
    for name in ("C", "D", "E"):
        assert in_mpa_level.params[name] == pytest.approx(in_pa.params[name], rel=1e-5, abs=1e-6)


def test_monotone_data_gets_a_peak_at_or_beyond_the_data_and_names_bound_parameters():
    tau = 3e5 * J_M + 100.0  # a straight rise, no peak, no curvature
    for law in LAWS:
        fit = fit_law(law, J_M, tau)
        assert all(math.isfinite(value) for value in fit.params.values()), law
        assert fit.r2 > 0.99
        for name in fit.at_bound:
            low, high = fit.search_bounds[name]
            assert fit.params[name] == pytest.approx(low, abs=1e-9) or fit.params[name] == pytest.approx(high)
    wong = fit_law("wong_peak", J_M, tau)
    assert wong.params["Kw"] >= J_M.max()


@settings(max_examples=8, deadline=None)
@given(
    noise_seed=st.integers(min_value=0, max_value=2**32 - 1),
    mean_pa=st.floats(min_value=1.0, max_value=1e5),
)
def test_pure_noise_gets_finite_parameters_inside_the_search_bounds(noise_seed, mean_pa):
    rng = np.random.default_rng(noise_seed)
    tau = mean_pa * rng.uniform(0.0, 2.0, 40)
    j = np.linspace(0.0, 0.01, 40)
    fit = fit_law("janosi_hanamoto", j, tau, seed=0)
    for name, value in fit.params.items():
        low, high = fit.search_bounds[name]
        assert math.isfinite(value) and low <= value <= high
    assert fit.r2 <= 1.0 and math.isfinite(fit.aic)
    assert not np.any(np.isnan(fit.covariance))


@pytest.mark.parametrize(
    ("j", "tau", "message"),
    [
        (J_M[:5], J_M[:5] * 1e5, "at least 6 points"),
        (J_M, np.where(J_M > 0.005, np.nan, 1e3), "finite"),
        (J_M, np.where(J_M > 0.005, np.inf, 1e3), "finite"),
        (J_M - 0.001, J_M * 1e5, "must be >= 0"),
        (J_M, np.full(J_M.size, 4000.0), "flat"),
        (np.full(J_M.size, 0.002), J_M * 1e5, "displacements are equal"),
        (J_M, -1e5 * J_M, "no positive shear stress"),
        (J_M, J_M[:-1], "equal length"),
        (J_M.reshape(3, 67), J_M.reshape(3, 67), "1-D"),
    ],
)
def test_bad_input_gets_a_clear_error(j, tau, message):
    with pytest.raises(ValueError, match=message):
        fit_law("magic_formula", j, tau)


def test_unknown_law_and_criterion_are_rejected(all_fits):
    with pytest.raises(ValueError, match="unknown shear law"):
        fit_law("bekker", J_M, J_M)
    with pytest.raises(ValueError, match="criterion"):
        best_fit(all_fits["wong_peak"], "r2")


def mohr_coulomb_curves(law, shape, cohesion_pa=4320.0, friction_angle_deg=3.76):
    curves = {}
    for index, sigma_pa in enumerate((25e3, 50e3, 75e3, 100e3)):
        tau_max = cohesion_pa + sigma_pa * math.tan(math.radians(friction_angle_deg))
        tau = noisy_curve(law, {"tau_max": tau_max, **shape}, noise_seed=10 + index)
        curves[sigma_pa] = (J_M, tau)
    return curves


@pytest.mark.parametrize(
    ("law", "shape"),
    [("magic_formula", {"C": 1.6, "D": 800.0, "E": 0.3}), ("wong_hump", {"Kw": 2e-3, "Kr": 0.7})],
)
def test_joint_fit_recovers_cohesion_friction_angle_and_shared_shape(law, shape):
    curves = mohr_coulomb_curves(law, shape)
    fit = fit_law_joint(law, curves, seed=0)
    assert fit.c_pa == pytest.approx(4320.0, rel=0.03)
    assert fit.phi_deg == pytest.approx(3.76, abs=0.1)
    for name, value in shape.items():
        assert fit.shape_params[name] == pytest.approx(value, rel=0.05, abs=0.05)
    assert list(fit.params) == ["c_pa", "phi_deg", *shape]
    assert fit.n_samples == 4 * J_M.size
    assert set(fit.r2_by_sigma) == set(curves)
    assert all(r2 > 0.95 for r2 in fit.r2_by_sigma.values())
    assert abs(fit.phi_deg - 3.76) < 4.0 * fit.standard_errors["phi_deg"]
    assert abs(fit.c_pa - 4320.0) < 4.0 * fit.standard_errors["c_pa"]
    # The joint law at each sigma is the law with tau_max on the Mohr-Coulomb line.
    sigma = 50e3
    np.testing.assert_allclose(
        fit.evaluate(J_M, sigma), LAWS[law].evaluate(J_M, fit.law_params(sigma)), rtol=0
    )
    assert fit.tau_max(0.0) == pytest.approx(fit.c_pa)


def test_joint_fit_needs_two_valid_normal_stresses():
    curves = mohr_coulomb_curves("janosi_hanamoto", {"K": 1e-3})
    with pytest.raises(ValueError, match="two or more normal stresses"):
        fit_law_joint("janosi_hanamoto", {25e3: curves[25e3]})
    with pytest.raises(ValueError, match="normal stress sigma"):
        fit_law_joint("janosi_hanamoto", {-25e3: curves[25e3], 50e3: curves[50e3]})
    flat = (J_M, np.full(J_M.size, 5e3))
    with pytest.raises(ValueError, match="sigma = 50000 Pa: shear stress is flat"):
        fit_law_joint("janosi_hanamoto", {25e3: curves[25e3], 50e3: flat})


def test_fit_figures_write_one_panel_per_curve(all_fits, tmp_path):
    curves = {law: (J_M, noisy_curve(law, TRUE_PARAMS[law])) for law in ("wong_peak", "wong_hump")}
    figure = plot_fits(curves, all_fits, ["wong_hump"], "test")
    visible = [axes for axes in figure.axes if axes.get_visible()]
    assert len(visible) == len(curves)
    assert visible[0].get_xlabel().endswith("(mm)") and visible[0].get_ylabel().endswith("(kPa)")
    # Data drawn in mm and kPa: the largest plotted stress is the data's, converted.
    data_line = visible[0].lines[0]
    assert max(data_line.get_ydata()) == pytest.approx(curves["wong_peak"][1].max() / 1e3)
    plot_classical_fits(curves, all_fits, tmp_path / "fig8.png")
    plot_magic_formula_fits(curves, all_fits, tmp_path / "fig9.png")
    for name in ("fig8.png", "fig9.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["fig8.png", "fig9.png"]
    with pytest.raises(ValueError, match="no fit for"):
        plot_fits(curves, {}, ["wong_hump"], "test")
