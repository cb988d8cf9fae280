"""Fitting the shear laws of :mod:`dpnc.laws` to shear stress - displacement curves.

The paper fitted the Magic Formula with particle swarm optimisation (section 3.2.2). Here every
law is fitted the same way: a seeded global search inside physical bounds derived from the data
(:func:`scipy.optimize.differential_evolution`), then a local least-squares polish
(:func:`scipy.optimize.least_squares`) from the best point found. A seed reproduces a fit
exactly.

* :func:`fit_law` fits one law to one curve and returns a :class:`FitResult`.
* :func:`fit_all_laws` fits several laws to one curve; :func:`best_fit` picks the best by AIC
  or BIC (the laws have 2 to 4 parameters, so R^2 alone favours the larger ones).
* :func:`fit_curves` fits several laws to several named curves and :func:`fits_table` lays the
  results out as a table (:func:`read_fits_table` reads one back, checked, and
  :func:`law_params_from_row` a row of it).
* :func:`fit_law_joint` fits one law to the direct-shear curves at several normal stresses at
  once, with ``tau_max = c + sigma tan(phi)`` and shared shape parameters, and returns a
  :class:`JointFitResult`.

Search bounds, from the data: ``j_max`` is the largest displacement, ``tau_peak`` the largest
stress, ``l_max = 10 j_max`` and ``l_min = max(step / 2, 1e-4 j_max)`` with ``step`` the median
displacement step. A length below half a sampling step cannot be resolved by the data: the law
would jump to its plateau before the first record, a flat ridge of equal cost that would trap
the global search.

======================== =========================================== =========
parameter                range searched                              scale
======================== =========================================== =========
``tau_max``              ``[0, 3 tau_peak]``                         linear
``K``, ``Kw``            ``[l_min, l_max]``                          log
``Kr``                   ``[1e-3, 1]``                               linear
``C``                    ``[1, 2]``                                  linear
``D``                    ``[1 / l_max, 1 / l_min]``                  log
``E``                    ``[-10, 0.999]``                            linear
``c_pa`` (joint)         ``[0, 3 tau_peak]``                         linear
``phi_deg`` (joint)      ``[0, atan(3 tau_peak / sigma_max)]``       linear
======================== =========================================== =========

Data without a peak (a monotone rise) is fitted like any other curve: a peaked law then puts
its peak at or beyond the end of the data, and every parameter that ends on a search bound is
named in the result's ``at_bound``; a fit never returns NaN parameters. Input that cannot be
fitted (too few points, non-finite or negative displacements, non-finite stresses, a flat
curve, no positive stress, a largest ``|tau|`` outside ``[1e-100, 1e100]`` Pa) raises
:class:`ValueError` saying why. Sums of squares are taken in units of the largest ``|tau|``, so
R^2, AIC and the covariance are finite and the fit is the same (``tau_max`` scaled) at any
stress level in that range.

Fit quality: ``r2 = 1 - SSR / SST`` (negative when a law fits worse than the data's mean,
possible since no law has a free offset), ``rmse = sqrt(SSR / n)``, and for Gaussian errors of
unknown variance ``aic = n ln(SSR / n) + 2 k``, ``bic = n ln(SSR / n) + k ln(n)`` with ``k`` the
number of fitted law parameters (the constant terms cancel when laws are compared on the same
data). Parameter uncertainty is the asymptotic covariance ``s^2 (J^T J)^-1`` at the optimum,
``s^2 = SSR / (n - k)``, with Student-t Wald confidence intervals; a parameter the data cannot
determine (a singular ``J^T J``) gets an infinite variance and interval.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import partial

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import optimize, stats

from dpnc.curves import cell_number, check_in_range, read_csv_cells
from dpnc.laws import LAWS, LawSpec, ParameterRange, get_law
from dpnc.traction import ShearLaw, full_scale_law

__all__ = [
    "FitResult",
    "JointFitResult",
    "fit_law",
    "fit_all_laws",
    "best_fit",
    "fit_law_joint",
    "fit_curves",
    "fits_table",
    "table_column",
    "law_params_from_row",
    "read_fits_table",
]

_PARAMETER_UNITS = {parameter.name: parameter.unit for spec in LAWS.values() for parameter in spec.parameters}
_UNIT_SUFFIXES = {"Pa": "pa", "m": "m", "1/m": "per_m"}

CONFIDENCE_LEVEL = 0.95
"""Coverage of the reported parameter confidence intervals."""

_TAU_MAX_SEARCH_FACTOR = 3.0
_LONGEST_LENGTH_FACTOR = 10.0  # l_max / j_max
_SHORTEST_LENGTH_STEPS = 0.5  # l_min in displacement steps ...
_SHORTEST_LENGTH_FACTOR = 1e-4  # ... but at least this fraction of j_max
_KR_SEARCH_RANGE = (1e-3, 1.0)
_E_SEARCH_RANGE = (-10.0, 0.999)  # E < 1 keeps the Magic Formula single-peaked
# Largest |tau| of a curve that can be fitted: far beyond any soil, inside what double precision
# handles (the search range 3 tau_peak, a hump law's terms and the covariance in Pa^2 stay finite).
_STRESS_SCALE_RANGE_PA = (1e-100, 1e100)


@dataclass(frozen=True)
class _SearchParameter:
    """One coordinate of the search: its physical range and whether it is searched in log10."""

    name: str
    low: float
    high: float
    log_scale: bool

    def to_search(self, value: float) -> float:
        return math.log10(value) if self.log_scale else value

    def to_physical(self, coordinate: float) -> float:
        return 10.0**coordinate if self.log_scale else coordinate

    def physical_per_search(self, value: float) -> float:
        """Derivative of the physical value by the search coordinate, at ``value``."""
        return value * math.log(10.0) if self.log_scale else 1.0

    def search_bounds(self) -> tuple[float, float]:
        return self.to_search(self.low), self.to_search(self.high)


@dataclass(frozen=True)
class _Optimum:
    """What the optimiser found: parameters in physical units, residuals in units of the data's
    stress scale (so that no square or sum of them overflows or underflows at any stress level).
    """

    values: np.ndarray
    stress_scale_pa: float
    residuals: np.ndarray  # residual / stress scale
    jacobian: np.ndarray  # d (residual / stress scale) / d physical parameter at the optimum


@dataclass(frozen=True)
class _Quality:
    r2: float
    rmse: float
    aic: float
    bic: float
    covariance: np.ndarray
    confidence_intervals: dict[str, tuple[float, float]]
    at_bound: tuple[str, ...]


@dataclass(frozen=True)
class FitResult:
    """A shear law fitted to one shear stress - displacement curve.

    Attributes
    ----------
    law : str
        The law's function name, a key of :data:`dpnc.laws.LAWS`.
    params : dict of str to float
        Fitted parameters keyed by the law's parameter names, SI units (Pa, m, 1/m, -).
    r2 : float
        Coefficient of determination, ``1 - SSR / SST``.
    rmse : float
        Root-mean-square residual, Pa.
    aic, bic : float
        Akaike and Bayesian information criteria (lower is better; compare on the same data).
    n_samples : int
        Number of points fitted.
    covariance : numpy.ndarray
        Asymptotic parameter covariance, in the order of ``params``; ``inf`` where a parameter
        is not determined by the data.
    confidence_intervals : dict of str to (float, float)
        Wald intervals at :data:`CONFIDENCE_LEVEL`, SI units; not clipped to the physical range.
    at_bound : tuple of str
        Parameters that ended on a search bound (the data does not pin them inside it).
    search_bounds : dict of str to (float, float)
        The ranges searched, SI units.
    seed : int
        Seed of the global search.
    """

    law: str
    params: dict[str, float]
    r2: float
    rmse: float
    aic: float
    bic: float
    n_samples: int
    covariance: np.ndarray
    confidence_intervals: dict[str, tuple[float, float]]
    at_bound: tuple[str, ...]
    search_bounds: dict[str, tuple[float, float]]
    seed: int

    @property
    def spec(self) -> LawSpec:
        """The fitted law's :class:`~dpnc.laws.LawSpec`."""
        return LAWS[self.law]

    @property
    def standard_errors(self) -> dict[str, float]:
        """Asymptotic standard error of each parameter, SI units."""
        return _standard_errors(self.params, self.covariance)

    def evaluate(self, j: ArrayLike) -> np.ndarray:
        """Shear stress of the fitted law, Pa, at shear displacement ``j``, m."""
        return self.spec.evaluate(j, self.params)

    __call__ = evaluate

    def as_row(self) -> dict[str, float | int | str]:
        """The fit as a :func:`fits_table` row (without the curve name)."""
        return {
            "law": self.law,
            **{table_column(name): value for name, value in self.params.items()},
            "r2": self.r2,
            "rmse_pa": self.rmse,
            "aic": self.aic,
            "bic": self.bic,
            "n_samples": self.n_samples,
            "at_bound": ";".join(self.at_bound),
        }


