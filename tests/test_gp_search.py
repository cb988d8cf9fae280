"""The Gaussian-process search (issue 29, point 3): its model, its choice of the next trial, and
the calibration it drives, with a synthetic soil in place of the DEM runs (as
tests/test_autocalibration.py does for the trust-region search)."""

import copy
import math

import numpy as np
import pytest
from test_autocalibration import Counting, MeasuredSoil, synthetic_soil

from dpnc.autocalibration import (
    GP_STOP_PROBABILITY,
    Goal,
    SearchSpace,
    TrialLog,
    TrialResult,
    _best_for_the_ensemble,
    _set_of,
    fitted_runs,
    packing_shift,
    projected_resolve_runs,
    residual_model,
    run_calibration,
    trial_result,
)
from dpnc.gp_search import (
    FAILED_CLEARANCE,
    SMALLEST_SPACING,
    Observations,
    ResidualModel,
    feasibility,
    initial_design,
    propose,
    resolved_within_goal,
    within_tolerance_probability,
)


def plane(points):
    """Residuals of a soil linear in its parameters, on target at (0.6, 0.3)."""
    points = np.atleast_2d(points)
    return np.column_stack([8.0 * (points[:, 0] - 0.6), 5.0 * (points[:, 1] - 0.3) + points[:, 0] - 0.6])


def test_the_model_reproduces_a_smooth_residual_and_knows_where_it_is_unsure():
    rng = np.random.default_rng(3)
    points = rng.random((12, 2))
    model = ResidualModel(Observations.of(points, plane(points), np.full((12, 2), 0.05)))
    queries = np.array([[0.5, 0.5], [0.2, 0.8], [0.6, 0.3]])
    mean, deviation = model.predict(queries)
    assert np.abs(mean - plane(queries)).max() < 0.3
    assert (deviation < 0.3).all()
    # far outside the trials (the cube's corner, none near it) the model is less sure
    _, far = model.predict(np.array([[1.0, 1.0]]))
    _, near = model.predict(points[:1])
    assert (far > near).all()


def test_four_trials_give_a_model_that_moves_with_both_parameters():
    # the four clean draft trials of the first search at quasi_static (2026-12-24, session 26;
    # validation/calibration/trials.csv): points of the unit cube (bond strength, contact
    # friction), residuals and their standard errors in tolerance units
    points = np.array([[0.4, 0.2], [0.0887, 0.5125], [0.3577, 0.4733], [0.6392, 0.8787]])
    residuals = np.array([[-8.1, 4.066], [-13.648, 5.699], [-4.917, 3.563], [4.346, 6.171]])
    errors = np.array([[2.237, 0.895], [1.842, 0.735], [2.953, 1.182], [3.576, 1.424]])
    model = ResidualModel(Observations.of(points, residuals, errors))
    (low_friction, high_friction), _ = model.predict(np.array([[0.5, 0.0], [0.5, 1.0]]))
    assert high_friction[1] - low_friction[1] > 1.0  # phi rises with the contact friction
    (weak, strong), _ = model.predict(np.array([[0.1, 0.5], [0.7, 0.5]]))
    assert strong[0] - weak[0] > 5.0  # c with the bond strength
    _, (near, far) = model.predict(np.array([[0.4, 0.2], [1.0, 0.0]]))
    assert (far > near).all()  # and it is less sure far from the trials


def test_the_next_trial_goes_where_the_goal_is_most_likely_and_clear_of_the_trials():
    rng = np.random.default_rng(5)
    points = rng.random((10, 2))
    model = ResidualModel(Observations.of(points, plane(points), np.full((10, 2), 0.05)))
    failed = np.array([[0.62, 0.32]])  # a failed trial right at the target
    point, probability = propose(model, points, failed, 2)
    assert np.abs(plane(point)).max() < 1.0  # within the goal
    assert probability > 0.5
    assert np.abs(points - point).max(axis=1).min() >= SMALLEST_SPACING
    assert np.abs(failed - point).max(axis=1).min() >= FAILED_CLEARANCE


