"""Track-check records: the DEM figures of one finished track-check case, kept in a tracked folder.

A track check at a slow preset takes longer than a session: at 0.0125 m/s the six cases of
config.yaml need about 15 CPU-hours (docs/track-check.md). ``snakemake -j2 track_check_records``
runs the cases of the config's fidelity that have no record yet and writes each one's record,
as soon as it finishes, to ``validation/track_check/runs/<fidelity>_lambda<l>_slip<i>.json``:
the case, the preset's knobs, the steady-cycle figures of :func:`dpnc.track_check.dem_statistics`,
the cost, the commit and the config (by digest, as the convergence records). Committed, the
records outlive the machine; the next one runs only the cases still missing. A record counts
for the config that makes the same scenes (its ``scene_digest``); how the run was split into
jobs (``track_check.periods_per_job``) changes nothing in it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pandas as pd

from dpnc.config import format_wildcard, soil_strength
from dpnc.curves import read_summary
from dpnc.provenance import json_digest
from dpnc.scenes.grouser_bed import track_check_bed_parameters
from dpnc.scenes.shared import LABEL_PARAMETERS, SceneFidelity
from dpnc.scenes.track_check import track_check_parameters
from dpnc.track_check import TrackSeries, dem_statistics

__all__ = [
    "TRACK_RECORDS_FOLDER",
    "record_name",
    "case_digest",
    "track_check_record",
    "missing_track_cases",
    "read_track_check_records",
]

TRACK_RECORDS_FOLDER = Path("validation/track_check")

# parameters that say where a scene reads and writes, or which part of the run a job slides:
# not what the case is
_NOT_THE_CASE = (
    "bed_state",
    "output_csv",
    "output_summary",
    "output_state",
    "first_period",
    "stop_period",
    "resume_state",
)


def record_name(fidelity: str, ratio: float, slip: float) -> str:
    """The record's file stem: ``<fidelity>_lambda<l>_slip<i>`` (as the case's result files)."""
    return f"{fidelity}_lambda{format_wildcard(ratio)}_slip{format_wildcard(slip)}"


def case_digest(config: Mapping[str, Any], ratio: float, slip: float) -> str:
    """12 hex digits of the SHA-256 of what makes the case at the config's fidelity: the bed's
    and the track's template parameters, paths, labels and the job split left out."""

    def case_only(parameters: Mapping[str, Any]) -> dict[str, Any]:
        return {
            key: value
            for key, value in parameters.items()
            if key not in _NOT_THE_CASE and key not in LABEL_PARAMETERS
        }

    whole_run = track_check_parameters(config, ratio, slip, "bed")
    return json_digest(
        {
            "bed": case_only(track_check_bed_parameters(config, ratio, slip)),
            "track": case_only(whole_run),
        }
    )


def track_check_record(
    series: TrackSeries,
    summary: Mapping[str, Any],
    config: Mapping[str, Any],
    cpu_time_s: float,
    commit: str,
    config_digest: str,
    date: str,
) -> dict[str, Any]:
    """The JSON record of a finished case: what it is, its DEM figures against the config's
    soil (the Coulomb limit), what it cost, where it came from."""
    fidelity = config["fidelity"]
    cohesion, friction_angle = soil_strength(config["soil"])
    return {
        "case": record_name(fidelity, series.ratio, series.slip),
        "fidelity": fidelity,
        "knobs": asdict(SceneFidelity.from_preset(config)),
        "scene_digest": case_digest(config, series.ratio, series.slip),
        "grouser_ratio": series.ratio,
        "slip": series.slip,
        "spacing_m": series.spacing,
        "grouser_height_m": series.grouser_height,
        "pitches_in_contact": series.pitches_in_contact,
        "contact_length_m": series.contact_length,
        "width_m": series.width,
        "normal_stress_pa": series.normal_stress,
        "track_speed_m_s": series.track_speed,
        "cohesion_pa": cohesion,
        "friction_angle_deg": math.degrees(friction_angle),
        "figures": dem_statistics(series, cohesion, friction_angle),
        "cost": {
            "cpu_time_s": float(cpu_time_s),
            "wall_time_s": float(summary["wall_time_s"]),
            "settle_steps": int(summary["settle_steps"]),
            "slide_steps": int(summary["slide_steps"]),
            "particles": int(summary["particles"]),
            "jobs": int(summary.get("jobs", 1)),
        },
        "commit": commit,
        "config": config_digest,
        "date": date,
    }


def missing_track_cases(config: Mapping[str, Any], folder: Path | str = TRACK_RECORDS_FOLDER) -> list[str]:
    """The config's track-check cases (as ``lambda<l>_slip<i>``) at its fidelity with no record
    in ``folder/runs`` of the scenes the config makes now, in the config's order."""
    runs = Path(folder) / "runs"
    missing = []
    for ratio in config["track_check"]["lambdas"]:
        for slip in config["track_check"]["slips"]:
            path = runs / f"{record_name(config['fidelity'], ratio, slip)}.json"
            if not path.is_file() or read_summary(path, {}).get("scene_digest") != case_digest(
                config, ratio, slip
            ):
                missing.append(f"lambda{format_wildcard(ratio)}_slip{format_wildcard(slip)}")
    return missing


def read_track_check_records(paths: Iterable[Path | str]) -> pd.DataFrame:
    """One row per record: the case, its fidelity and shear speed, the DEM figures, the CPU
    time, the commit; sorted by fidelity, lambda and slip."""
    rows = []
    for path in paths:
        document = read_summary(path, {})  # strict JSON: a NaN figure is refused naming its key
        rows.append(
            {
                "case": document["case"],
                "fidelity": document["fidelity"],
                "shear_speed_m_s": document["knobs"]["shear_speed_m_s"],
                "grouser_ratio": document["grouser_ratio"],
                "slip": document["slip"],
                "spacing_m": document["spacing_m"],
                "pitches_in_contact": document["pitches_in_contact"],
                **document["figures"],
                "cpu_time_s": document["cost"]["cpu_time_s"],
                "jobs": document["cost"]["jobs"],
                "commit": document["commit"],
                "scene_digest": document["scene_digest"],
            }
        )
    if not rows:
        return pd.DataFrame()
    return pd.DataFrame(rows).sort_values(["fidelity", "grouser_ratio", "slip"]).reset_index(drop=True)
