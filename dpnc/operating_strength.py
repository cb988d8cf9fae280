"""The soil's strength where the vehicle works (issue 28, point 3).

The soil is calibrated at 25-100 kPa; Kunlong 500 presses the seabed with about 3.6 kPa. This
study shears the direct-shear box at the grouser scenes' normal stress and a little above
(``operating_strength.normal_stresses_kpa``, null the grouser stress) on more packing seeds than
the calibration's, and sets each stress's peak beside the target soil's Mohr-Coulomb strength
c + sigma tan(phi) there.

Each run is a :class:`dpnc.convergence.ConvergenceRun` at the section's fidelity and shear knobs
(by default the convergence study's candidate: draft's discs, 0.025 m/s undamped with a 0.5 mm
ramp, so the grouser stress's first three seeds are that study's records), run and recorded by
the convergence study's rules into ``validation/convergence/runs``. From the records:

* :func:`strength_table` -- per normal stress, the moving-average peak (the calibration's
  reading) over the seeds: mean, standard deviation, 95 % Student-t interval, the target's
  strength and the error, and the verdict against the calibration's cohesion tolerance (at these
  stresses the strength is mostly cohesion): ``within`` where the interval lies inside the
  tolerance band about the target, ``outside`` where it lies wholly beyond it, ``unresolved``
  where it straddles the band's edge (more seeds would tell);
* :func:`operating_line` -- the Mohr-Coulomb line through every seed's peak at these stresses,
  with its standard errors, against the target's c and phi.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import pandas as pd

from dpnc.calibration import fit_mohr_coulomb
from dpnc.config import soil_strength
from dpnc.convergence import RECORDS_FOLDER, ConvergenceRun, ran_records, study_base_run
from dpnc.intervals import CONFIDENCE, t_interval
from dpnc.scenes.geometry import grouser_normal_stress

__all__ = ["OperatingStrengthStudy", "strength_table", "operating_line", "TABLE", "LINE"]

TABLE = RECORDS_FOLDER / "operating_strength.csv"
LINE = RECORDS_FOLDER / "operating_strength_line.json"
PEAK = "peak_moving_average_pa"


@dataclass(frozen=True)
class OperatingStrengthStudy:
    """The runs of the operating strength, from the config's ``operating_strength`` section."""

    normal_stresses_kpa: tuple[float, ...]
    seeds: tuple[int, ...]
    base: ConvergenceRun

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> OperatingStrengthStudy:
        study = config["operating_strength"]
        grouser_kpa = 1e-3 * grouser_normal_stress(config)
        stresses = tuple(grouser_kpa if s is None else float(s) for s in study["normal_stresses_kpa"])
        return cls(
            normal_stresses_kpa=stresses,
            seeds=tuple(int(seed) for seed in study["packing_seeds"]),
            base=study_base_run(config, "operating_strength", "direct_shear", stresses[0]),
        )

    def runs(self, config: Mapping[str, Any] | None = None) -> dict[str, ConvergenceRun]:
        """Every run by name: by seed, then stress (an interrupted study has every stress on its
        first seeds)."""
        runs = [
            replace(self.base, case=stress, packing_seed=seed)
            for seed in self.seeds
            for stress in self.normal_stresses_kpa
        ]
        return {run.name: run for run in runs}


def _peaks(study: OperatingStrengthStudy, records: pd.DataFrame) -> pd.DataFrame:
    """The study's runs that ran: normal stress (Pa) and peak (Pa), one row per run."""
    planned = study.runs()
    ran = ran_records(records, planned)
    return pd.DataFrame(
        {
            "normal_stress_pa": [1e3 * planned[name].case for name in ran["run"]],
            "peak_pa": ran[PEAK].to_numpy(dtype=float),
        }
    ).dropna()


