"""Calibration check of the DEM soil: peak shear stresses against the Mohr-Coulomb target.

tau_peak = c + sigma tan(phi): the peaks of the direct-shear curves at several normal stresses
are fitted with a straight line and its c, phi compared with the soil's (Song et al. 2023,
section 3.2.1 and Fig. 5; docs/model.md section 5.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MohrCoulombFit:
    """A least-squares line tau = c + sigma tan(phi) through peak stresses (SI, phi in degrees)."""

    cohesion: float  # Pa
    friction_angle_deg: float
    r2: float
    normal_stresses: tuple  # Pa
    peak_stresses: tuple  # Pa
    # the fit's standard errors, from the scatter of the peaks about the line (nan with no more
    # peaks than the line's two unknowns): how finely these peaks resolve c and phi
    cohesion_standard_error: float = float("nan")  # Pa
    friction_angle_standard_error_deg: float = float("nan")

    def shear_strength(self, normal_stress):
        """tau = c + sigma tan(phi), Pa of Pa."""
        return self.cohesion + np.asarray(normal_stress) * np.tan(np.radians(self.friction_angle_deg))


def fit_mohr_coulomb(normal_stresses, peak_stresses, robust: bool = False) -> MohrCoulombFit:
    """Fit tau = c + sigma tan(phi) to peaks at two or more distinct normal stresses (Pa).

    ``robust``: standard errors that do not assume the peaks scatter alike at every stress
    (HC3, :func:`_robust_line_standard_errors`), for a fit whose runs crowd some stresses: the
    least squares' own pool the scatter of every run, so where most runs sit at a stress that
    scatters less, they understate the error of what the others measure."""
    sigma = np.asarray(normal_stresses, dtype=float)
    tau = np.asarray(peak_stresses, dtype=float)
    if sigma.shape != tau.shape or sigma.ndim != 1:
        raise ValueError("normal and peak stresses must be 1-D arrays of the same length")
    if np.unique(sigma).size < 2:
        raise ValueError("a Mohr-Coulomb line needs peaks at two or more distinct normal stresses")
    if not (np.all(np.isfinite(sigma)) and np.all(np.isfinite(tau))):
        raise ValueError("normal and peak stresses must be finite")
    slope, intercept = np.polyfit(sigma, tau, 1)
    residual = tau - (intercept + slope * sigma)
    spread = np.sum((tau - tau.mean()) ** 2)
    r2 = 1.0 - np.sum(residual**2) / spread if spread > 0 else float("nan")
    errors = _robust_line_standard_errors if robust else _line_standard_errors
    cohesion_error, slope_error = errors(sigma, residual)
    return MohrCoulombFit(
        cohesion=float(intercept),
        friction_angle_deg=float(np.degrees(np.arctan(slope))),
        r2=float(r2),
        normal_stresses=tuple(map(float, sigma)),
        peak_stresses=tuple(map(float, tau)),
        cohesion_standard_error=cohesion_error,
        # d(phi)/d(slope) = 1 / (1 + slope^2)
        friction_angle_standard_error_deg=float(np.degrees(slope_error / (1.0 + slope**2))),
    )


def _line_standard_errors(sigma: np.ndarray, residual: np.ndarray) -> tuple[float, float]:
    """Standard errors of the intercept and the slope of a least-squares line through points at
    abscissae ``sigma`` with residuals ``residual`` (nan without a degree of freedom left)."""
    freedom = sigma.size - 2
    if freedom < 1:
        return float("nan"), float("nan")
    variance = np.sum(residual**2) / freedom
    spread = np.sum((sigma - sigma.mean()) ** 2)
    return (
        float(np.sqrt(variance * (1.0 / sigma.size + sigma.mean() ** 2 / spread))),
        float(np.sqrt(variance / spread)),
    )


def _robust_line_standard_errors(sigma: np.ndarray, residual: np.ndarray) -> tuple[float, float]:
    """Heteroscedasticity-consistent (HC3: each squared residual over (1 - its leverage)^2)
    standard errors of the intercept and slope of a least-squares line; nan with fewer than
    three points or a point of leverage 1 (the only one at its abscissa among two)."""
    if sigma.size < 3:
        return float("nan"), float("nan")
    design = np.column_stack([np.ones(sigma.size), sigma])
    inverse = np.linalg.inv(design.T @ design)
    leverage = np.einsum("ij,jk,ik->i", design, inverse, design)
    if np.any(leverage >= 1.0 - 1e-12):
        return float("nan"), float("nan")
    weights = (residual / (1.0 - leverage)) ** 2
    covariance = inverse @ (design.T * weights) @ design @ inverse
    return float(np.sqrt(covariance[0, 0])), float(np.sqrt(covariance[1, 1]))


@dataclass(frozen=True)
class CalibrationCheck:
    """A Mohr-Coulomb fit against its target, with the errors and whether they are in tolerance."""

    fit: MohrCoulombFit
    target_cohesion: float  # Pa
    target_friction_angle_deg: float
    cohesion_tolerance: float  # relative
    friction_angle_tolerance_deg: float

    @property
    def cohesion_error(self) -> float:
        """(c - c_target) / c_target"""
        return (self.fit.cohesion - self.target_cohesion) / self.target_cohesion

    @property
    def friction_angle_error_deg(self) -> float:
        """phi - phi_target, degrees"""
        return self.fit.friction_angle_deg - self.target_friction_angle_deg

    @property
    def within_tolerance(self) -> bool:
        return (
            abs(self.cohesion_error) <= self.cohesion_tolerance
            and abs(self.friction_angle_error_deg) <= self.friction_angle_tolerance_deg
        )

    def as_dict(self) -> dict:
        return {
            "cohesion_kpa": self.fit.cohesion / 1e3,
            "friction_angle_deg": self.fit.friction_angle_deg,
            "r2": self.fit.r2,
            "target_cohesion_kpa": self.target_cohesion / 1e3,
            "target_friction_angle_deg": self.target_friction_angle_deg,
            "cohesion_error_relative": self.cohesion_error,
            "friction_angle_error_deg": self.friction_angle_error_deg,
            "cohesion_tolerance_relative": self.cohesion_tolerance,
            "friction_angle_tolerance_deg": self.friction_angle_tolerance_deg,
            "within_tolerance": self.within_tolerance,
            "normal_stresses_kpa": [s / 1e3 for s in self.fit.normal_stresses],
            "peak_stresses_kpa": [t / 1e3 for t in self.fit.peak_stresses],
        }
