"""Static and dynamic traction of a grousered track (Song et al. 2023, eq. 1-4, section 4.3).

The soil under a track slipping at slip ``i`` is sheared by ``j = i x`` at distance ``x``
behind the track front (eq. 2). The classical (static) traction integrates the shear law over
the whole ground contact (eq. 3); the dynamic traction follows the grousers through one period
of the track, each grouser shearing the soil segment behind it (eq. 4 with the convention of
docs/model.md section 4):

* :func:`mean_shear_stress` -- ``(1/J) int_0^J tau(j) dj``, the kernel of every integral here;
* :func:`static_traction` -- ``Fs(i) = B int_0^L tau(i x) dx`` (eq. 3);
* :func:`dynamic_traction_at` -- ``Fd(u)`` at given grouser phases ``u`` (eq. 4), optionally
  with the shear influence range of section 4.3;
* :func:`dynamic_traction` -- ``Fd`` over one period sampled at equally spaced phases, with the
  period statistics (:class:`DynamicTraction`);
* :func:`coulomb_shear_strength` -- ``c + sigma tan(phi)``, the default ``tau_max``;
* :func:`grouser_ratio_study`, :func:`traction_table`, :func:`traction_series`,
  :func:`recommend_grouser_ratio` -- the grouser-ratio study (Fig. 12, 13), its tables and
  its design choice.

A shear law is any callable ``tau(j)`` (Pa of m) that evaluates element-wise on numpy arrays,
such as ``functools.partial(dpnc.laws.magic_formula, tau_max=..., C=..., D=..., E=...)``.
SI units throughout: m, Pa, N.

References
----------
Song, Y., Yin, S., Zhang, N., Lu, F., Cheng, Z. (2023). Dynamic Traction of Deep-Sea
Polymetallic Nodule Collector. J. Mar. Sci. Eng. 11, 146.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from dpnc.vehicle import Vehicle

__all__ = [
    "ShearLaw",
    "DynamicTraction",
    "coulomb_shear_strength",
    "mean_shear_stress",
    "static_traction",
    "dynamic_traction_at",
    "dynamic_traction",
    "CurveTraction",
    "grouser_ratio_study",
    "traction_table",
    "traction_series",
    "recommend_grouser_ratio",
    "full_scale_law",
]

ShearLaw = Callable[[np.ndarray], np.ndarray]
"""A shear law ``tau(j)``: shear stress (Pa) of shear displacement (m), element-wise."""

# Composite Gauss-Legendre rule on [0, 1] with panels graded geometrically towards 0:
# [0, 2^-40], [2^-40, 2^-39], ..., [1/2, 1], 6 nodes each. A shear law changes fastest at small
# displacement (the initial rise over a length K), and at slip i the track's displacements span
# 0 ... i L; geometric panels resolve a rise of any length from 1e-12 i L to i L with the same
# relative accuracy (about 1e-9 against the closed forms of docs/model.md section 3).
_PANEL_RATIO = 2.0
_GRADED_PANELS = 40
_NODES_PER_PANEL = 6

# Laws are evaluated in blocks of about this many displacements, which keeps numpy's
# temporaries in cache (about twice as fast as one large array for the Magic Formula).
_BLOCK = 1 << 13

# Most grousers on the track that dynamic_traction_at takes (L / b); beyond it Fd = Fs to within
# 1e-6 and one period would take minutes. Grousers are handled in chunks of about
# _GROUSER_CHUNK (phase, grouser) pairs, so a million of them need no gigabytes.
_MOST_GROUSERS = 1e6
_GROUSER_CHUNK = 1 << 16
# Fewest sampled phases with a grouser in contact (they are all of them when b <= L): the
# schema's least phases_per_period. With n such phases the sampled period mean errs by about
# 5 / n^2 (Janosi-Hanamoto, K = 0.02 m, slip 0.2: 7 % at n = 8, 0.5 % at n = 32); a pitch much
# longer than the track with no phase in contact gave a mean of exactly 0.
_LEAST_PHASES_IN_CONTACT = 8


def _graded_gauss_legendre() -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the composite Gauss-Legendre rule on [0, 1] (see above)."""
    reference_nodes, reference_weights = np.polynomial.legendre.leggauss(_NODES_PER_PANEL)
    inner_edges = _PANEL_RATIO ** -np.arange(_GRADED_PANELS, -1, -1, dtype=float)
    edges = np.concatenate([[0.0], inner_edges])
    left, width = edges[:-1, None], np.diff(edges)[:, None]
    nodes = left + 0.5 * width * (reference_nodes + 1.0)
    weights = 0.5 * width * reference_weights
    return nodes.ravel(), weights.ravel()


