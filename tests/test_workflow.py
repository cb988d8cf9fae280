"""The whole workflow on the smoke-scale config (tests/smoke.py): real YADE runs of every scene
through to the report. The track check's period and Coulomb limit at draft are a validation
(validation/test_track_check_draft.py)."""

import copy
import json
import time

import pandas as pd
import pytest
import yaml
from snakemake_output import assert_dem_runs_recorded, block_estimate, cost_block, job_counts, run_snakemake

from dpnc.cost import read_job_cost

pytestmark = [pytest.mark.dem, pytest.mark.workflow, pytest.mark.wall_minutes(6)]
# The tiny study's DEM runs: 2 direct shear, 2 grouser beds (one per packing seed) with 2 lambdas
# on each, the influence range, a track-check bed and its run in two jobs, and 10 of the fidelity study.
DEM_RUNS = 2 + 2 + 2 * 2 + 1 + 3 + 10


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory, tiny_config):
    workdir = tmp_path_factory.mktemp("tiny_study")
    (workdir / "config.yaml").write_text(yaml.safe_dump(tiny_config))
    start = time.monotonic()
    result = run_snakemake(workdir, "-j2", "all")
    result.wall_time_s = time.monotonic() - start
    return workdir, tiny_config, result


def test_the_tiny_study_runs(tiny_study):
    _, _, result = tiny_study
    assert result.returncode == 0, result.stderr[-3000:]


def test_calibration_check_is_written(tiny_study):
    workdir, config, _ = tiny_study
    check = json.loads((workdir / "results/smoke/calibration/mohr_coulomb.json").read_text())
    assert check["normal_stresses_kpa"] == [25.0, 75.0]
    assert all(peak > 0 for peak in check["peak_stresses_kpa"])
    assert check["target_cohesion_kpa"] == config["soil"]["cohesion_kpa"]
    assert (workdir / "results/smoke/figures/fig05_direct_shear_envelope.png").stat().st_size > 10_000


def test_every_run_has_a_log_and_a_benchmark(tiny_study):
    workdir, _, _ = tiny_study
    assert_dem_runs_recorded(
        workdir / "results/smoke", ["run_direct_shear_25kpa_seed1", "run_direct_shear_75kpa_seed1"]
    )


@pytest.mark.parametrize(
    "kind, curves",
    [
        ("direct_shear", {"direct_shear_25kpa_seed1", "direct_shear_75kpa_seed1"}),
        (
            "grouser_shear",
            {f"grouser_shear_lambda{ratio}_seed{seed}" for ratio in ("0.4", "1.4") for seed in (1, 2)},
        ),
    ],
)
def test_laws_are_fitted_to_every_curve(tiny_study, kind, curves):
    workdir, _, _ = tiny_study
    fits = pd.read_csv(workdir / f"results/smoke/fits/{kind}_fits.csv")
    assert set(fits["curve"]) == curves
    assert set(fits["law"]) == {"janosi_hanamoto", "wong_peak", "wong_hump", "magic_formula"}
    # what each scene was travels from its summary into the table (issue 30, point 3)
    assert set(fits["fidelity"]) == {"smoke"}
    assert set(fits["packing_seed"]) == ({1} if kind == "direct_shear" else {1, 2})
    if kind == "direct_shear":
        assert sorted(set(fits["target_normal_stress_pa"])) == [25e3, 75e3]
    else:
        assert sorted(set(fits["grouser_ratio"])) == [0.4, 1.4]
        assert (fits["grouser_height_m"] > 0).all()
        assert fits["grouser_height_m"].to_numpy() == pytest.approx(
            fits["grouser_ratio"].to_numpy() * fits["grouser_spacing_m"].to_numpy()
        )


def test_grouser_trend_and_traction_per_lambda(tiny_study):
    workdir, config, _ = tiny_study
    trend = pd.read_csv(workdir / "results/smoke/fits/grouser_trend.csv")
    assert sorted(zip(trend["grouser_ratio"], trend["packing_seed"])) == [
        (0.4, 1),
        (0.4, 2),
        (1.4, 1),
        (1.4, 2),
    ]
    assert (trend["tau_max_pa"] >= trend["tau_res_pa"]).all()  # Kr <= 1
    assert (trend["k_omega_m"] > 0).all()
    # per lambda: the mean over the two seeds' beds, inside its interval
    intervals = pd.read_csv(workdir / "results/smoke/fits/grouser_trend_intervals.csv")
    assert list(intervals["grouser_ratio"]) == [0.4, 1.4] and set(intervals["seeds"]) == {2}
    for row in intervals.itertuples():
        seeds = trend[trend["grouser_ratio"] == row.grouser_ratio]["tau_max_pa"]
        assert row.tau_max_pa_mean == pytest.approx(seeds.mean())
        assert row.tau_max_pa_low <= seeds.min() and seeds.max() <= row.tau_max_pa_high
    traction = pd.read_csv(workdir / "results/smoke/traction/traction.csv")
    assert len(traction) == 2 * 2 * len(config["traction"]["slips"])  # lambdas x seeds x slips
    assert (traction["static_n"] >= 0).all() and (traction["mean_n"] >= 0).all()
    traction_intervals = pd.read_csv(workdir / "results/smoke/traction/traction_intervals.csv")
    assert len(traction_intervals) == 2 * len(config["traction"]["slips"])
    assert (traction_intervals["mean_n_low"] <= traction_intervals["mean_n_mean"]).all()
    recommendation = json.loads((workdir / "results/smoke/traction/recommendation.json").read_text())
    assert recommendation["vehicle"] == config["vehicle"]["name"]
    assert recommendation["seeds"] == [1, 2] and recommendation["verdict"]
    if recommendation["recommended"] is None:  # named only where the intervals separate
        assert recommendation["indistinguishable"] or recommendation["best"] is None
    assert (workdir / "results/smoke/report/index.html").stat().st_size > 10_000