def test_a_failed_trial_makes_its_neighbourhood_unlikely_to_run():
    failed = np.array([[0.9, 0.5], [0.9, 0.6]])
    clean = np.array([[0.2, 0.2]])
    tried = np.vstack([clean, failed])
    far, beside_failures, beside_clean = feasibility(
        np.array([[0.2, 0.9], [0.9, 0.55], [0.2, 0.2]]), tried, failed
    )
    assert far == pytest.approx(1.0, abs=1e-6) and beside_clean == pytest.approx(1.0, abs=1e-6)
    assert 1 / 3 < beside_failures < 0.5  # next to two failed trials, none clean
    assert feasibility(np.array([[0.9, 0.55]]), np.vstack([tried, [[0.9, 0.55]]]), failed)[0] > 0.5


def test_the_next_trial_keeps_away_from_where_trials_failed(monkeypatch):
    # the goal is a band along the second parameter; trials failed at its high end of the first
    # (as draft trials with the strongest bonds fail at the grouser stress): the next trial goes
    # where the band is as likely and nothing failed, where without the factor it goes beside them
    def band(points):
        points = np.atleast_2d(points)
        return np.column_stack(
            [6 * (points[:, 1] - 0.5) + 2.5 * (points[:, 0] - 0.95), 6 * (points[:, 1] - 0.5)]
        )

    points = np.random.default_rng(7).random((8, 2)) * [0.7, 1.0]
    failed = np.array([[0.9, 0.3], [0.9, 0.45], [0.9, 0.6], [1.0, 0.5]])
    tried = np.vstack([points, failed])
    model = ResidualModel(Observations.of(points, band(points), np.full((8, 2), 0.05)))
    point, probability = propose(model, tried, failed, 2)
    assert feasibility(point, tried, failed)[0] > 0.9 and probability > 0.5
    assert np.abs(band(point)).max() < 1.0
    monkeypatch.setattr("dpnc.gp_search.feasibility", lambda points, *_: np.ones(len(np.atleast_2d(points))))
    unaware, _ = propose(model, tried, failed, 2)
    assert feasibility(unaware, tried, failed)[0] < 0.6


def test_the_initial_design_starts_at_the_start_and_is_the_same_every_time():
    first = initial_design(2, 5, [0.25, 0.75])
    assert first.shape == (5, 2)
    assert first[0].tolist() == [0.25, 0.75]
    assert np.array_equal(first, initial_design(2, 5, [0.25, 0.75]))
    assert len({tuple(point) for point in first}) == 5


def test_probability_and_resolution_of_the_goal():
    mean = np.array([[0.0, 0.0], [0.9, 0.0], [3.0, 0.0]])
    deviation = np.array([[0.1, 0.1], [0.5, 0.1], [0.1, 0.1]])
    probability = within_tolerance_probability(mean, deviation)
    assert probability[0] > 0.99 and 0.3 < probability[1] < 0.7 and probability[2] < 1e-6
    assert resolved_within_goal(mean, deviation).tolist() == [True, False, False]


def test_observations_refuse_what_they_cannot_model():
    with pytest.raises(ValueError, match="do not match"):
        Observations.of([[0.1, 0.2]], [[1.0, 2.0], [3.0, 4.0]], [[0.1, 0.1]])
    with pytest.raises(ValueError, match="finite"):
        Observations.of([[0.1, 0.2]], [[np.nan, 2.0]], [[0.1, 0.1]])
    # a trial without standard errors takes the largest of the others'
    observations = Observations.of(
        [[0.1, 0.2], [0.3, 0.4]], [[1.0, 2.0], [3.0, 4.0]], [[0.2, np.nan], [0.1, 0.3]]
    )
    assert observations.errors[0, 1] == pytest.approx(0.3)


