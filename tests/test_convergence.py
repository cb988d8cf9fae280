"""The convergence study (dpnc/convergence.py): its plan, its tables and rate extrapolation on
synthetic records, the config's checks, and the workflow target on smoke-scale scenes (real YADE
runs) with its records in the work folder."""

from __future__ import annotations

import copy
import json
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml
from snakemake_output import job_counts, run_snakemake

from dpnc.config import ConfigError, format_wildcard, validate_config
from dpnc.convergence import (
    MINIMUM_RUNGS,
    ConvergenceStudy,
    extrapolate,
    extrapolation_table,
    fit_rate_law,
    ladder_table,
    paired_change_table,
    preset_check_table,
    rate_law,
)
from dpnc.cost import read_job_cost
from dpnc.scenes.geometry import grouser_normal_stress


@pytest.fixture
def study(study_config):
    return ConvergenceStudy.from_config(study_config)


def test_null_is_the_grouser_scenes_normal_stress(study_config, study):
    stresses = [case for scene, case in study.cases if scene == "direct_shear"]
    assert stresses[0] == pytest.approx(1e-3 * grouser_normal_stress(study_config))
    assert len(study.cases) == (
        len(study_config["convergence"]["direct_shear_normal_stresses_kpa"])
        + len(study_config["convergence"]["grouser_lambdas"])
    )


def test_each_target_case_reaches_the_target_inertial_number_in_at_least_three_rungs(study_config, study):
    targets = 0
    for (scene, case, ladder), rungs in study.ladders(study_config).items():
        if ladder != "speed":
            continue
        inertial = [rung[0].inertial_number(study_config) for rung in rungs]
        assert len(rungs) >= MINIMUM_RUNGS
        assert inertial == sorted(inertial, reverse=True)
        if (scene, case) not in study.target_cases:  # the extrapolation covers it
            assert len(rungs) == MINIMUM_RUNGS
            continue
        targets += 1
        if (scene, case) in study.past_target_cases:  # one rung past the one that reached it
            assert inertial[-1] < inertial[-2] <= study.target_inertial_number
            inertial = inertial[:-1]
        # it stops at the first rung at or below the target once it has three
        assert inertial[-1] <= study.target_inertial_number or len(inertial) == len(study.speeds_m_s)
        assert len(inertial) == MINIMUM_RUNGS or inertial[-2] > study.target_inertial_number
    # issue 27, point 2: at least one direct shear and one grouser case reach I <= 1e-3
    assert {scene for scene, _ in study.target_cases} == {"direct_shear", "grouser_shear"}
    assert targets == len(study.target_cases)
    assert study.past_target_cases <= study.target_cases


def test_each_scene_takes_its_own_record_interval_and_only_its_runs_are_renamed(study_config):
    config = copy.deepcopy(study_config)
    preset_interval = config["fidelity_presets"][config["convergence"]["base_preset"]]["record_interval_mm"]
    config["convergence"]["direct_shear_record_interval_mm"] = None
    config["convergence"]["grouser_record_interval_mm"] = 0.01
    runs = ConvergenceStudy.from_config(config).runs(config)
    grouser = [run for run in runs.values() if run.scene == "grouser_shear"]
    direct = [run for run in runs.values() if run.scene == "direct_shear"]
    assert grouser and direct
    assert all("_rec0.01_" in run.name for run in grouser)
    assert all(f"_rec{format_wildcard(preset_interval)}_" in run.name for run in direct)
    assert grouser[0].parameters(config, "bed")["record_interval_m"] == pytest.approx(1e-5)
    assert direct[0].parameters(config)["record_interval_m"] == pytest.approx(1e-3 * preset_interval)
    config["convergence"]["direct_shear_record_interval_mm"] = 0.02
    renamed = ConvergenceStudy.from_config(config).runs(config)
    assert {name for name, run in renamed.items() if run.scene == "grouser_shear"} == {
        run.name for run in grouser
    }
    assert all("_rec0.02_" in run.name for run in renamed.values() if run.scene == "direct_shear")


