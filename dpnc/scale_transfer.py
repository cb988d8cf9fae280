"""The scale transfer (issue 28, point 4): does the grouser scene's curve scale with the grouser
height, as the full-scale transfer assumes?

The study carries the model grouser (about 8 mm) to the vehicle's (0.13 m) by geometric
similarity (:func:`dpnc.traction.full_scale_law`: K and every length times h_vehicle / h_model,
stresses unchanged). The discs cannot scale with it, so the assumption is testable: the grouser
scene at one lambda with grouser heights of 8, 16 and 24 mm at the same disc size (the bed's
length and depth, the grouser thickness, the shear distance and the ramp in proportion; the pitch
count and lambda kept), and at the first height on a bed ``deep_bed_factor`` times deeper, every
run on every packing seed.

Each run is a :class:`dpnc.convergence.ConvergenceRun` with its ``grouser_scale`` and
``bed_depth_factor``, at ``scale_transfer.fidelity``'s discs, shear distance and record interval
and the section's shear speed, damping and ramp (by default the convergence study's candidate:
0.025 m/s, undamped, a 0.5 mm ramp; at the first height that run is the convergence study's own,
so its record serves both), so the convergence study's rules run it and its record goes to the
same tracked folder (``validation/convergence/runs``). At one speed a larger scene has a lower
inertial number (the shear zone is the grouser height): on the converged side that is no longer
a difference. From the records:

* :func:`scale_table` -- tau_max, tau_res, K_omega and the displacement at the peak per height
  and bed depth: seed mean and standard deviation;
* :func:`scale_exponents` -- each quantity's exponent a in q ~ h^a (least squares on log q
  against log h over every seed's run, with its 95 % interval): geometric similarity means a = 1
  for K_omega and the peak displacement, a = 0 for the stresses;
* :func:`deep_bed_check` -- the deeper bed's seed means against the standard bed's, in standard
  errors of their difference (beyond 2: the default bed is too shallow).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from dpnc.convergence import RECORDS_FOLDER, ConvergenceRun, ran_records, read_records, study_base_run
from dpnc.intervals import CONFIDENCE, slope_interval
from dpnc.io import atomic_output

__all__ = ["ScaleTransferStudy", "scale_table", "scale_exponents", "deep_bed_check", "SIMILARITY_EXPONENTS"]

QUANTITIES = ("tau_max_pa", "tau_res_pa", "k_omega_m", "curve_peak_displacement_m")
SIMILARITY_EXPONENTS = {
    "tau_max_pa": 0.0,
    "tau_res_pa": 0.0,
    "k_omega_m": 1.0,
    "curve_peak_displacement_m": 1.0,
}
"""The exponent of h that geometric similarity gives each quantity: lengths scale with h, stresses
do not."""
TABLES = {
    "scale": RECORDS_FOLDER / "scale_transfer.csv",
    "exponents": RECORDS_FOLDER / "scale_transfer_exponents.csv",
    "deep_bed": RECORDS_FOLDER / "scale_transfer_deep_bed.csv",
}
DEEP_BED_LIMIT = 2.0
"""Standard errors of the difference beyond which the deeper bed changes the curve."""


@dataclass(frozen=True)
class ScaleTransferStudy:
    """The runs of the scale transfer, from the config's ``scale_transfer`` section."""

    grouser_lambda: float
    scales: tuple[float, ...]  # grouser heights over grouser.model_height_mm
    model_height_mm: float
    deep_bed_factor: float
    seeds: tuple[int, ...]
    base: ConvergenceRun  # the grouser scene of the config's size at the study's fidelity

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> ScaleTransferStudy:
        study = config["scale_transfer"]
        base = study_base_run(config, "scale_transfer", "grouser_shear", float(study["grouser_lambda"]))
        return cls(
            grouser_lambda=float(study["grouser_lambda"]),
            scales=tuple(float(scale) for scale in study["grouser_scales"]),
            model_height_mm=float(config["grouser"]["model_height_mm"]),
            deep_bed_factor=float(study["deep_bed_factor"]),
            seeds=tuple(int(s) for s in study["packing_seeds"]),
            base=base,
        )

    def run(self, scale: float, seed: int, bed_depth_factor: float = 1.0) -> ConvergenceRun:
        """The scene ``scale`` times the model's (the grouser height a target, as at the model
        height: whole pitches fill the bed): every length of the scene and the motion scaled."""
        return replace(
            self.base,
            shear_distance_mm=self.base.shear_distance_mm * scale,
            shear_ramp_mm=self.base.shear_ramp_mm * scale,
            packing_seed=seed,
            grouser_scale=scale,
            bed_depth_factor=bed_depth_factor,
        )

    def runs(self, config: Mapping[str, Any] | None = None) -> dict[str, ConvergenceRun]:
        """Every run by name, cheapest first: by size, then seed; the deeper bed last."""
        runs = [self.run(scale, seed) for scale in sorted(self.scales) for seed in self.seeds]
        runs += [self.run(self.scales[0], seed, self.deep_bed_factor) for seed in self.seeds]
        return {run.name: run for run in runs}

    def beds(self, config: Mapping[str, Any] | None = None) -> dict[str, ConvergenceRun]:
        """One periodic bed per size, depth and seed (named by ``bed_name``)."""
        return {run.bed_name: run for run in self.runs(config).values()}


