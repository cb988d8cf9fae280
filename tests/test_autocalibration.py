"""The automatic calibration's search, with a synthetic soil in place of the DEM runs: it finds
a set within the goal within its budget, records every trial, resumes without redoing finished
trials, and carries on past a failed one."""

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dpnc.autocalibration import (
    FAILED_RESIDUAL,
    DirectShearTrials,
    Goal,
    RunTable,
    SearchSpace,
    TrialLog,
    TrialResult,
    calibrated_config,
    fitted_runs,
    open_trial_table,
    packing_shift,
    read_calibrated_set,
    residual_model,
    run_calibration,
    run_layout,
    trial_config,
    trial_result,
    trial_runs,
    trial_scene_digest,
    write_calibrated_set,
)
from dpnc.config import ConfigError, validate_config
from dpnc.runner import SceneFailed
from dpnc.scenes.direct_shear import direct_shear_packing_parameters
from dpnc.scenes.geometry import grouser_normal_stress
from dpnc.scenes.shared import SceneFidelity


def synthetic_soil(fidelity, values, scatter_pa=0.0):
    """c grows with the bond strength, phi with the contact friction; the draft soil is a little
    weaker than the standard one (as the real DEM is), with a packing scatter from the values."""
    weaker = 0.85 if fidelity == "draft" else 1.0
    cohesion = weaker * 330.0 * (values["bond_strength_kpa"] - 7.0)
    friction = 3.0 + 40.0 * values["contact_friction"] + 0.01 * values["bond_strength_kpa"]
    noise = np.random.default_rng(int(1e6 * sum(values.values())) % 2**32).normal(0.0, scatter_pa)
    return TrialResult(
        cohesion=cohesion + noise,
        friction_angle_deg=friction,
        cohesion_standard_error=max(scatter_pa, 1.0),
        friction_angle_standard_error_deg=0.1,
        peak_stresses=(1.0, 2.0),
        dem_runs=8,
        cpu_time_s=1.0,
    )


class Counting:
    def __init__(self, soil=synthetic_soil, fail_at=(), stop_after=None):
        self.calls, self.soil, self.fail_at, self.stop_after = [], soil, set(fail_at), stop_after

    def __call__(self, fidelity, values):
        if self.stop_after is not None and len(self.calls) >= self.stop_after:
            raise KeyboardInterrupt("the calibration was interrupted")
        self.calls.append((fidelity, dict(values)))
        if len(self.calls) in self.fail_at:
            return TrialResult(dem_runs=8, cpu_time_s=0.5, failure="normal_stress_drift")
        return self.soil(fidelity, values)


@pytest.fixture
def calibrate_config(config):
    config["fidelity"] = "standard"
    # the trust-region search, which these tests' expectations were written for (the default is
    # the Gaussian process since 2026-12-18; tests/test_gp_search.py has its own, and a test
    # parametrized by search sets it)
    config["calibrate"].update(
        explore_trials=12, confirm_candidates=2, confirm_trials=5, search="trust_region"
    )
    # direct_shear's four stresses: the synthetic Packings below measure four runs a packing
    config["calibrate"]["normal_stresses_kpa"] = None
    # no resolve stage (the default's 500 runs), which the tests of that stage set themselves
    config["calibrate"]["resolve_runs"] = 0
    return config


def test_the_search_meets_the_goal_within_its_budget(tmp_path, calibrate_config):
    evaluate = Counting()
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    best = run_calibration(calibrate_config, evaluate, log)
    stages = [row["stage"] for row in log.rows]
    assert stages.count("explore") <= 12
    assert stages.count("confirm") == 2
    assert stages.count("confirm") + stages.count("refine") <= 5
    assert {fidelity for fidelity, _ in evaluate.calls} == {"draft", "standard"}
    assert best is not None and best["fidelity"] == "standard" and best["within_goal"]
    assert abs(best["cohesion_error_relative"]) <= 0.05
    assert abs(best["friction_angle_error_deg"]) <= 0.5
    assert len(evaluate.calls) == len(log.rows)  # every DEM trial is in the table


def test_the_search_sees_through_the_packing_scatter(tmp_path, calibrate_config):
    # c scatters by 200 Pa (about 5 % of the target) from one set to the next
    noisy = Counting(lambda fidelity, values: synthetic_soil(fidelity, values, scatter_pa=200.0))
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    best = run_calibration(calibrate_config, noisy, log)
    assert best["within_goal"], log.table().to_string()


def test_every_trial_is_recorded_with_its_figures(tmp_path, calibrate_config):
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    run_calibration(calibrate_config, Counting(), log)
    table = TrialLog.open(tmp_path / "trials.csv", log.space).table()
    for column in (
        "bond_strength_kpa",
        "contact_friction",
        "cohesion_kpa",
        "friction_angle_deg",
        "cohesion_error_relative",
        "friction_angle_error_deg",
        "cohesion_standard_error_kpa",
        "friction_angle_standard_error_deg",
        "cpu_time_s",
        "dem_runs",
    ):
        assert table[column].notna().all(), column
    bounds = calibrate_config["calibrate"]["parameters"]
    assert table["bond_strength_kpa"].between(*bounds["bond_strength_kpa"]).all()
    assert table["contact_friction"].between(*bounds["contact_friction"]).all()