def test_a_past_target_case_runs_one_speed_more_than_as_a_target(study_config):
    config = copy.deepcopy(study_config)
    config["convergence"]["past_target_grouser_lambdas"] = [0.62]
    past = ConvergenceStudy.from_config(config).speed_ladder(config, "grouser_shear", 0.62)
    config["convergence"]["past_target_grouser_lambdas"] = []
    target = ConvergenceStudy.from_config(config).speed_ladder(config, "grouser_shear", 0.62)
    assert past[:-1] == target and past[-1] < target[-1]


@pytest.mark.parametrize(
    "key, value",
    [
        ("target_grouser_lambdas", [0.5]),
        ("target_direct_shear_normal_stresses_kpa", [None, 50]),
        ("past_target_grouser_lambdas", [1.4]),
        ("past_target_direct_shear_normal_stresses_kpa", [25]),
    ],
)
def test_a_target_case_that_is_not_a_case_is_refused(study_config, key, value):
    config = copy.deepcopy(study_config)
    config["convergence"][key] = value
    refusal = rf"convergence\.{key}\[{len(value) - 1}\].*is not a (target )?case"
    with pytest.raises(ConfigError, match=refusal):
        validate_config(config)


def test_every_rung_runs_on_every_seed_and_a_shared_run_once(study_config, study):
    runs = study.runs(study_config)
    for (_scene, _case, ladder), rungs in study.ladders(study_config).items():
        for rung in rungs:
            speed = rung[0].shear_speed_m_s
            slow = ladder == "speed" and speed <= study.extra_seeds_from_speed_m_s
            assert [run.packing_seed for run in rung] == list(study.seeds + study.extra_seeds * slow)
            assert all(run.name in runs for run in rung)
    # the speed ladder's rung at the damping ladder's speed and damping is one run
    total = sum(len(rung) for rungs in study.ladders(study_config).values() for rung in rungs)
    assert len(runs) < total
    assert len(set(runs)) == len(runs)


def test_the_slow_rungs_alone_take_the_extra_seeds(study_config):
    config = copy.deepcopy(study_config)
    config["convergence"].update(extra_packing_seeds=[7, 8], extra_seeds_from_speed_m_s=0.025)
    study = ConvergenceStudy.from_config(config)
    seeds_by_speed = {
        rung[0].shear_speed_m_s: [run.packing_seed for run in rung]
        for (_scene, _case, ladder), rungs in study.ladders(config).items()
        if ladder == "speed"
        for rung in rungs
    }
    assert seeds_by_speed[0.05] == [1, 2, 3]
    assert seeds_by_speed[0.025] == seeds_by_speed[0.0125] == [1, 2, 3, 7, 8]
    # adding extra seeds renames no run of the others'
    fewer = copy.deepcopy(config)
    fewer["convergence"].update(extra_packing_seeds=[], extra_seeds_from_speed_m_s=None)
    assert set(ConvergenceStudy.from_config(fewer).runs(fewer)) < set(study.runs(config))
    # the damping ladder runs where no extra seed is asked for
    config["convergence"]["damping_ladder_speed_m_s"] = 0.025
    damped = ConvergenceStudy.from_config(config).ladders(config)[("grouser_shear", 0.62, "damping")]
    assert all([run.packing_seed for run in rung] == [1, 2, 3] for rung in damped)


def test_runs_are_ordered_fastest_first(study_config, study):
    speeds = [run.shear_speed_m_s for run in study.runs(study_config).values()]
    assert speeds == sorted(speeds, reverse=True)


def test_rungs_of_a_seed_shear_the_same_packing(study_config, study):
    """Two rungs differ in their shear knobs only: same discs, seed, consolidation damping and
    time step (so the same consolidated packing), and one bed per seed for the grouser runs."""
    for (scene, case, ladder), rungs in study.ladders(study_config).items():
        bed = "/beds/bed.yade.gz"
        first, last = (rungs[0][0].parameters(study_config, bed), rungs[-1][0].parameters(study_config, bed))
        differing = {key for key in first if first[key] != last[key]}
        assert differing <= {"shear_speed_m_s", "shear_local_damping"}, (scene, case, ladder, differing)
        assert first["local_damping"] == study_config["dem_soil"]["local_damping"]
        assert first["shear_ramp_m"] == pytest.approx(1e-3 * study_config["convergence"]["shear_ramp_mm"])
    beds = study.beds(study_config)
    assert sorted(run.packing_seed for run in beds.values()) == sorted(study.seeds + study.extra_seeds)