@dataclass(frozen=True)
class JointFitResult:
    """A shear law fitted jointly to direct-shear curves at several normal stresses.

    ``tau_max(sigma) = c + sigma tan(phi)``; the law's other (shape) parameters are shared by
    all curves.

    Attributes
    ----------
    law : str
        The law's function name.
    c_pa : float
        Cohesion c, Pa.
    phi_deg : float
        Friction angle phi, degrees.
    shape_params : dict of str to float
        The shared shape parameters, keyed by the law's names, SI units.
    params : dict of str to float
        All fitted parameters: ``c_pa``, ``phi_deg`` and the shape parameters, in the order of
        ``covariance``.
    r2, rmse, aic, bic, n_samples
        Fit quality over all points of all curves, as in :class:`FitResult`.
    r2_by_sigma : dict of float to float
        R^2 of each curve, keyed by its normal stress, Pa.
    covariance, confidence_intervals, at_bound, search_bounds, seed
        As in :class:`FitResult`.
    """

    law: str
    c_pa: float
    phi_deg: float
    shape_params: dict[str, float]
    params: dict[str, float]
    r2: float
    rmse: float
    aic: float
    bic: float
    n_samples: int
    r2_by_sigma: dict[float, float]
    covariance: np.ndarray
    confidence_intervals: dict[str, tuple[float, float]]
    at_bound: tuple[str, ...]
    search_bounds: dict[str, tuple[float, float]]
    seed: int

    @property
    def spec(self) -> LawSpec:
        """The fitted law's :class:`~dpnc.laws.LawSpec`."""
        return LAWS[self.law]

    @property
    def standard_errors(self) -> dict[str, float]:
        """Asymptotic standard error of each parameter (``phi_deg`` in degrees)."""
        return _standard_errors(self.params, self.covariance)

    def tau_max(self, sigma_pa: float) -> float:
        """Mohr-Coulomb ``tau_max = c + sigma tan(phi)``, Pa, at normal stress ``sigma_pa``."""
        return self.c_pa + sigma_pa * math.tan(math.radians(self.phi_deg))

    def law_params(self, sigma_pa: float) -> dict[str, float]:
        """The law's parameters at normal stress ``sigma_pa`` (Pa), keyed by the law's names."""
        return {"tau_max": self.tau_max(sigma_pa), **self.shape_params}

    def evaluate(self, j: ArrayLike, sigma_pa: float) -> np.ndarray:
        """Shear stress, Pa, at shear displacement ``j`` (m) and normal stress ``sigma_pa``."""
        return self.spec.evaluate(j, self.law_params(sigma_pa))