@pytest.mark.parametrize("search", ["trust_region", "gaussian_process"])
def test_an_interrupted_calibration_resumes_without_redoing_trials(tmp_path, calibrate_config, search):
    calibrate_config["calibrate"]["search"] = search
    space = SearchSpace.from_config(calibrate_config)
    whole = Counting()
    expected = run_calibration(calibrate_config, whole, TrialLog.open(tmp_path / "whole.csv", space))
    interrupted = Counting(stop_after=7)
    with pytest.raises(KeyboardInterrupt):
        run_calibration(calibrate_config, interrupted, TrialLog.open(tmp_path / "resumed.csv", space))
    resumed = Counting()
    best = run_calibration(calibrate_config, resumed, TrialLog.open(tmp_path / "resumed.csv", space))
    assert len(interrupted.calls) == 7
    assert len(resumed.calls) == len(whole.calls) - 7  # the 7 finished trials are not rerun
    assert resumed.calls == whole.calls[7:]
    assert best["trial"] == expected["trial"] and best["objective"] == pytest.approx(expected["objective"])


def test_a_failed_trial_is_recorded_and_the_search_goes_on(tmp_path, calibrate_config):
    evaluate = Counting(fail_at={2})
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    best = run_calibration(calibrate_config, evaluate, log)
    failed = [row for row in log.rows if row["status"] == "failed"]
    assert [row["failure"] for row in failed] == ["normal_stress_drift"]
    assert failed[0]["objective"] == pytest.approx(2 * FAILED_RESIDUAL**2)
    assert len(log.rows) > 2 and best is not None


def test_a_search_that_cannot_meet_the_goal_says_so(tmp_path, calibrate_config):
    def too_weak(fidelity, values):  # c never reaches the target
        return TrialResult(
            cohesion=100.0 * values["bond_strength_kpa"],
            friction_angle_deg=3.8,
            peak_stresses=(1.0,),
            dem_runs=8,
            cpu_time_s=1.0,
        )

    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    best = run_calibration(calibrate_config, Counting(too_weak), log)
    assert not best["within_goal"]
    # it pushed the bond strength to its upper bound, the strongest soil the bounds allow
    assert best["bond_strength_kpa"] == pytest.approx(
        calibrate_config["calibrate"]["parameters"]["bond_strength_kpa"][1]
    )
    document = write_calibrated_set(tmp_path / "calibrated.yaml", calibrate_config, best, log.space)
    assert read_calibrated_set(tmp_path / "calibrated.yaml") == document
    assert document["within_goal"] is False


def test_a_table_without_standard_errors_resumes(tmp_path, calibrate_config):
    """A table written before the standard errors were recorded is read back (nan for them)."""
    space = SearchSpace.from_config(calibrate_config)
    log = TrialLog.open(tmp_path / "trials.csv", space)
    run_calibration(calibrate_config, Counting(), log)
    old = log.table().drop(columns=["cohesion_standard_error_kpa", "friction_angle_standard_error_deg"])
    old.to_csv(tmp_path / "old.csv", index=False)
    resumed = Counting()
    best = run_calibration(calibrate_config, resumed, TrialLog.open(tmp_path / "old.csv", space))
    assert resumed.calls == [] and best["within_goal"]


@pytest.mark.parametrize(
    "cohesion_error, angle_error, runs",
    [
        (0.5 * 0.05 * 4320.0, 0.1, 8.0),  # c's standard error half its tolerance: as it is
        (0.05 * 4320.0, 0.1, 32.0),  # twice that: four times the runs
        (10.0, 0.5, 32.0),  # phi's standard error decides
    ],
)
def test_runs_to_resolve_the_goal(config, cohesion_error, angle_error, runs):
    goal = Goal.from_config(config)
    result = TrialResult(
        cohesion=4320.0,
        friction_angle_deg=3.76,
        cohesion_standard_error=cohesion_error,
        friction_angle_standard_error_deg=angle_error,
        dem_runs=8,
    )
    assert goal.runs_to_resolve(result) == pytest.approx(runs)
    assert np.isnan(goal.runs_to_resolve(TrialResult(dem_runs=8, failure="timeout")))


def test_the_calibrated_set_is_validated(config):
    with pytest.raises(ConfigError, match="dem_soil.contact_friction"):
        calibrated_config(config, {"contact_friction": 2.0})
    assert calibrated_config(config, {"bond_strength_kpa": 21.0})["dem_soil"]["bond_strength_kpa"] == 21.0


@pytest.mark.parametrize(
    "change, fragment",
    [
        ({"parameters": {"bond_strength_kpa": [30.0, 10.0]}}, "calibrate.parameters.bond_strength_kpa"),
        ({"parameters": {"contact_friction": [0.0, 3.0]}}, "outside dem_soil.contact_friction's range"),
        ({"parameters": {"poisson": [0.1, 0.3]}}, "calibrate.parameters"),
        ({"explore_fidelity": "quick"}, "calibrate.explore_fidelity"),
        ({"confirm_candidates": 5, "confirm_trials": 3}, "calibrate.confirm_trials"),
        ({"packing_seeds": []}, "calibrate.packing_seeds"),
        ({"packing_seeds": [1, 1]}, "calibrate.packing_seeds"),
        ({"normal_stresses_kpa": [None]}, "calibrate.normal_stresses_kpa"),
        ({"normal_stresses_kpa": [None, 0.0]}, "calibrate.normal_stresses_kpa[1]"),
    ],
)
def test_bad_calibrate_keys_are_named(config, change, fragment):
    config["calibrate"].update(change)
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    assert fragment in str(raised.value)


