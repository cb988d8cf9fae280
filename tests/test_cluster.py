"""The smoke-scale study (tests/smoke.py) on a single-node SLURM cluster through
``--profile profiles/slurm``, unchanged: its jobs run as SLURM jobs with the rules' threads,
memory and runtime, and its results match a local run of the same config.

The target is the calibration check and the direct-shear law fits of the tiny config of
tests/conftest.py (two direct-shear DEM runs, the check, the fits: four SLURM jobs), not ``all``:
the grouser and influence-range DEM jobs go through the same rule script, runner and executor
as the direct-shear ones, so they would add minutes of DEM twice over (cluster and local) and
test little more of the cluster set-up.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml
from slurm_cluster import LocalSlurm, missing_commands
from snakemake_output import assert_dem_runs_recorded, run_snakemake

pytestmark = [pytest.mark.dem, pytest.mark.workflow, pytest.mark.cluster, pytest.mark.wall_minutes(3)]

REPO = Path(__file__).resolve().parent.parent
PROFILE = REPO / "profiles" / "slurm"
RESULTS = "results/smoke"
TARGETS = [f"{RESULTS}/calibration/mohr_coulomb.json", f"{RESULTS}/fits/direct_shear_fits.csv"]
# the jobs that the cluster runs (the scene renderings are local rules)
CLUSTER_JOBS = {"run_direct_shear": 2, "calibration_check": 1, "fit_laws": 1}
# files that both runs write and that must agree; summaries are left out (they hold wall times)
COMPARED_TABLES = [
    "dem/direct_shear_25kpa_seed1.csv",
    "dem/direct_shear_75kpa_seed1.csv",
    "calibration/peaks.csv",
    "fits/direct_shear_fits.csv",
]
RUN_TIMEOUT_S = 1800


def _profile_resources() -> dict:
    return yaml.safe_load((PROFILE / "config.yaml").read_text())["default-resources"]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """munged, slurmctld and slurmd on localhost, with the profile's partition; stopped after."""
    if os.geteuid() != 0:
        pytest.skip("the test cluster's daemons run as root (SlurmUser=root); run the tests as root")
    missing = missing_commands()
    if missing:
        pytest.skip(
            f"{', '.join(missing)} not installed: make test installs Debian's "
            f"slurm-wlm and munge (apt-get install slurm-wlm munge)"
        )
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        pytest.skip("snakemake-executor-plugin-slurm is not installed (pip install -r requirements.txt)")
    slurm = LocalSlurm(tmp_path_factory.mktemp("slurm"), partition=_profile_resources()["slurm_partition"])
    try:
        slurm.start()
        yield slurm
    finally:
        slurm.stop()


def _tiny_study(workdir: Path, tiny_config: dict) -> Path:
    (workdir / "config.yaml").write_text(yaml.safe_dump(tiny_config))
    return workdir


