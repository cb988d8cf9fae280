"""The cost models of the DEM runs (dpnc/cost.py), on synthetic inputs: the work a scene's
parameters give, the measured ratios and which runs an estimate takes them from, the schedule
on a few cores, the block a run prints and the progress line per finished run."""

import copy
import json
import math
import subprocess
import sys

import pandas as pd
import pytest

from dpnc import cost
from dpnc.autocalibration import SearchSpace, trial_scene_digest
from dpnc.fidelity import read_benchmark
from dpnc.scenes.direct_shear import direct_shear_parameters, influence_range_parameters
from dpnc.scenes.estimates import PACKING_FRACTION
from dpnc.scenes.grouser_bed import grouser_bed_parameters, track_check_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters
from dpnc.scenes.shared import SceneFidelity, track_check_bed_length
from dpnc.scenes.track_check import track_check_parameters

DEPTH = 0.020


def _disc_area(parameters):
    low, high = parameters["radius_min_m"], parameters["radius_max_m"]
    return math.pi * (low**2 + low * high + high**2) / 3


def test_the_direct_shear_work_is_its_discs_times_its_steps(config):
    config["fidelity"] = "draft"
    parameters = direct_shear_parameters(config, 25.0)
    work = cost.work_from_parameters("direct_shear.py.j2", parameters, DEPTH)
    assert work.kind == "direct_shear"
    area = parameters["box_length_m"] * parameters["box_height_m"]
    assert work.particles == pytest.approx(PACKING_FRACTION * area / _disc_area(parameters))
    assert work.particles == pytest.approx(1180, rel=0.01)  # what the draft scenes report
    assert work.shear_time_s == pytest.approx(5e-3 / 0.2)
    assert work.timestep_s == pytest.approx(2.0e-6, rel=0.05)  # the draft summaries' 1.9-2.1 us
    assert work.settle_time_s == pytest.approx(cost.consolidation_time_s(25e3, 0.020))
    assert work.steps == pytest.approx((work.settle_time_s + work.shear_time_s) / work.timestep_s)
    assert work.work == pytest.approx(work.particles * work.steps)


def test_a_residual_speed_shortens_the_shear_by_its_schedule(config):
    """The cost model follows templates/partials/ramp.py.j2's schedule: 0.5 mm of ramp from rest
    to 0.0125 m/s (as long as 1 mm at that speed), on to 1.5 mm at it, the change to 0.05 m/s over
    0.5 mm at constant acceleration, 3 mm at 0.05 m/s; a residual speed equal to the shear speed
    changes nothing."""
    config["fidelity"] = "draft"
    slow = dict(direct_shear_parameters(config, 25.0), shear_speed_m_s=0.0125, shear_ramp_m=0.5e-3)
    one_speed = cost.work_from_parameters("direct_shear.py.j2", slow, DEPTH).shear_time_s
    assert one_speed == pytest.approx(5.5e-3 / 0.0125)
    tail = dict(slow, residual_shear_speed_m_s=0.05, residual_shear_from_m=1.5e-3)
    assert cost.work_from_parameters("direct_shear.py.j2", tail, DEPTH).shear_time_s == pytest.approx(
        2e-3 / 0.0125 + 2 * 0.5e-3 / 0.0625 + 3e-3 / 0.05
    )
    same = dict(tail, residual_shear_speed_m_s=0.0125)
    assert cost.work_from_parameters("direct_shear.py.j2", same, DEPTH).shear_time_s == pytest.approx(
        one_speed
    )


def test_a_ramp_a_slower_speed_and_long_double_cost_more(config):
    config["fidelity"] = "draft"
    base = cost.work_from_parameters("direct_shear.py.j2", direct_shear_parameters(config, 25.0), DEPTH)
    ramped = dict(direct_shear_parameters(config, 25.0), shear_ramp_m=0.5e-3)
    assert cost.work_from_parameters("direct_shear.py.j2", ramped, DEPTH).shear_time_s == pytest.approx(
        5.5e-3 / 0.2
    )
    slow = dict(direct_shear_parameters(config, 25.0), shear_speed_m_s=0.05)
    slow_work = cost.work_from_parameters("direct_shear.py.j2", slow, DEPTH)
    assert (
        slow_work.shear_time_s == pytest.approx(4 * base.shear_time_s) and slow_work.steps > 2.5 * base.steps
    )
    longdouble = cost.work_from_parameters(
        "direct_shear.py.j2", direct_shear_parameters(config, 25.0), DEPTH, "longdouble"
    )
    assert longdouble.work == pytest.approx(cost.LONGDOUBLE_FACTOR["direct_shear"] * base.work)