def test_finite_difference_steps_are_a_fixed_share_of_each_bound(tmp_path, calibrate_config):
    # scipy's own steps shrink with the distance to a zero bound (0.2 % of the friction range
    # here), far below the packing scatter; the search steps a fixed share of each width
    evaluate = Counting()
    run_calibration(
        calibrate_config,
        evaluate,
        TrialLog.open(tmp_path / "t.csv", SearchSpace.from_config(calibrate_config)),
    )
    (_, start), (_, first), (_, second) = evaluate.calls[:3]
    step = calibrate_config["calibrate"]["finite_difference_step"]
    bounds = calibrate_config["calibrate"]["parameters"]
    width = {name: high - low for name, (low, high) in bounds.items()}
    moved = [{name: abs(point[name] - start[name]) for name in bounds} for point in (first, second)]
    assert moved[0]["bond_strength_kpa"] == pytest.approx(step * width["bond_strength_kpa"])
    assert moved[0]["contact_friction"] == 0.0
    assert moved[1]["contact_friction"] == pytest.approx(step * width["contact_friction"])
    assert moved[1]["bond_strength_kpa"] == 0.0


class Packings:
    """The synthetic soil measured run by run, as the DEM is: four runs per packing (a trial's own
    two packings, and ``extra_packings`` more), each run's c scattering by ``run_scatter_pa``
    about the soil's; a trial's c is the mean over its runs and its standard error is estimated
    from their scatter (so that, as in the DEM, it is itself uncertain); ``own_error_factor``
    scales that estimate for a trial on its own packings (below 1: it looks finer than it is)."""

    def __init__(self, run_scatter_pa=800.0, own_packings=2, own_error_factor=1.0, stop_after=None):
        self.run_scatter_pa, self.own_packings, self.stop_after = run_scatter_pa, own_packings, stop_after
        self.own_error_factor = own_error_factor
        self.calls = []

    def __call__(self, fidelity, values, extra_packings=0):
        if self.stop_after is not None and len(self.calls) >= self.stop_after:
            raise KeyboardInterrupt("the calibration was interrupted")
        earlier = max(
            (extra for f, v, extra in self.calls if (f, v) == (fidelity, dict(values))),
            default=-self.own_packings,
        )
        self.calls.append((fidelity, dict(values), extra_packings))
        runs = 4 * (self.own_packings + extra_packings)
        soil = synthetic_soil(fidelity, values)
        seed = int(1e6 * sum(values.values())) % 2**32
        noise = np.array(
            [np.random.default_rng([seed, run]).normal(0.0, self.run_scatter_pa) for run in range(runs)]
        )
        return TrialResult(
            cohesion=soil.cohesion + float(noise.mean()),
            friction_angle_deg=soil.friction_angle_deg,
            cohesion_standard_error=float(noise.std(ddof=1) / np.sqrt(runs))
            * (self.own_error_factor if extra_packings == 0 else 1.0),
            friction_angle_standard_error_deg=0.4 / np.sqrt(runs),
            peak_stresses=(1.0,) * runs,
            dem_runs=4 * (extra_packings - max(earlier, 0)) if earlier >= 0 else runs,
            cpu_time_s=1.0,
        )


def test_no_resolve_stage_without_resolve_runs(tmp_path, calibrate_config):
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    evaluate = Packings()
    best = run_calibration(calibrate_config, evaluate, log)
    assert "resolve" not in {row["stage"] for row in log.rows}
    assert {extra for _, _, extra in evaluate.calls} == {0}
    # one trial on two packings (c +- about 280 Pa) cannot resolve half the 216 Pa tolerance
    assert not best["resolved"]


def _resolved_within(row, goal_config):
    goal = goal_config["calibrate"]
    return (
        row["cohesion_standard_error_kpa"]
        <= 0.5 * goal["cohesion_tolerance"] * goal_config["soil"]["cohesion_kpa"]
        and row["friction_angle_standard_error_deg"] <= 0.5 * goal["friction_angle_tolerance_deg"]
    )


def test_the_resolve_stage_adds_packings_until_the_verdict_stands(tmp_path, calibrate_config):
    calibrate_config["calibrate"]["resolve_runs"] = 400
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    evaluate = Packings()
    best = run_calibration(calibrate_config, evaluate, log)
    resolve = [row for row in log.rows if row["stage"] == "resolve"]
    assert resolve and best is resolve[-1]
    assert best["resolved"] and _resolved_within(best, calibrate_config)
    assert not any(row["resolved"] for row in resolve[:-1])  # it stops once resolved
    confirmed = [row for row in log.rows if row["stage"] in ("confirm", "refine")]
    set_of = lambda row: {name: row[name] for name in log.space.names}  # noqa: E731
    assert set_of(best) == set_of(min(confirmed, key=lambda row: row["objective"]))
    # the packings added ran once each: the DEM runs of the steps add up to the last one's extra
    assert sum(row["dem_runs"] for row in resolve) == 4 * evaluate.calls[-1][2]
    assert len(trial_result(best).peak_stresses) == 8 + 4 * evaluate.calls[-1][2]
    document = write_calibrated_set(tmp_path / "calibrated.yaml", calibrate_config, best, log.space)
    assert document["resolved"] is True and document["trial"] == best["trial"]


def test_a_resolve_step_that_adds_fewer_runs_than_planned_ends_the_stage(tmp_path, calibrate_config):
    # five stresses a packing planned, four measured (as when a packing's run drops out of the
    # fit): the step it would ask next is the one it has, so it stops instead of repeating it
    calibrate_config["calibrate"].update(resolve_runs=400, normal_stresses_kpa=[None, 25, 50, 75, 100])
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    evaluate = Packings()
    best = run_calibration(calibrate_config, evaluate, log)
    steps = [extra for _, _, extra in evaluate.calls if extra > 0]
    assert steps and len(steps) == len(set(steps)) and steps == sorted(steps)
    assert best["stage"] == "resolve"