def strength_table(
    study: OperatingStrengthStudy,
    records: pd.DataFrame,
    soil: Mapping[str, Any],
    tolerance: float,
    confidence: float = CONFIDENCE,
) -> pd.DataFrame:
    """Per normal stress: the seeds run, the peak's mean, standard deviation and interval, the
    target's strength, the mean's relative error and the verdict against ``tolerance`` (relative,
    the calibration's cohesion tolerance)."""
    cohesion, friction = soil_strength(soil)
    rows = []
    for stress, group in _peaks(study, records).groupby("normal_stress_pa", sort=True):
        target = cohesion + stress * math.tan(friction)
        mean, low, high = t_interval(group["peak_pa"].to_numpy(), confidence)
        band = (target * (1 - tolerance), target * (1 + tolerance))
        if math.isnan(low):
            verdict = "unresolved"
        elif band[0] <= low and high <= band[1]:
            verdict = "within"
        elif high < band[0] or low > band[1]:
            verdict = "outside"
        else:
            verdict = "unresolved"
        rows.append(
            {
                "normal_stress_kpa": 1e-3 * stress,
                "seeds": len(group),
                "peak_mean_pa": mean,
                "peak_std_pa": float(group["peak_pa"].std(ddof=1)) if len(group) > 1 else math.nan,
                "peak_low_pa": low,
                "peak_high_pa": high,
                "target_pa": target,
                "error_relative": mean / target - 1.0,
                "verdict": verdict,
            }
        )
    return pd.DataFrame(rows)


def operating_line(study: OperatingStrengthStudy, records: pd.DataFrame, soil: Mapping[str, Any]) -> dict:
    """The Mohr-Coulomb line through every seed's peak at the study's stresses, with its
    standard errors, beside the target's c and phi (None where fewer than two stresses ran, or
    a standard error without a degree of freedom)."""
    peaks = _peaks(study, records)
    cohesion, friction = soil_strength(soil)
    line = {"target_cohesion_pa": cohesion, "target_friction_angle_deg": math.degrees(friction)}
    fitted = {
        "cohesion_pa": None,
        "cohesion_standard_error_pa": None,
        "friction_angle_deg": None,
        "friction_angle_standard_error_deg": None,
    }
    if peaks["normal_stress_pa"].nunique() >= 2:
        fit = fit_mohr_coulomb(peaks["normal_stress_pa"].to_numpy(), peaks["peak_pa"].to_numpy())
        values = (
            fit.cohesion,
            fit.cohesion_standard_error,
            fit.friction_angle_deg,
            fit.friction_angle_standard_error_deg,
        )
        # strict JSON: a standard error without a degree of freedom left is null, not NaN
        fitted = {key: (None if math.isnan(value) else float(value)) for key, value in zip(fitted, values)}
    return {**line, **fitted, "runs": len(peaks)}


def operating_strength_tables(
    study: OperatingStrengthStudy, records: pd.DataFrame, config: Mapping[str, Any]
) -> tuple[pd.DataFrame, dict]:
    """The strength table and the operating line of the config's soil and cohesion tolerance."""
    tolerance = float(config["calibrate"]["cohesion_tolerance"])
    return (
        strength_table(study, records, config["soil"], tolerance),
        operating_line(study, records, config["soil"]),
    )


def describe_line(line: Mapping[str, Any]) -> str:
    """The operating line in words, kPa and degrees."""
    if line["cohesion_pa"] is None:
        return f"no line yet ({line['runs']} runs)"

    def error(key: str, scale: float, digits: int) -> str:
        return "" if line[key] is None else f" +- {scale * line[key]:.{digits}f}"

    return (
        f"c = {1e-3 * line['cohesion_pa']:.2f}{error('cohesion_standard_error_pa', 1e-3, 2)} kPa, "
        f"phi = {line['friction_angle_deg']:.1f}{error('friction_angle_standard_error_deg', 1.0, 1)} deg "
        f"over {line['runs']} runs, against the target's {1e-3 * line['target_cohesion_pa']:.2f} kPa "
        f"and {line['target_friction_angle_deg']:.2f} deg"
    )