def _scale_records(study: ScaleTransferStudy, records: pd.DataFrame) -> pd.DataFrame:
    """The study's records that ran, with their grouser height (mm) and bed depth factor."""
    planned = study.runs()
    ran = ran_records(records, planned).copy()
    ran["grouser_height_mm"] = [study.model_height_mm * planned[name].grouser_scale for name in ran["run"]]
    ran["bed_depth_factor"] = [planned[name].bed_depth_factor for name in ran["run"]]
    return ran


def scale_table(study: ScaleTransferStudy, records: pd.DataFrame) -> pd.DataFrame:
    """Per grouser height and bed depth: the seeds run, and each quantity's seed mean and
    standard deviation (NaN with one seed), with the CPU of a run."""
    ran = _scale_records(study, records)
    rows = []
    for (height, depth), group in ran.groupby(["grouser_height_mm", "bed_depth_factor"], sort=True):
        row = {"grouser_height_mm": height, "bed_depth_factor": depth, "seeds": len(group)}
        for quantity in (*QUANTITIES, "cpu_time_s"):
            values = group[quantity].dropna().to_numpy(dtype=float)
            row[f"{quantity}_mean"] = float(values.mean()) if values.size else math.nan
            row[f"{quantity}_std"] = float(values.std(ddof=1)) if values.size > 1 else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def scale_exponents(
    study: ScaleTransferStudy, records: pd.DataFrame, confidence: float = CONFIDENCE
) -> pd.DataFrame:
    """Each quantity's exponent a in q ~ h^a over the standard bed's runs (every seed's), with
    its interval, the exponent geometric similarity gives it, and whether the measured one is
    told apart from it (``similar``: the interval holds it; NaN bounds with too few runs)."""
    ran = _scale_records(study, records)
    ran = ran[ran["bed_depth_factor"] == 1.0]
    rows = []
    for quantity in QUANTITIES:
        points = ran[["grouser_height_mm", quantity]].dropna()
        points = points[points[quantity] > 0]
        expected = SIMILARITY_EXPONENTS[quantity]
        row = {"quantity": quantity, "similarity_exponent": expected, "runs": len(points)}
        if points["grouser_height_mm"].nunique() < 2:
            row.update(exponent=math.nan, exponent_low=math.nan, exponent_high=math.nan, similar=None)
        else:
            exponent, low, high = slope_interval(
                np.log(points["grouser_height_mm"]), np.log(points[quantity]), confidence=confidence
            )
            similar = None if math.isnan(low) else bool(low <= expected <= high)
            row.update(exponent=exponent, exponent_low=low, exponent_high=high, similar=similar)
        rows.append(row)
    return pd.DataFrame(rows)


def deep_bed_check(study: ScaleTransferStudy, records: pd.DataFrame) -> pd.DataFrame:
    """At the first height, the deeper bed's seed mean of each quantity against the standard
    bed's: the difference, its standard error and their ratio (beyond DEEP_BED_LIMIT: the depth
    changes the curve beyond the seed scatter, and the default bed should grow)."""
    ran = _scale_records(study, records)
    first = study.model_height_mm * study.scales[0]
    at_first = ran[np.isclose(ran["grouser_height_mm"], first)]
    standard = at_first[at_first["bed_depth_factor"] == 1.0]
    deep = at_first[at_first["bed_depth_factor"] == study.deep_bed_factor]
    rows = []
    for quantity in QUANTITIES:
        a, b = standard[quantity].dropna().to_numpy(float), deep[quantity].dropna().to_numpy(float)
        row = {"quantity": quantity, "standard_seeds": a.size, "deep_seeds": b.size}
        if a.size < 2 or b.size < 2:
            row.update(standard_mean=math.nan, deep_mean=math.nan, standard_error=math.nan)
            row.update(difference_in_standard_errors=math.nan, beyond_scatter=None)
        else:
            error = math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
            distance = abs(b.mean() - a.mean()) / error if error > 0 else math.inf
            row.update(
                standard_mean=float(a.mean()),
                deep_mean=float(b.mean()),
                standard_error=error,
                difference_in_standard_errors=distance,
                beyond_scatter=bool(distance > DEEP_BED_LIMIT),
            )
        rows.append(row)
    return pd.DataFrame(rows)


def write_scale_transfer_tables(
    study: ScaleTransferStudy, record_paths, outputs: Mapping[str, Any] = TABLES
) -> dict[str, pd.DataFrame]:
    """The three tables from the records at ``record_paths``, each written (atomically) to its
    path in ``outputs`` (by the names of TABLES); returns them by name."""
    records = read_records(record_paths)
    tables = {
        "scale": scale_table(study, records),
        "exponents": scale_exponents(study, records),
        "deep_bed": deep_bed_check(study, records),
    }
    for name, table in tables.items():
        with atomic_output(outputs[name]) as temporary:
            table.to_csv(temporary, index=False)
    return tables