def test_the_resolve_stage_keeps_within_its_runs(tmp_path, calibrate_config):
    calibrate_config["calibrate"]["resolve_runs"] = 10  # two packings more, far fewer than needed
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    best = run_calibration(calibrate_config, Packings(), log)
    assert sum(row["dem_runs"] for row in log.rows if row["stage"] == "resolve") == 8
    assert best["stage"] == "resolve" and not best["resolved"]
    assert len(trial_result(best).peak_stresses) == 16


def test_a_resolve_step_that_falls_short_is_followed_by_another(tmp_path, calibrate_config):
    calibrate_config["calibrate"]["resolve_runs"] = 400
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    evaluate = Packings(own_error_factor=0.6)  # the confirmed trial's scatter looks smaller
    best = run_calibration(calibrate_config, evaluate, log)
    steps = [extra for _, _, extra in evaluate.calls if extra > 0]
    assert len(steps) >= 2 and steps == sorted(steps)
    assert best["resolved"] and _resolved_within(best, calibrate_config)


@pytest.mark.parametrize("own_error_factor", [1.0, 0.6])
def test_an_interrupted_resolve_stage_resumes(tmp_path, calibrate_config, own_error_factor):
    """Interrupted before its first step, or (two steps) between them."""
    calibrate_config["calibrate"]["resolve_runs"] = 400
    space = SearchSpace.from_config(calibrate_config)
    whole = Packings(own_error_factor=own_error_factor)
    expected = run_calibration(calibrate_config, whole, TrialLog.open(tmp_path / "whole.csv", space))
    stop = max(index for index, call in enumerate(whole.calls) if call[2] > 0)  # before the last step
    interrupted = Packings(own_error_factor=own_error_factor, stop_after=stop)
    with pytest.raises(KeyboardInterrupt):
        run_calibration(calibrate_config, interrupted, TrialLog.open(tmp_path / "resumed.csv", space))
    resumed = Packings(own_error_factor=own_error_factor)
    best = run_calibration(calibrate_config, resumed, TrialLog.open(tmp_path / "resumed.csv", space))
    assert [call[2] for call in resumed.calls] == [whole.calls[-1][2]]
    assert best["trial"] == expected["trial"] and best["resolved"]


def test_a_set_without_standard_errors_gets_one_packing_more_first(tmp_path, calibrate_config):
    """A fit through two peaks has no standard errors: the first step adds one packing."""
    calibrate_config["calibrate"]["resolve_runs"] = 400
    packings = Packings()

    def without_errors_on_its_own(fidelity, values, extra_packings=0):
        result = packings(fidelity, values, extra_packings)
        if extra_packings:
            return result
        return TrialResult(
            cohesion=result.cohesion,
            friction_angle_deg=result.friction_angle_deg,
            peak_stresses=(1.0, 2.0),
            dem_runs=2,
            cpu_time_s=1.0,
        )

    best = run_calibration(
        calibrate_config,
        without_errors_on_its_own,
        TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config)),
    )
    steps = [extra for _, _, extra in packings.calls if extra > 0]
    assert steps[0] == 1 and len(steps) >= 2 and best["resolved"]


def test_a_shared_trial_table_resumes_from_its_own_configs_rows_and_keeps_the_others(
    tmp_path, calibrate_config
):
    """Issue 29, point 4: the tracked table gathers trials of several configs (machines); each
    row names its scene digest, commit and config, and a search replays only its own rows."""
    table = tmp_path / "trials.csv"
    provenance = {"commit": "abc123", "config": "c0ffee000000"}
    other = copy.deepcopy(calibrate_config)
    other["soil"]["cohesion_kpa"] *= 1.1  # another target: its trials measure another goal
    first = Counting()
    run_calibration(other, first, open_trial_table(other, table, provenance))
    recorded = pd.read_csv(table)
    assert set(recorded["commit"]) == {"abc123"} and set(recorded["config"]) == {"c0ffee000000"}
    assert recorded["scene_digest"].nunique() == 2  # explore at draft, confirm at standard

    ours = Counting()
    log = open_trial_table(calibrate_config, table, provenance)
    assert log.rows == [] and len(log.foreign) == len(recorded)  # none of the other's reused
    run_calibration(calibrate_config, ours, log)
    assert len(ours.calls) > 0
    both = pd.read_csv(table)
    assert len(both) == len(recorded) + len(ours.calls)  # the other config's rows are kept
    assert list(both["trial"]) == list(range(1, len(both) + 1))
    assert len(open_trial_table(calibrate_config, table).own_table()) == len(ours.calls)

    again = Counting()  # a rerun of either config finds every trial it needs in the table
    run_calibration(calibrate_config, again, open_trial_table(calibrate_config, table, provenance))
    run_calibration(other, again, open_trial_table(other, table, provenance))
    assert again.calls == []


def test_the_scene_digest_leaves_the_searched_parameters_out(calibrate_config):
    space = SearchSpace.from_config(calibrate_config)
    # the trials' packings consolidate with the config's consolidation friction (trial_config):
    # with it null, that is the config's contact friction, the search's start, and a table of
    # trials from another start consolidated other packings
    moved = copy.deepcopy(calibrate_config)
    moved["dem_soil"]["contact_friction"] *= 1.5
    assert trial_scene_digest(moved, space, "draft") != trial_scene_digest(calibrate_config, space, "draft")
    calibrate_config["dem_soil"]["consolidation_contact_friction"] = 0.01
    moved = copy.deepcopy(calibrate_config)
    for name in space.names:
        moved["dem_soil"][name] = moved["dem_soil"][name] * 1.01
    assert trial_scene_digest(moved, space, "draft") == trial_scene_digest(calibrate_config, space, "draft")
    assert trial_scene_digest(calibrate_config, space, "draft") != trial_scene_digest(
        calibrate_config, space, "standard"
    )
    moved["direct_shear"]["box_length_mm"] += 1.0
    assert trial_scene_digest(moved, space, "draft") != trial_scene_digest(calibrate_config, space, "draft")