_UNIT_NODES, _UNIT_WEIGHTS = _graded_gauss_legendre()


def _stress(law: ShearLaw, displacement: np.ndarray) -> np.ndarray:
    """``law`` at ``displacement`` (m) as a float array of the same shape, Pa."""
    stress = np.asarray(law(displacement), dtype=float)
    if stress.shape != displacement.shape:  # e.g. a constant law returning a scalar
        stress = np.broadcast_to(stress, displacement.shape)
    return stress


def _require_finite(values: np.ndarray, what: str, at: Callable[[int], str]) -> None:
    """ValueError naming where ``values`` is first not finite (``at(flat index)``)."""
    if not np.isfinite(values).all():
        first = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ValueError(f"the shear law gave a non-finite {what} at {at(first)}")


def _positive_length(name: str, value: float) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(f"{name} must be in (0, inf) m, got {value!r}")
    return number


def _slip_array(slip: ArrayLike) -> np.ndarray:
    slip = np.asarray(slip, dtype=float)
    valid = (slip >= 0.0) & (slip <= 1.0)
    if not np.all(valid):
        first_bad = slip[~valid].ravel()[0]
        raise ValueError(f"slip must be in [0, 1] (dimensionless), got {first_bad:g}")
    return slip


def coulomb_shear_strength(cohesion: float, friction_angle: float, normal_stress: float) -> float:
    """Mohr-Coulomb shear strength ``c + sigma tan(phi)``, Pa (paper eq. 5's ``tau_max``).

    Parameters
    ----------
    cohesion : float
        Soil cohesion ``c``, Pa.
    friction_angle : float
        Internal friction angle ``phi``, rad.
    normal_stress : float
        Normal stress ``sigma``, Pa; the mean ground pressure ``W / A`` under a track.

    Returns
    -------
    float
        Shear strength, Pa. For the paper's soil under Kunlong 500: 4.554 kPa.
    """
    return cohesion + normal_stress * math.tan(friction_angle)


