#!/usr/bin/env python3
"""Cost of the direct-shear scene at each fidelity, and what the recorder and monitor cost.

Prints, per fidelity preset and with the recorder and health monitor on and off: particle count,
steps (consolidation and shear), wall time and particle-steps per second while shearing.  One
core per run, runs one after another.  A benchmark prints figures; it asserts nothing.

    .venv/bin/python benchmarks/bench_direct_shear.py                      # every preset
    .venv/bin/python benchmarks/bench_direct_shear.py --fidelity draft standard --shear-distance-mm 2
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from dpnc.config import load_config  # noqa: E402
from dpnc.curves import read_summary  # noqa: E402
from dpnc.runner import run_scene  # noqa: E402
from dpnc.scenes import render_scene  # noqa: E402
from dpnc.scenes.direct_shear import direct_shear_parameters  # noqa: E402
from dpnc.scenes.shared import SceneFidelity  # noqa: E402


def measure(
    config: dict,
    fidelity: str,
    normal_stress_kpa: float,
    shear_distance_mm: float | None,
    record_and_monitor: bool,
    workdir: Path,
) -> dict:
    parameters = direct_shear_parameters(
        config, normal_stress_kpa, SceneFidelity.from_preset(config, fidelity)
    )
    if shear_distance_mm is not None:
        parameters["shear_distance_m"] = 1e-3 * shear_distance_mm
    parameters["record_and_monitor"] = record_and_monitor
    name = f"{fidelity}_{'on' if record_and_monitor else 'off'}"
    script = workdir / f"{name}.py"
    script.write_text(render_scene("direct_shear.py.j2", parameters))
    outputs = {"summary.json": workdir / f"{name}.json"}
    if record_and_monitor:
        outputs["curve.csv"] = workdir / f"{name}.csv"
    run_scene(script, outputs, workdir / f"{name}.log", timeout_s=6 * 3600, threads=1)
    summary = read_summary(outputs["summary.json"], {})
    summary["shear_distance_mm"] = 1e3 * parameters["shear_distance_m"]
    summary["shear_particle_steps_per_s"] = (
        summary["particles"] * summary["shear_steps"] / summary["shear_wall_time_s"]
    )
    return summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--config", default=str(REPO / "config.yaml"))
    parser.add_argument("--fidelity", nargs="+", help="presets to measure (default: all)")
    parser.add_argument("--normal-stress-kpa", type=float, default=50.0)
    parser.add_argument(
        "--shear-distance-mm",
        type=float,
        help="shear this far instead of the preset's distance (a cheaper measure of the same rates)",
    )
    arguments = parser.parse_args()
    config = load_config(arguments.config)
    presets = arguments.fidelity or list(config["fidelity_presets"])
    unknown = sorted(set(presets) - set(config["fidelity_presets"]))
    if unknown:
        parser.error(
            f"unknown fidelity {', '.join(unknown)} (accepted: {', '.join(config['fidelity_presets'])})"
        )
    header = (
        f"{'fidelity':<10} {'recorder':<9} {'discs':>6} {'shear mm':>8} {'consol.':>8} "
        f"{'shear':>8} {'wall s':>8} {'shear s':>8} {'part-steps/s':>13} {'cost':>7}"
    )
    print(header)
    print("-" * len(header))
    with tempfile.TemporaryDirectory(prefix="bench_direct_shear_") as scratch:
        for fidelity in presets:
            rows = {}
            for record_and_monitor in (True, False):
                rows[record_and_monitor] = row = measure(
                    config,
                    fidelity,
                    arguments.normal_stress_kpa,
                    arguments.shear_distance_mm,
                    record_and_monitor,
                    Path(scratch),
                )
                cost = ""
                if not record_and_monitor:
                    overhead = rows[True]["shear_wall_time_s"] / row["shear_wall_time_s"] - 1.0
                    cost = f"{100 * overhead:+.0f} %"
                print(
                    f"{fidelity:<10} {'on' if record_and_monitor else 'off':<9} "
                    f"{row['particles']:>6} {row['shear_distance_mm']:>8.1f} "
                    f"{row['consolidation_steps']:>8} {row['shear_steps']:>8} "
                    f"{row['wall_time_s']:>8.1f} {row['shear_wall_time_s']:>8.1f} "
                    f"{row['shear_particle_steps_per_s']:>13.3g} {cost:>7}",
                    flush=True,
                )
    print("cost: shear wall time with the recorder and health monitor on, relative to off")


if __name__ == "__main__":
    main()
