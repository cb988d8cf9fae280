"""The whole workflow on a tiny config: real draft DEM runs through to the calibration check."""
import copy
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

pytestmark = [pytest.mark.dem, pytest.mark.workflow]

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory, study_config):
    workdir = tmp_path_factory.mktemp("tiny_study")
    config = copy.deepcopy(study_config)
    config["fidelity"] = "draft"
    config["direct_shear"]["normal_stresses_kpa"] = [25, 75]
    (workdir / "config.yaml").write_text(yaml.safe_dump(config))
    result = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"),
                             "-d", str(workdir), "-j2", "all"],
                            capture_output=True, text=True, timeout=1800)
    return workdir, config, result


def test_the_tiny_study_runs(tiny_study):
    _, _, result = tiny_study
    assert result.returncode == 0, result.stderr[-3000:]


def test_calibration_check_is_written(tiny_study):
    workdir, config, _ = tiny_study
    check = json.loads((workdir / "results/draft/calibration/mohr_coulomb.json").read_text())
    assert check["normal_stresses_kpa"] == [25.0, 75.0]
    assert all(peak > 0 for peak in check["peak_stresses_kpa"])
    assert check["target_cohesion_kpa"] == config["soil"]["cohesion_kpa"]
    assert (workdir / "results/draft/figures/fig05_direct_shear_envelope.png").stat().st_size > 10_000


def test_every_run_has_a_log_and_a_benchmark(tiny_study):
    workdir, _, _ = tiny_study
    for sigma in ("25", "75"):
        log = (workdir / f"results/draft/logs/run_direct_shear_{sigma}kpa.log").read_text()
        assert "100.0 % done" in log
        benchmark = pd.read_csv(workdir / f"results/draft/benchmarks/run_direct_shear_{sigma}kpa.tsv", sep="\t")
        assert benchmark["s"].iloc[0] > 0


def test_laws_are_fitted_to_every_curve(tiny_study):
    workdir, _, _ = tiny_study
    fits = pd.read_csv(workdir / "results/draft/fits/direct_shear_fits.csv")
    assert set(fits["curve"]) == {"direct_shear_25kpa", "direct_shear_75kpa"}
    assert set(fits["law"]) == {"janosi_hanamoto", "wong_peak", "wong_hump", "magic_formula"}


def test_a_second_run_has_nothing_to_do(tiny_study):
    workdir, _, _ = tiny_study
    result = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"),
                             "-d", str(workdir), "-n", "all"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0
    assert "Nothing to be done" in result.stdout + result.stderr
