"""The curves that the DEM scenes write (CSV, one row per record interval, SI units): reading
them, and the figures read off them (peak, residual, displacement at the peak)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

DIRECT_SHEAR_COLUMNS = (
    "shear_displacement_m", "shear_stress_pa", "shear_stress_moving_half_pa", "normal_stress_pa",
    "dilation_m", "unbalanced_force", "kinetic_energy_j", "intact_bonds", "time_s", "iteration",
)


@dataclass(frozen=True)
class ShearCurve:
    """A shear stress - shear displacement curve with the figures recorded beside it (SI)."""

    name: str
    columns: dict[str, np.ndarray]

    @property
    def shear_displacement(self) -> np.ndarray:
        """m"""
        return self.columns["shear_displacement_m"]

    @property
    def shear_stress(self) -> np.ndarray:
        """Pa, read on the stationary half of the box."""
        return self.columns["shear_stress_pa"]

    @property
    def normal_stress(self) -> np.ndarray:
        """Pa"""
        return self.columns["normal_stress_pa"]


def read_curve(path: Path | str, required=("shear_displacement_m", "shear_stress_pa")) -> ShearCurve:
    """Read a scene's curve CSV; raise ValueError naming the file for a missing column or no rows."""
    path = Path(path)
    with open(path) as stream:
        header = stream.readline().strip().split(",")
    missing = [name for name in required if name not in header]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if table.shape[0] == 0:
        raise ValueError(f"{path}: no rows")
    if not np.all(np.isfinite(table)):
        raise ValueError(f"{path}: non-finite values")
    return ShearCurve(name=path.stem, columns={name: table[:, index] for index, name in enumerate(header)})


def moving_average(x: np.ndarray, y: np.ndarray, window: float) -> np.ndarray:
    """Centred moving average of y(x) over a window of width ``window`` (units of x).

    x must be increasing.  Near the ends the window is cut short.  Cumulative sums make it
    O(n) for any window.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1 or x.size == 0:
        raise ValueError("x and y must be 1-D arrays of the same, non-zero length")
    if window < 0:
        raise ValueError(f"window must be >= 0, got {window!r}")
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must be strictly increasing")
    cumulative = np.concatenate([[0.0], np.cumsum(y)])
    # widened by a rounding margin so that a point exactly half a window away is always inside
    half = 0.5 * window + 1e-9 * (x[-1] - x[0])
    low = np.searchsorted(x, x - half, side="left")
    high = np.searchsorted(x, x + half, side="right")
    return (cumulative[high] - cumulative[low]) / (high - low)


def peak_shear_stress(shear_displacement: np.ndarray, shear_stress: np.ndarray,
                      window: float) -> tuple[float, float]:
    """Peak of a curve: the maximum of its moving average over ``window`` (m).

    Returns (peak shear stress in Pa, shear displacement at the peak in m).  The window keeps
    single-record force spikes of a small DEM sample from being read as the soil's strength.
    """
    smooth = moving_average(shear_displacement, shear_stress, window)
    index = int(np.argmax(smooth))
    return float(smooth[index]), float(np.asarray(shear_displacement)[index])


@dataclass(frozen=True)
class CurveFeatures:
    """What the paper reads off a track-shear curve (Fig. 7): peak, residual, and K_omega."""

    peak_shear_stress: float          # Pa, tau_max
    residual_shear_stress: float      # Pa, tau_res
    displacement_at_peak: float       # m, K_omega (Wong's shear deformation modulus)


def curve_features(shear_displacement: np.ndarray, shear_stress: np.ndarray, window: float,
                   residual_fraction: float = 0.2) -> CurveFeatures:
    """tau_max and K_omega from the moving average over ``window`` (m), tau_res as the mean of
    the last ``residual_fraction`` of the shear displacement."""
    if not 0 < residual_fraction <= 1:
        raise ValueError(f"residual_fraction must be in (0, 1], got {residual_fraction!r}")
    j = np.asarray(shear_displacement, dtype=float)
    tau = np.asarray(shear_stress, dtype=float)
    peak, at_peak = peak_shear_stress(j, tau, window)
    tail = j >= j[0] + (1 - residual_fraction) * (j[-1] - j[0])
    return CurveFeatures(peak_shear_stress=peak, residual_shear_stress=float(tau[tail].mean()),
                         displacement_at_peak=at_peak)