def test_a_calibration_may_shear_at_stresses_of_its_own_the_vehicles_among_them(calibrate_config):
    """Issue 29, point 5: the set must hold at the grouser's 3.6 kPa too. By default a trial shears
    at direct_shear's stresses on each seed and its trials keep their digest; with
    calibrate.normal_stresses_kpa (null: the grouser scenes' stress) at those, and the digest
    moves, so that no trial of the other stresses is reused."""
    space = SearchSpace.from_config(calibrate_config)
    seeds = (
        calibrate_config["calibrate"].get("packing_seeds")
        or calibrate_config["direct_shear"]["packing_seeds"]
    )
    default = trial_runs(calibrate_config)
    assert default == [
        (float(s), int(seed))
        for s in calibrate_config["direct_shear"]["normal_stresses_kpa"]
        for seed in seeds
    ]
    assert trial_runs(calibrate_config, extra_packings=2)[-1] == (default[-1][0], max(seeds) + 2)
    digest = trial_scene_digest(calibrate_config, space, "draft")
    calibrate_config["calibrate"]["normal_stresses_kpa"] = None
    assert trial_scene_digest(calibrate_config, space, "draft") == digest
    calibrate_config["calibrate"]["normal_stresses_kpa"] = [None, 25, 100]
    validate_config(calibrate_config)
    vehicle_kpa = 1e-3 * grouser_normal_stress(calibrate_config)
    assert [sigma for sigma, _ in trial_runs(calibrate_config)][:: len(seeds)] == [
        pytest.approx(vehicle_kpa),
        25.0,
        100.0,
    ]
    assert trial_scene_digest(calibrate_config, space, "draft") != digest


def test_every_trial_shears_the_packings_of_the_configs_consolidation_friction(tmp_path, calibrate_config):
    """Common random numbers (issue 29, points 1 and 2): trials that search the contact friction
    consolidate with the config's, so they load the same packings; the calibrated set keeps
    that friction, so the study consolidates as its trials did."""
    base_friction = calibrate_config["dem_soil"]["contact_friction"]
    draft = SceneFidelity.from_preset(calibrate_config, "draft")
    packings = [
        direct_shear_packing_parameters(
            trial_config(calibrate_config, {"bond_strength_kpa": strength, "contact_friction": friction}),
            50,
            draft,
        )
        for strength, friction in ((12.0, 0.0), (30.0, 0.04))
    ]
    assert packings[0] == packings[1] and packings[0]["consolidation_friction"] == base_friction
    best = {"bond_strength_kpa": 30.0, "contact_friction": 0.04, "fidelity": "draft", "trial": 3}
    best.update(cohesion_kpa=4.3, friction_angle_deg=3.8, within_goal=True, resolved=False)
    document = write_calibrated_set(
        tmp_path / "set.yaml", calibrate_config, best, SearchSpace.from_config(calibrate_config)
    )
    assert document["dem_soil"]["consolidation_contact_friction"] == base_friction
    study = calibrated_config(calibrate_config, document["dem_soil"])
    assert direct_shear_packing_parameters(study, 50, draft) == packings[0]


def test_the_confirm_stage_may_start_from_a_probe_recorded_by_hand(tmp_path, calibrate_config):
    """A set recorded by hand at the explore fidelity (a "probe": benchmarks/
    calibration_sensitivity.py --record) informs the explore model without spending the explore
    budget, and the confirm stage starts from it where it is the most promising trial."""
    calibrate_config["calibrate"].update(search="gaussian_process", explore_trials=5, confirm_trials=1)
    space, goal = SearchSpace.from_config(calibrate_config), Goal.from_config(calibrate_config)
    log = TrialLog.open(tmp_path / "trials.csv", space)
    on_target = {"bond_strength_kpa": 22.4, "contact_friction": 0.0134}  # the synthetic draft soil's goal
    log.record("probe", "draft", on_target, synthetic_soil("draft", on_target), goal)
    evaluate = Counting()
    run_calibration(calibrate_config, evaluate, log)
    stages = [row["stage"] for row in log.rows]
    # the explore stage may stop early: its model gives the probe a high chance of the goal
    assert 1 <= stages.count("explore") <= 5 and stages.count("probe") == 1
    confirmed = [values for fidelity, values in evaluate.calls if fidelity == "standard"]
    assert confirmed == [on_target]


class FakeDirectShear:
    """dpnc.runner.run_scene for the calibration's scenes without YADE: a packing is a file, a
    direct shear a curve whose peak is c + sigma tan(phi) of the scene's bonds and stress."""

    def __init__(self):
        self.scenes = []

    def __call__(self, script, outputs, log_path, timeout_s, **_):
        import re

        text = Path(script).read_text()
        self.scenes.append(Path(script).name)
        Path(log_path).write_text("fake\n")
        if "packing.yade.gz" in outputs:
            Path(outputs["packing.yade.gz"]).write_bytes(b"packing")
            Path(outputs["summary.json"]).write_text("{}")
            return
        sigma = float(re.search(r"^NORMAL_STRESS = ([-+0-9.e]+)", text, re.M).group(1))
        bonds = float(re.search(r"^BOND_STRENGTH = ([-+0-9.e]+)", text, re.M).group(1))
        peak = 0.2 * bonds + 0.07 * sigma
        displacement = np.linspace(1e-5, 5e-3, 200)
        stress = peak * np.minimum(1.0, displacement / 1e-3)
        rows = "\n".join(f"{j:.9e},{tau:.9e}" for j, tau in zip(displacement, stress))
        Path(outputs["curve.csv"]).write_text("shear_displacement_m,shear_stress_pa\n" + rows + "\n")
        Path(outputs["summary.json"]).write_text('{"wall_time_s": 1.5}')


