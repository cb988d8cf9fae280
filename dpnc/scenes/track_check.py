"""The parameters of ``templates/track_check.py.j2`` (SI): a track segment at one lambda and
slip whose grousers enter one pitch apart, the DEM check of the dynamic traction (docs/model.md
section 5.4; docs/track-check.md)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from dpnc.config import format_wildcard
from dpnc.scenes.geometry import grouser_geometry, grouser_normal_stress
from dpnc.scenes.shared import (
    SceneFidelity,
    particle_parameters,
    scene_fidelity,
    track_blade_positions,
    track_pitches_in_contact,
    track_steady_periods,
)


def track_check_jobs(config: Mapping[str, Any], ratio: float) -> list[tuple[int, int]]:
    """The periods of each job of the track check at one lambda, as (first, stop) pairs: one
    job for the whole run, or with track_check.periods_per_job set, that many periods a job
    (the last takes what is left), each going on from the state the one before saved."""
    periods = track_pitches_in_contact(config, ratio) + track_steady_periods(config, ratio)
    per_job = config["track_check"]["periods_per_job"] or periods
    return [(first, min(first + per_job, periods)) for first in range(0, periods, per_job)]


def off_track_drag_time_s(config: Mapping[str, Any], fidelity: SceneFidelity) -> float | None:
    """The relaxation time (s) of the drag on the discs off the track: the fidelity's own, else
    track_check.off_track_drag_time_ms; None: no drag."""
    if fidelity.off_track_drag_time_s is not None:
        return fidelity.off_track_drag_time_s
    milliseconds = config["track_check"]["off_track_drag_time_ms"]
    return None if milliseconds is None else 1e-3 * float(milliseconds)


def track_check_parameters(
    config: Mapping[str, Any],
    ratio: float,
    slip: float,
    bed_state: str,
    fidelity: SceneFidelity | None = None,
    job: int | None = None,
    resume_state: str | None = None,
) -> dict[str, Any]:
    """Template parameters (SI) of the track check at one lambda and slip: the grousers of the
    grouser sweep's case at that lambda, sliding at the fidelity's shear speed (default: the
    config's preset), on the bed of :func:`dpnc.scenes.grouser_bed.track_check_bed_parameters`.

    ``job``: None for the whole run in one job; else the job's index in
    :func:`track_check_jobs`, which saves its state (``state.yade.gz``) for the next and, after
    the first, goes on from ``resume_state``, the state the one before saved."""
    fidelity = scene_fidelity(config, fidelity)
    jobs = track_check_jobs(config, ratio)
    if job is None:
        first, stop = 0, jobs[-1][1]
    elif not 0 <= job < len(jobs):
        raise ValueError(
            f"job {job!r} of the track check at lambda {ratio:g}: it has jobs 0 to {len(jobs) - 1}"
        )
    else:
        first, stop = jobs[job]
    if (resume_state is None) != (first == 0):
        raise ValueError(
            f"job {job!r} of the track check at lambda {ratio:g} starts at period {first}: "
            f"{'it needs' if first else 'it takes no'} resume_state (given {resume_state!r})"
        )
    geometry = grouser_geometry(config, ratio)
    check = config["track_check"]
    return {
        "description": f"track check at lambda {format_wildcard(ratio)}, slip "
        f"{format_wildcard(slip)}, fidelity {fidelity.name}",
        "bed_state": str(bed_state),
        "grouser_ratio": geometry.ratio,
        "grouser_height_m": geometry.height,
        "grouser_spacing_m": geometry.spacing,
        "grouser_thickness_m": geometry.thickness,
        "pitches_in_contact": track_pitches_in_contact(config, ratio),
        "steady_periods": track_steady_periods(config, ratio),
        "margin_pitches": int(check["margin_pitches"]),
        "slip": float(slip),
        "blade_positions_m": track_blade_positions(config, ratio, slip),
        "slip_speed_m_s": fidelity.shear_speed_m_s,
        "records_per_period": int(check["records_per_period"]),
        "off_track_drag_time_s": off_track_drag_time_s(config, fidelity),
        "first_period": first,
        "stop_period": stop,
        "resume_state": None if resume_state is None else str(resume_state),
        "output_state": None if job is None else "state.yade.gz",
        "normal_stress_pa": grouser_normal_stress(config),
        "normal_stress_tolerance": float(config["dem_run"]["normal_stress_tolerance"]),
        **particle_parameters(config, fidelity),
        "output_csv": "series.csv",
        "output_summary": "summary.json",
    }
