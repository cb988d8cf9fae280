"""The code's form (issue 30, point 6): ruff's linter and formatter as pyproject.toml configures
them, over the package, the workflow, the tests, the benchmarks and the validations; and
Snakemake's own linter, whose one accepted lint is the rules' missing conda environment (YADE
comes from Debian, the Python packages from the pinned venv: README, "Set-up")."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LINTED = ["dpnc", "workflow", "tests", "benchmarks", "validation"]
RUFF = [sys.executable, "-m", "ruff"]
ACCEPTED_SNAKEMAKE_LINT = "Specify a conda environment or container for each rule."


def run(command):
    return subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("command", [["check"], ["format", "--check"]], ids=["lint", "format"])
def test_ruff_finds_nothing(command):
    result = run([*RUFF, *command, *LINTED])
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]


def test_snakemake_lint_shows_only_the_missing_conda_environments():
    result = run([str(Path(sys.executable).with_name("snakemake")), "--lint"])
    lints = re.findall(r"^    \* (.+?):?$", result.stdout + result.stderr, re.MULTILINE)
    assert lints, result.stdout[-2000:] + result.stderr[-2000:]  # the linter ran and reported
    assert set(lints) == {ACCEPTED_SNAKEMAKE_LINT}, sorted(set(lints))