def test_consolidation_takes_longer_at_a_low_stress_and_in_a_deeper_box():
    assert cost.consolidation_time_s(3.6e3, 0.02) == pytest.approx(0.061, rel=0.05)  # draft, measured
    assert cost.consolidation_time_s(100e3, 0.02) == pytest.approx(0.015, rel=0.05)
    assert cost.consolidation_time_s(25e3, 0.01) == pytest.approx(0.5 * cost.consolidation_time_s(25e3, 0.02))


def test_each_template_has_its_kind(config):
    config["fidelity"] = "draft"
    influence = cost.work_from_parameters("direct_shear.py.j2", influence_range_parameters(config), DEPTH)
    assert influence.kind == "influence_range" and influence.particles == pytest.approx(6112, rel=0.01)
    bed = cost.work_from_parameters("grouser_bed.py.j2", grouser_bed_parameters(config), DEPTH)
    assert (
        bed.kind == "grouser_bed" and bed.shear_time_s == 0 and bed.particles == pytest.approx(1528, rel=0.01)
    )
    shear = cost.work_from_parameters(
        "grouser_shear.py.j2", grouser_shear_parameters(config, 1.4, "bed"), DEPTH
    )
    assert shear.kind == "grouser_shear" and shear.particles == pytest.approx(bed.particles)
    assert shear.settle_time_s == pytest.approx(cost.grouser_settle_time_s(1.4, 0.008))
    track_bed = cost.work_from_parameters(
        "grouser_bed.py.j2", track_check_bed_parameters(config, 0.4, 0.1), DEPTH
    )
    assert track_bed.kind == "track_bed"
    track = cost.work_from_parameters(
        "track_check.py.j2", track_check_parameters(config, 0.4, 0.1, "bed"), DEPTH
    )
    assert track.kind == "track_check" and track.particles == pytest.approx(track_bed.particles)
    parameters = track_check_parameters(config, 0.4, 0.1, "bed")
    assert cost.track_bed_length_m(parameters) == pytest.approx(track_check_bed_length(config, 0.4, 0.1))
    periods = parameters["pitches_in_contact"] + parameters["steady_periods"]
    assert track.shear_time_s == pytest.approx(periods * parameters["grouser_spacing_m"] * 0.1 / 0.2)
    with pytest.raises(ValueError, match="no cost model"):
        cost.work_from_parameters("report.html.j2", {}, DEPTH)


def test_the_recorded_runs_steps_are_the_models(config):
    """RECORDED_RUNS's steps of the docs' runs are what the model gives them today (regenerate
    them when the model changes)."""
    cases = {
        "paper, 50 kPa": ("direct_shear.py.j2", lambda c, f: direct_shear_parameters(c, 50.0, f), "paper"),
        "standard, lambda 1.4": (
            "grouser_shear.py.j2",
            lambda c, f: grouser_shear_parameters(c, 1.4, "b", f),
            "standard",
        ),
        "draft, lambda 0.4, slip 0.3": (
            "track_check.py.j2",
            lambda c, f: track_check_parameters(c, 0.4, 0.3, "b", f),
            "draft",
        ),
        "standard, lambda 0.62, slip 0.1": (
            "track_check.py.j2",
            lambda c, f: track_check_parameters(c, 0.62, 0.1, "b", f),
            "standard",
        ),
        "draft, 160 x 40 mm": ("direct_shear.py.j2", influence_range_parameters, "draft"),
    }
    recorded = {label: (particles, steps) for _, label, particles, steps, _, _ in cost.RECORDED_RUNS}
    for label, (template, parameters, preset) in cases.items():
        fidelity = SceneFidelity.from_preset(config, preset)
        work = cost.work_from_parameters(template, parameters(config, fidelity), DEPTH)
        particles, steps = recorded[label]
        assert work.particles == pytest.approx(particles, rel=0.01), label
        assert work.steps == pytest.approx(steps, rel=0.01), label


def test_the_recorded_ratios_are_near_one():
    """The model's first principles already give every recorded run within a factor of 2.5."""
    for run in cost.recorded_runs():
        assert 0.4 < run.ratio < 2.5, run.label


def _run(kind, work, cpu, source="this machine"):
    return cost.MeasuredRun(kind, work, cpu, source)