def test_the_run_name_carries_every_knob(study_config, study):
    run = next(iter(study.runs(study_config).values()))
    assert run.name == (
        f"{run.case_name}_r2_j5_rec0.05_ramp0.5_v{run.shear_speed_m_s:g}"
        f"_d{run.shear_local_damping:g}_s{run.packing_seed}"
    )


@pytest.mark.parametrize("exponent", [1.0, 0.5, 1.5])
def test_the_rate_law_recovers_its_quasi_static_value(exponent):
    inertial = np.array([8e-3, 4e-3, 2e-3, 1e-3, 5e-4])
    values = rate_law(inertial, 3000.0, 2e5 if exponent == 1.0 else 4e4, exponent)
    q0, _, n = fit_rate_law(inertial, values)
    assert q0 == pytest.approx(3000.0, rel=0.02)
    assert n == pytest.approx(exponent, abs=0.05)


def test_three_rungs_fit_a_straight_line():
    q0, a, n = fit_rate_law([3e-3, 2e-3, 1e-3], [3.3, 3.2, 3.1])
    assert (q0, a, n) == pytest.approx((3.0, 100.0, 1.0))
    with pytest.raises(ValueError, match="at least two rungs"):
        fit_rate_law([1e-3], [1.0])


def test_the_bootstrap_uncertainty_grows_with_the_seed_scatter():
    inertial = [4e-3, 2e-3, 1e-3]
    exact = extrapolate(inertial, [[3.4, 3.4, 3.4], [3.2, 3.2, 3.2], [3.1, 3.1, 3.1]])
    noisy = extrapolate(inertial, [[3.0, 3.4, 3.8], [2.8, 3.2, 3.6], [2.7, 3.1, 3.5]])
    assert exact["q0_std"] == pytest.approx(0.0, abs=1e-12)
    assert noisy["q0_std"] > 0.1
    assert noisy["q0"] == pytest.approx(exact["q0"])


def _synthetic_records(study_config, study, quantity_of_run, failed=(), missing=()):
    rows = []
    for name, run in study.runs(study_config).items():
        if name in missing:
            continue
        value = quantity_of_run(run)
        rows.append(
            {
                "run": name,
                "inertial_number": run.inertial_number(study_config),
                "tau_max_pa": value,
                "tau_res_pa": 0.5 * value,
                "k_omega_m": 1e-3,
                "cpu_time_s": 10.0 / run.shear_speed_m_s,
                "failure": "normal_stress_drift" if name in failed else "",
                "commit": "x",
            }
        )
    return pd.DataFrame(rows)


def _seed_offset(study, run):
    """The run's seed less its rung's mean seed: a noise that leaves every rung's mean alone."""
    return run.packing_seed - float(np.mean(study.speed_rung_seeds(run.shear_speed_m_s)))


def _rate_dependent(study_config, scatter=0.0):
    study = ConvergenceStudy.from_config(study_config)

    def value(run):
        noise = scatter * _seed_offset(study, run)
        return 3000.0 * (1 + 50 * run.inertial_number(study_config)) + noise

    return value


def test_the_ladder_table_has_seed_means_and_counts(study_config, study):
    runs = list(study.runs(study_config))
    records = _synthetic_records(
        study_config, study, _rate_dependent(study_config, scatter=100.0), failed={runs[0]}, missing={runs[1]}
    )
    table = ladder_table(study, study_config, records)
    first, second = study.runs(study_config)[runs[0]], study.runs(study_config)[runs[1]]
    row = table[
        (table["case"] == first.case_name)
        & (table["ladder"] == "speed")
        & (table["shear_speed_m_s"] == first.shear_speed_m_s)
    ].iloc[0]
    assert (row.seeds_ran, row.seeds_failed, row.failures) == (len(study.seeds) - 1, 1, "normal_stress_drift")
    row = table[
        (table["case"] == second.case_name)
        & (table["ladder"] == "speed")
        & (table["shear_speed_m_s"] == second.shear_speed_m_s)
    ].iloc[0]
    assert row.seeds_missing == 1
    complete = table[table["seeds_ran"] == len(study.seeds)].iloc[0]
    assert complete.tau_max_pa_std == pytest.approx(100.0)