# the Gaussian-process calibration on a small budget, at standard fidelity
GP_CALIBRATE = dict(explore_trials=10, confirm_candidates=1, confirm_trials=4, search="gaussian_process")


@pytest.fixture
def gp_config(config):
    config["fidelity"] = "standard"
    config["calibrate"].update(GP_CALIBRATE)
    return config


def test_the_gaussian_process_calibration_meets_the_goal_within_its_budget(tmp_path, gp_config):
    evaluate = Counting()
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(gp_config))
    best = run_calibration(gp_config, evaluate, log)
    stages = [row["stage"] for row in log.rows]
    assert 5 <= stages.count("explore") <= 10  # the Sobol design first, then the model's choices
    assert 1 <= stages.count("confirm") <= 4
    assert best is not None and best["fidelity"] == "standard" and best["within_goal"]
    assert len(evaluate.calls) == len(log.rows)
    # it stops once its model gives a trial the goal: the confirm stage, starting from the
    # explore stage's model (draft is 15 % weaker), needs fewer trials than its budget
    model = residual_model(log, log.space, Goal.from_config(gp_config), "standard")
    points = np.array([log.space.unit(row) for row in log.rows if row["fidelity"] == "standard"])
    assert within_tolerance_probability(*model.predict(points)).max() >= GP_STOP_PROBABILITY or (
        stages.count("confirm") == 4
    )


def test_a_failed_trial_is_avoided_and_the_gaussian_process_search_goes_on(tmp_path, gp_config):
    evaluate = Counting(fail_at={2})
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(gp_config))
    best = run_calibration(gp_config, evaluate, log)
    failed = [log.space.unit(row) for row in log.rows if row["status"] == "failed"]
    later = [log.space.unit(row) for row in log.rows[5:]]  # chosen by the model
    assert len(failed) == 1 and best is not None and best["within_goal"]
    assert all(np.abs(point - failed[0]).max() >= FAILED_CLEARANCE for point in later)


class SharedPackingsOffset:
    """The synthetic soil of ``synthetic_soil`` measured as the DEM measures it on shared packings:
    a trial's own 8 runs (two packings) read phi 1 deg low and c 200 Pa low, the packings a resolve
    step adds read the soil itself, and a fit pools them (a mean over runs); the standard errors
    fall as one over the square root of the runs."""

    def __init__(self):
        self.calls = []

    def __call__(self, fidelity, values, extra_packings=0):
        self.calls.append((fidelity, dict(values), extra_packings))
        soil = synthetic_soil(fidelity, values)
        own, added = 8, 4 * extra_packings
        share = own / (own + added)
        return TrialResult(
            cohesion=soil.cohesion - 200.0 * share,
            friction_angle_deg=soil.friction_angle_deg - 1.0 * share,
            cohesion_standard_error=1200.0 / np.sqrt(own + added),
            friction_angle_standard_error_deg=1.6 / np.sqrt(own + added),
            peak_stresses=(1.0,) * (own + added),
            dem_runs=own + added,
            cpu_time_s=1.0,
        )


def test_a_set_the_resolve_stage_puts_outside_the_goal_sends_the_search_on_from_the_packings_offset(
    tmp_path, gp_config
):
    """The confirm stage finds a set on target on the packings every trial shares; the resolve
    stage's new packings show that the ensemble reads phi 1 deg higher, outside the goal. The
    search goes on with every trial shifted by that offset (within the confirm budget) and the
    set it then finds is resolved within the goal."""
    # direct_shear's four stresses, the four runs a packing of SharedPackingsOffset
    gp_config["calibrate"].update(confirm_trials=8, resolve_runs=400, normal_stresses_kpa=None)
    space, goal = SearchSpace.from_config(gp_config), Goal.from_config(gp_config)
    log = TrialLog.open(tmp_path / "trials.csv", space)
    best = run_calibration(gp_config, SharedPackingsOffset(), log)
    resolved_sets = {
        tuple(row[name] for name in space.names) for row in log.rows if row["stage"] == "resolve"
    }
    assert len(resolved_sets) >= 2
    first = next(row for row in log.rows if row["stage"] == "resolve")
    assert not goal.may_meet(
        trial_result(log.rows_of("standard", space.values(space.unit(first)), "resolve")[-1])
    )
    assert best["stage"] == "resolve" and best["resolved"] and best["within_goal"]
    assert packing_shift(log, space, goal, "standard") == pytest.approx(
        [200.0 / (0.05 * 4320.0), 1.0 / 0.5], rel=1e-6
    )


