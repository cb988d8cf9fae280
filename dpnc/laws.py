"""Shear stress - shear displacement laws tau(j) of Song et al. (2023), section 3.2.2.

Four empirical laws, each a pure function vectorised over numpy arrays, SI units throughout:
shear displacement ``j`` in m, stresses in Pa. The equations and parameter ranges are those
fixed in ``docs/model.md`` section 2:

* :func:`janosi_hanamoto` -- monotone rise to ``tau_max`` (paper eq. 5);
* :func:`wong_peak` -- peak at ``j = Kw``, then decay to zero (eq. 6);
* :func:`wong_hump` -- ``tau_max`` at ``j = Kw``, then settles at ``Kr tau_max`` (eq. 7);
* :func:`magic_formula` -- Pacejka's Magic Formula (eq. 8).

The laws are meant for ``j >= 0`` (the soil sheared in the direction of travel); ``j`` is not
checked, so an array with NaN or negative entries gives NaN or mirrored values, not an error.
Parameters outside their physical range raise :class:`ValueError` naming the parameter and the
accepted range.

:data:`LAWS` maps each law's function name to a :class:`LawSpec` with its parameter names,
physical ranges and the function, so callers (fitting, traction, the workflow) can pick a law
by name.

References
----------
Song, Z., et al. (2023). Dynamic Traction of Deep-Sea Polymetallic Nodule Collector.
J. Mar. Sci. Eng. 11, 146.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "ParameterRange",
    "LawSpec",
    "LAWS",
    "janosi_hanamoto",
    "wong_peak",
    "wong_hump",
    "magic_formula",
    "get_law",
]


@dataclass(frozen=True)
class ParameterRange:
    """The physical range of one law parameter.

    Parameters
    ----------
    name : str
        Parameter name as in the law's signature (``tau_max``, ``K``, ...).
    unit : str
        SI unit of the parameter, ``"-"`` for dimensionless ones.
    low, high : float
        Range ends; ``-inf`` / ``inf`` for an unbounded side.
    low_inclusive, high_inclusive : bool
        Whether the value at the end itself is physical.
    meaning : str
        One-line description for messages and tables.
    """

    name: str
    unit: str
    low: float
    high: float
    low_inclusive: bool
    high_inclusive: bool
    meaning: str

    def contains(self, value: float) -> bool:
        """Whether ``value`` is finite (or an allowed infinite end) and inside the range."""
        if math.isnan(value):
            return False
        above_low = value >= self.low if self.low_inclusive else value > self.low
        below_high = value <= self.high if self.high_inclusive else value < self.high
        return above_low and below_high and math.isfinite(value)

    def describe(self) -> str:
        """The range in interval notation, e.g. ``(0, 1]``."""
        left = "[" if self.low_inclusive else "("
        right = "]" if self.high_inclusive else ")"
        return f"{left}{_format_end(self.low)}, {_format_end(self.high)}{right}"

    def _unit_suffix(self) -> str:
        return " (dimensionless)" if self.unit == "-" else f" {self.unit}"

    def check(self, value: float) -> float:
        """Return ``value`` as float, or raise ValueError naming the parameter and its range."""
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValueError(
                f"{self.name} must be a real number in {self.describe()}{self._unit_suffix()}, got {value!r}"
            ) from None
        if not self.contains(number):
            raise ValueError(
                f"{self.name} ({self.meaning}) must be in {self.describe()}{self._unit_suffix()}, "
                f"got {number!r}"
            )
        return number


def _format_end(value: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:g}"


_TAU_MAX = ParameterRange("tau_max", "Pa", 0.0, math.inf, True, False, "peak shear stress")
_K = ParameterRange("K", "m", 0.0, math.inf, False, False, "shear deformation modulus")
_KW = ParameterRange("Kw", "m", 0.0, math.inf, False, False, "shear displacement at the peak")
_KR = ParameterRange("Kr", "-", 0.0, 1.0, False, True, "residual / peak shear stress ratio")
_C = ParameterRange("C", "-", 1.0, 2.0, True, True, "Magic Formula shape factor")
_D = ParameterRange("D", "1/m", 0.0, math.inf, False, False, "Magic Formula stiffness factor")
_E = ParameterRange("E", "-", -math.inf, 1.0, False, False, "Magic Formula curvature factor")


def janosi_hanamoto(j: ArrayLike, tau_max: float, K: float) -> np.ndarray:
    """Janosi-Hanamoto exponential law, paper eq. (5).

    ``tau = tau_max (1 - exp(-j / K))``: rises monotonically from 0 and tends to ``tau_max``
    without a peak (loose sand, saturated clay, disturbed soil).

    Parameters
    ----------
    j : array_like
        Shear displacement, m (``j >= 0``).
    tau_max : float
        Asymptotic shear stress ``c + sigma tan(phi)``, Pa, ``>= 0``.
    K : float
        Shear deformation modulus, m, ``> 0``; ``tau`` reaches 63 % of ``tau_max`` at ``j = K``.

    Returns
    -------
    numpy.ndarray
        Shear stress, Pa, same shape as ``j``.

    Raises
    ------
    ValueError
        If a parameter lies outside its physical range.
    """
    tau_max = _TAU_MAX.check(tau_max)
    K = _K.check(K)
    j = np.asarray(j, dtype=float)
    return tau_max * -np.expm1(-j / K)


def wong_peak(j: ArrayLike, tau_max: float, Kw: float) -> np.ndarray:
    """Wong's peak law, paper eq. (6).

    ``tau = tau_max (j / Kw) exp(1 - j / Kw)``: peaks at ``tau_max`` at ``j = Kw`` and then
    decays towards zero (organic ground over peat).

    Parameters
    ----------
    j : array_like
        Shear displacement, m (``j >= 0``).
    tau_max : float
        Peak shear stress, Pa, ``>= 0``.
    Kw : float
        Shear displacement at the peak, m, ``> 0``.

    Returns
    -------
    numpy.ndarray
        Shear stress, Pa, same shape as ``j``.

    Raises
    ------
    ValueError
        If a parameter lies outside its physical range.
    """
    tau_max = _TAU_MAX.check(tau_max)
    Kw = _KW.check(Kw)
    j = np.asarray(j, dtype=float)
    relative_j = j / Kw
    return tau_max * relative_j * np.exp(1.0 - relative_j)


def wong_hump(j: ArrayLike, tau_max: float, Kw: float, Kr: float) -> np.ndarray:
    """Wong's hump (peak and residual) law, paper eq. (7).

    ``tau = tau_max Kr {1 + [1 / (Kr (1 - 1/e)) - 1] exp(1 - j/Kw)} (1 - exp(-j/Kw))``
    (dense sand, silt, frozen snow). ``tau = tau_max`` exactly at ``j = Kw`` and
    ``tau -> Kr tau_max`` as ``j`` grows. The curve's maximum lies exactly at ``Kw`` only for
    ``Kr = e (e - 2) / (e - 1)^2 ~ 0.661``; for smaller ``Kr`` it lies a little before ``Kw``
    and above ``tau_max``, for larger ``Kr`` a little after (Wong's law, not a choice here).

    Parameters
    ----------
    j : array_like
        Shear displacement, m (``j >= 0``).
    tau_max : float
        Shear stress at ``j = Kw``, Pa, ``>= 0``.
    Kw : float
        Shear displacement of the hump, m, ``> 0``.
    Kr : float
        Residual / peak shear stress ratio, dimensionless, in ``(0, 1]`` (docs/model.md: the ratio
        residual / peak, despite the paper's wording "peak to residual").

    Returns
    -------
    numpy.ndarray
        Shear stress, Pa, same shape as ``j``.

    Raises
    ------
    ValueError
        If a parameter lies outside its physical range.
    """
    tau_max = _TAU_MAX.check(tau_max)
    Kw = _KW.check(Kw)
    Kr = _KR.check(Kr)
    j = np.asarray(j, dtype=float)
    relative_j = j / Kw
    hump_amplitude = 1.0 / (Kr * (1.0 - math.exp(-1.0))) - 1.0
    return tau_max * Kr * (1.0 + hump_amplitude * np.exp(1.0 - relative_j)) * -np.expm1(-relative_j)


def magic_formula(j: ArrayLike, tau_max: float, C: float, D: float, E: float) -> np.ndarray:
    """Pacejka's Magic Formula for the shear curve, paper eq. (8).

    ``tau = tau_max sin{C arctan[D j - E (D j - arctan(D j))]}``. The paper's ``D`` is
    Pacejka's stiffness factor B and its ``tau_max`` is Pacejka's peak factor D. For
    ``1 < C < 2`` the curve peaks at ``tau_max`` and then settles at ``tau_max sin(C pi / 2)``;
    ``C = 1`` gives a monotone rise to ``tau_max`` without a peak; ``E < 1`` keeps the arctan
    argument increasing in ``j``, so the curve has a single peak.

    Parameters
    ----------
    j : array_like
        Shear displacement, m (``j >= 0``).
    tau_max : float
        Peak shear stress, Pa, ``>= 0``.
    C : float
        Shape factor, dimensionless, in ``[1, 2]``; sets the residual ``sin(C pi / 2)``.
    D : float
        Stiffness factor, 1/m, ``> 0``; the initial slope is ``tau_max C D``.
    E : float
        Curvature factor, dimensionless, ``< 1``; shapes the descent after the peak.

    Returns
    -------
    numpy.ndarray
        Shear stress, Pa, same shape as ``j``.

    Raises
    ------
    ValueError
        If a parameter lies outside its physical range.
    """
    tau_max = _TAU_MAX.check(tau_max)
    C = _C.check(C)
    D = _D.check(D)
    E = _E.check(E)
    j = np.asarray(j, dtype=float)
    scaled_j = D * j
    return tau_max * np.sin(C * np.arctan(scaled_j - E * (scaled_j - np.arctan(scaled_j))))


@dataclass(frozen=True)
class LawSpec:
    """A shear law with its parameters, for picking a law by name.

    Parameters
    ----------
    name : str
        The function name, the key in :data:`LAWS` (``"magic_formula"``, ...).
    label : str
        Human-readable name for tables and figure legends.
    equation : str
        Equation number in Song et al. (2023).
    function : callable
        ``function(j, *params)`` returning the shear stress, Pa.
    parameters : tuple of ParameterRange
        The law's parameters, in the function's argument order.
    """

    name: str
    label: str
    equation: str
    function: Callable[..., np.ndarray]
    parameters: tuple[ParameterRange, ...]

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Parameter names in the function's argument order."""
        return tuple(parameter.name for parameter in self.parameters)

    @property
    def n_parameters(self) -> int:
        """Number of free parameters of the law."""
        return len(self.parameters)

    def bounds(self) -> dict[str, tuple[float, float]]:
        """Physical ``(low, high)`` range of each parameter (ends may be open or infinite)."""
        return {parameter.name: (parameter.low, parameter.high) for parameter in self.parameters}

    def evaluate(self, j: ArrayLike, params: Mapping[str, float]) -> np.ndarray:
        """Shear stress, Pa, at displacement ``j`` (m) for parameters keyed by name."""
        missing = [name for name in self.parameter_names if name not in params]
        unknown = [name for name in params if name not in self.parameter_names]
        if missing or unknown:
            raise ValueError(
                f"{self.name} takes parameters {list(self.parameter_names)}; "
                f"missing {missing}, unknown {unknown}"
            )
        return self.function(j, *(params[name] for name in self.parameter_names))


LAWS: dict[str, LawSpec] = {
    spec.name: spec
    for spec in (
        LawSpec("janosi_hanamoto", "Janosi-Hanamoto", "eq. 5", janosi_hanamoto, (_TAU_MAX, _K)),
        LawSpec("wong_peak", "Wong peak", "eq. 6", wong_peak, (_TAU_MAX, _KW)),
        LawSpec("wong_hump", "Wong hump", "eq. 7", wong_hump, (_TAU_MAX, _KW, _KR)),
        LawSpec("magic_formula", "Magic Formula", "eq. 8", magic_formula, (_TAU_MAX, _C, _D, _E)),
    )
}
"""Shear laws keyed by function name."""


def get_law(name: str) -> LawSpec:
    """The :class:`LawSpec` of the law called ``name``; ValueError listing the known names."""
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"unknown shear law {name!r}; known laws: {sorted(LAWS)}") from None