def test_a_trial_cut_short_resumes_run_by_run_from_the_run_table_on_another_machine(
    tmp_path, calibrate_config, monkeypatch
):
    """Every finished run's peak goes to the run table beside the trial table, so a trial (or a
    resolve step) on a machine without the first one's work folder reruns none of the runs the
    table holds (issue 29, point 4), and its c and phi are those the runs gave."""
    import dpnc.runner

    fake = FakeDirectShear()
    monkeypatch.setattr(dpnc.runner, "run_scene", fake)
    values = {"bond_strength_kpa": 20.0, "contact_friction": 0.01}
    runs = len(trial_runs(calibrate_config))
    first = DirectShearTrials(
        calibrate_config, tmp_path / "machine1", run_table=RunTable.open(tmp_path / "runs.csv")
    )
    whole = first("draft", values)
    assert whole.dem_runs == runs and len(pd.read_csv(tmp_path / "runs.csv")) == runs
    ran = len(fake.scenes)
    second = DirectShearTrials(
        calibrate_config, tmp_path / "machine2", run_table=RunTable.open(tmp_path / "runs.csv")
    )
    again = second("draft", values)
    assert len(fake.scenes) == ran and again.dem_runs == 0  # nothing ran on the second machine
    assert again.cohesion == pytest.approx(whole.cohesion) and again.friction_angle_deg == pytest.approx(
        whole.friction_angle_deg
    )
    more = second("draft", values, extra_packings=1)  # only the new packing's runs run
    seeds = (
        calibrate_config["calibrate"].get("packing_seeds")
        or calibrate_config["direct_shear"]["packing_seeds"]
    )
    assert more.dem_runs == runs // len(seeds)
    other = second("draft", {**values, "bond_strength_kpa": 25.0})  # another set runs in full
    assert other.dem_runs == runs and other.cohesion > whole.cohesion


@pytest.mark.parametrize("reason", ["killed", "yade_missing", "normal_stress_drift"])
def test_only_a_failure_of_the_scene_is_recorded_as_a_failed_trial(
    tmp_path, calibrate_config, monkeypatch, reason
):
    """A run stopped from outside (a cancelled job, a session's end) or a machine without YADE
    says nothing of the set: the calibration stops with the reason and records no trial, which
    would otherwise be a large residual that the search steers away from when it resumes. A
    failure of the scene itself (the servo losing its stress) is a result: a failed trial."""
    import dpnc.runner

    fake = FakeDirectShear()
    attempts = []

    def stopped_after_four_runs(script, outputs, log_path, timeout_s, **options):
        if "curve.csv" in outputs:
            attempts.append(script)
            if len(attempts) > 4:
                raise SceneFailed(reason, f"{script} was stopped")
        return fake(script, outputs, log_path, timeout_s, **options)

    monkeypatch.setattr(dpnc.runner, "run_scene", stopped_after_four_runs)
    runs = RunTable.open(tmp_path / "runs.csv")
    evaluate = DirectShearTrials(calibrate_config, tmp_path / "work", run_table=runs)
    space = SearchSpace.from_config(calibrate_config)
    log = TrialLog.open(tmp_path / "trials.csv", space)
    if reason == "normal_stress_drift":  # every trial fails so, and the search goes on to its budget
        assert run_calibration(calibrate_config, evaluate, log) is None
        assert len(log.rows) > 1 and {row["failure"] for row in log.rows} == {reason}
        return
    with pytest.raises(SceneFailed) as raised:
        run_calibration(calibrate_config, evaluate, log)
    assert raised.value.reason == reason
    # the trial's other runs are not started (Executor.map cancels what no worker has taken):
    # the failing run and at most the one the worker had already taken
    assert len(attempts) <= 4 + 2
    assert TrialLog.open(tmp_path / "trials.csv", space).rows == []
    assert len(pd.read_csv(tmp_path / "runs.csv")) == 4  # the finished runs stay for the resume


def test_the_search_models_the_trials_shifted_by_what_the_resolve_steps_measured(tmp_path, calibrate_config):
    """A resolve step pools packings beyond the shared ones, so its residual at its trial's
    point differs from the trial's by the shared packings' offsets: the model is of the trials
    (not of the steps, which would sit at their trials' points with other residuals), shifted
    by the offset the steps measured."""
    calibrate_config["calibrate"]["resolve_runs"] = 400
    space = SearchSpace.from_config(calibrate_config)
    goal = Goal.from_config(calibrate_config)
    log = TrialLog.open(tmp_path / "trials.csv", space)
    run_calibration(calibrate_config, Packings(), log)
    assert "resolve" in {row["stage"] for row in log.rows}
    without = TrialLog.open(tmp_path / "without.csv", space)
    for row in log.rows:
        if row["stage"] != "resolve":
            without.record(
                row["stage"], row["fidelity"], space.values(space.unit(row)), trial_result(row), goal
            )
    points = np.random.default_rng(1).random((5, 2))
    model = residual_model(log, space, goal, "standard")
    expected = residual_model(without, space, goal, "standard")
    shift = packing_shift(log, space, goal, "standard")
    assert abs(shift[0]) > 0.01 and np.all(packing_shift(without, space, goal, "standard") == 0.0)
    np.testing.assert_allclose(model.predict(points)[0], expected.predict(points)[0] + shift, atol=1e-9)