def test_with_its_confirm_budget_spent_a_rerun_with_a_larger_one_goes_on_from_the_offset(tmp_path, gp_config):
    """The confirm budget spent when the resolve stage rules the best set out: the calibration
    ends outside the goal; raising calibrate.confirm_trials and rerunning goes on from the table
    (no trial rerun), from the measured offset, to a set resolved within the goal."""
    gp_config["calibrate"].update(confirm_trials=1, resolve_runs=400, normal_stresses_kpa=None)
    space = SearchSpace.from_config(gp_config)
    log = TrialLog.open(tmp_path / "trials.csv", space)
    first = run_calibration(gp_config, SharedPackingsOffset(), log)
    assert first["stage"] == "resolve" and not first["within_goal"]
    ran = len(log.rows)
    gp_config["calibrate"]["confirm_trials"] = 8
    evaluate = SharedPackingsOffset()
    log = TrialLog.open(tmp_path / "trials.csv", space)
    best = run_calibration(gp_config, evaluate, log)
    assert len(log.rows) > ran and all(row["trial"] > ran for row in log.rows[ran:])
    assert len(evaluate.calls) == len(log.rows) - ran  # the recorded trials were read back
    assert best["stage"] == "resolve" and best["resolved"] and best["within_goal"]


def test_a_set_whose_verdict_would_not_stand_within_the_budget_sends_the_search_on(tmp_path, gp_config):
    """The trials' own packings read c 190 Pa (4.4 %) low, so the set the confirm stage finds on
    target sits near the goal's edge in the ensemble (c some 4 % high): its verdict would take
    more runs than calibrate.resolve_runs has left. Once its steps (which measure the packings'
    offset) show that (projected_resolve_runs), the stage leaves it, and the search goes on from
    the offset."""
    from dpnc.scenes.geometry import grouser_normal_stress

    stresses = [grouser_normal_stress(gp_config) / 1e3, 25.0, 50.0, 75.0, 100.0]
    gp_config["calibrate"].update(
        confirm_trials=8, resolve_runs=150, normal_stresses_kpa=[None, 25, 50, 75, 100]
    )
    space, goal = SearchSpace.from_config(gp_config), Goal.from_config(gp_config)
    log = TrialLog.open(tmp_path / "trials.csv", space)
    best = run_calibration(gp_config, MeasuredSoil(stresses, shared_bias_pa=-340.0), log)
    resolve = [row for row in log.rows if row["stage"] == "resolve"]
    sets = []
    for row in resolve:
        key = tuple(row[name] for name in space.names)
        if key not in sets:
            sets.append(key)
    first = [row for row in resolve if tuple(row[name] for name in space.names) == sets[0]]
    last = trial_result(first[-1])
    spent = fitted_runs(last) - 10
    assert goal.may_meet(last) and not goal.resolves(last)  # its verdict still open ...
    assert spent < 150  # ... with runs of its budget left, ...
    assert math.isinf(projected_resolve_runs(goal, last, 150 - spent))  # ... but not enough of them
    later = [row for row in log.rows if row["stage"] == "confirm" and row["trial"] > first[-1]["trial"]]
    assert later  # the search went on
    assert packing_shift(log, space, goal, "standard")[0] > 0.3  # from the offset: c reads higher
    assert tuple(best[name] for name in space.names) != sets[0]


