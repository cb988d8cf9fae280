"""Read the curves that the DEM scenes write (CSV, one row per record interval, SI units)."""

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