def fit_law(name: str, j: ArrayLike, tau: ArrayLike, seed: int = 0) -> FitResult:
    """Fit the shear law ``name`` to one shear stress - displacement curve.

    Parameters
    ----------
    name : str
        The law's function name: ``"janosi_hanamoto"``, ``"wong_peak"``, ``"wong_hump"`` or
        ``"magic_formula"``.
    j : array_like
        Shear displacement, m, finite and ``>= 0``, 1-D.
    tau : array_like
        Shear stress, Pa, finite, same length as ``j``.
    seed : int, optional
        Seed of the global search; the same seed and data give the same fit.

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        Unknown law; fewer than (number of parameters + 2) points; non-finite values; negative
        displacements; no spread in ``j`` or ``tau``; no positive stress; a largest ``|tau|``
        outside ``[1e-100, 1e100]`` Pa.
    """
    spec = get_law(name)
    j, tau = _checked_curve(j, tau, spec.n_parameters, "curve")
    search = _law_search_space(spec, float(j.max()), float(tau.max()), _median_step(j))

    def residuals_pa(values: np.ndarray) -> np.ndarray:
        return spec.function(j, *values) - tau

    optimum = _least_squares_fit(search, residuals_pa, _stress_scale(tau), seed)
    quality = _quality(optimum, search, tau)
    return FitResult(
        law=spec.name,
        params=dict(zip(spec.parameter_names, optimum.values.tolist())),
        r2=quality.r2,
        rmse=quality.rmse,
        aic=quality.aic,
        bic=quality.bic,
        n_samples=int(tau.size),
        covariance=quality.covariance,
        confidence_intervals=quality.confidence_intervals,
        at_bound=quality.at_bound,
        search_bounds={parameter.name: (parameter.low, parameter.high) for parameter in search},
        seed=seed,
    )


def fit_all_laws(
    j: ArrayLike, tau: ArrayLike, seed: int = 0, laws: Iterable[str] | None = None
) -> dict[str, FitResult]:
    """Fit several laws (default: all of :data:`dpnc.laws.LAWS`) to one curve, keyed by law."""
    names = list(LAWS) if laws is None else list(laws)
    return {name: fit_law(name, j, tau, seed=seed) for name in names}