def test_the_extrapolation_predicts_the_slowest_rung_of_a_rate_law(study_config, study):
    records = _synthetic_records(study_config, study, _rate_dependent(study_config, scatter=50.0))
    table = extrapolation_table(study, study_config, records)
    tau_max = table[table["quantity"] == "tau_max_pa"]
    assert len(tau_max) == len(study.cases)
    assert tau_max["q0"].to_numpy() == pytest.approx(3000.0, rel=0.02)
    assert tau_max["prediction_within_scatter"].all()


def test_the_check_fails_where_the_slowest_rung_leaves_the_trend(study_config, study):
    law = _rate_dependent(study_config, scatter=10.0)

    def value(run):  # the slowest speed of every case 20 % below the trend
        slowest = min(
            rung[0].shear_speed_m_s for rung in study.ladders(study_config)[(run.scene, run.case, "speed")]
        )
        return law(run) * (0.8 if run.shear_speed_m_s == slowest else 1.0)

    table = extrapolation_table(study, study_config, _synthetic_records(study_config, study, value))
    assert not table[table["quantity"] == "tau_max_pa"]["prediction_within_scatter"].any()


def _preset_check(study_config, study, value):
    records = _synthetic_records(study_config, study, value)
    ladders = ladder_table(study, study_config, records)
    return preset_check_table(ladders, extrapolation_table(study, study_config, records))


def test_a_speed_whose_figures_sit_within_the_slowest_rungs_scatter_is_converged(study_config, study):
    """A rate dependence far below the seed scatter: every speed is on the converged side, its
    reference the slowest rung of its case (or, at that rung, the extrapolated value)."""
    check = _preset_check(
        study_config,
        study,
        lambda run: 3000.0 * (1 + run.inertial_number(study_config)) + 200.0 * _seed_offset(study, run),
    )
    assert check["within"].all()
    slowest = check.groupby("case")["inertial_number"].transform("min")
    assert (check[check["inertial_number"] == slowest]["reference_kind"] == "extrapolated").all()
    assert (check[check["inertial_number"] > slowest]["reference_kind"] == "slowest").all()


def test_a_speed_whose_figures_move_beyond_the_scatter_is_not_converged(study_config, study):
    check = _preset_check(study_config, study, _rate_dependent(study_config, scatter=10.0))
    tau_max = check[check["quantity"] == "tau_max_pa"]
    fastest = tau_max["shear_speed_m_s"] == tau_max["shear_speed_m_s"].max()
    assert not tau_max[fastest]["within"].any()  # 50 I of 3 kPa against 10 Pa of scatter


def test_the_paired_change_takes_out_each_packings_own_offset(study_config, study):
    """Each seed's packing shifts every rung alike: the seed-by-seed change from the slowest rung
    is the rate law's alone, and a seed that failed at a rung leaves that rung's pairs."""
    law = _rate_dependent(study_config)

    def value(run):
        return law(run) + 400.0 * run.packing_seed

    runs = study.runs(study_config)
    ladder = study.ladders(study_config)[("grouser_shear", 0.62, "speed")]
    failed = ladder[0][0].name  # the fastest rung's first seed
    records = _synthetic_records(study_config, study, value, failed={failed})
    paired = paired_change_table(study, study_config, records)
    rows = paired[(paired["case"] == ladder[0][0].case_name) & (paired["quantity"] == "tau_max_pa")]
    slowest = ladder[-1][0]
    assert len(rows) == len(ladder) - 1 and slowest.shear_speed_m_s not in set(rows["shear_speed_m_s"])
    for _, row in rows.iterrows():
        rung = next(rung for rung in ladder if rung[0].shear_speed_m_s == row.shear_speed_m_s)
        inertial = rung[0].inertial_number(study_config)
        expected = 3000.0 * 50 * (inertial - slowest.inertial_number(study_config))
        assert row.paired_change == pytest.approx(expected, rel=1e-9)
        assert row.paired_change_se == pytest.approx(0.0, abs=1e-6)
        shared = set(study.speed_rung_seeds(rung[0].shear_speed_m_s))
        if rung[0].shear_speed_m_s == runs[failed].shear_speed_m_s:
            shared.discard(runs[failed].packing_seed)
        assert row.paired_seeds == len(shared)
    # the preset check carries them beside its own columns, which they do not change
    ladders = ladder_table(study, study_config, records)
    extrapolation = extrapolation_table(study, study_config, records)
    plain = preset_check_table(ladders, extrapolation)
    check = preset_check_table(ladders, extrapolation, paired)
    assert check[plain.columns].equals(plain)
    assert check["paired_change"].notna().sum() == paired["paired_change"].notna().sum()