def _ensemble_offset_study(config, stop_after=None):
    """The study's five stresses on a soil whose trials' own packings read 400 Pa high: each
    resolve step's new packings shift every trial's residuals (packing_shift), enough to re-rank
    them while a set is being resolved."""
    from dpnc.scenes.geometry import grouser_normal_stress

    stresses = [grouser_normal_stress(config) / 1e3, 25.0, 50.0, 75.0, 100.0]
    return MeasuredSoil(stresses, shared_bias_pa=400.0, stop_after=stop_after)


@pytest.fixture(scope="module")
def ensemble_offset_calibration(study_config, tmp_path_factory):
    """The Gaussian-process calibration of _ensemble_offset_study, run once: (its config, its
    table, its evaluate)."""
    config = copy.deepcopy(study_config)
    config["fidelity"] = "standard"
    config["calibrate"].update(GP_CALIBRATE, resolve_runs=400, normal_stresses_kpa=[None, 25, 50, 75, 100])
    evaluate = _ensemble_offset_study(config)
    log = TrialLog.open(
        tmp_path_factory.mktemp("ensemble_offset") / "trials.csv", SearchSpace.from_config(config)
    )
    best = run_calibration(config, evaluate, log)
    return config, log, evaluate, best


def test_every_resolve_step_is_on_the_set_best_for_the_ensemble_given_the_steps_before_it(
    tmp_path, ensemble_offset_calibration
):
    """The Gaussian-process calibration resolves one step at a time, on the set that the trials,
    shifted by the offset every step so far measured, rank best: a step that re-ranks them moves
    the stage to the set the evidence now favours (resolving each set to its verdict first took a
    step on a set the offset no longer favoured here)."""
    config, log, _, best = ensemble_offset_calibration
    space, goal = log.space, Goal.from_config(config)
    resolve_sets = []
    for index, row in enumerate(log.rows):
        if row["stage"] != "resolve":
            continue
        before = TrialLog(path=tmp_path / "before.csv", space=space, rows=log.rows[:index])
        ranked = _best_for_the_ensemble(
            before, space, goal, "standard", ("explore", "confirm"), config["calibrate"]["resolve_runs"]
        )
        assert ranked is not None and _set_of(space, ranked) == _set_of(space, row), row["trial"]
        resolve_sets.append(_set_of(space, row))
    assert len(set(resolve_sets)) >= 2  # the offset moved the stage on
    assert best["stage"] == "resolve" and best["resolved"] and best["within_goal"]


@pytest.mark.parametrize("after_first_step", [1, 2])
def test_a_calibration_cut_short_in_its_resolve_stage_resumes_on_the_same_path(
    tmp_path, ensemble_offset_calibration, after_first_step
):
    """A resolve step takes hours at the study's fidelity, so the calibration is cut short
    between steps and resumed from the table, perhaps on another machine: the resumed
    calibration takes the same steps on the same sets as one never cut, and runs only those it
    had not run (resolving each set to its verdict went on with the set being resolved
    uncut, but resumed on the set the table ranked best)."""
    config, whole, whole_evaluate, _ = ensemble_offset_calibration
    space = whole.space

    def path_of(log):
        return [(row["stage"], _set_of(space, row), row["dem_runs"]) for row in log.rows]

    cut = next(index for index, row in enumerate(whole.rows) if row["stage"] == "resolve") + after_first_step
    table = tmp_path / "trials.csv"
    with pytest.raises(KeyboardInterrupt):
        run_calibration(config, _ensemble_offset_study(config, stop_after=cut), TrialLog.open(table, space))
    resumed_evaluate = _ensemble_offset_study(config)
    resumed = TrialLog.open(table, space)
    run_calibration(config, resumed_evaluate, resumed)
    assert path_of(resumed) == path_of(whole)
    assert len(resumed_evaluate.calls) == len(whole_evaluate.calls) - cut