def best_fit(fits: Mapping[str, FitResult] | Sequence[FitResult], criterion: str = "aic") -> FitResult:
    """The fit with the lowest information criterion, ``"aic"`` or ``"bic"``."""
    if criterion not in ("aic", "bic"):
        raise ValueError(f"criterion must be 'aic' or 'bic', got {criterion!r}")
    candidates = list(fits.values()) if isinstance(fits, Mapping) else list(fits)
    if not candidates:
        raise ValueError("no fits to choose from")
    sample_counts = {fit.n_samples for fit in candidates}
    if len(sample_counts) > 1:
        raise ValueError(f"information criteria compare fits to the same data; got sizes {sample_counts}")
    return min(candidates, key=lambda fit: getattr(fit, criterion))


def fit_curves(
    curves: Mapping[str, tuple[ArrayLike, ArrayLike]],
    seed: int = 0,
    laws: Iterable[str] | None = None,
) -> dict[str, dict[str, FitResult]]:
    """Fit several laws (default: all) to each named curve: ``{curve name: {law: FitResult}}``.

    A curve that cannot be fitted raises ValueError naming the curve.
    """
    fits = {}
    for curve_name, (j, tau) in curves.items():
        try:
            fits[curve_name] = fit_all_laws(j, tau, seed=seed, laws=laws)
        except ValueError as error:
            raise ValueError(f"curve {curve_name!r}: {error}") from error
    return fits


def table_column(parameter_name: str) -> str:
    """Table column of a law parameter: its name with its SI unit, e.g. ``tau_max_pa``."""
    unit = _PARAMETER_UNITS[parameter_name]
    return parameter_name if unit == "-" else f"{parameter_name}_{_UNIT_SUFFIXES[unit]}"


IDENTITY_COLUMNS = (
    "fidelity",
    "packing_seed",
    "target_normal_stress_pa",
    "grouser_ratio",
    "grouser_height_m",
    "grouser_spacing_m",
)
"""What a fitted curve's scene was, as its summary says (:data:`dpnc.curves.SCENE_SUMMARY_KEYS`):
the columns after ``curve`` in a fits table, empty where the scene has no such key."""


def fits_table(
    fits: Mapping[str, Mapping[str, FitResult]], identities: Mapping[str, Mapping[str, object]] | None = None
) -> pd.DataFrame:
    """One row per curve and law: ``curve``, the scene's identity (:data:`IDENTITY_COLUMNS`,
    from ``identities``: curve name to its scene summary), ``law``, the parameters, the fit
    quality.

    Parameter columns carry their unit (:func:`table_column`: ``tau_max_pa``, ``K_m``,
    ``Kw_m``, ``Kr``, ``C``, ``D_per_m``, ``E``) and are empty for laws without that parameter;
    ``rmse_pa`` is in Pa; ``at_bound`` lists parameters that ended on a search bound,
    separated by ``;``.
    """
    parameter_columns = [table_column(name) for name in _PARAMETER_UNITS]
    rows = []
    identity_columns = []
    for curve_name, curve_fits in fits.items():
        identity = {
            key: value
            for key, value in (identities or {}).get(curve_name, {}).items()
            if key in IDENTITY_COLUMNS
        }
        identity_columns += [key for key in identity if key not in identity_columns]
        rows.extend({"curve": curve_name, **identity, **fit.as_row()} for fit in curve_fits.values())
    identity_columns = [key for key in IDENTITY_COLUMNS if key in identity_columns]
    metric_columns = ["r2", "rmse_pa", "aic", "bic", "n_samples", "at_bound"]
    return pd.DataFrame(
        rows, columns=["curve", *identity_columns, "law", *parameter_columns, *metric_columns]
    )


def law_params_from_row(row: Mapping[str, object]) -> tuple[str, dict[str, float]]:
    """The law and its parameters (SI, keyed by the law's names) from a :func:`fits_table` row."""
    spec = get_law(str(row["law"]))
    return spec.name, {name: float(row[table_column(name)]) for name in spec.parameter_names}


# The fits tables' peak stress tau_max is bounded far above this soil's (kPa-scale, below 1 MPa
# at the study's 25-100 kPa normal stresses) but far below a corrupted cell: a tau_max of 1e30 Pa
# gave a traction of 2.8e30 N. The laws themselves take any tau_max >= 0 (fits of curves in
# [1e-100, 1e100] Pa are tested), so the bound is the table reader's, not the law's.
FITS_TAU_MAX_LIMIT_PA = 1e8
_POSITIVE_IDENTITY_COLUMNS = (
    "target_normal_stress_pa",
    "grouser_ratio",
    "grouser_height_m",
    "grouser_spacing_m",
)
_METRIC_COLUMNS = ("r2", "rmse_pa", "aic", "bic", "n_samples")


