"""Running the study's Snakefile, and reading what a run prints and leaves behind (shared by
the workflow tests)."""

import subprocess
import sys
from pathlib import Path

import pandas as pd

from dpnc.cost import parse_cpu

SNAKEFILE = Path(__file__).resolve().parent.parent / "Snakefile"


RUN_TIMEOUT_S = 3600
"""A guard against a hung run, not a speed limit: the longest smoke runs (the study, the
convergence target) take 6-10 min on a machine of validation/costs.csv's speed, and over 30 min
on one three times slower (2026-12-21: a 10-million-step Python loop in 1.7 CPU-s, the DEM runs
2.4-3.8 times their estimates) beside the other worker's DEM jobs."""


def run_snakemake(
    workdir: Path, *arguments: str, timeout: float = RUN_TIMEOUT_S, env: dict | None = None
) -> subprocess.CompletedProcess:
    """Snakemake on the repository's Snakefile in ``workdir`` (output captured)."""
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "-d", str(workdir), *arguments],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def job_counts(output: str) -> dict[str, int]:
    """The "Job stats" table of a dry run: rule name -> planned jobs (and "total")."""
    lines = output.splitlines()
    start = next(index for index, line in enumerate(lines) if line.startswith("Job stats"))
    counts = {}
    for line in lines[start + 3 :]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit():
            break
        counts[parts[0]] = int(parts[1])
    return counts


def assert_dem_runs_recorded(results: Path, runs: list[str]) -> None:
    """Each DEM run (``run_direct_shear_25kpa_seed1``, ...) under ``results`` has a log that
    reached 100 % and a benchmark with a wall time."""
    for run in runs:
        assert "100.0 % done" in (results / "logs" / f"{run}.log").read_text(), run
        benchmark = pd.read_csv(results / "benchmarks" / f"{run}.tsv", sep="\t")
        assert benchmark["s"].iloc[0] > 0, run


def cost_block(output: str) -> list[str]:
    """The lines of the block a run prints before its first job (dpnc.cost.plan_block)."""
    lines = output.splitlines()
    start = next(index for index, line in enumerate(lines) if line.startswith("DEM runs of this run"))
    block = [lines[start]]
    for line in lines[start + 1 :]:
        if not line.startswith("  "):
            break
        block.append(line)
    return block


def block_estimate(block: list[str]) -> tuple[int, float]:
    """(DEM runs, estimated CPU s) of the block's total line."""
    total = next(line for line in block if line.split()[:1] == ["total"]).split()
    return int(total[1]), parse_cpu(" ".join(total[2:4]))