def test_the_track_check_compares_each_case_with_eq_4(tiny_study):
    """The track check's table has a row per case with the DEM's steady-cycle statistics (their
    period and Coulomb limit are checked at draft: validation/test_track_check_draft.py) beside
    eq. 4's, its figure and its section of the report."""
    workdir, config, _ = tiny_study
    table = pd.read_csv(workdir / "results/smoke/track_check/track_check.csv")
    assert len(table) == len(config["track_check"]["lambdas"]) * len(config["track_check"]["slips"])
    for row in table.to_dict(orient="records"):
        assert row["dem_mean_n"] > 0 and 0 < row["dem_cycle_max_n"] <= row["dem_max_n"]
        assert row["coulomb_limit_n"] > 0 and 0 <= row["dem_periodicity_p"] <= 1
        assert row["model_mean_n"] > 0 and row["static_n"] > 0
    # the case ran in two jobs, joined into one run's series; the state they handed on is gone
    cases = workdir / "results/smoke/dem/track_check"
    summary = json.loads((cases / "lambda1.4_slip0.2.json").read_text())
    assert summary["jobs"] == 2 and summary["first_period"] == 0 and summary["stop_period"] == 9
    assert (cases / "lambda1.4_slip0.2_job1.json").is_file() and not list(cases.glob("*_job*.yade.gz"))
    assert (workdir / "results/smoke/figures/track_check_dem_and_model.png").stat().st_size > 10_000
    assert (
        "DEM check of the dynamic traction model" in (workdir / "results/smoke/report/index.html").read_text()
    )