def _table_range(parameter: ParameterRange) -> ParameterRange:
    """A law parameter's range in a fits table: the law's, tau_max at most 1e8 Pa."""
    if parameter.name != "tau_max":
        return parameter
    return replace(parameter, high=FITS_TAU_MAX_LIMIT_PA, high_inclusive=True)


def read_fits_table(
    path: str | os.PathLike, curves: Iterable[str] | None = None, identity: Sequence[str] = ()
) -> pd.DataFrame:
    """A :func:`fits_table` CSV, checked, as :func:`pandas.read_csv` reads it.

    ValueError naming the file, the row and the column for: what :func:`dpnc.curves.read_csv_cells`
    refuses (binary bytes, a row cut short or with an extra cell, a column named twice, no rows);
    a missing ``curve`` or ``law`` column; a ``law`` that is not a known law; an empty ``curve``
    or, when ``curves`` is given, one that is not among them; a curve and law in two rows; a
    missing parameter column of a law in the table (naming the law); a parameter cell of a row's
    law that is not a finite number inside the law's :class:`~dpnc.laws.ParameterRange`
    (``tau_max`` at most :data:`FITS_TAU_MAX_LIMIT_PA`); a cell of another parameter, of a
    metric or of a scene's normal stress or grouser geometry that is neither empty nor a number
    (the last four > 0); a column of ``identity`` (:data:`IDENTITY_COLUMNS` the reader needs)
    missing, or empty on a row.
    """
    cells = read_csv_cells(path, ("curve", "law", *identity))
    known_curves = None if curves is None else set(curves)
    column = {name: index for index, name in enumerate(cells.header)}
    parameter_columns = [table_column(name) for name in _PARAMETER_UNITS]
    seen: dict[tuple[str, str], int] = {}
    for row, values in cells.rows:
        law, curve = values[column["law"]], values[column["curve"]]
        if law not in LAWS:
            raise cells.error(row, "law", f"{law!r} is not a shear law", ", ".join(sorted(LAWS)))
        if not curve.strip():
            raise cells.error(row, "curve", "empty", "the name of a fitted curve")
        if known_curves is not None and curve not in known_curves:
            raise cells.error(
                row, "curve", f"{curve!r} is not a curve of this study", ", ".join(sorted(known_curves))
            )
        if (curve, law) in seen:
            raise cells.error(
                row,
                "law",
                f"{curve!r} fitted with {law} again (first on row {seen[curve, law]})",
                "one row per curve and law",
            )
        seen[curve, law] = row
        for name in identity:
            if not values[column[name]].strip():
                raise cells.error(
                    row,
                    name,
                    "empty",
                    "the scene summary's value (fit the curves again if the table predates the column)",
                )
        law_columns = [table_column(name) for name in LAWS[law].parameter_names]
        for parameter, name in zip(LAWS[law].parameters, law_columns):
            if name not in column:
                raise cells.error(
                    row,
                    name,
                    f"missing: law {law!r} needs it",
                    f"the columns of {law}: {', '.join(law_columns)}",
                )
            value = cell_number(cells, row, name, values[column[name]])
            check_in_range(cells, row, name, value, _table_range(parameter))
        others = [name for name in parameter_columns if name not in law_columns]
        for name in [*others, *_METRIC_COLUMNS, *_POSITIVE_IDENTITY_COLUMNS]:
            if name in column and values[column[name]].strip():
                value = cell_number(cells, row, name, values[column[name]])
                if name in _POSITIVE_IDENTITY_COLUMNS and not value > 0:
                    raise cells.error(
                        row,
                        name,
                        f"{value:.12g} is outside its physical range",
                        "> 0 (the scene summary's value), or empty where the scene has none",
                    )
    return pd.read_csv(io.StringIO(cells.text))