def test_a_trial_tells_of_its_runs_as_they_finish(tmp_path, calibrate_config, monkeypatch):
    """A quasi_static trial takes some 20 minutes and a resolve step hours: the calibration's log
    names each trial as it starts, with the runs the run table already holds, and each run
    that finishes, with its peak."""
    import dpnc.runner

    monkeypatch.setattr(dpnc.runner, "run_scene", FakeDirectShear())
    values = {"bond_strength_kpa": 20.0, "contact_friction": 0.01}
    runs = len(trial_runs(calibrate_config))
    lines = []
    trials = DirectShearTrials(
        calibrate_config, tmp_path, run_table=RunTable.open(tmp_path / "runs.csv"), progress=lines.append
    )
    trials("draft", values)
    assert lines[0].startswith("draft trial of bond_strength_kpa 20, contact_friction 0.01")
    assert f"{runs} runs, 0 of them in the run table" in lines[0]
    assert [line.split(" (")[0].strip() for line in lines[1:]] == [
        f"run {count} of {runs}" for count in range(1, runs + 1)
    ]
    assert all("peak" in line and "kPa, seed" in line for line in lines[1:])
    lines.clear()
    trials("draft", values, extra_packings=1)  # only the new packing's runs run
    added = runs // len(calibrate_config["direct_shear"]["packing_seeds"])
    assert f"{runs + added} runs, {runs} of them in the run table" in lines[0]
    assert len(lines) == 1 + added and lines[-1].strip().startswith(f"run {added} of {added}")


def test_a_set_outside_the_goal_is_not_resolved(tmp_path, calibrate_config):
    """The resolve stage buys a verdict's resolution with hundreds of runs at the study's
    fidelity: it runs for a best set that may be within the goal, not for one that two standard
    errors put outside it."""
    calibrate_config["calibrate"]["resolve_runs"] = 64

    def too_weak(fidelity, values, extra_packings=0):  # c never reaches the target
        return TrialResult(
            cohesion=100.0 * values["bond_strength_kpa"],
            friction_angle_deg=3.8,
            cohesion_standard_error=300.0,
            friction_angle_standard_error_deg=0.4,
            peak_stresses=(1.0,) * 8,
            dem_runs=8,
            cpu_time_s=1.0,
        )

    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    best = run_calibration(calibrate_config, too_weak, log)
    assert not best["within_goal"]
    assert "resolve" not in {row["stage"] for row in log.rows}


def test_a_set_outside_the_goal_is_found_out_early_in_the_resolve_stage(tmp_path, calibrate_config):
    """A set 1.5 deg off in phi looks as if it may be within the goal on its own 8 runs (phi's
    standard error is 0.71 deg there), and c's scatter would ask for some 220 runs to resolve a
    set on target.  The resolve stage doubles its runs at most a step and stops at the step whose
    two standard errors put phi outside the goal (at 20 runs; at 16 phi sits on the edge,
    1.5 - 2 x 0.5 = 0.5 deg off), instead of running the 220."""
    calibrate_config["calibrate"]["resolve_runs"] = 400
    target_phi = calibrate_config["soil"]["friction_angle_deg"]
    asked = []

    def off_in_phi(fidelity, values, extra_packings=0):
        asked.append(extra_packings)
        runs = 4 * (2 + extra_packings)
        return TrialResult(
            cohesion=1e3 * calibrate_config["soil"]["cohesion_kpa"],
            friction_angle_deg=target_phi + 1.5,
            cohesion_standard_error=1600.0 / np.sqrt(runs),
            friction_angle_standard_error_deg=2.0 / np.sqrt(runs),
            peak_stresses=(1.0,) * runs,
            dem_runs=runs,
            cpu_time_s=1.0,
        )

    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(calibrate_config))
    best = run_calibration(calibrate_config, off_in_phi, log)
    goal = Goal.from_config(calibrate_config)
    resolve = [row for row in log.rows if row["stage"] == "resolve"]
    assert [extra for extra in asked if extra] == [2, 3]  # 16, then 20 runs
    assert best is resolve[-1] and best["resolved"] and not best["within_goal"]  # resolved: outside
    assert not goal.may_meet(trial_result(best))
    assert goal.may_meet(trial_result(resolve[0]))  # 16 runs could not tell yet