def _snakemake(workdir: Path, *arguments: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return run_snakemake(workdir, *arguments, timeout=RUN_TIMEOUT_S, env=env)


@pytest.fixture(scope="module")
def cluster_run(cluster, tmp_path_factory, tiny_config):
    """The targets through ``--profile profiles/slurm``; then what squeue knows of its jobs."""
    workdir = _tiny_study(tmp_path_factory.mktemp("cluster_run"), tiny_config)
    # the first status check after 5 s instead of 40 s: the jobs here take seconds to a minute
    result = _snakemake(
        workdir,
        "--profile",
        str(PROFILE),
        "--slurm-init-seconds-before-status-checks",
        "5",
        *TARGETS,
        env=cluster.environment,
    )
    # MinJobAge keeps finished jobs in squeue for 300 s: read them now
    jobs = subprocess.run(
        ["squeue", "--states=all", "--noheader", "--format=%k|%P|%T|%C|%m|%l"],
        capture_output=True,
        text=True,
        env=cluster.environment,
        timeout=60,
    )
    return workdir, result, jobs.stdout.splitlines()


@pytest.fixture(scope="module")
def local_run(cluster_run, tmp_path_factory, tiny_config):
    """The same targets and config, run locally (after the cluster run: one DEM load at a time)."""
    workdir = _tiny_study(tmp_path_factory.mktemp("local_run"), tiny_config)
    return workdir, _snakemake(workdir, "-j2", *TARGETS)


def _failure(result: subprocess.CompletedProcess, cluster: LocalSlurm | None = None) -> str:
    text = f"snakemake exited {result.returncode}:\n{result.stderr[-4000:]}"
    return text + (f"\n{cluster.logs()}" if cluster else "")


def test_the_study_runs_through_the_slurm_profile(cluster, cluster_run):
    _, result, _ = cluster_run
    assert result.returncode == 0, _failure(result, cluster)
    assert "Using profile" in result.stderr and str(PROFILE) in result.stderr


def _rule_of(comment: str) -> str:
    """The rule name from the plugin's job comment, ``rule_<name>_wildcards_<...>``."""
    return comment.removeprefix("rule_").split("_wildcards_")[0]


def test_every_cluster_job_completed_in_the_profiles_partition(cluster_run):
    _, _, jobs = cluster_run
    rules = [_rule_of(line.split("|")[0]) for line in jobs]
    assert {rule: rules.count(rule) for rule in set(rules)} == CLUSTER_JOBS, jobs
    partition = _profile_resources()["slurm_partition"]
    for line in jobs:
        _, job_partition, state, *_ = line.split("|")
        assert (job_partition, state) == (partition, "COMPLETED"), line


def test_dem_jobs_ask_slurm_for_the_rules_threads_memory_and_runtime(cluster_run, study_config):
    _, _, jobs = cluster_run
    dem_jobs = [line.split("|") for line in jobs if _rule_of(line.split("|")[0]) == "run_direct_shear"]
    assert dem_jobs, jobs
    runtime_min = int(study_config["dem_run"]["timeout_min"]) + 5  # common.smk, DEM_RESOURCES
    for _, _, _, cpus, memory, time_limit in dem_jobs:
        assert int(cpus) == study_config["dem_run"]["threads"]
        assert memory == "2000M"
        assert time_limit == f"{runtime_min // 60}:{runtime_min % 60:02d}:00"


def test_the_cluster_jobs_wrote_logs_and_benchmarks_on_the_shared_filesystem(cluster_run):
    workdir, _, _ = cluster_run
    assert_dem_runs_recorded(
        workdir / RESULTS, ["run_direct_shear_25kpa_seed1", "run_direct_shear_75kpa_seed1"]
    )


@pytest.mark.parametrize("table", COMPARED_TABLES)
def test_the_cluster_results_match_a_local_run(cluster_run, local_run, table):
    cluster_dir, cluster_result, _ = cluster_run
    local_dir, local_result = local_run
    assert cluster_result.returncode == 0, _failure(cluster_result)
    assert local_result.returncode == 0, _failure(local_result)
    # one thread and a fixed packing seed: the DEM is deterministic, so the curves, peaks and
    # fits agree to the last digit written
    pd.testing.assert_frame_equal(
        pd.read_csv(cluster_dir / RESULTS / table), pd.read_csv(local_dir / RESULTS / table), check_exact=True
    )


def test_the_cluster_calibration_check_matches_the_local_one(cluster_run, local_run):
    cluster_dir, _, _ = cluster_run
    local_dir, _ = local_run
    check = f"{RESULTS}/calibration/mohr_coulomb.json"
    assert json.loads((cluster_dir / check).read_text()) == json.loads((local_dir / check).read_text())


def test_a_rerun_through_the_profile_has_nothing_to_do(cluster, cluster_run):
    workdir, _, _ = cluster_run
    result = _snakemake(workdir, "--profile", str(PROFILE), "-n", *TARGETS, env=cluster.environment)
    assert result.returncode == 0, _failure(result)
    assert "Nothing to be done" in result.stdout + result.stderr