def test_the_track_check_records_each_case_once_in_the_tracked_folder(tiny_study):
    """snakemake track_check_records on the finished study records its case without a DEM job:
    the figures of its joined series, the CPU of its bed and both jobs, the commit; then the
    case is no longer missing, and a second call runs nothing."""
    from dpnc.track_check import read_track_series
    from dpnc.track_check_records import missing_track_cases

    workdir, config, _ = tiny_study
    folder = workdir / "validation/track_check"
    assert missing_track_cases(config, folder) == ["lambda1.4_slip0.2"]
    result = run_snakemake(workdir, "-j1", "track_check_records", timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "rule run_track" not in result.stderr  # the case's DEM had run
    record = json.loads((folder / "runs/smoke_lambda1.4_slip0.2.json").read_text())
    cases = workdir / "results/smoke/dem/track_check"
    series = read_track_series(cases / "lambda1.4_slip0.2.csv", cases / "lambda1.4_slip0.2.json")
    assert record["figures"]["dem_mean_n"] == pytest.approx(series.steady["traction_n"].mean(), rel=1e-12)
    logs = [read_job_cost(log) for log in (workdir / "results/smoke/logs").glob("run_track_*.log")]
    assert len(logs) == 3 and record["cost"]["cpu_time_s"] == pytest.approx(sum(logs))
    assert record["cost"]["jobs"] == 2 and record["commit"] and (folder / "configs").is_dir()
    assert missing_track_cases(config, folder) == []
    # a second call runs no job but the target's own (a rule without files always runs)
    again = run_snakemake(workdir, "-n", "track_check_records", timeout=300)
    assert again.returncode == 0, again.stderr[-3000:]
    assert job_counts(again.stdout + again.stderr) == {"track_check_records": 1, "total": 1}


def test_the_fidelity_study_tabulates_cost_and_error(tiny_study):
    workdir, config, _ = tiny_study
    folder = workdir / "results/fidelity_study"
    ladders = pd.read_csv(folder / "fidelity_ladders.csv")
    assert set(ladders["knob"]) == {"radius_scale", "timestep_safety"}
    assert set(ladders["scene"]) == {"direct_shear", "grouser_shear"}
    references = ladders[ladders["reference"]]
    assert (references["error"] == 0).all() and len(references) == 4
    assert (ladders["cpu_time_s"] > 0).all() and (ladders["tau_max_pa"] > 0).all()
    radius = ladders[(ladders["scene"] == "direct_shear") & (ladders["knob"] == "radius_scale")]
    assert radius["particles"].is_monotonic_increasing  # finer levels have more discs
    seeds = pd.read_csv(folder / "fidelity_seed_scatter.csv")
    assert (seeds["seeds"] == 2).all() and (seeds["tau_max_pa_std"] > 0).all()
    presets = pd.read_csv(folder / "fidelity_presets.csv")
    assert list(presets["preset"].unique()) == ["coarse", "smoke"]
    budget = json.loads((folder / "fidelity_budget.json").read_text())
    assert budget["reference_preset"] == "smoke"
    coarse_error = presets.loc[presets["preset"] == "coarse", "error"].max()
    assert (budget["preset"] == "coarse") == (
        coarse_error <= config["fidelity_study"]["error_budget_relative"]
    )
    assert (workdir / "results/smoke/report/fidelity_pareto.png").is_file()


def _dem_logs(workdir):
    return sorted((workdir / "results").glob("*/logs/run_*.log"))


def test_the_estimate_before_the_first_job_is_within_a_factor_of_2(tiny_study):
    """The block comes before the first job and its CPU time for the tiny study's DEM runs is
    within a factor of 2 of what they took (each job's cost line: the CPU of its script and
    scene; the wall time is printed, not compared: the cores are shared with other work)."""
    workdir, _, result = tiny_study
    output = result.stderr
    block = cost_block(output)
    first_job = min(
        position for position in (output.find("\nrule "), output.find("\nlocalrule ")) if position >= 0
    )
    assert 0 <= output.find("DEM runs of this run") < first_job
    runs, estimated = block_estimate(block)
    logs = _dem_logs(workdir)
    measured = [read_job_cost(log) for log in logs]
    assert runs == len(logs) == DEM_RUNS and None not in measured
    print(
        f"tiny study: estimated {estimated:.0f} s CPU for {runs} DEM runs, measured {sum(measured):.0f} s; "
        f"wall time {result.wall_time_s:.0f} s, estimated: {[line for line in block if 'total' in line]}"
    )
    assert 0.5 <= estimated / sum(measured) <= 2.0, block
    assert any(
        line.startswith("  cheapest first result: snakemake -j2 without_fidelity_study") for line in block
    )


def test_each_finished_dem_job_logs_the_cpu_time_done_and_left(tiny_study):
    _, _, result = tiny_study
    lines = [line for line in result.stderr.splitlines() if line.startswith("DEM progress: ")]
    assert len(lines) == DEM_RUNS
    assert lines[0].startswith(f"DEM progress: 1 of {DEM_RUNS} runs done (") and "left" in lines[0]
    assert lines[-1].startswith(f"DEM progress: {DEM_RUNS} of {DEM_RUNS} runs done (")
    assert "about 0 s left" in lines[-1]
    assert all("finish about" in line and "x their estimates" in line for line in lines)


def test_a_dry_run_prints_the_block_from_this_machines_runs(tiny_study):
    workdir, _, _ = tiny_study
    block = cost_block(_dry_run(workdir, "--forceall"))
    assert block[0].endswith(f"{DEM_RUNS} to run") and block_estimate(block)[0] == DEM_RUNS
    assert any(line.startswith("  costs from: this machine") for line in block)
    assert any(line.startswith("  cheapest first result:") for line in block)


def _dry_run(workdir, *arguments):
    result = run_snakemake(workdir, "-n", "all", *arguments, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout + result.stderr


def test_a_second_run_has_nothing_to_do(tiny_study):
    workdir, _, _ = tiny_study
    assert "Nothing to be done" in _dry_run(workdir)


def _with_lambdas(workdir, config, ratios):
    """A config file like the tiny study's with other lambda values (the study's is kept)."""
    edited = copy.deepcopy(config)
    edited["grouser"]["lambdas"] = ratios
    path = workdir / f"config_lambdas_{len(ratios)}.yaml"
    path.write_text(yaml.safe_dump(edited))
    return str(path)


def test_adding_a_lambda_runs_only_the_new_case_and_the_aggregates(tiny_study):
    workdir, config, _ = tiny_study
    edited = _with_lambdas(workdir, config, [0.4, 0.8, 1.4])
    jobs = job_counts(_dry_run(workdir, "--configfile", edited))
    assert jobs.pop("render_grouser_shear") == 2  # the new lambda on each seed's bed
    assert jobs.pop("run_grouser_shear") == 2
    assert jobs.pop("fit_laws") == 1  # the grouser-shear fits only
    assert set(jobs) == {
        "grouser_trend",
        "traction_study",
        "influence_traction",
        "track_check",
        "study_report",
        "all",
        "total",
    }


def test_removing_a_lambda_drops_it_from_the_aggregates(tiny_study):
    workdir, config, _ = tiny_study
    # 1.4 stays: the track check's lambda must be one of the sweep's
    output = _dry_run(workdir, "--configfile", _with_lambdas(workdir, config, [1.4]))
    jobs = job_counts(output)
    assert "run_grouser_shear" not in jobs
    assert {"fit_laws", "grouser_trend", "traction_study"} <= set(jobs)
    aggregate_inputs = [
        line
        for line in output.splitlines()
        if line.strip().startswith("input:") and "grouser_shear_lambda1.4" in line
    ]
    assert aggregate_inputs, "no job reads the remaining lambda's curve"
    assert not any("grouser_shear_lambda0.4" in line for line in aggregate_inputs)
