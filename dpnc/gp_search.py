"""A Gaussian-process search of the calibration's unit cube (issue 29, point 3).

The calibration looks for micro-parameters whose trials give c and phi on target: residuals
``r = ((c - c*) / (tol_c c*), (phi - phi*) / tol_phi)`` within [-1, 1], each trial measuring them
with the scatter of its packings (its standard errors, in the same units).  A trust-region step
needs a Jacobian, which finite differences measure through that scatter at the price of one
trial per parameter per step; a Gaussian process instead pools every trial run so far, wherever
it lies, into a model of each residual over the cube with its uncertainty, and the next trial
goes where the model gives the best chance of being on target and of running cleanly (a failed
trial, which the model cannot use, makes its neighbourhood unlikely).  The models are scikit-learn's
Gaussian processes (a Matern 5/2 kernel with one length scale per parameter and a white-noise
term fitted to the trials: trials on the same packings scatter far less about one another than
a trial's own standard error over its packings says, so the noise is learnt, not assumed); the
choice of the next point is this module's.  The model's uncertainty is that of the trials'
packings' mean: whether the ensemble over packings is on target is for the resolve stage (more
packings at the chosen set) to show.

Nothing here is random from one call to the next: the initial design is a scrambled Sobol
sequence with a fixed seed and the kernel's fit starts from fixed points, so the same trials
give the same next point, and a search resumes from its trial table (any machine's trials, in
any order) without replaying anything.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.stats import norm, qmc
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

DESIGN_SEED = 29  # of the scrambled Sobol sequences: the initial design and the candidates
CANDIDATES = 2048  # points of the cube at which the acquisition is evaluated
LOCAL_CANDIDATES = 256  # of them, around the most promising trial
SMALLEST_SPACING = 0.02  # no new point nearer than this to a trial (unit cube, Chebyshev)
FAILED_CLEARANCE = 0.1  # nor nearer than this to a trial that failed
FEASIBILITY_WIDTH = 0.1  # of the kernel by which failed trials make their neighbourhood unlikely
NOISE_FLOOR = 1e-3  # the least noise deviation the fit may learn, in units of a residual's spread


@dataclass(frozen=True)
class Observations:
    """Trials that ran cleanly: points of the unit cube (n, d), their residuals (n, m) and the
    residuals' standard errors (n, m), in tolerance units."""

    points: np.ndarray
    residuals: np.ndarray
    errors: np.ndarray

    @classmethod
    def of(
        cls, points: Sequence[Sequence[float]], residuals: Sequence[Sequence[float]], errors
    ) -> Observations:
        points = np.atleast_2d(np.asarray(points, dtype=float))
        residuals = np.atleast_2d(np.asarray(residuals, dtype=float))
        errors = np.atleast_2d(np.asarray(errors, dtype=float))
        if not (points.shape[0] == residuals.shape[0] == errors.shape[0]) or residuals.shape != errors.shape:
            raise ValueError(
                f"points {points.shape}, residuals {residuals.shape} and errors {errors.shape} do not match"
            )
        if not (np.isfinite(points).all() and np.isfinite(residuals).all()):
            raise ValueError("observations must be finite (a failed trial is not an observation)")
        # a trial without a standard error (a fit through two peaks) is given the largest seen
        finite = errors[np.isfinite(errors)]
        errors = np.where(np.isfinite(errors), errors, finite.max() if finite.size else 1.0)
        return cls(points, residuals, np.maximum(errors, NOISE_FLOOR))

    @property
    def count(self) -> int:
        return int(self.points.shape[0])


# mean residuals at points (n, d) -> (n, m): a cheaper fidelity's model that this one departs from
PriorMean = Callable[[np.ndarray], np.ndarray]


