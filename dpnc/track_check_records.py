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

import copy
import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from dpnc.config import format_wildcard, soil_strength
from dpnc.convergence import RECORDS_FOLDER as CONVERGENCE_RECORDS_FOLDER
from dpnc.convergence import ConvergenceRun, record_matches
from dpnc.curves import read_summary
from dpnc.laws import wong_hump
from dpnc.provenance import json_digest
from dpnc.scenes.geometry import grouser_normal_stress
from dpnc.scenes.grouser_bed import track_check_bed_parameters
from dpnc.scenes.shared import LABEL_PARAMETERS, SceneFidelity
from dpnc.scenes.track_check import track_check_parameters
from dpnc.track_check import TrackSeries, dem_statistics
from dpnc.traction import dynamic_traction

__all__ = [
    "TRACK_RECORDS_FOLDER",
    "record_name",
    "case_digest",
    "track_check_record",
    "missing_track_cases",
    "read_track_check_records",
    "grouser_run_at_record_preset",
    "record_against_eq4",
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


def grouser_run_at_record_preset(
    document: Mapping[str, Any], packing_seed: int, shear_speed_m_s: float | None = None
) -> ConvergenceRun:
    """The convergence study's grouser run at a track-check record's lambda and preset (its
    discs, shear distance, records, ramp, speed and shear damping) on ``packing_seed``; at
    another shear speed if given."""
    knobs = document["knobs"]
    speed = float(knobs["shear_speed_m_s"]) if shear_speed_m_s is None else float(shear_speed_m_s)
    return ConvergenceRun(
        scene="grouser_shear",
        case=float(document["grouser_ratio"]),
        radius_scale=float(knobs["radius_scale"]),
        shear_distance_mm=round(1e3 * float(knobs["shear_distance_m"]), 9),
        record_interval_mm=round(1e3 * float(knobs["record_interval_m"]), 9),
        shear_ramp_mm=round(1e3 * float(knobs["shear_ramp_m"]), 9),
        shear_speed_m_s=speed,
        shear_local_damping=float(knobs["shear_local_damping"]),
        packing_seed=int(packing_seed),
    )


_EQ4_FIGURES = (
    "eq4_mean_n",
    "eq4_mean_se_n",
    "static_n",
    "static_se_n",
    "dem_over_eq4",
    "dem_over_eq4_se",
    "dem_fd_over_fs",
    "dem_fd_over_fs_se",
    "eq4_fd_over_fs",
    "eq4_fd_over_fs_se",
)
"""The figures :func:`record_against_eq4` gives beside the DEM's (NaN with no grouser record)."""


def _grouser_stem(document: Mapping[str, Any], speed: float) -> str:
    """The grouser run's record name at the record's preset and ``speed``, its seed left off."""
    return grouser_run_at_record_preset(document, 1, speed).name[: -len("_s1")]


def _grouser_figures(
    folder: Path, stem: str, document: Mapping[str, Any], speed: float, config: Mapping[str, Any]
) -> list[tuple[int, Mapping[str, Any]]]:
    """(seed, figures) of every finished record ``folder/<stem>_s<seed>.json`` that the config
    makes now (its scene digest), by seed."""
    found = []
    for path in folder.glob(f"{stem}_s*.json"):
        seed_text = path.stem[len(stem) + 2 :]
        if not seed_text.isdigit():
            continue
        if not record_matches(path, grouser_run_at_record_preset(document, int(seed_text), speed), config):
            continue
        grouser = read_summary(path, {})
        if not grouser["failure"]:
            found.append((int(seed_text), grouser["figures"]))
    return sorted(found, key=lambda item: item[0])


def _ratio_and_error(numerator: float, numerator_se: float, denominator: float, denominator_se: float):
    """numerator / denominator and its standard error from the two relative errors (first order,
    the two independent)."""
    if not denominator:
        return math.nan, math.nan
    ratio = numerator / denominator
    relative = math.hypot(numerator_se / numerator if numerator else math.nan, denominator_se / denominator)
    return ratio, abs(ratio) * relative


def record_against_eq4(
    document: Mapping[str, Any],
    config: Mapping[str, Any],
    convergence_folder: Path | str = CONVERGENCE_RECORDS_FOLDER,
    phases: int = 256,
    grouser_figures: list[tuple[int, Mapping[str, Any]]] | None = None,
) -> dict[str, Any]:
    """A track-check record beside eq. 4 from the grouser scene's convergence records at the
    record's lambda, preset and normal stress (issue 27, point 4), with their scatter.

    Every seed's record of that grouser run that the config makes now (its scene digest) and that
    finished gives Wong's hump law (tau_max, Kw = K_omega, Kr = tau_res / tau_max, the records'
    figures) and so eq. 4's period mean and the static traction Fs at the record's contact, slip
    and spacing.  The DEM mean's standard error is its period means' scatter over the square
    root of its steady periods (the periods taken as independent); eq. 4's and Fs's are the
    seeds' standard deviation over the square root of their count.  ``dem_over_eq4`` is DEM /
    eq. 4, ``dem_fd_over_fs`` the DEM mean over Fs, ``eq4_fd_over_fs`` eq. 4's mean over Fs
    (seed by seed, then averaged); each ``*_se`` is its standard error.

    Where the grouser scene has no record at the record's own shear speed, the slowest faster
    speed of ``convergence.shear_speeds_m_s`` that has one stands in (``grouser_speed_m_s`` says
    which): the convergence study's preset check holds such a rung within the seed scatter of
    the slower ones.  With none at all every figure is NaN and ``grouser_run`` names the run to
    make at the record's speed.

    ``grouser_figures`` ((seed, figures) pairs, the records' figure names) sets the grouser laws
    instead, for a track check whose grouser scene has no convergence record (a scene of a side
    config, e.g. at another normal stress: benchmarks/track_check_against_curves.py);
    ``grouser_run`` is then "given".
    """
    folder = Path(convergence_folder) / "runs"
    if not math.isclose(float(document["normal_stress_pa"]), grouser_normal_stress(config), rel_tol=1e-3):
        # a record at another normal stress (a side config's; 0.1 % apart is the same) matches
        # only grouser records there
        config = copy.deepcopy(dict(config))
        config["grouser"]["normal_stress_kpa"] = 1e-3 * float(document["normal_stress_pa"])
    own_speed = float(document["knobs"]["shear_speed_m_s"])
    faster = sorted(float(v) for v in config["convergence"]["shear_speeds_m_s"] if float(v) > own_speed)
    speed, stem, recorded = own_speed, _grouser_stem(document, own_speed), []
    if grouser_figures is not None:
        stem, recorded = "given", list(grouser_figures)
    for candidate in [own_speed, *faster] if grouser_figures is None else []:
        candidate_stem = _grouser_stem(document, candidate)
        found = _grouser_figures(folder, candidate_stem, document, candidate, config)
        if found:
            speed, stem, recorded = candidate, candidate_stem, found
            break
    means, statics, seeds = [], [], []
    for seed, figures in recorded:
        law = partial(
            wong_hump,
            tau_max=figures["tau_max_pa"],
            Kw=figures["k_omega_m"],
            Kr=figures["tau_res_pa"] / figures["tau_max_pa"],
        )
        traction = dynamic_traction(
            law,
            float(document["slip"]),
            float(document["contact_length_m"]),
            float(document["width_m"]),
            float(document["spacing_m"]),
            phases,
        )
        means.append(traction.mean)
        statics.append(traction.static)
        seeds.append(seed)
    dem = document["figures"]
    dem_mean = float(dem["dem_mean_n"])
    periods = int(dem["dem_steady_periods"])
    dem_se = float(dem["dem_period_mean_scatter_n"]) / math.sqrt(periods) if periods > 1 else math.nan
    row: dict[str, Any] = {
        "case": document["case"],
        "grouser_run": stem,
        "grouser_speed_m_s": speed,
        "grouser_seeds": seeds,
        "dem_mean_n": dem_mean,
        "dem_mean_se_n": dem_se,
    }
    if not seeds:
        return {**row, **dict.fromkeys(_EQ4_FIGURES, math.nan)}

    def mean_and_se(values: list[float]) -> tuple[float, float]:
        array = np.asarray(values, dtype=float)
        se = float(array.std(ddof=1) / math.sqrt(array.size)) if array.size > 1 else math.nan
        return float(array.mean()), se

    eq4_mean, eq4_se = mean_and_se(means)
    static, static_se = mean_and_se(statics)
    model_ratio, model_ratio_se = mean_and_se([m / s for m, s in zip(means, statics)])
    dem_over_eq4, dem_over_eq4_se = _ratio_and_error(dem_mean, dem_se, eq4_mean, eq4_se)
    dem_fd_fs, dem_fd_fs_se = _ratio_and_error(dem_mean, dem_se, static, static_se)
    return {
        **row,
        "eq4_mean_n": eq4_mean,
        "eq4_mean_se_n": eq4_se,
        "static_n": static,
        "static_se_n": static_se,
        "dem_over_eq4": dem_over_eq4,
        "dem_over_eq4_se": dem_over_eq4_se,
        "dem_fd_over_fs": dem_fd_fs,
        "dem_fd_over_fs_se": dem_fd_fs_se,
        "eq4_fd_over_fs": model_ratio,
        "eq4_fd_over_fs_se": model_ratio_se,
    }
