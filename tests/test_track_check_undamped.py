"""An undamped track check, run for real at smoke scale (docs/track-check.md, "A drag off the
track"): a viscous drag on the discs off the track keeps the free surface, and a run split into
jobs goes on with it as one job does."""

from __future__ import annotations

import copy
import json

import numpy as np
import pandas as pd
import pytest
from draft_scenes import run_in

from dpnc.scenes.grouser_bed import track_check_bed_parameters
from dpnc.scenes.track_check import track_check_jobs, track_check_parameters

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(3)]

RATIO, SLIP = 1.4, 0.2  # the smoke config's one case: 7 shoes, 2 steady periods, 422 discs


@pytest.fixture(scope="module")
def undamped(tmp_path_factory, tiny_config):
    """The smoke case sliding undamped at 0.025 m/s from a 0.5 mm ramp, in one job and in jobs
    of 4 periods, on one bed."""
    folder = tmp_path_factory.mktemp("track_undamped")
    config = copy.deepcopy(tiny_config)
    config["fidelity_presets"]["smoke"].update(
        shear_speed_m_s=0.025, shear_local_damping=0.0, shear_ramp_mm=0.5
    )
    config["track_check"].update(off_track_drag_time_ms=1.0, periods_per_job=4)
    bed = run_in(folder / "bed", "grouser_bed.py.j2", track_check_bed_parameters(config, RATIO, SLIP))
    bed_state = str(bed["bed.yade.gz"])
    whole = run_in(
        folder / "whole", "track_check.py.j2", track_check_parameters(config, RATIO, SLIP, bed_state)
    )
    jobs, state = [], None
    for job in range(2):  # the first two of three
        parameters = track_check_parameters(config, RATIO, SLIP, bed_state, job=job, resume_state=state)
        jobs.append(run_in(folder / f"job{job}", "track_check.py.j2", parameters))
        state = str(jobs[-1]["state.yade.gz"])
    return config, whole, jobs


def test_the_undamped_slide_keeps_its_free_surface(undamped):
    config, whole, _ = undamped
    summary = json.loads(whole["summary.json"].read_text())
    series = pd.read_csv(whole["series.csv"])
    # every period slid (without the drag, the same case fails by escaped_particles in period
    # 2: benchmarks/track_check_damping.py), within the ejection limit of the scene
    assert series["period"].max() == summary["periods"] - 1 == 8
    assert summary["ejected_discs"] <= 0.005 * summary["particles"]
    assert summary["off_track_drag_time_s"] == pytest.approx(1e-3)
    # the drag's force on the bed is in the series, one value a record, and not nothing (it
    # acts on the discs off the track, which move)
    assert (series["off_track_drag_n"] != 0.0).mean() > 0.9
    # the track held its load undamped: every checked record is within the scene's tolerance
    checked = series[series["shoe_entering"] == 0.0]
    assert len(checked) > 0.5 * len(series)
    assert (np.abs(checked["normal_stress_pa"] / summary["normal_stress_pa"] - 1.0) <= 0.05).all()
    assert track_check_jobs(config, RATIO) == [(0, 4), (4, 8), (8, 9)]


def test_a_resumed_job_goes_on_with_the_drag(undamped):
    _, whole, jobs = undamped
    one = pd.read_csv(whole["series.csv"])
    second = pd.read_csv(jobs[1]["series.csv"])
    summary = json.loads(jobs[1]["summary.json"].read_text())
    # the drag engine is among the saved engines: the second job slides its four periods within
    # the ejection limit (with the loaded drag's viscosity set to nothing, it fails by
    # escaped_particles in them, 3 discs: measured), and its first record is the whole run's,
    # the traction and the drag's force, within 1e-2 of their scale (measured 1.4e-3: the
    # state loads with its contacts in another order, and the rear shoe's lift at the period's
    # start, undamped, spreads that last-digit difference at once)
    assert summary["ejected_discs"] <= 0.005 * summary["particles"]
    assert second["period"].min() == 4 and second["period"].max() == 7
    for column in ("traction_n", "off_track_drag_n"):
        reference = one[one["period"] == 4][column].to_numpy()
        resumed = second[second["period"] == 4][column].to_numpy()
        scale = np.abs(one[column]).mean()
        assert abs(resumed[0] - reference[0]) < 1e-2 * scale, column