def fit_law_joint(
    name: str, curves: Mapping[float, tuple[ArrayLike, ArrayLike]], seed: int = 0
) -> JointFitResult:
    """Fit one law to direct-shear curves at several normal stresses at once.

    ``tau_max = c + sigma tan(phi)`` with ``c`` and ``phi`` fitted; the law's shape parameters
    (``K``; ``Kw``; ``Kw, Kr``; ``C, D, E``) are shared by all curves.

    Parameters
    ----------
    name : str
        The law's function name.
    curves : mapping of float to (array_like, array_like)
        Normal stress sigma, Pa (finite, ``>= 0``), to its curve ``(j, tau)`` in m and Pa.
        At least two distinct normal stresses.
    seed : int, optional
        Seed of the global search.

    Returns
    -------
    JointFitResult

    Raises
    ------
    ValueError
        Fewer than two curves, a bad normal stress, or a curve that :func:`fit_law` would
        reject.
    """
    spec = get_law(name)
    if len(curves) < 2:
        raise ValueError(f"a joint fit needs curves at two or more normal stresses, got {len(curves)}")
    checked: dict[float, tuple[np.ndarray, np.ndarray]] = {}
    for sigma, (j, tau) in curves.items():
        sigma_pa = float(sigma)
        if not math.isfinite(sigma_pa) or sigma_pa < 0.0:
            raise ValueError(f"normal stress sigma must be finite and >= 0 Pa, got {sigma!r}")
        # Each curve must carry the shared shape and its own Mohr-Coulomb point.
        label = f"curve at sigma = {sigma_pa:g} Pa"
        checked[sigma_pa] = _checked_curve(j, tau, spec.n_parameters, label)
    sigmas = sorted(checked)
    all_j = np.concatenate([checked[sigma][0] for sigma in sigmas])
    all_tau = np.concatenate([checked[sigma][1] for sigma in sigmas])

    tau_peak = float(all_tau.max())
    max_phi_deg = math.degrees(math.atan(_TAU_MAX_SEARCH_FACTOR * tau_peak / max(sigmas)))
    # Interleaved records of different curves must not shrink the step: take each curve's own.
    median_step = float(np.median([_median_step(checked[sigma][0]) for sigma in sigmas]))
    shape_search = _law_search_space(spec, float(all_j.max()), tau_peak, median_step)[1:]
    search = (
        _SearchParameter("c_pa", 0.0, _TAU_MAX_SEARCH_FACTOR * tau_peak, log_scale=False),
        _SearchParameter("phi_deg", 0.0, max_phi_deg, log_scale=False),
        *shape_search,
    )

    def residuals_pa(values: np.ndarray) -> np.ndarray:
        cohesion_pa, friction_angle_deg, *shape = values
        tan_phi = math.tan(math.radians(friction_angle_deg))
        return np.concatenate(
            [
                spec.function(checked[sigma][0], cohesion_pa + sigma * tan_phi, *shape) - checked[sigma][1]
                for sigma in sigmas
            ]
        )

    optimum = _least_squares_fit(search, residuals_pa, _stress_scale(all_tau), seed)
    quality = _quality(optimum, search, all_tau)
    params = dict(zip((parameter.name for parameter in search), optimum.values.tolist()))
    shape_params = {parameter.name: params[parameter.name] for parameter in shape_search}

    r2_by_sigma = {}
    start = 0
    for sigma in sigmas:
        tau = checked[sigma][1]
        curve_residuals = optimum.residuals[start : start + tau.size]
        r2_by_sigma[sigma] = _r2(curve_residuals, tau / optimum.stress_scale_pa)
        start += tau.size

    return JointFitResult(
        law=spec.name,
        c_pa=params["c_pa"],
        phi_deg=params["phi_deg"],
        shape_params=shape_params,
        params=params,
        r2=quality.r2,
        rmse=quality.rmse,
        aic=quality.aic,
        bic=quality.bic,
        n_samples=int(all_tau.size),
        r2_by_sigma=r2_by_sigma,
        covariance=quality.covariance,
        confidence_intervals=quality.confidence_intervals,
        at_bound=quality.at_bound,
        search_bounds={parameter.name: (parameter.low, parameter.high) for parameter in search},
        seed=seed,
    )


def _checked_curve(
    j: ArrayLike, tau: ArrayLike, n_parameters: int, label: str
) -> tuple[np.ndarray, np.ndarray]:
    """The curve as 1-D float arrays, or ValueError saying why it cannot be fitted."""
    j = np.asarray(j, dtype=float)
    tau = np.asarray(tau, dtype=float)
    if j.ndim != 1 or tau.ndim != 1 or j.shape != tau.shape:
        raise ValueError(
            f"{label}: j and tau must be 1-D arrays of equal length, got shapes {j.shape} and {tau.shape}"
        )
    # Two points beyond the parameter count leave residual degrees of freedom for s^2 and R^2.
    minimum_points = n_parameters + 2
    if j.size < minimum_points:
        raise ValueError(
            f"{label}: a law with {n_parameters} parameters needs at least "
            f"{minimum_points} points, got {j.size}"
        )
    if not (np.all(np.isfinite(j)) and np.all(np.isfinite(tau))):
        raise ValueError(f"{label}: j and tau must be finite (no NaN or inf)")
    if np.any(j < 0.0):
        raise ValueError(f"{label}: shear displacement j must be >= 0 m, got min {j.min():g} m")
    if np.ptp(j) == 0.0:
        raise ValueError(f"{label}: all shear displacements are equal ({j[0]:g} m); nothing to fit")
    if np.ptp(tau) == 0.0:
        raise ValueError(f"{label}: shear stress is flat (zero variance, {tau[0]:g} Pa); R^2 is undefined")
    if tau.max() <= 0.0:
        raise ValueError(
            f"{label}: no positive shear stress (max {tau.max():g} Pa); the laws need tau_max > 0"
        )
    low, high = _STRESS_SCALE_RANGE_PA
    if not low <= _stress_scale(tau) <= high:
        raise ValueError(
            f"{label}: the largest |shear stress| is {_stress_scale(tau):g} Pa, outside "
            f"[{low:g}, {high:g}] Pa, the range fitted in double precision (is tau in Pa?)"
        )
    return j, tau


