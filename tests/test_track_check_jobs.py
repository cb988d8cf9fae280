"""A track check split into jobs (track_check.periods_per_job), run for real at smoke scale: each
job goes on from the state the one before saved, and the joined series is the run in one job's."""

from __future__ import annotations

import copy
import json
import math
import subprocess

import numpy as np
import pandas as pd
import pytest
from draft_scenes import run_in

from dpnc.runner import YADE_PYTHON, SceneFailed, scene_environment
from dpnc.scenes import render_scene
from dpnc.scenes.grouser_bed import track_check_bed_parameters
from dpnc.scenes.track_check import track_check_jobs, track_check_parameters
from dpnc.track_check import join_track_check_jobs, read_track_series

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(2)]

RATIO, SLIP = 1.4, 0.2  # the smoke config's one case: 7 shoes, 2 steady periods


@pytest.fixture(scope="module")
def runs(tmp_path_factory, tiny_config):
    """The smoke case in one job and in jobs of 4 periods, on one bed."""
    folder = tmp_path_factory.mktemp("track_jobs")
    config = copy.deepcopy(tiny_config)
    config["track_check"]["periods_per_job"] = 4
    bed = run_in(folder / "bed", "grouser_bed.py.j2", track_check_bed_parameters(config, RATIO, SLIP))
    bed_state = str(bed["bed.yade.gz"])
    whole = run_in(
        folder / "whole", "track_check.py.j2", track_check_parameters(config, RATIO, SLIP, bed_state)
    )
    jobs, state = [], None
    for job in range(len(track_check_jobs(config, RATIO))):
        parameters = track_check_parameters(config, RATIO, SLIP, bed_state, job=job, resume_state=state)
        jobs.append(run_in(folder / f"job{job}", "track_check.py.j2", parameters))
        state = str(jobs[-1]["state.yade.gz"])
    return config, folder, bed_state, whole, jobs


def test_the_jobs_cover_the_run_and_their_join_is_a_whole_run(runs):
    config, folder, _, whole, jobs = runs
    assert track_check_jobs(config, RATIO) == [(0, 4), (4, 8), (8, 9)]
    joined_summary = join_track_check_jobs(
        [job["series.csv"] for job in jobs],
        [job["summary.json"] for job in jobs],
        folder / "joined.csv",
        folder / "joined.json",
    )
    one, split = pd.read_csv(whole["series.csv"]), pd.read_csv(folder / "joined.csv")
    assert list(split.columns) == list(one.columns) and len(split) == len(one)
    assert split["period"].tolist() == one["period"].tolist()
    # each record where the run in one job took it, or a time step on (the resumed clock's last
    # digits differ): one step's travel of the track
    summary = json.loads(whole["summary.json"].read_text())
    step_travel = summary["track_speed_m_s"] * summary["timestep_s"]
    assert np.abs(split["phase_m"] - one["phase_m"]).max() <= 1.01 * step_travel
    # the joined run reads as a run in one job does (rows, periods, the summary's keys)
    series = read_track_series(folder / "joined.csv", folder / "joined.json")
    assert series.pitches_in_contact == 7
    assert joined_summary["jobs"] == 3 and joined_summary["curve_rows"] == len(one)
    assert joined_summary["settle_steps"] > 0
    # the first job is the whole run's first four periods to the last digit: saving the state
    # changes nothing
    first = split["period"] < 4
    pd.testing.assert_frame_equal(split[first], one[first])


def test_a_job_goes_on_from_the_state_the_one_before_saved(runs):
    _, _, _, whole, jobs = runs
    one = pd.read_csv(whole["series.csv"])
    second = pd.read_csv(jobs[1]["series.csv"])
    # the second job starts in period 4 where the first stopped, on the same track: its first
    # records are the whole run's to within 1e-3 of the traction (measured: 1e-6 N against a
    # mean of 0.032 N; a servo, a ramp or a shoe not restored is off by far more). The loaded
    # state is the saved one but for the order of its contacts, so the two runs then part as
    # two runs whose states differ in the last digits do.
    reference = one[one["period"] == 4]["traction_n"].to_numpy()
    resumed = second[second["period"] == 4]["traction_n"].to_numpy()
    scale = np.abs(one["traction_n"]).mean()
    assert np.abs(resumed[:4] - reference[:4]).max() < 1e-3 * scale
    assert second["iteration"].iloc[0] > pd.read_csv(jobs[0]["series.csv"])["iteration"].iloc[-1]


def test_a_job_refuses_the_state_of_another_place_in_the_run(runs, tmp_path):
    config, _, bed_state, _, jobs = runs
    parameters = track_check_parameters(
        config, RATIO, SLIP, bed_state, job=2, resume_state=str(jobs[0]["state.yade.gz"])
    )
    with pytest.raises(SceneFailed, match="is not the state of this run before period 8"):
        run_in(tmp_path / "wrong", "track_check.py.j2", parameters)
    assert not (tmp_path / "wrong" / "series.csv").exists()


# Loads a job's saved state with the next job's scene definitions (its main() not run) and
# prints the mean overlap of the discs under each shoe in contact, as an entering shoe asks it
# before the job's first step.
OVERLAPS_AFTER_LOAD = """
import json
from yade import O
{definitions}
O.load({state!r})
saved = json.loads(O.tags[RESUME_TAG])
print("OVERLAPS", json.dumps({{"radius_min_m": RADIUS_MIN,
                               "overlaps_m": [Shoe(blade, 0.0, plate).mean_plate_overlap()
                                              for blade, plate in saved["shoes"]]}}))
"""


def test_a_resumed_job_reads_the_discs_under_its_shoes_before_its_first_step(runs, tmp_path):
    """A resumed job's first entering plate takes out the discs it would overlap by more than
    the front shoe's discs overlap it: that overlap, read before the first step of a loaded
    state, was NaN (YADE's contact geometry until the next step), so nothing was taken out and
    the plate landed on them (a 1.7 times normal-stress jolt at quasi_static, 2026-12-24)."""
    config, _, bed_state, _, jobs = runs
    parameters = track_check_parameters(config, RATIO, SLIP, bed_state, job=1, resume_state="state")
    scene = render_scene("track_check.py.j2", parameters)
    definitions = scene[: scene.rindex("run_guarded(main)")]  # the scene less its last line
    script = tmp_path / "overlaps.py"
    state = str(jobs[0]["state.yade.gz"])
    script.write_text(OVERLAPS_AFTER_LOAD.format(definitions=definitions, state=state))
    done = subprocess.run(
        [YADE_PYTHON, str(script)],
        cwd=tmp_path,
        env=scene_environment(1),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    line = next(line for line in done.stdout.splitlines() if line.startswith("OVERLAPS"))
    read = json.loads(line.split(" ", 1)[1])
    overlaps = read["overlaps_m"]
    assert len(overlaps) == 7
    assert all(math.isfinite(overlap) for overlap in overlaps)
    # the shoes bear the load on the discs under them: they overlap them, by less than a radius
    assert sum(overlaps) > 0
    assert max(overlaps) < read["radius_min_m"]
