"""`snakemake calibrate` for real on a tiny budget at smoke scale (tests/smoke.py): DEM trials at
two fidelities and a resolve step, every trial in the table, the calibrated set written, and the
study using it afterwards."""

import copy
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from snakemake_output import run_snakemake

pytestmark = [pytest.mark.dem, pytest.mark.workflow, pytest.mark.wall_minutes(2)]

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def calibration(tmp_path_factory, tiny_config):
    workdir = tmp_path_factory.mktemp("calibrate")
    config = copy.deepcopy(tiny_config)  # smoke fidelity, two normal stresses on one seed
    # the trials run two packings at each stress (so their fits have standard errors), the
    # study's check one
    # and a goal far finer than they resolve, so that the resolve stage adds its two packings
    config["calibrate"].update(
        explore_fidelity="coarse",
        confirm_fidelity=None,
        explore_trials=3,
        confirm_candidates=1,
        confirm_trials=1,
        packing_seeds=[1, 2],
        cohesion_tolerance=0.001,
        resolve_runs=4,
        normal_stresses_kpa=None,  # the tiny study's two (the default adds the grouser stress)
    )
    (workdir / "config.yaml").write_text(yaml.safe_dump(config))
    result = run_snakemake(workdir, "-j2", "calibrate")
    return workdir, config, result


def test_the_calibration_runs(calibration):
    _, _, result = calibration
    assert result.returncode == 0, result.stderr[-3000:]


def test_every_trial_is_in_the_table_with_its_cost(calibration):
    workdir, config, _ = calibration
    trials = pd.read_csv(workdir / "results/calibrate/trials.csv")
    assert list(trials["stage"]) == ["explore"] * 3 + ["confirm", "resolve"]
    assert list(trials["fidelity"]) == ["coarse"] * 3 + ["smoke"] * 2
    assert (trials["dem_runs"] == 4).all() and (trials["cpu_time_s"] > 0).all()
    # the resolve trial ran four new packings (seeds from 3, at least one at each stress:
    # resolve_step_runs) and pooled their peaks with the confirmed trial's, as its row records
    confirmed, resolved = trials.iloc[3], trials.iloc[4]
    assert resolved["bond_strength_kpa"] == confirmed["bond_strength_kpa"]

    def runs(row):
        return dict(
            zip(
                zip(str(row["normal_stresses_kpa"]).split(";"), str(row["packing_seeds"]).split(";")),
                str(row["peak_stresses_kpa"]).split(";"),
            )
        )

    own, pooled = runs(confirmed), runs(resolved)
    assert len(own) == 4 and len(pooled) == 8 and not resolved["resolved"]
    assert all(pooled[case] == peak for case, peak in own.items())
    added = [case for case in pooled if case not in own]
    assert {seed for _, seed in added} >= {"3"} and all(int(seed) >= 3 for _, seed in added)
    assert {stress for stress, _ in added} == {stress for stress, _ in own}
    assert resolved["cohesion_standard_error_kpa"] != confirmed["cohesion_standard_error_kpa"]
    ok = trials[trials["status"] == "ok"]
    assert (ok["cohesion_kpa"].notna()).all() and ok["friction_angle_deg"].between(-45, 45).all()
    assert (ok["cohesion_standard_error_kpa"] > 0).all() and (
        ok["friction_angle_standard_error_deg"] > 0
    ).all()
    low, high = config["calibrate"]["parameters"]["bond_strength_kpa"]
    assert trials["bond_strength_kpa"].between(low, high).all()
    log = (workdir / "results/calibrate/logs/calibrate.log").read_text()
    assert "trial 4 (confirm, smoke)" in log and "trial 5 (resolve, smoke)" in log


def test_the_study_uses_the_calibrated_set(calibration):
    workdir, _, _ = calibration
    calibrated = yaml.safe_load((workdir / "results/calibrate/calibrated_dem_soil.yaml").read_text())
    assert calibrated["trial"] == 5 and calibrated["fidelity"] == "smoke"
    assert calibrated["resolved"] is False
    result = run_snakemake(workdir, "-n", "calibration_check", timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "dem_soil from results/calibrate/calibrated_dem_soil.yaml" in result.stdout + result.stderr


def test_a_second_calibration_has_nothing_to_do(calibration):
    workdir, _, _ = calibration
    result = run_snakemake(workdir, "-n", "calibrate", timeout=300)
    assert "Nothing to be done" in result.stdout + result.stderr


def test_the_benchmark_prints_the_cost(calibration):
    workdir, _, _ = calibration
    result = subprocess.run(
        [
            sys.executable,
            str(REPO / "benchmarks/bench_calibration.py"),
            str(workdir / "results/calibrate/trials.csv"),
            "--config",
            str(workdir / "config.yaml"),
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert "explore  coarse" in result.stdout and "total" in result.stdout
    # every clean trial's resolution: c +- its standard error, and the runs it would need, adding
    # every stress alike and by the resolve stage's design (its own runs at least)
    resolution = result.stdout.split("by design\n")[1].splitlines()
    rows = [line.split() for line in resolution if line.split() and line.split()[0].isdigit()]
    assert rows and all(float(row[-2]) > 0 for row in rows), result.stdout
    assert all(float(row[-1]) >= float(row[2]) for row in rows), result.stdout