def test_a_ratio_is_the_measured_over_the_modelled_cpu_beyond_the_overhead():
    run = _run("direct_shear", 1e8, cost.OVERHEAD_CPU_S + 2 * cost.CPU_PER_PARTICLE_STEP_S * 1e8)
    assert run.ratio == pytest.approx(2.0)
    assert cost.modelled_cpu_s(1e8, run.ratio) == pytest.approx(run.cpu_s)
    assert _run("direct_shear", 1e12, 1.0).ratio == 0.05  # clamped


def test_the_nearest_measured_runs_of_the_kind_give_the_ratio():
    small = [_run("direct_shear", 1e6, cost.modelled_cpu_s(1e6, 0.5), "records")]
    large = [_run("direct_shear", 1e9, cost.modelled_cpu_s(1e9, 2.0), "records")]
    model = cost.CostModel(records=small + large)
    assert model.ratio("direct_shear", 2e6) == (pytest.approx(0.5, rel=0.3), "records")
    assert model.ratio("direct_shear", 5e8)[0] > model.ratio("direct_shear", 2e6)[0]
    assert model.ratio("track_check", 1e8) == (1.0, "model")  # no run of the kind


def test_this_machines_runs_come_first_and_set_its_speed_for_the_other_kinds():
    records = [
        _run("direct_shear", 1e8, cost.modelled_cpu_s(1e8, 1.0), "records"),
        _run("grouser_shear", 1e8, cost.modelled_cpu_s(1e8, 1.0), "records"),
    ]
    model = cost.CostModel(local=[_run("direct_shear", 1e8, cost.modelled_cpu_s(1e8, 2.0))], records=records)
    assert model.ratio("direct_shear", 1e8) == (pytest.approx(2.0), "this machine")
    assert model.machine_factor() == pytest.approx(2.0)
    assert model.ratio("grouser_shear", 1e8) == (pytest.approx(2.0), "records")
    work = cost.SceneWork("grouser_shear", 1000, 1e-6, 0.05, 0.05)
    assert model.cpu_s(work) == pytest.approx(cost.modelled_cpu_s(work.work, 2.0))


def test_the_benchmark_cpu_time_gets_half_of_the_interval_it_may_have_missed(tmp_path):
    assert cost.benchmark_cpu_s(10.0, 8.0) == 8.0  # sampled every 0.5 s
    assert cost.benchmark_cpu_s(100.0, 60.0) == 75.0  # up to 30 s missed
    assert cost.benchmark_cpu_s(100.0, 95.0) == 97.5
    assert cost.benchmark_cpu_s(20.0, math.nan) == 20.0  # none measured: the wall time
    path = tmp_path / "run_direct_shear.tsv"
    path.write_text("s\th:m:s\tmax_rss\tcpu_time\n100.0\t0:01:40\t50\t60.0\n")
    assert cost.read_benchmark_cpu_s(path) == 75.0
    assert cost.read_benchmark_cpu_s(tmp_path / "missing.tsv") is None


def test_a_records_cpu_time_is_the_jobs_own_where_its_log_has_it(tmp_path):
    """The records' reader takes the CPU time a job's log ends in (its own rusage) over the
    benchmark's 30 s samples, which read a 43 s grouser bed as 13 of its 38 CPU-s."""
    benchmark = tmp_path / "run_grouser_bed_r2_s4.tsv"
    benchmark.write_text("s\th:m:s\tmax_rss\tcpu_time\n42.76\t0:00:42\t328\t13.08\n")
    log = tmp_path / "run_grouser_bed_r2_s4.log"
    log.write_text("[bed] consolidated in 31000 steps\n")
    assert read_benchmark(benchmark) == (13.08, 42.76)
    assert read_benchmark(benchmark, log) == (13.08, 42.76)  # no cost line: the benchmark's
    cost.write_job_cost(log)
    logged = cost.read_job_cost(log)
    assert read_benchmark(benchmark, log) == (logged, 42.76)
    log.write_text("DPNC-COST cpu_time_s=38.294 wall_time_s=43.119\n")
    assert read_benchmark(benchmark, log) == (38.294, 42.76)
    assert read_benchmark(benchmark, tmp_path / "missing.log") == (13.08, 42.76)


