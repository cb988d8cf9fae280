"""The shear influence range (Song et al. 2023, section 4.3, Fig. 14-16; docs/model.md section 5.3).

The direct-shear scene in a long box (160 x 40 mm) writes the particles' displacement fields
(``pos - refPos`` since the start of shear) at a few shear displacements ``j`` of the moving
half. From each field:

* :func:`read_displacement_fields` -- the VTK fields and the scene summary's wall positions,
  as :class:`DisplacementField` records (read with meshio);
* :func:`influence_length` -- ``l(j)``, the extent along x of the zone behind the pushing wall
  whose displacement is of the same order as the wall's (see its docstring for the precise
  definition);
* :func:`saturation_length`, :func:`fit_saturation` -- ``l(j) = l_max (1 - exp(-j / j_l))``
  fitted to the measured lengths (:class:`InfluenceFit`);
* :func:`influence_traction_table` -- the dynamic traction of every grouser ratio with and
  without the influence range (paper eq. 4 and Fig. 16, :func:`dpnc.traction.dynamic_traction`).

*Scale.* ``l(j)`` is measured at model scale, in a box of the same soil and particles as the
grouser track-shear scene. Like the track-shear laws (:func:`dpnc.traction.full_scale_law`) it
is carried to the vehicle by geometric similarity with the grouser height ratio
``s = h_vehicle / h_model``: lengths and displacements both scale by ``s``, so
``l_full(j) = s l_model(j / s)``, i.e. ``l_max`` and ``j_l`` are multiplied by ``s``
(:meth:`InfluenceFit.scaled`). That is an assumption: the box's height and the particle size are
not scaled with the grouser in the DEM, only the reading is.

SI units throughout: m, Pa, N.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from dpnc.curves import SummaryKey, read_summary
from dpnc.traction import ShearLaw, dynamic_traction
from dpnc.vehicle import Vehicle

__all__ = [
    "DisplacementField",
    "read_displacement_field",
    "read_displacement_fields",
    "influence_length",
    "influence_lengths",
    "saturation_length",
    "InfluenceFit",
    "fit_saturation",
    "influence_traction_table",
]


@dataclass(frozen=True)
class DisplacementField:
    """The discs' displacement since the start of shear, at one shear displacement.

    Parameters
    ----------
    shear_displacement : float
        Displacement ``j`` of the moving (upper) half, m.
    wall_x : float
        Inner face of the upper-left wall (the one that pushes the soil), m; ``j`` past its
        position at the start of shear.
    shear_plane : float
        Height of the shear plane, m; the upper half holds the discs above it.
    box_length : float
        Length ``L`` of the box, m.
    position : numpy.ndarray
        Disc centres (x, y), m, shape (n, 2).
    displacement : numpy.ndarray
        ``pos - refPos`` (x, y), m, shape (n, 2).
    radius : numpy.ndarray
        Disc radii, m, shape (n,).
    """

    shear_displacement: float
    wall_x: float
    shear_plane: float
    box_length: float
    position: np.ndarray
    displacement: np.ndarray
    radius: np.ndarray

    @property
    def magnitude(self) -> np.ndarray:
        """``|displacement|``, m, shape (n,)."""
        return np.hypot(self.displacement[:, 0], self.displacement[:, 1])


def read_displacement_field(path: os.PathLike | str, record: Mapping, box_length: float) -> DisplacementField:
    """One VTK field written by the scene, with its summary record (``snapshots[k]``).

    Parameters
    ----------
    path : path-like
        The VTK file (point data ``displacement`` and ``radius``).
    record : mapping
        The summary's record of that snapshot: ``shear_displacement_m``, ``wall_x_m``,
        ``shear_plane_m``.
    box_length : float
        Box length, m (the summary's ``box_length_m``).
    """
    import meshio

    mesh = meshio.read(str(path))
    return DisplacementField(
        shear_displacement=float(record["shear_displacement_m"]),
        wall_x=float(record["wall_x_m"]),
        shear_plane=float(record["shear_plane_m"]),
        box_length=float(box_length),
        position=np.asarray(mesh.points[:, :2], dtype=float),
        displacement=np.asarray(mesh.point_data["displacement"][:, :2], dtype=float),
        radius=np.asarray(mesh.point_data["radius"], dtype=float).ravel(),
    )


def read_displacement_fields(
    summary_path: os.PathLike | str, field_paths: Sequence[os.PathLike | str]
) -> list[DisplacementField]:
    """Every field the scene's summary lists, matched to ``field_paths`` by file name, by ``j``."""
    # checked: strict JSON, the box length a positive number (issue 26)
    summary = read_summary(summary_path, {"box_length_m": SummaryKey(lambda value: value > 0, "> 0 m")})
    if not isinstance(summary.get("snapshots"), list):
        raise ValueError(
            f"{summary_path}, key 'snapshots': missing or not a list (accepted: the "
            f"influence scene's summary.json, which lists its snapshots)"
        )
    by_name = {Path(path).name: Path(path) for path in field_paths}
    fields = []
    for record in summary["snapshots"]:
        if record["file"] not in by_name:
            raise ValueError(
                f"{summary_path}: snapshot {record['file']!r} is not among the "
                f"fields given ({', '.join(sorted(by_name))})"
            )
        fields.append(read_displacement_field(by_name[record["file"]], record, summary["box_length_m"]))
    return sorted(fields, key=lambda field: field.shear_displacement)


def influence_length(field: DisplacementField, threshold: float, bin_width: float) -> float:
    """Influence length ``l(j)``: how far behind the pushing wall the soil moves with it, m.

    The moving half is the upper half (discs whose centre is above the shear plane); it moves
    along +x, so its left wall (inner face at ``wall_x = j``) pushes the soil and the zone
    "behind the moving wall" is the soil in front of that face, at distance
    ``s = x - wall_x >= 0`` into the sample. The upper half is cut into strips of
    ``bin_width`` along ``s`` from the wall, ``[0, w), [w, 2 w), ...`` up to the box length. A
    strip *moves with the wall* when at least half of its discs have a displacement magnitude
    ``|pos - refPos| >= threshold j`` (a median test: a stray disc neither makes nor breaks a
    strip). ``l`` is the far edge of the last strip of the unbroken run of moving strips that
    starts at the wall, clipped to the box length: 0 when the first strip does not move, ``L``
    when the whole upper half moves.

    Parameters
    ----------
    field : DisplacementField
        The field at shear displacement ``j > 0``.
    threshold : float
        Fraction of ``j``, dimensionless, in (0, 1] ("of the same order as the box's").
    bin_width : float
        Strip width, m, > 0 (a few disc diameters).

    Returns
    -------
    float
        ``l``, m, in ``[0, L]``.
    """
    if not (0.0 < threshold <= 1.0):
        raise ValueError(f"threshold must be in (0, 1] (fraction of j), got {threshold!r}")
    if not (math.isfinite(bin_width) and bin_width > 0.0):
        raise ValueError(f"bin_width must be in (0, inf) m, got {bin_width!r}")
    if not field.shear_displacement > 0.0:
        raise ValueError(f"the field's shear displacement must be > 0 m, got {field.shear_displacement!r}")
    upper = field.position[:, 1] > field.shear_plane
    distance = field.position[upper, 0] - field.wall_x
    moves = field.magnitude[upper] >= threshold * field.shear_displacement
    strips = int(math.ceil(field.box_length / bin_width - 1e-9))
    strip = np.floor(distance / bin_width).astype(int)
    length = 0.0
    for index in range(strips):
        in_strip = strip == index
        if not in_strip.any() or moves[in_strip].mean() < 0.5:
            break
        length = min((index + 1) * bin_width, field.box_length)
    return length


def influence_lengths(
    fields: Sequence[DisplacementField], threshold: float, bin_width: float
) -> pd.DataFrame:
    """``l(j)`` of every field: columns ``shear_displacement_m``, ``influence_length_m``,
    ``particles`` (discs in the field)."""
    return pd.DataFrame(
        {
            "shear_displacement_m": [field.shear_displacement for field in fields],
            "influence_length_m": [influence_length(field, threshold, bin_width) for field in fields],
            "particles": [len(field.radius) for field in fields],
        }
    )


def saturation_length(j: ArrayLike, l_max: float, j_l: float) -> np.ndarray:
    """``l(j) = l_max (1 - exp(-j / j_l))``, m (the growth then saturation of Fig. 15, 16).

    Parameters
    ----------
    j : array_like
        Shear displacement, m, >= 0.
    l_max : float
        Saturated influence length, m.
    j_l : float
        Displacement over which ``l`` approaches ``l_max`` (63 % at ``j = j_l``), m, > 0.
    """
    return l_max * -np.expm1(-np.asarray(j, dtype=float) / j_l)


@dataclass(frozen=True)
class InfluenceFit:
    """``l(j) = l_max (1 - exp(-j / j_l))`` fitted to measured influence lengths.

    Parameters
    ----------
    l_max, j_l : float
        m (see :func:`saturation_length`).
    rmse : float
        Root-mean-square residual, m.
    points : int
        Measured lengths fitted.
    saturated : bool
        False when ``j_l`` sits at the search bound (the lengths grow linearly over the
        measured range: ``l_max`` is then an extrapolation, not a plateau seen).
    """

    l_max: float
    j_l: float
    rmse: float
    points: int
    saturated: bool

    def __call__(self, j: ArrayLike) -> np.ndarray:
        return saturation_length(j, self.l_max, self.j_l)

    @classmethod
    def from_record(cls, record: Mapping) -> InfluenceFit:
        """The fit as rule influence_range writes it (``influence_fit.json``: m, SI)."""
        return cls(
            float(record["l_max_m"]),
            float(record["j_l_m"]),
            float(record["rmse_m"]),
            int(record["points"]),
            bool(record["saturated"]),
        )

    def scaled(self, factor: float) -> InfluenceFit:
        """The law for a geometry ``factor`` times larger: ``l'(j) = factor l(j / factor)``."""
        if not factor > 0:
            raise ValueError(f"scale factor must be > 0, got {factor!r}")
        return InfluenceFit(
            self.l_max * factor, self.j_l * factor, self.rmse * factor, self.points, self.saturated
        )


# j_l is searched over [min j / _J_L_RANGE, max j * _J_L_RANGE] (log scale)
_J_L_RANGE = 100.0


def fit_saturation(j: ArrayLike, length: ArrayLike) -> InfluenceFit:
    """Least-squares fit of :func:`saturation_length` to measured ``l(j)``.

    For a given ``j_l`` the best ``l_max`` is linear (``sum(l g) / sum(g^2)`` with
    ``g = 1 - exp(-j / j_l)``), so the fit is a bounded one-dimensional search over
    ``log j_l``: deterministic, and exact through two points that saturate.

    Parameters
    ----------
    j : array_like
        Shear displacements, m, > 0, at least two distinct values.
    length : array_like
        Influence lengths, m, >= 0, same shape.

    Raises
    ------
    ValueError
        On fewer than two distinct displacements, non-positive ``j``, negative or non-finite
        lengths, or lengths that are all zero.
    """
    j = np.asarray(j, dtype=float).ravel()
    length = np.asarray(length, dtype=float).ravel()
    if j.shape != length.shape:
        raise ValueError(f"j and length differ in size ({j.size} and {length.size})")
    if np.unique(j).size < 2:
        raise ValueError(f"the fit needs at least two distinct shear displacements, got {j.tolist()}")
    if not (np.all(np.isfinite(j)) and np.all(j > 0)):
        raise ValueError(f"shear displacements must be finite and > 0 m, got {j.tolist()}")
    if not (np.all(np.isfinite(length)) and np.all(length >= 0)) or not np.any(length > 0):
        raise ValueError(f"influence lengths must be finite, >= 0 m and not all zero, got {length.tolist()}")

    def best_l_max(log_j_l: float) -> float:
        growth = -np.expm1(-j / math.exp(log_j_l))
        return float(length @ growth / (growth @ growth))

    def residual(log_j_l: float) -> float:
        return float(np.sum((saturation_length(j, best_l_max(log_j_l), math.exp(log_j_l)) - length) ** 2))

    low, high = math.log(j.min() / _J_L_RANGE), math.log(j.max() * _J_L_RANGE)
    search = minimize_scalar(residual, bounds=(low, high), method="bounded", options={"xatol": 1e-10})
    log_j_l = float(search.x)
    saturated = log_j_l < high - 1e-3 * (high - low)
    return InfluenceFit(
        l_max=best_l_max(log_j_l),
        j_l=math.exp(log_j_l),
        rmse=math.sqrt(residual(log_j_l) / j.size),
        points=int(j.size),
        saturated=bool(saturated),
    )


def influence_traction_table(
    laws: Mapping[str, tuple[float, ShearLaw]],
    vehicle: Vehicle,
    slips: ArrayLike,
    phases: int,
    influence: Callable[[np.ndarray], np.ndarray],
) -> pd.DataFrame:
    """Dynamic traction of each grouser ratio without and with the shear influence range.

    Both use :func:`dpnc.traction.dynamic_traction` (paper eq. 4, docs/model.md section 4); the
    second passes ``influence_length=influence`` (the linear decay of Fig. 16 behind each
    grouser over ``min(l(j_k), b)``).

    Parameters
    ----------
    laws : mapping of str to (float, callable)
        Curve to (grouser ratio, full-scale law), as :func:`dpnc.traction.track_laws_from_fits` returns.
    vehicle : Vehicle
        The collector; its grouser spacing becomes ``h / lambda`` per curve.
    slips : array_like
        Slips, dimensionless, in [0, 1].
    phases : int
        Phases per grouser period.
    influence : callable
        Full-scale ``l(j)``, m of m.

    Returns
    -------
    pandas.DataFrame
        One row per curve and slip: ``curve, grouser_ratio, grouser_spacing_m, slip,
        static_n`` (Fs), ``mean_n, fluctuation`` (Fd without), ``mean_influence_n,
        fluctuation_influence`` (Fd with the influence range), ``influence_change``
        (``mean_influence / mean - 1``) and ``influence_length_first_m`` (``l`` at the
        first grouser's displacement ``i b``, full scale, before the cap at ``b``).
    """
    slips = np.atleast_1d(np.asarray(slips, dtype=float))
    frames = []
    for curve, (ratio, law) in sorted(laws.items(), key=lambda item: item[1][0]):
        case = vehicle.with_grouser_ratio(ratio)
        geometry = (case.track_length, case.total_width, case.grouser_spacing, int(phases))
        plain = dynamic_traction(law, slips, *geometry)
        decayed = dynamic_traction(law, slips, *geometry, influence_length=influence)
        frames.append(
            pd.DataFrame(
                {
                    "curve": curve,
                    "grouser_ratio": ratio,
                    "grouser_spacing_m": case.grouser_spacing,
                    "slip": slips,
                    "static_n": np.atleast_1d(plain.static),
                    "mean_n": np.atleast_1d(plain.mean),
                    "fluctuation": np.atleast_1d(plain.fluctuation),
                    "mean_influence_n": np.atleast_1d(decayed.mean),
                    "fluctuation_influence": np.atleast_1d(decayed.fluctuation),
                    "influence_change": np.atleast_1d(decayed.mean) / np.atleast_1d(plain.mean) - 1.0,
                    "influence_length_first_m": np.asarray(
                        influence(slips * case.grouser_spacing), dtype=float
                    ),
                }
            )
        )
    return pd.concat(frames, ignore_index=True)