def _median_step(j: np.ndarray) -> float:
    """The median displacement step of a curve, m."""
    return float(np.median(np.diff(np.unique(j))))


def _law_search_space(
    spec: LawSpec, j_max: float, tau_peak: float, median_step: float
) -> tuple[_SearchParameter, ...]:
    """Search ranges for the law's parameters, scaled to the data (see the module docstring)."""
    shortest_length = max(_SHORTEST_LENGTH_STEPS * median_step, _SHORTEST_LENGTH_FACTOR * j_max)
    longest_length = _LONGEST_LENGTH_FACTOR * j_max
    ranges = {
        "tau_max": (0.0, _TAU_MAX_SEARCH_FACTOR * tau_peak, False),
        "K": (shortest_length, longest_length, True),
        "Kw": (shortest_length, longest_length, True),
        "Kr": (*_KR_SEARCH_RANGE, False),
        "C": (1.0, 2.0, False),
        "D": (1.0 / longest_length, 1.0 / shortest_length, True),
        "E": (*_E_SEARCH_RANGE, False),
    }
    return tuple(_SearchParameter(name, *ranges[name]) for name in spec.parameter_names)


def _stress_scale(tau: np.ndarray) -> float:
    return float(np.max(np.abs(tau)))


def _least_squares_fit(
    search: Sequence[_SearchParameter],
    residuals_pa: Callable[[np.ndarray], np.ndarray],
    stress_scale_pa: float,
    seed: int,
) -> _Optimum:
    """Seeded global search then local polish of the sum of squared residuals."""

    def to_physical(coordinates: np.ndarray) -> np.ndarray:
        return np.array([parameter.to_physical(c) for parameter, c in zip(search, coordinates)])

    def scaled_residuals(coordinates: np.ndarray) -> np.ndarray:
        # Dimensionless residuals keep the optimiser's tolerances meaningful for any stress level.
        return residuals_pa(to_physical(coordinates)) / stress_scale_pa

    def cost(coordinates: np.ndarray) -> float:
        residuals = scaled_residuals(coordinates)
        return float(residuals @ residuals)

    bounds = [parameter.search_bounds() for parameter in search]
    global_search = optimize.differential_evolution(
        cost, bounds, seed=seed, tol=1e-8, maxiter=1000, polish=False, init="latinhypercube"
    )
    lower, upper = np.array(bounds).T
    polished = optimize.least_squares(
        scaled_residuals,
        np.clip(global_search.x, lower, upper),
        bounds=(lower, upper),
        method="trf",
        x_scale="jac",
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
    )
    # The trust-region polish only accepts steps that lower the cost, so it never loses ground.
    values = to_physical(polished.x)
    search_per_physical = np.array(
        [1.0 / parameter.physical_per_search(value) for parameter, value in zip(search, values)]
    )
    return _Optimum(
        values=values,
        stress_scale_pa=stress_scale_pa,
        residuals=residuals_pa(values) / stress_scale_pa,
        jacobian=polished.jac * search_per_physical,
    )


def _standard_errors(params: Mapping[str, float], covariance: np.ndarray) -> dict[str, float]:
    return dict(zip(params, np.sqrt(np.diag(covariance)).tolist()))


def _r2(residuals: np.ndarray, tau: np.ndarray) -> float:
    """``1 - SSR / SST``; ``residuals`` and ``tau`` in the same unit (any)."""
    total = float(np.sum((tau - tau.mean()) ** 2))
    return 1.0 - float(residuals @ residuals) / total