def test_a_job_writes_its_cost_line_and_it_is_read_back(tmp_path):
    log = tmp_path / "run.log"
    log.write_text("100.0 % done\n")
    script = (
        "import sys, subprocess; from dpnc.cost import write_job_cost; "
        "subprocess.run([sys.executable, '-c', 'sum(range(3_000_000))']); "
        f"print(write_job_cost({str(log)!r}))"
    )
    printed = float(
        subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    )
    assert cost.read_job_cost(log) == pytest.approx(printed, abs=1e-3) and printed > 0.05
    assert "DPNC-COST cpu_time_s=" in log.read_text().splitlines()[-1]
    benchmark = tmp_path / "run.tsv"
    benchmark.write_text("s\tcpu_time\n50\t5\n")
    assert cost.measured_job_cpu_s(log, benchmark) == pytest.approx(printed, abs=1e-3)
    assert cost.measured_job_cpu_s(tmp_path / "none.log", benchmark) == cost.benchmark_cpu_s(50, 5)
    assert cost.read_job_cost(tmp_path / "none.log") is None


def _results(tmp_path, folder, name, summary, cpu=None, benchmark=(30.0, 20.0)):
    base = tmp_path / "results" / folder
    for sub in ("benchmarks", "logs", "dem"):
        (base / sub).mkdir(parents=True, exist_ok=True)
    (base / "benchmarks" / f"run_{name}.tsv").write_text(f"s\tcpu_time\n{benchmark[0]}\t{benchmark[1]}\n")
    (base / "dem" / f"{name}.json").write_text(json.dumps(summary))
    if cpu is not None:
        (base / "logs" / f"run_{name}.log").write_text(
            f"done\ncost.DPNC-COST\nDPNC-COST cpu_time_s={cpu} wall_time_s=1\n"
        )
    return base / "benchmarks" / f"run_{name}.tsv"


def test_this_machines_finished_runs_are_read_from_results(tmp_path):
    _results(
        tmp_path,
        "draft",
        "direct_shear_25kpa_seed1",
        {"particles": 1000, "steps": 20000, "consolidation_steps": 8000, "shear_steps": 12000},
        cpu=30.0,
    )
    _results(
        tmp_path,
        "draft",
        "grouser_shear_lambda0.4",
        {"particles": 1500, "insertion_steps": 20000, "settle_steps": 8000, "shear_steps": 27000},
    )
    _results(tmp_path, "draft", "collect_direct_shear", {"particles": 1})  # no DEM run
    runs = {run.kind: run for run in cost.local_runs(tmp_path / "results")}
    assert set(runs) == {"direct_shear", "grouser_shear"}
    assert runs["direct_shear"].cpu_s == 30.0 and runs["direct_shear"].work == 1000 * 20000
    assert runs["grouser_shear"].cpu_s == cost.benchmark_cpu_s(30.0, 20.0)  # no cost line: the benchmark
    assert runs["grouser_shear"].work == 1500 * 55000


def test_a_dag_jobs_work_is_the_model_s(tmp_path):
    benchmark = _results(
        tmp_path, "draft", "direct_shear_25kpa_seed1", {"particles": 1000, "steps": 20000}, cpu=30.0
    )
    work = cost.SceneWork("direct_shear", 500, 1e-6, 0.01, 0.01)
    [run] = cost.local_runs(tmp_path / "results", {str(benchmark): work})
    assert run.work == work.work


def test_the_tracked_convergence_records_are_measured_runs(study_config):
    runs = cost.convergence_records(study_config)
    kinds = {run.kind for run in runs}
    assert {"direct_shear", "grouser_shear", "grouser_bed"} <= kinds
    assert all(run.cpu_s > 0 and run.work > 1e6 for run in runs)
    assert all(0.3 < run.ratio < 3 for run in runs)


def test_a_record_from_a_slower_machine_is_brought_to_the_records_speed(tmp_path, study_config):
    """machine_cpu_factor divides a record's CPU and, unless bed_machine_cpu_factor says
    otherwise (its bed ran at another time), its bed's."""
    tracked = cost.REPOSITORY / "validation" / "convergence"
    name = "grouser_shear_lambda0.62_r2_j5_rec0.05_ramp0.5_v0.1_d0_s1"
    record = json.loads((tracked / "runs" / f"{name}.json").read_text())
    (tmp_path / "runs").mkdir()
    (tmp_path / "configs").mkdir()
    config_file = f"{record['config']}.yaml"
    (tmp_path / "configs" / config_file).write_text((tracked / "configs" / config_file).read_text())

    def measured(**factors):
        (tmp_path / "runs" / f"{name}.json").write_text(json.dumps({**record, **factors}))
        runs = {run.kind: run.cpu_s for run in cost.convergence_records(study_config, tmp_path)}
        return runs["grouser_shear"], runs["grouser_bed"]

    run_cpu, bed_cpu = measured()
    assert measured(machine_cpu_factor=2.0) == pytest.approx((run_cpu / 2, bed_cpu / 2))
    bed_apart = measured(machine_cpu_factor=2.0, bed_machine_cpu_factor=1.0)
    assert bed_apart == pytest.approx((run_cpu / 2, bed_cpu))