@pytest.mark.parametrize(
    "key, value, fragment",
    [
        ("base_preset", "quick", "convergence.base_preset': 'quick' is not a preset"),
        ("shear_ramp_mm", 5.0, "convergence.shear_ramp_mm': 5.0 is not shorter"),
        (
            "shear_speeds_m_s",
            [0.05, 0.1],
            "convergence.shear_speeds_m_s': [0.05, 0.1] is not in falling order",
        ),
        ("damping_ladder", [0.0, 0.2], "convergence.damping_ladder': [0.0, 0.2] is not in falling order"),
        ("damping_ladder", [0.2, -0.1], "convergence.damping_ladder[1]"),
        ("shear_local_damping", 1.0, "convergence.shear_local_damping"),
        ("grouser_lambdas", [0.05], "convergence.grouser_lambdas[0]': 0.05 gives a pitch"),
        ("shear_speeds_m_s", [0.1, 0.0999999999], "are both written '0.1' in file names"),
        ("direct_shear_normal_stresses_kpa", [None, 0.01], "convergence.direct_shear_normal_stresses_kpa[1]"),
        ("target_inertial_number", float("nan"), "convergence.target_inertial_number"),
        ("shear_speeds_m_s", [0.1, 0.05, 1e-4], "convergence.shear_speeds_m_s[2]': 0.0001 m/s needs about"),
        ("damping_ladder_speed_m_s", 1e-4, "beyond dem_run.timeout_min = 240"),
        ("extra_packing_seeds", [4, 2], "extra_packing_seeds[1]': 2 is one of convergence.packing_seeds"),
        ("extra_packing_seeds", [], "extra_packing_seeds': [] while convergence.extra_seeds_from"),
        ("extra_seeds_from_speed_m_s", None, "extra_seeds_from_speed_m_s': None while convergence"),
        ("extra_seeds_from_speed_m_s", -0.01, "convergence.extra_seeds_from_speed_m_s"),
    ],
)
def test_bad_convergence_keys_are_named(config, key, value, fragment):
    config["convergence"][key] = value
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    assert fragment in str(raised.value)


# ---- the workflow target, at smoke scale ----------------------------------------------------


def smoke_convergence(tiny_config: dict) -> dict:
    """Direct shear at 25 kPa and the grouser scene at lambda 1.4 (smoke scale), three speeds,
    a two-level damping ladder at the fastest, two seeds. Fast speeds keep it to minutes (at
    0.4-0.1 m/s it took 11 min of make test); a run that fails there is a record too."""
    config = copy.deepcopy(tiny_config)
    config["convergence"].update(
        base_preset="smoke",
        direct_shear_normal_stresses_kpa=[25],
        grouser_lambdas=[1.4],
        shear_ramp_mm=0.2,
        shear_speeds_m_s=[0.8, 0.4, 0.2],
        target_inertial_number=1e-6,
        target_direct_shear_normal_stresses_kpa=[25],
        target_grouser_lambdas=[1.4],
        past_target_direct_shear_normal_stresses_kpa=[],
        past_target_grouser_lambdas=[],
        damping_ladder=[0.2, 0.0],
        damping_ladder_speed_m_s=0.8,
        packing_seeds=[1, 2],
    )
    return config


@pytest.fixture(scope="module")
def convergence_run(tmp_path_factory, tiny_config):
    workdir = tmp_path_factory.mktemp("convergence")
    config = smoke_convergence(tiny_config)
    (workdir / "config.yaml").write_text(yaml.safe_dump(config))
    result = run_snakemake(workdir, "-j2", "convergence")
    return workdir, config, result