def _quality(optimum: _Optimum, search: Sequence[_SearchParameter], tau: np.ndarray) -> _Quality:
    n_samples = tau.size
    n_parameters = len(search)
    scale = optimum.stress_scale_pa
    # Sums of squares in units of scale^2: SSR in Pa^2 overflows for stresses above ~1e150 Pa
    # and underflows below ~1e-150 Pa (R^2 and AIC were NaN or log(0) there).
    sum_squares = float(optimum.residuals @ optimum.residuals)
    # An exact fit (synthetic data) would give log(0); floor SSR at round-off of the stresses.
    sum_squares_floor = n_samples * np.finfo(float).eps ** 2
    log_likelihood_term = n_samples * (
        math.log(max(sum_squares, sum_squares_floor) / n_samples) + 2.0 * math.log(scale)
    )

    # s^2 (J^T J)^-1 is the same in scaled units as in Pa: the scale cancels.
    residual_variance = sum_squares / (n_samples - n_parameters)
    covariance = _covariance(optimum.jacobian, residual_variance)
    half_width_factor = stats.t.ppf(0.5 + CONFIDENCE_LEVEL / 2.0, n_samples - n_parameters)
    half_widths = half_width_factor * np.sqrt(np.diag(covariance))
    confidence_intervals = {
        parameter.name: (float(value - half_width), float(value + half_width))
        for parameter, value, half_width in zip(search, optimum.values, half_widths)
    }
    at_bound = tuple(
        parameter.name
        for parameter, value in zip(search, optimum.values)
        if _on_bound(parameter.to_search(value), *parameter.search_bounds())
    )
    return _Quality(
        r2=_r2(optimum.residuals, tau / scale),
        rmse=scale * math.sqrt(sum_squares / n_samples),
        aic=log_likelihood_term + 2.0 * n_parameters,
        bic=log_likelihood_term + n_parameters * math.log(n_samples),
        covariance=covariance,
        confidence_intervals=confidence_intervals,
        at_bound=at_bound,
    )


def _on_bound(value: float, low: float, high: float) -> bool:
    """Whether a search coordinate sits on an end of its range, to a millionth of the range."""
    tolerance = 1e-6 * (high - low)
    return value - low <= tolerance or high - value <= tolerance


def _covariance(jacobian: np.ndarray, residual_variance: float) -> np.ndarray:
    """``s^2 (J^T J)^-1`` by SVD; all ``inf`` if the data does not determine every parameter.

    The columns are scaled to unit norm first, so that the rank test does not depend on the
    parameters' units (tau_max in Pa beside a dimensionless C: at stresses of 1e100 Pa the
    unscaled tau_max column looked like round-off next to the others).
    """
    unknown = np.full((jacobian.shape[1], jacobian.shape[1]), np.inf)
    column_norms = np.linalg.norm(jacobian, axis=0)
    if not np.all(np.isfinite(column_norms) & (column_norms > 0.0)):
        return unknown  # a parameter that does not move the residuals
    _, singular_values, right_vectors = np.linalg.svd(jacobian / column_norms, full_matrices=False)
    threshold = np.finfo(float).eps * max(jacobian.shape) * singular_values[0]
    if np.any(singular_values <= threshold):
        # As scipy's curve_fit: a rank-deficient Jacobian leaves the uncertainty unknown.
        return unknown
    inverse = (right_vectors.T / singular_values**2) @ right_vectors
    return residual_variance * inverse / np.outer(column_norms, column_norms)


def track_laws_from_fits(
    fits: pd.DataFrame, law_name: str, full_height: float, displacement_exponent: float = 1.0
) -> dict[str, tuple[float, ShearLaw]]:
    """``{curve: (grouser ratio, tau(j))}`` from a grouser-shear fits table, scaled to the
    vehicle's grouser height ``full_height`` (m) by :func:`dpnc.traction.full_scale_law` with
    ``displacement_exponent`` (1: geometric similarity).

    Each row's lambda and model grouser height are its ``grouser_ratio`` and
    ``grouser_height_m`` (the scene's, from its summary: :func:`fits_table`); read the table
    with ``read_fits_table(..., identity=("grouser_ratio", "grouser_height_m"))``."""
    missing = [name for name in ("grouser_ratio", "grouser_height_m") if name not in fits.columns]
    if missing:
        raise ValueError(
            f"the fits table has no {', '.join(missing)} column: fit the grouser-shear "
            f"curves again (their scene summaries give them)"
        )
    rows = fits[fits["law"] == law_name]
    if rows.empty:
        raise ValueError(f"the fits table has no {law_name!r} rows; laws: {sorted(fits['law'].unique())}")
    laws = {}
    for row in rows.to_dict(orient="records"):
        name, params = law_params_from_row(row)
        model_law = partial(get_law(name).function, **params)
        laws[str(row["curve"])] = (
            float(row["grouser_ratio"]),
            full_scale_law(model_law, float(row["grouser_height_m"]), full_height, displacement_exponent),
        )
    return laws