def _planned(key, cpu, deps=(), threads=1, kind="direct_shear"):
    run = cost.PlannedRun(key, str(key), "", kind, [cost.SceneWork(kind, 1, 1, 0, 0)], threads, set(deps))
    run.cpu_s = cpu
    return run


def test_the_schedule_keeps_the_dependencies_and_the_cores_busy():
    assert cost.schedule_wall_s([_planned(i, 10.0) for i in range(4)], 2) == 20.0
    assert cost.schedule_wall_s([_planned(i, 10.0) for i in range(4)], 1) == 40.0
    chain = [_planned("bed", 5.0), _planned("a", 10.0, ["bed"]), _planned("b", 10.0, ["bed"])]
    assert cost.schedule_wall_s(chain, 2) == 15.0
    assert cost.schedule_wall_s(chain, 8) == 15.0  # more cores do not shorten the chain
    # the longest first: 30 on one core, the 10s on the other
    assert cost.schedule_wall_s([_planned("long", 30.0)] + [_planned(i, 10.0) for i in range(3)], 2) == 30.0
    # a run of two threads holds both cores for half its CPU time
    assert cost.schedule_wall_s([_planned("calibrate", 40.0, threads=2), _planned("x", 10.0)], 2) == 30.0
    # a running run goes first with the CPU time it has left
    assert cost.schedule_wall_s([_planned("a", 10.0), _planned("b", 10.0)], 1, running={"b": 2.0}) == 12.0
    assert cost.schedule_wall_s([], 2) == 0.0


def test_the_study_runs_of_a_preset_leave_out_those_done(tmp_path, tiny_config):
    runs = cost.study_runs(tiny_config, "smoke", tmp_path)
    kinds = [run.kind for run in runs]
    # two lambdas on each of the two seeds' beds (tests/smoke.py)
    assert kinds.count("direct_shear") == 2 and kinds.count("grouser_shear") == 4
    assert kinds.count("grouser_bed") == 2 and kinds.count("influence_range") == 1
    # the track check in two jobs (track_check.periods_per_job 5 of 9 periods), a chain
    assert kinds.count("track_bed") == 1 and kinds.count("track_check") == 2
    by_key = {run.key: run for run in runs}
    assert by_key["grouser_shear_lambda0.4_seed2"].deps == {"grouser_bed_seed2"}
    first, second = by_key["track_check/lambda1.4_slip0.2_job0"], by_key["track_check/lambda1.4_slip0.2_job1"]
    assert first.deps == {"track_check/bed_lambda1.4_slip0.2"}
    assert second.deps == {"track_check/lambda1.4_slip0.2_job0"}
    # only the first settles the track; each slides its own periods (5 and 4 of the same slide)
    assert first.works[0].settle_time_s > 0 and second.works[0].settle_time_s == 0
    assert first.works[0].shear_time_s == pytest.approx(5 / 4 * second.works[0].shear_time_s)
    (tmp_path / "smoke" / "dem").mkdir(parents=True)
    (tmp_path / "smoke" / "dem" / "grouser_bed_seed1.json").write_text("{}")
    left = {run.key for run in cost.study_runs(tiny_config, "smoke", tmp_path)}
    assert "grouser_bed_seed1" not in left and "grouser_bed_seed2" in left