def mean_shear_stress(law: ShearLaw, displacement: ArrayLike) -> np.ndarray:
    """Mean shear stress over displacements 0 ... J: ``(1/J) int_0^J tau(j) dj``, Pa.

    Written as ``int_0^1 tau(J t) dt``, so ``J = 0`` gives ``tau(0)`` without dividing by zero.
    Integrated with a composite Gauss-Legendre rule graded towards ``j = 0`` (relative error
    about 1e-9 for the laws of docs/model.md section 2).

    Parameters
    ----------
    law : callable
        Shear law ``tau(j)``, Pa of m, element-wise on arrays.
    displacement : array_like
        Upper displacement ``J``, m, ``>= 0``.

    Returns
    -------
    numpy.ndarray
        Mean shear stress, Pa, same shape as ``displacement``.
    """
    displacement = np.asarray(displacement, dtype=float)
    flat = displacement.ravel()
    mean = np.empty_like(flat)
    rows = max(1, _BLOCK // _UNIT_NODES.size)
    for start in range(0, flat.size, rows):
        nodes = flat[start : start + rows, None] * _UNIT_NODES
        mean[start : start + rows] = _stress(law, nodes) @ _UNIT_WEIGHTS
    _require_finite(mean, "mean shear stress", lambda row: f"J = {flat[row]:g} m")
    return mean.reshape(displacement.shape)


def static_traction(law: ShearLaw, slip: ArrayLike, length: float, width: float) -> np.ndarray:
    """Classical (static) traction ``Fs(i) = B int_0^L tau(i x) dx``, N (paper eq. 3).

    Every point of the ground contact is sheared by ``j = i x`` (eq. 2). Integrated
    numerically (:func:`mean_shear_stress`); matches the closed forms of docs/model.md section 3 to
    about 1e-9 relative.

    Parameters
    ----------
    law : callable
        Shear law ``tau(j)``, Pa of m, element-wise on arrays.
    slip : array_like
        Slip ``i = 1 - v / (r omega)`` (eq. 1), dimensionless, in [0, 1].
    length : float
        Track ground contact length ``L``, m.
    width : float
        Total track width ``B`` (all tracks), m.

    Returns
    -------
    numpy.ndarray
        Static traction, N, same shape as ``slip`` (a numpy scalar for a scalar slip).

    Raises
    ------
    ValueError
        If a slip is outside [0, 1] or ``length`` or ``width`` is not positive.
    """
    slip = _slip_array(slip)
    length = _positive_length("length", length)
    width = _positive_length("width", width)
    return (width * length * mean_shear_stress(law, slip * length))[()]


def dynamic_traction_at(
    law: ShearLaw,
    slip: ArrayLike,
    phase: ArrayLike,
    length: float,
    width: float,
    spacing: float,
    influence_length: Callable[[np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """Dynamic traction ``Fd(u)`` at grouser phase ``u``, N (paper eq. 4, docs/model.md section 4).

    At phase ``u`` (reduced to ``[0, b)``) the grousers in contact sit at
    ``x_k = u + (k - 1) b < L``. Grouser ``k`` shears the segment behind it,
    ``S_k = [x_k, min(x_k + b, L))``, by its own displacement ``j_k = i x_k``; the soil in front
    of the first grouser is not yet sheared. Hence

        Fd(u) = B sum_k |S_k| tau(i x_k).

    With ``influence_length`` (section 4.3, Fig. 16) the displacement decays linearly behind
    each grouser, ``j(x) = j_k max(0, 1 - (x - x_k) / l_k)`` on ``S_k`` with
    ``l_k = min(l(j_k), b)``, and ``Fd_l(u) = B sum_k int_{S_k} tau(j(x)) dx``, integrated
    numerically with the rule of :func:`mean_shear_stress`.

    Parameters
    ----------
    law : callable
        Shear law ``tau(j)``, Pa of m, element-wise on arrays.
    slip : array_like
        Slip ``i``, dimensionless, in [0, 1]; broadcast against ``phase``.
    phase : array_like
        Grouser phase ``u = v_T t``, m; any real value, the force has period ``b``.
    length : float
        Track ground contact length ``L``, m.
    width : float
        Total track width ``B``, m.
    spacing : float
        Grouser spacing ``b``, m; ``b >= L`` leaves at most one grouser in contact.
    influence_length : callable, optional
        Shear influence length ``l(j)``, m of m (>= 0), element-wise on arrays. None (default)
        shears the whole segment behind a grouser uniformly.

    Returns
    -------
    numpy.ndarray
        Dynamic traction, N, of the broadcast shape of ``slip`` and ``phase``.

    Raises
    ------
    ValueError
        If a slip is outside [0, 1], a length is not positive, a phase is not finite, the
        spacing puts more than 1e6 grousers on the track (``L / b``; Fd is Fs to within about
        ``b / L`` there), or the law or the influence length returns non-finite (or negative)
        values.
    """
    slip = _slip_array(slip)
    length = _positive_length("length", length)
    width = _positive_length("width", width)
    spacing = _positive_length("spacing", spacing)
    phase = np.asarray(phase, dtype=float)
    if not np.all(np.isfinite(phase)):
        first_bad = phase[~np.isfinite(phase)].ravel()[0]
        raise ValueError(f"phase must be finite (m), got {first_bad}")
    first_grouser = np.mod(phase, spacing)
    first_grouser = np.where(first_grouser >= spacing, 0.0, first_grouser)  # rounding of mod

    # Grousers k = 1 ... most_in_contact at every phase; those at x_k >= L get a zero segment
    # (and a displacement capped at i L, inside the law's range). The grousers are taken in
    # chunks that keep the arrays of positions small however many the track carries (one chunk
    # for any real track), and each chunk in blocks along the leading axis.
    most_in_contact = _grousers_on_track(length, spacing)
    grousers_per_chunk = max(1, _GROUSER_CHUNK // max(first_grouser.size, 1))
    shape = np.broadcast_shapes(slip.shape, first_grouser.shape)
    slip = np.broadcast_to(slip, shape)[..., None]
    force_per_width = np.zeros(shape)
    for first in range(0, most_in_contact, grousers_per_chunk):
        grouser = np.arange(first, min(first + grousers_per_chunk, most_in_contact))
        position = first_grouser[..., None] + spacing * grouser
        segment = np.broadcast_to(np.clip(length - position, 0.0, spacing), shape + grouser.shape)
        sheared_position = np.broadcast_to(np.minimum(position, length), segment.shape)
        for block in _leading_blocks(segment.shape):
            displacement = slip[block] * sheared_position[block]
            if influence_length is None:
                stress = _stress(law, displacement)
                force_per_width[block] += np.einsum("...k,...k->...", segment[block], stress)
            else:
                segment_force = _decaying_segment_force(
                    law, influence_length, displacement, segment[block], spacing
                )
                force_per_width[block] += segment_force.sum(axis=-1)

    # A non-finite stress anywhere on the track makes the summed force non-finite.
    _require_finite(
        force_per_width,
        "stress",
        lambda index: (
            f"slip {slip.flat[index]:g}, phase {np.broadcast_to(first_grouser, shape).flat[index]:g} m"
        ),
    )
    return width * force_per_width


def _leading_blocks(shape: tuple[int, ...]) -> list[tuple[slice, ...] | tuple[()]]:
    """Index blocks along the first axis of ``shape`` holding about ``_BLOCK`` elements.

    The last axis (the grousers) is never split; a single block when ``shape`` is 1-D.
    """
    if len(shape) == 1:
        return [()]
    per_index = math.prod(shape[1:])
    step = max(1, _BLOCK // max(per_index, 1))
    return [(slice(start, start + step),) for start in range(0, shape[0], step)]


def _grousers_on_track(length: float, spacing: float) -> int:
    """The most grousers in contact at any phase, ``floor(L / b) + 1``; ValueError past
    :data:`_MOST_GROUSERS` (there Fd is Fs to within about b / L, at a cost that grows as L / b).
    """
    count = length / spacing
    if not count < _MOST_GROUSERS:
        raise ValueError(
            f"spacing b = {spacing:g} m puts {count:.3g} grousers on a track of length "
            f"L = {length:g} m, more than {_MOST_GROUSERS:.0e}; Fd equals Fs to within about "
            f"b / L there: use static_traction"
        )
    return math.floor(count) + 1


def _decaying_segment_force(
    law: ShearLaw,
    influence_length: Callable[[np.ndarray], np.ndarray],
    displacement: np.ndarray,
    segment: np.ndarray,
    spacing: float,
) -> np.ndarray:
    """``int_{S_k} tau(j(x)) dx`` per grouser, N/m, for the linear decay of section 4.3.

    With ``q = 1 - (x - x_k) / l_k`` the sheared part of ``S_k`` (length
    ``m = min(l_k, |S_k|)``) gives ``l_k int_{q0}^1 tau(j_k q) dq`` with ``q0 = 1 - m / l_k``,
    that is ``l_k [H(j_k) - q0 H(q0 j_k)]`` with ``H`` the :func:`mean_shear_stress`; the rest
    of the segment carries ``tau(0)``.
    """
    influence = np.broadcast_to(np.asarray(influence_length(displacement), dtype=float), displacement.shape)
    if not np.all(np.isfinite(influence) & (influence >= 0.0)):
        raise ValueError("influence_length must return finite lengths >= 0 m")
    decay_length = np.minimum(influence, spacing)
    sheared = np.minimum(decay_length, segment)
    # j at the end of the sheared part, as a fraction of j_k (1 where nothing is sheared)
    end_fraction = np.divide(
        decay_length - sheared, decay_length, out=np.ones_like(sheared), where=decay_length > 0
    )
    sheared_force = decay_length * (
        mean_shear_stress(law, displacement)
        - end_fraction * mean_shear_stress(law, end_fraction * displacement)
    )
    unsheared_force = (segment - sheared) * _stress(law, np.zeros(1))[0]
    return sheared_force + unsheared_force


@dataclass(frozen=True)
class DynamicTraction:
    """Dynamic traction over one grouser period and its statistics (paper Fig. 11-13).

    Statistics have the shape of the slip (broadcast); ``force`` has that shape plus one axis
    of phases.

    Parameters
    ----------
    slip : numpy.ndarray
        Slip ``i``, dimensionless.
    phase : numpy.ndarray
        Grouser phases ``u``, m, equally spaced in ``[0, b)``; time is ``t = u / v_T``.
    force : numpy.ndarray
        Dynamic traction ``Fd(u)``, N (eq. 4).
    mean, min, max : numpy.ndarray
        Period mean, minimum and maximum of ``Fd``, N.
    q1, median, q3 : numpy.ndarray
        Quartiles of ``Fd`` over the period, N (the box plot of Fig. 13).
    fluctuation : numpy.ndarray
        ``(max - min) / mean``, dimensionless.
    static : numpy.ndarray
        Static traction ``Fs`` at the same slip, N (eq. 3).
    ratio : numpy.ndarray
        ``mean / static`` (``Fd / Fs``), dimensionless (Fig. 12).

    Notes
    -----
    At zero slip both forces vanish; ``fluctuation`` and ``ratio`` are then their limits as
    the slip tends to 0, which for a law with a non-zero initial stiffness are those of a
    linear law ``tau = k j``. So are they at slips so small that ``i L`` is below the smallest
    normal float (about 2e-308 m), where the forces are round-off. A zero mean (or zero
    ``Fs``) at positive slip gives 0.
    """

    slip: np.ndarray
    phase: np.ndarray
    force: np.ndarray
    mean: np.ndarray
    min: np.ndarray
    max: np.ndarray
    q1: np.ndarray
    median: np.ndarray
    q3: np.ndarray
    fluctuation: np.ndarray
    static: np.ndarray
    ratio: np.ndarray


def _linear_law(displacement: np.ndarray) -> np.ndarray:
    """``tau = j`` (Pa per m of displacement): the small-slip limit of any smooth law."""
    return displacement


def _safe_ratio(numerator: np.ndarray, denominator: np.ndarray) -> np.ndarray:
    return np.divide(numerator, denominator, out=np.zeros(np.shape(numerator)), where=denominator != 0)


def dynamic_traction(
    law: ShearLaw,
    slip: ArrayLike,
    length: float,
    width: float,
    spacing: float,
    phases: int = 256,
    influence_length: Callable[[np.ndarray], np.ndarray] | None = None,
) -> DynamicTraction:
    """Dynamic traction over one grouser period ``T = b / v_T`` with its statistics, N.

    Samples :func:`dynamic_traction_at` (paper eq. 4, docs/model.md section 4) at ``phases``
    equally spaced phases ``u = b n / phases`` and reports the period mean, extremes,
    quartiles, fluctuation ``(max - min) / mean`` and ``Fd / Fs`` against
    :func:`static_traction` (eq. 3). Vectorised over slip and phase.

    Parameters
    ----------
    law : callable
        Shear law ``tau(j)``, Pa of m, element-wise on arrays.
    slip : array_like
        Slip ``i``, dimensionless, in [0, 1]; any shape.
    length : float
        Track ground contact length ``L``, m.
    width : float
        Total track width ``B``, m.
    spacing : float
        Grouser spacing ``b``, m.
    phases : int, optional
        Number of phases per period, >= 1 (default 256).
    influence_length : callable, optional
        Shear influence length ``l(j)``, m of m, for the section 4.3 variant (see
        :func:`dynamic_traction_at`).

    Returns
    -------
    DynamicTraction
        Phases, forces and period statistics.

    Raises
    ------
    ValueError
        If ``phases`` is not an integer >= 1; if a spacing longer than the track leaves fewer
        than 8 of the phases (or fewer than all, when ``phases`` < 8) with a grouser in
        contact, since the period statistics would then miss the contact (the message says
        how many phases suffice); or as :func:`dynamic_traction_at`.
    """
    if isinstance(phases, bool) or not isinstance(phases, (int, np.integer)) or phases < 1:
        raise ValueError(f"phases must be an integer >= 1, got {phases!r}")
    slip = _slip_array(slip)
    length = _positive_length("length", length)
    spacing = _positive_length("spacing", spacing)
    phase = spacing * np.arange(phases) / phases
    in_contact = int(np.count_nonzero(phase < length))
    if in_contact < min(phases, _LEAST_PHASES_IN_CONTACT):
        raise ValueError(
            f"spacing b = {spacing:g} m is {spacing / length:.3g} times the track length "
            f"L = {length:g} m: only {in_contact} of {phases} phases per period have a grouser "
            f"in contact, at least {_LEAST_PHASES_IN_CONTACT} are needed; use phases >= "
            f"{math.ceil(_LEAST_PHASES_IN_CONTACT * spacing / length)}"
        )
    force = dynamic_traction_at(law, slip[..., None], phase, length, width, spacing, influence_length)
    static = np.asarray(static_traction(law, slip, length, width))
    mean = force.mean(axis=-1)
    lowest, highest = force.min(axis=-1), force.max(axis=-1)
    q1, median, q3 = np.quantile(force, [0.25, 0.5, 0.75], axis=-1)
    fluctuation = _safe_ratio(highest - lowest, mean)
    ratio = _safe_ratio(mean, static)

    # Below the smallest normal float the displacements i x lose their relative precision, and
    # so would Fd / Fs (a slip of 5e-324 gave 0.85 against a limit of 0.93): there, as at zero
    # slip, ratio and fluctuation are their small-slip limits.
    at_rest = slip * length < np.finfo(float).tiny
    if np.any(at_rest):
        if influence_length is None:
            initial_influence = None
        else:
            initial_length = float(np.asarray(influence_length(np.zeros(1)), dtype=float)[0])

            def initial_influence(displacement: np.ndarray) -> np.ndarray:
                return np.full(np.shape(displacement), initial_length)

        limit = dynamic_traction(_linear_law, 1.0, length, width, spacing, phases, initial_influence)
        fluctuation = np.where(at_rest, limit.fluctuation, fluctuation)
        ratio = np.where(at_rest, limit.ratio, ratio)

    return DynamicTraction(
        slip=slip,
        phase=phase,
        force=force,
        mean=mean[()],
        min=lowest[()],
        max=highest[()],
        q1=q1[()],
        median=median[()],
        q3=q3[()],
        fluctuation=fluctuation[()],
        static=static[()],
        ratio=ratio[()],
    )


@dataclass(frozen=True)
class CurveTraction:
    """The dynamic traction of a vehicle whose grousers match one sheared curve.

    Parameters
    ----------
    curve : str
        Name of the shear stress - displacement curve (one DEM track-shear run).
    vehicle : Vehicle
        The vehicle with the curve's grouser ratio (spacing ``b = h / lambda``).
    traction : DynamicTraction
        Its dynamic traction at the study's slips.
    """

    curve: str
    vehicle: Vehicle
    traction: DynamicTraction


def grouser_ratio_study(
    curves: Mapping[str, tuple[float, ShearLaw]],
    vehicle: Vehicle,
    slips: ArrayLike,
    phases: int = 256,
) -> list[CurveTraction]:
    """Dynamic traction of ``vehicle`` for each grouser ratio and its shear law (Fig. 12, 13).

    Each curve comes from a track-shear run at grouser ratio ``lambda``; the vehicle keeps its
    grouser height ``h`` and takes the spacing ``b = h / lambda`` (docs/model.md section 5).

    Parameters
    ----------
    curves : mapping of str to (float, callable)
        Curve name to its grouser ratio ``lambda`` (dimensionless, > 0) and the shear law
        ``tau(j)`` fitted to it (Pa of m).
    vehicle : Vehicle
        The collector; its grouser spacing is replaced per curve.
    slips : array_like
        Slips ``i``, dimensionless, in [0, 1], 1-D.
    phases : int, optional
        Phases per grouser period (default 256).

    Returns
    -------
    list of CurveTraction
        One per curve, in the order of ``curves``.
    """
    slips = np.atleast_1d(_slip_array(slips))
    studies = []
    for curve, (grouser_ratio, law) in curves.items():
        curve_vehicle = vehicle.with_grouser_ratio(grouser_ratio)
        traction = dynamic_traction(
            law,
            slips,
            curve_vehicle.track_length,
            curve_vehicle.total_width,
            curve_vehicle.grouser_spacing,
            phases,
        )
        studies.append(CurveTraction(curve, curve_vehicle, traction))
    return studies


_STATISTICS = {
    "static_n": "static",
    "mean_n": "mean",
    "min_n": "min",
    "max_n": "max",
    "q1_n": "q1",
    "median_n": "median",
    "q3_n": "q3",
    "fluctuation": "fluctuation",
    "ratio": "ratio",
}


def _case_columns(case: CurveTraction) -> dict[str, Any]:
    return {
        "curve": case.curve,
        "grouser_ratio": case.vehicle.grouser_ratio,
        "grouser_spacing_m": case.vehicle.grouser_spacing,
    }


def traction_table(cases: list[CurveTraction]) -> pd.DataFrame:
    """One row per curve and slip: ``Fs``, ``Fd`` statistics (N), fluctuation, ``Fd / Fs``.

    Parameters
    ----------
    cases : list of CurveTraction
        As returned by :func:`grouser_ratio_study` (1-D slips).

    Returns
    -------
    pandas.DataFrame
        Columns ``curve, grouser_ratio, grouser_spacing_m, slip``, then ``static_n, mean_n,
        min_n, max_n, q1_n, median_n, q3_n`` (N), ``fluctuation`` and ``ratio`` (-).
    """
    frames = []
    for case in cases:
        columns = {name: np.atleast_1d(getattr(case.traction, field)) for name, field in _STATISTICS.items()}
        frame = pd.DataFrame({"slip": np.atleast_1d(case.traction.slip), **columns})
        for name, value in reversed(_case_columns(case).items()):
            frame.insert(0, name, value)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def traction_series(cases: list[CurveTraction]) -> pd.DataFrame:
    """``Fd`` over one period, long format: one row per curve, slip and phase (Fig. 11, 12).

    Parameters
    ----------
    cases : list of CurveTraction
        As returned by :func:`grouser_ratio_study` (1-D slips).

    Returns
    -------
    pandas.DataFrame
        Columns ``curve, grouser_ratio, grouser_spacing_m, slip, phase_m``, ``period_fraction``
        (``u / b = t / T``, -), ``force_n`` (``Fd``, N) and ``static_n`` (``Fs``, N).
    """
    frames = []
    for case in cases:
        traction = case.traction
        slips = np.atleast_1d(traction.slip)
        force = traction.force.reshape(slips.size, traction.phase.size)
        frame = pd.DataFrame(
            {
                "slip": np.repeat(slips, traction.phase.size),
                "phase_m": np.tile(traction.phase, slips.size),
                "period_fraction": np.tile(traction.phase / case.vehicle.grouser_spacing, slips.size),
                "force_n": force.ravel(),
                "static_n": np.repeat(np.atleast_1d(traction.static), traction.phase.size),
            }
        )
        for name, value in reversed(_case_columns(case).items()):
            frame.insert(0, name, value)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def recommend_grouser_ratio(table: pd.DataFrame, fluctuation_limit: float) -> dict[str, Any]:
    """The grouser ratio with the largest mean traction whose fluctuation stays in the limit.

    A curve qualifies when its fluctuation ``(max - min) / mean`` does not exceed
    ``fluctuation_limit`` at any slip of the table; its score is the mean of ``Fd`` (period
    mean) over those slips. The paper's design advice (section 4.3) weighs the same two
    things: a large, steady traction.

    Parameters
    ----------
    table : pandas.DataFrame
        As returned by :func:`traction_table`.
    fluctuation_limit : float
        Largest acceptable fluctuation, dimensionless, > 0 (config
        ``traction.fluctuation_limit``).

    Returns
    -------
    dict
        ``criterion`` (text), ``fluctuation_limit``, ``slips``, ``recommended`` (the chosen
        curve's ``curve, grouser_ratio, grouser_spacing_m, mean_traction_n,
        max_fluctuation``, or None when no curve qualifies) and ``candidates`` (the same
        record for every curve, with ``meets_limit``), JSON-ready.
    """
    fluctuation_limit = float(fluctuation_limit)
    if not (math.isfinite(fluctuation_limit) and fluctuation_limit > 0.0):
        raise ValueError(f"fluctuation_limit must be in (0, inf) (dimensionless), got {fluctuation_limit!r}")
    per_curve = table.groupby("curve", sort=False).agg(
        grouser_ratio=("grouser_ratio", "first"),
        grouser_spacing_m=("grouser_spacing_m", "first"),
        mean_traction_n=("mean_n", "mean"),
        max_fluctuation=("fluctuation", "max"),
    )
    per_curve["meets_limit"] = per_curve["max_fluctuation"] <= fluctuation_limit
    candidates = [
        {
            "curve": str(curve),
            "grouser_ratio": float(row.grouser_ratio),
            "grouser_spacing_m": float(row.grouser_spacing_m),
            "mean_traction_n": float(row.mean_traction_n),
            "max_fluctuation": float(row.max_fluctuation),
            "meets_limit": bool(row.meets_limit),
        }
        for curve, row in per_curve.iterrows()
    ]
    qualifying = [candidate for candidate in candidates if candidate["meets_limit"]]
    recommended = None
    if qualifying:
        best = max(qualifying, key=lambda candidate: candidate["mean_traction_n"])
        recommended = {key: value for key, value in best.items() if key != "meets_limit"}
    return {
        "criterion": (
            "largest mean dynamic traction (period mean, averaged over the slips) among the "
            "curves whose fluctuation (max - min) / mean does not exceed the limit at any slip"
        ),
        "fluctuation_limit": fluctuation_limit,
        "slips": sorted(float(slip) for slip in table["slip"].unique()),
        "recommended": recommended,
        "candidates": candidates,
    }


def full_scale_law(
    law: ShearLaw, model_grouser_height: float, full_grouser_height: float, displacement_exponent: float = 1.0
) -> ShearLaw:
    """A track-shear law measured at model scale, for the full-size track.

    The DEM track-shear scene runs a model whose grousers have height ``model_grouser_height``
    (m) with the track's lambda.  With the same soil and normal stress, stresses carry over as
    they are and displacements scale with the grouser height to the power
    ``displacement_exponent``: tau_full(j) = tau_model(j (h_model / h_full)^a). a = 1 is
    geometric similarity; the scale transfer (dpnc.scale_transfer) measures a.

    Parameters
    ----------
    law : callable tau(j), Pa of m, at model scale.
    model_grouser_height, full_grouser_height : m, both > 0.
    displacement_exponent : a, dimensionless, in [0, 2].
    """
    if not (model_grouser_height > 0 and full_grouser_height > 0):
        raise ValueError(
            f"grouser heights must be > 0 m, got model {model_grouser_height!r}, "
            f"full size {full_grouser_height!r}"
        )
    if not 0.0 <= displacement_exponent <= 2.0:
        raise ValueError(f"displacement_exponent must be in [0, 2], got {displacement_exponent!r}")
    ratio = (model_grouser_height / full_grouser_height) ** displacement_exponent

    def scaled(j):
        return law(np.asarray(j, dtype=float) * ratio)

    return scaled
