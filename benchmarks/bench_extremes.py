"""The grouser sweep's extremes at each fidelity: do they run stably, and what do they cost?

A script, not a test: it prints figures and asserts nothing (issue 5, point 7; the tests run the
extremes at draft fidelity only). For each fidelity it asks Snakemake for the track-shear curves
of the smallest and the largest lambda of ``grouser.lambdas`` (the bed included; finished runs
are not redone) and prints, per run, whether it ended cleanly or the reason it failed, its CPU
time, tau_max and where it fell, the last tau, the range of the normal stress against its
target and tolerance, the largest sinkage and kinetic energy. Run from the repository root:

    .venv/bin/python benchmarks/bench_extremes.py [--fidelity paper ...] [-j 2] [--no-run]

A paper-fidelity grouser run takes about an hour of one core; Snakemake options after ``--``
go to Snakemake (``-- --configfile my.yaml``).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import yaml

from dpnc.config import format_wildcard
from dpnc.curves import read_scene_summary, read_table
from dpnc.fidelity import read_benchmark
from dpnc.runner import FAILURE_MARKER, failure_line
from dpnc.scenes.geometry import grouser_normal_stress


def _missing(log: Path) -> str:
    """Why a run has no curve: its named failure, or that it has not run (or not finished)."""
    if not log.is_file():
        return "not run"
    line = failure_line(log)
    if line:
        return "failed: " + line.split(FAILURE_MARKER, 1)[1].strip(" :")
    return f"no curve yet: running, killed or stopped (see {log})"


def _row(results: Path, ratio: str, seed: int, target: float, tolerance: float) -> str:
    name = f"grouser_shear_lambda{ratio}_seed{seed}"
    curve = results / "dem" / f"{name}.csv"
    if not curve.is_file():
        return f"{ratio:>6} {_missing(results / 'logs' / f'run_{name}.log')}"
    cpu, _ = read_benchmark(results / "benchmarks" / f"run_{name}.tsv")
    summary = read_scene_summary(curve, "grouser_shear")
    frame = read_table(curve, ("shear_stress_pa", "normal_stress_pa"))
    peak = frame["shear_stress_pa"].idxmax()
    drift = max(abs(frame["normal_stress_pa"] - target)) / target
    return (
        f"{ratio:>6} {'ok':>6} {cpu:9.0f} {frame['shear_stress_pa'].max() / 1e3:9.2f} "
        f"{1e3 * frame['shear_displacement_m'][peak]:8.2f} {frame['shear_stress_pa'].iloc[-1] / 1e3:8.2f} "
        f"{frame['normal_stress_pa'].min() / 1e3:6.3f}-{frame['normal_stress_pa'].max() / 1e3:.3f} "
        f"{100 * drift:6.1f}/{100 * tolerance:.0f} {1e3 * frame['sinkage_m'].max():8.3f} "
        f"{frame['kinetic_energy_j'].max():9.2e} {summary['grouser_count']:4d}"
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config.yaml", help="the study's config (default: %(default)s)")
    parser.add_argument(
        "--fidelity", nargs="+", help="fidelity presets (default: every preset of the config)"
    )
    parser.add_argument("-j", "--cores", default="2", help="Snakemake cores (default: %(default)s)")
    parser.add_argument("--no-run", action="store_true", help="only report the runs already made")
    parser.add_argument("snakemake_options", nargs="*", help="after --: passed to Snakemake")
    arguments = parser.parse_args(argv)
    config = yaml.safe_load(Path(arguments.config).read_text())
    fidelities = arguments.fidelity or list(config["fidelity_presets"])
    unknown = [name for name in fidelities if name not in config["fidelity_presets"]]
    if unknown:
        print(
            f"unknown fidelity {unknown}: the config's presets are {list(config['fidelity_presets'])}",
            file=sys.stderr,
        )
        return 2
    lambdas = [float(value) for value in config["grouser"]["lambdas"]]
    ratios = [format_wildcard(min(lambdas)), format_wildcard(max(lambdas))]
    target = grouser_normal_stress(config)
    seed = int(config["grouser"]["packing_seeds"][0])  # the first seed's bed
    tolerance = float(config["dem_run"]["normal_stress_tolerance"])
    print(
        f"lambda {ratios[0]} and {ratios[1]} at a normal stress of {target / 1e3:.3f} kPa "
        f"(tolerance {100 * tolerance:.0f} %)"
    )
    for fidelity in fidelities:
        results = Path("results") / fidelity
        if not arguments.no_run:
            targets = [
                str(results / "dem" / f"grouser_shear_lambda{ratio}_seed{seed}.csv") for ratio in ratios
            ]
            command = [
                "snakemake",
                "-j",
                arguments.cores,
                "--keep-going",
                "--config",
                f"fidelity={fidelity}",
                *arguments.snakemake_options,
                "--",
                *targets,
            ]
            print(f"$ {' '.join(command)}", flush=True)
            subprocess.run(command, check=False)
        preset = config["fidelity_presets"][fidelity]
        print(f"\n{fidelity}: {preset}")
        print(
            f"{'lambda':>6} {'status':>6} {'CPU (s)':>9} {'tau_max':>9} {'at j':>8} {'tau end':>8} "
            f"{'sigma (kPa)':>13} {'drift %':>8} {'sinkage':>8} {'KE max':>9} {'n':>4}"
        )
        print(
            f"{'':>6} {'':>6} {'':>9} {'(kPa)':>9} {'(mm)':>8} {'(kPa)':>8} {'':>13} {'':>8} "
            f"{'(mm)':>8} {'(J)':>9} {'':>4}"
        )
        for ratio in ratios:
            print(_row(results, ratio, seed, target, tolerance))
    return 0


if __name__ == "__main__":
    sys.exit(main())