def test_the_calibration_runs_its_trial_budgets(config, tmp_path):
    config["calibrate"]["resolve_runs"] = 0  # the trials' budgets alone first; the resolve runs below
    settings = config["calibrate"]
    per_trial = len(settings["normal_stresses_kpa"]) * len(config["direct_shear"]["packing_seeds"])
    works = cost.calibration_works(config)
    assert len(works) == per_trial * (settings["explore_trials"] + settings["confirm_trials"])
    assert len(settings["normal_stresses_kpa"]) != len(config["direct_shear"]["normal_stresses_kpa"])
    assert {work.kind for work in works} == {"direct_shear"}
    # the trials of this config in the table are left out; another config's (a row of another
    # scene digest, as a shared table holds) are not
    space = SearchSpace.from_config(config)
    confirm = settings["confirm_fidelity"] or config["fidelity"]
    values = {name: config["dem_soil"][name] for name in space.names}
    rows = [
        {
            "trial": trial,
            "stage": stage,
            "fidelity": fidelity,
            **values,
            "dem_runs": 8,
            "scene_digest": digest,
        }
        for trial, stage, fidelity, digest in (
            (1, "explore", "draft", trial_scene_digest(config, space, "draft")),
            (2, "explore", "draft", trial_scene_digest(config, space, "draft")),
            (3, "confirm", confirm, trial_scene_digest(config, space, confirm)),
            (4, "explore", "draft", "0123456789ab"),
        )
    ]
    table = tmp_path / "trials.csv"
    pd.DataFrame(rows).to_csv(table, index=False)
    assert len(cost.calibration_works(config, table)) == len(works) - 3 * per_trial
    config["calibrate"]["resolve_runs"] = 3
    assert len(cost.calibration_works(config)) == len(works) + 3


def test_durations_read_back():
    for seconds, text in ((45, "45 s"), (228, "3.8 min"), (720, "12 min"), (12240, "3.4 h")):
        assert cost.format_cpu(seconds) == text
        assert cost.parse_cpu(text) == pytest.approx(seconds, rel=0.03)
    assert cost.format_wall(24000) == "6 h 40 min" and cost.format_wall(50) == "50 s"
    with pytest.raises(ValueError):
        cost.parse_cpu("soon")


def _study(tiny_config):
    model = cost.CostModel(records=cost.recorded_runs())
    runs = cost.study_runs(tiny_config, "smoke", "/nonexistent")
    for index, run in enumerate(runs):
        run.key = index
    keys = {run.label: run.key for run in runs}
    for run in runs:
        run.deps = {keys[dep] for dep in run.deps}
    runs[-1].group = "fidelity study"
    return cost.estimate(runs, model), model


def test_the_block_gives_the_runs_by_kind_their_cost_and_a_first_result(tiny_config):
    runs, model = _study(tiny_config)
    first = cost.cheapest_first_result(tiny_config, model, 2, "/nonexistent")
    assert first.command.startswith("snakemake -j2 without_fidelity_study --config fidelity=")
    block = cost.plan_block(runs, 2, {"render": 8, "analysis": 10}, first, done_before=3)
    lines = block.splitlines()
    assert lines[0].startswith("DEM runs of this run") and f"{len(runs)} to run, 3 done before" in lines[0]
    assert any(line.split()[:2] == ["direct", "shear"] and line.split()[2] == "2" for line in lines)
    assert any(line.strip().startswith("fidelity study: track check") for line in lines)
    total = next(line for line in lines if line.strip().startswith("total"))
    assert "with 2 runs at a time (2 cores)" in total
    estimated = cost.parse_cpu(" ".join(total.split()[2:4]))
    assert estimated == pytest.approx(sum(run.cpu_s for run in runs), rel=0.06)
    assert "18 other jobs" in block and "costs from: records" in block
    assert lines[-1].startswith("  cheapest first result: snakemake -j2 without_fidelity_study")
    assert cost.plan_block([], 2).endswith("0 to run")


def test_a_progress_line_per_finished_run_corrects_the_runs_left(tiny_config):
    runs, model = _study(tiny_config)
    progress = cost.StudyProgress(runs, copy.deepcopy(model), 2)
    estimates = {run.key: run.cpu_s for run in runs}
    first = runs[0]
    progress.start(first.key, when=1000.0)
    line = progress.finish(first.key, 2 * estimates[first.key], now=1000.0 + 2 * estimates[first.key])
    assert line.startswith(f"DEM progress: 1 of {len(runs)} runs done ({first.label}: ")
    assert "the finished runs took 2.00 x their estimates" in line and "finish about" in line
    left = sum(estimates[run.key] for run in runs[1:])
    assert f"about {cost.format_cpu(left)} left" not in line  # the direct shear left now costs more
    assert progress.finish(first.key, 1.0) is None  # once per run
    assert progress.finish("not a DEM run", 1.0) is None
    last = runs[-1]  # the track check's second job (tests/smoke.py: two jobs)
    assert f"({last.label}: failed)" in progress.finish(last.key, None, failed=True)
    assert last.label == "track_check/lambda1.4_slip0.2_job1"