def test_the_trial_table_report_reads_the_committed_table():
    """benchmarks/calibration_table.py on the tracked table: the packing offsets' share of the
    scatter per fidelity, and the model's prediction of every confirm trial from the others."""
    import subprocess
    import sys

    repo = Path(__file__).resolve().parents[1]
    result = subprocess.run(
        [sys.executable, str(repo / "benchmarks/calibration_table.py")],
        cwd=repo,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    shares = [
        float(line.split("(")[1].split("%")[0]) / 100
        for line in result.stdout.splitlines()
        if line.startswith(("draft", "quasi_static"))
    ]
    assert shares and all(0.0 < share < 1.0 for share in shares), result.stdout
    errors = result.stdout.split("root mean square error: c ")[1].split()
    assert np.isfinite(float(errors[0].rstrip(","))) and np.isfinite(float(errors[2])), result.stdout


@pytest.mark.parametrize(
    "cohesion, angle, resolved, runs",
    [
        # c 4 % low (0.8 of its tolerance) with a standard error of 2.5 % (0.5): its interval
        # reaches 9 %, so not resolved within; the 0.2 left takes (0.5 / 0.1)^2 = 25 times the runs
        (0.96 * 4320.0, 3.76, False, 8.0 * 25.0),
        # c 9 % low (1.8) with the same error: 1.8 - 2 x 0.5 = 0.8, not beyond the edge yet; out at
        # an error of 0.4, (0.5 / 0.4)^2 times the runs
        (0.91 * 4320.0, 3.76, False, 8.0 * 1.5625),
        (0.85 * 4320.0, 3.76, True, 8.0 * 0.25),  # 15 % low (3.0): outside at two standard errors
        (4320.0, 3.76 + 0.5, False, math.inf),  # phi on the goal's edge: no run count settles it
    ],
)
def test_a_verdict_is_resolved_where_it_stands_at_two_standard_errors(
    config, cohesion, angle, resolved, runs
):
    """Within the goal means |error| + 2 standard errors inside the tolerance, outside it one
    residual's |error| - 2 standard errors beyond it; a standard error of half the tolerance
    settles only an estimate on target."""
    goal = Goal.from_config(config)
    result = TrialResult(
        cohesion=cohesion,
        friction_angle_deg=angle,
        cohesion_standard_error=0.5 * 0.05 * 4320.0,  # half the tolerance: 0.5 in its units
        friction_angle_standard_error_deg=0.05,
        dem_runs=8,
    )
    assert goal.resolves(result) is resolved
    assert goal.runs_to_resolve(result) == pytest.approx(runs)


class MeasuredSoil:
    """The synthetic soil measured run by run at each stress and seed, as the DEM measures it:
    each run's peak is the soil's line plus its packing's offset (+300 Pa on an odd seed, -300 Pa
    on an even one: a trial's own two packings are not biased) and the trial's own noise
    (100 Pa), and ``shared_bias_pa`` on the trials' own packings; c, phi and their standard errors
    are the fitted line's.  ``with_layout`` False: a
    table that does not record the runs' stresses and seeds (the resolve stage adds every stress
    alike).  ``stop_after``: the calibration is interrupted at that call."""

    def __init__(
        self, normal_stresses_kpa, seeds=(1, 2), with_layout=True, shared_bias_pa=0.0, stop_after=None
    ):
        self.normal_stresses_kpa, self.seeds, self.with_layout = list(normal_stresses_kpa), seeds, with_layout
        self.shared_bias_pa, self.stop_after = shared_bias_pa, stop_after
        self.calls = []

    def __call__(self, fidelity, values, extra_packings=0):
        if self.stop_after is not None and len(self.calls) >= self.stop_after:
            raise KeyboardInterrupt("the calibration was interrupted")
        self.calls.append((fidelity, dict(values), extra_packings))
        counts = (
            extra_packings
            if isinstance(extra_packings, tuple)
            else (extra_packings,) * len(self.normal_stresses_kpa)
        )
        runs = [
            (1e3 * sigma, seed)
            for sigma, extra in zip(self.normal_stresses_kpa, counts, strict=True)
            for seed in (*self.seeds, *range(max(self.seeds) + 1, max(self.seeds) + 1 + extra))
        ]
        soil = synthetic_soil(fidelity, values)
        key = int(1e6 * sum(values.values())) % 2**32
        peaks = [
            soil.cohesion
            + sigma * math.tan(math.radians(soil.friction_angle_deg))
            + (300.0 if seed % 2 else -300.0)
            + (self.shared_bias_pa if seed in self.seeds else 0.0)
            + np.random.default_rng([key, round(sigma), seed]).normal(0.0, 100.0)
            for sigma, seed in runs
        ]
        result = TrialResult.of_runs(runs, peaks, dem_runs=len(runs), cpu_time_s=1.0)
        return (
            result if self.with_layout else dataclasses.replace(result, normal_stresses=(), packing_seeds=())
        )


def test_the_resolve_steps_add_runs_where_the_line_is_measured(tmp_path, calibrate_config):
    """c is the line's intercept: most of a resolve step's new runs go to the lowest stress, phi's
    to both ends (resolve_step_runs). On the same soil and the same confirmed set, the stage
    then reaches its verdict with fewer runs than adding every stress alike, and the steps'
    rows record where each run was."""
    stresses = [grouser_normal_stress(calibrate_config) / 1e3, 25.0, 50.0, 75.0, 100.0]
    calibrate_config["calibrate"].update(resolve_runs=1000, normal_stresses_kpa=[None, 25, 50, 75, 100])
    space, goal = SearchSpace.from_config(calibrate_config), Goal.from_config(calibrate_config)
    by_design = MeasuredSoil(stresses)
    best = run_calibration(calibrate_config, by_design, TrialLog.open(tmp_path / "design.csv", space))
    alike = MeasuredSoil(stresses, with_layout=False)
    old = run_calibration(calibrate_config, alike, TrialLog.open(tmp_path / "alike.csv", space))
    assert best["stage"] == old["stage"] == "resolve"
    assert {name: best[name] for name in space.names} == {name: old[name] for name in space.names}
    assert best["resolved"] and old["resolved"]
    assert goal.resolves(trial_result(best))
    design_runs, alike_runs = fitted_runs(trial_result(best)), fitted_runs(trial_result(old))
    assert design_runs < 0.7 * alike_runs, (design_runs, alike_runs)
    steps = [extra for _, _, extra in by_design.calls if extra != 0]
    assert steps and all(isinstance(step, tuple) for step in steps)
    added = np.array(steps[-1])
    assert added[0] > max(added[1:4]) and added[-1] >= max(added[1:4])
    layout = run_layout(trial_result(best))
    assert len(layout) == design_runs and sorted({seed for _, seed in layout})[:2] == [1, 2]