@pytest.mark.dem
@pytest.mark.workflow
@pytest.mark.wall_minutes(7)
class TestConvergenceTarget:
    def test_it_runs(self, convergence_run):
        _, _, result = convergence_run
        assert result.returncode == 0, result.stderr[-3000:]

    def test_every_run_leaves_a_record_with_its_provenance(self, convergence_run):
        workdir, config, _ = convergence_run
        study = ConvergenceStudy.from_config(config)
        for name, run in study.runs(config).items():
            record = json.loads((workdir / "validation/convergence/runs" / f"{name}.json").read_text())
            assert record["knobs"]["shear_speed_m_s"] == run.shear_speed_m_s
            assert len(record["commit"]) >= 40
            assert (workdir / "validation/convergence/configs" / f"{record['config']}.yaml").exists()
            if record["failure"] is None:
                figures = record["figures"]
                assert figures["tau_max_pa"] > 0 and figures["cpu_time_s"] > 0
                assert (figures["bed_cpu_time_s"] > 0) == (run.scene == "grouser_shear")
                # the job's own CPU time, which its log ends in, not the benchmark's 30 s samples
                logs = workdir / "results/convergence/logs"
                assert figures["cpu_time_s"] == read_job_cost(logs / f"run_{name}.log")
                if run.scene == "grouser_shear":
                    assert figures["bed_cpu_time_s"] == read_job_cost(logs / f"run_{run.bed_name}.log")
            else:
                assert record["failure"]["reason"]

    def test_the_tables_cover_the_plan(self, convergence_run):
        workdir, config, _ = convergence_run
        ladders = pd.read_csv(workdir / "validation/convergence/ladders.csv")
        assert set(ladders["case"]) == {"direct_shear_25kpa", "grouser_shear_lambda1.4"}
        assert (ladders["seeds_missing"] == 0).all()
        extrapolation = pd.read_csv(workdir / "validation/convergence/extrapolation.csv")
        assert len(extrapolation) == 2 * 3
        assert (workdir / "results/convergence/figures/convergence.png").stat().st_size > 10_000

    def test_the_records_alone_are_the_study_on_a_new_machine(self, convergence_run):
        """Without results/ nothing reruns; a new seed runs only its own runs (and bed)."""
        workdir, config, _ = convergence_run
        shutil.rmtree(workdir / "results")
        shutil.rmtree(workdir / ".snakemake")
        result = run_snakemake(workdir, "-n", "convergence", timeout=300)
        counts = job_counts(result.stdout)
        assert "run_convergence_scene" not in counts and "run_convergence_bed" not in counts, result.stdout[
            -2000:
        ]
        config = copy.deepcopy(config)
        config["convergence"]["packing_seeds"] = [1, 2, 3]
        (workdir / "config.yaml").write_text(yaml.safe_dump(config))
        result = run_snakemake(workdir, "-n", "convergence", timeout=300)
        counts = job_counts(result.stdout)
        new_runs = len(ConvergenceStudy.from_config(config).runs(config)) // 3
        assert counts["run_convergence_scene"] == new_runs
        assert counts["run_convergence_bed"] == 1


def test_a_record_of_another_scene_does_not_count(tmp_path, study_config, study):
    """A record counts for its run only while the config makes the same scene (scene_digest):
    another bond strength, or another bed for a grouser run, and the run is missing again."""
    from dpnc.convergence import missing_runs, record

    runs = study.runs(study_config)
    chosen = {name: run for name, run in runs.items() if run.packing_seed == 1 and run.shear_speed_m_s == 0.1}
    for name, run in chosen.items():
        document = record(
            run, study_config, {"tau_max_pa": 1.0}, None, commit="x", config_digest="y", date="z"
        )
        (tmp_path / f"{name}.json").write_text(json.dumps(document))
    assert missing_runs(chosen, tmp_path, study_config) == []
    softer = copy.deepcopy(study_config)
    softer["dem_soil"]["bond_strength_kpa"] = 10.0
    assert missing_runs(chosen, tmp_path, softer) == list(chosen)
    deeper = copy.deepcopy(study_config)
    deeper["grouser"]["bed_depth_mm"] = 24.0  # the grouser runs' bed, and only theirs
    assert missing_runs(chosen, tmp_path, deeper) == [
        name for name, run in chosen.items() if run.scene == "grouser_shear"
    ]