class ResidualModel:
    """One Gaussian process per residual over the unit cube, fitted to ``observations`` (after
    subtracting ``prior``'s mean where one is given: the cheaper fidelity's model, so that a few
    trials at the dearer fidelity learn only how it departs from the cheap one; and then the
    least-squares affine trend, once there are d + 2 trials or more, so that the process models
    what a plane leaves)."""

    def __init__(self, observations: Observations, prior: PriorMean | None = None):
        self.prior = prior
        dimension = observations.points.shape[1]
        target = observations.residuals - (prior(observations.points) if prior else 0.0)
        # an affine trend first, where the trials leave a degree of freedom beyond it: with a
        # handful of trials the kernel's fit alone can make a residual flat along a parameter
        # that moves it (as contact friction moves phi), and the model then extrapolates nothing
        self.trend = None
        if observations.count >= dimension + 2:
            design = np.column_stack([np.ones(observations.count), observations.points])
            self.trend = np.linalg.lstsq(design, target, rcond=None)[0]  # (d + 1, m)
            target = target - design @ self.trend
            # the plane's own uncertainty (ordinary least squares), so that it is no surer far
            # from the trials than near them
            spread = (target**2).sum(axis=0) / (observations.count - dimension - 1)
            self.trend_covariance = np.linalg.pinv(design.T @ design)[None, :, :] * spread[:, None, None]
        points = np.ascontiguousarray(observations.points, dtype=float)  # the fits' cache key
        self.processes = []
        self.offsets = []
        self.scales = []
        for column in range(target.shape[1]):
            values = target[:, column]
            offset = float(values.mean())
            scale = float(values.std()) or 1.0
            # at most a trial's own standard error over its packings (trials on other packings)
            largest_noise = max(
                float(np.max(observations.errors[:, column]) / scale) ** 2, 2 * NOISE_FLOOR**2
            )
            normalised = np.ascontiguousarray((values - offset) / scale, dtype=float)
            self.processes.append(
                _fitted_process(points.tobytes(), points.shape, normalised.tobytes(), largest_noise)
            )
            self.offsets.append(offset)
            self.scales.append(scale)

    def predict(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and standard deviation of the residuals (of the trials' mean, without
        one trial's own noise) at ``points`` (n, d): two (n, m) arrays."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        means, deviations = [], []
        for process, offset, scale in zip(self.processes, self.offsets, self.scales, strict=True):
            # the latent residual's deviation, without the trials' own noise
            noise = process.kernel_.k2.noise_level
            mean, deviation = process.predict(points, return_std=True)
            deviation = np.sqrt(np.maximum(deviation**2 - noise, 0.0))
            means.append(offset + scale * mean)
            deviations.append(scale * deviation)
        mean = np.column_stack(means) + (self.prior(points) if self.prior else 0.0)
        deviation = np.column_stack(deviations)
        if self.trend is not None:
            design = np.column_stack([np.ones(len(points)), points])
            mean = mean + design @ self.trend
            trend_variance = np.einsum("ni,mij,nj->nm", design, self.trend_covariance, design)
            deviation = np.sqrt(deviation**2 + trend_variance)
        return mean, deviation


@lru_cache(maxsize=512)
def _fitted_process(
    points: bytes, shape: tuple[int, int], values: bytes, largest_noise: float
) -> GaussianProcessRegressor:
    """One residual's Gaussian process fitted to ``values`` (normalised) at ``points`` (the
    arrays' bytes, so that the fit is cached: the fit is deterministic, and a resumed or
    re-entered search refits the same trials at every step it replays)."""
    points = np.frombuffer(points, dtype=float).reshape(shape)
    values = np.frombuffer(values, dtype=float)
    kernel = ConstantKernel(1.0, (1e-2, 1e2)) * Matern(
        length_scale=np.full(shape[1], 0.5), length_scale_bounds=(0.05, 20.0), nu=2.5
    ) + WhiteKernel(noise_level=largest_noise, noise_level_bounds=(NOISE_FLOOR**2, largest_noise))
    process = GaussianProcessRegressor(
        kernel=kernel, alpha=1e-10, n_restarts_optimizer=3, random_state=DESIGN_SEED
    )
    with warnings.catch_warnings():
        # a length scale at its bound is a flat residual along that parameter: the model is
        # still the best fit within the bounds
        warnings.simplefilter("ignore", ConvergenceWarning)
        process.fit(points, values)
    return process


def within_tolerance_probability(mean: np.ndarray, deviation: np.ndarray) -> np.ndarray:
    """The probability that every residual's ensemble mean lies in [-1, 1] (the goal), the
    residuals independent and normal with ``mean`` and ``deviation`` (n, m); shape (n,)."""
    deviation = np.maximum(deviation, 1e-12)
    inside = norm.cdf((1.0 - mean) / deviation) - norm.cdf((-1.0 - mean) / deviation)
    return np.prod(inside, axis=1)


def resolved_within_goal(mean: np.ndarray, deviation: np.ndarray) -> np.ndarray:
    """Whether every residual is within [-1, 1] at two standard deviations; shape (n,)."""
    return np.all(np.abs(mean) + 2.0 * deviation <= 1.0, axis=1)


def initial_design(dimension: int, count: int, start: Sequence[float]) -> np.ndarray:
    """``start`` and then the first points of a scrambled Sobol sequence (fixed seed): the
    points a search runs before it has trials enough to fit a model (count, d)."""
    sobol = qmc.Sobol(dimension, scramble=True, seed=DESIGN_SEED).random(max(count - 1, 1))
    return np.vstack([np.clip(np.asarray(start, dtype=float), 0.0, 1.0), sobol])[:count]


def _clear_of(candidates: np.ndarray, points: np.ndarray, distance: float) -> np.ndarray:
    if points.size == 0:
        return np.ones(len(candidates), dtype=bool)
    gaps = np.abs(candidates[:, None, :] - points[None, :, :]).max(axis=2)
    return gaps.min(axis=1) >= distance


def feasibility(points: np.ndarray, tried: np.ndarray, failed: np.ndarray) -> np.ndarray:
    """The chance that a trial at each of ``points`` (n, d) runs cleanly, from the trials near
    it: (1 + clean weight) / (1 + all weight), each trial weighing exp(-r^2 / 2 w^2) at a
    distance r (unit cube, w = FEASIBILITY_WIDTH).  1 far from every failure; next to k failed
    trials and no clean one, 1 / (1 + k).  ``tried`` holds the failed trials too; shape (n,).
    (The residual model sees only clean trials, so without it the search goes on asking for
    sets next to those that failed wherever the model's extrapolation points.)"""
    points = np.atleast_2d(np.asarray(points, dtype=float))

    def weight(others):
        others = np.asarray(others, dtype=float).reshape(-1, points.shape[1])
        if not len(others):
            return np.zeros(len(points))
        squared = ((points[:, None, :] - others[None, :, :]) ** 2).sum(axis=2)
        return np.exp(-squared / (2.0 * FEASIBILITY_WIDTH**2)).sum(axis=1)

    every, failures = weight(tried), weight(failed)
    return (1.0 + every - failures) / (1.0 + every)


def propose(
    model: ResidualModel, tried: np.ndarray, failed: np.ndarray, dimension: int
) -> tuple[np.ndarray, float]:
    """The next trial: among fixed candidates over the cube and around the most promising trial,
    those clear of every trial (``tried``, ``failed``: (k, d) arrays), the one most likely both
    to run cleanly (:func:`feasibility`) and to be on target; ties (where no candidate has a
    chance worth the name, as when the goal lies outside what the trials have seen) go to the
    least expected loss, the expected squared residual where it runs cleanly and the worst
    clean trial's where it fails.  Returns the point and that probability."""
    tried = np.asarray(tried, dtype=float).reshape(-1, dimension)
    failed = np.asarray(failed, dtype=float).reshape(-1, dimension)
    clean = tried[_clear_of(tried, failed, 1e-12)] if len(tried) else tried
    worst = float(np.max(_chance_and_expected_square(model, clean)[1])) if len(clean) else 0.0

    def ranked(points):
        chance, expected_square = _chance_and_expected_square(model, points)
        runs = feasibility(points, tried, failed)
        probability = chance * runs
        loss = runs * expected_square + (1.0 - runs) * worst
        return np.lexsort((loss, -probability)), probability

    global_candidates = qmc.Sobol(dimension, scramble=True, seed=DESIGN_SEED + 1).random(CANDIDATES)
    candidates = global_candidates
    if len(clean):
        best = clean[most_promising(model, clean)]
        local = qmc.Sobol(dimension, scramble=True, seed=DESIGN_SEED + 2).random(LOCAL_CANDIDATES)
        candidates = np.vstack([candidates, np.clip(best + 0.2 * (local - 0.5), 0.0, 1.0)])
    keep = _clear_of(candidates, tried, SMALLEST_SPACING) & _clear_of(candidates, failed, FAILED_CLEARANCE)
    if not keep.any():
        keep = _clear_of(candidates, tried, SMALLEST_SPACING)
    candidates = candidates[keep] if keep.any() else global_candidates
    order, probability = ranked(candidates)
    return candidates[order[0]], float(probability[order[0]])


def _chance_and_expected_square(model: ResidualModel, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """At ``points`` (n, d): the model's chance of the goal and its expected squared residual."""
    mean, deviation = model.predict(points)
    return within_tolerance_probability(mean, deviation), np.sum(mean**2 + deviation**2, axis=1)


def most_promising(model: ResidualModel, points: np.ndarray) -> int:
    """The index of the point of ``points`` (n, d) most likely on target by ``model`` (ties, as
    when none has a chance worth the name: the least expected squared residual)."""
    probability, expected_square = _chance_and_expected_square(model, points)
    return int(np.lexsort((expected_square, -probability))[0])
