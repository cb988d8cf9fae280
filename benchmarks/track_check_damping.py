#!/usr/bin/env python3
"""Does the track check keep its free surface with little or no local damping while it slides?

Runs the tiny study's track-check case (tests/smoke.py: lambda 1.4, slip 0.2, 422 discs, 9
periods), or a case at a preset's discs (--fidelity, --ratio, --slip), at the given slip speed
with each local damping while sliding (from a 0.5 mm ramp) and drag on the discs off the track
(--drag-times, ms), and prints whether the run passed, the discs it ejected
off the free surface (the scene allows 0.5 % of the bed), its CPU seconds and, where it passed,
the steady cycle's mean traction beside the mean force of the drag on the bed. A benchmark
prints; it asserts nothing.

    .venv/bin/python benchmarks/track_check_damping.py --speed 0.025 --dampings 0 0.02 0.05
    .venv/bin/python benchmarks/track_check_damping.py --dampings 0 --drag-times none 1
    .venv/bin/python benchmarks/track_check_damping.py --fidelity quasi_static --ratio 1.4 \
        --slip 0.1 --speed 0.0125 --dampings 0 --drag-times 1
"""

from __future__ import annotations

import argparse
import copy
import itertools
import json
import resource
import sys
import tempfile
from pathlib import Path

import pandas as pd
import yaml

REPOSITORY = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPOSITORY / "tests"))

from draft_scenes import run_in  # noqa: E402
from smoke import smoke_config  # noqa: E402

from dpnc.runner import SceneFailed  # noqa: E402
from dpnc.scenes.grouser_bed import track_check_bed_parameters  # noqa: E402
from dpnc.scenes.track_check import track_check_parameters  # noqa: E402


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=0.025, help="slip speed, m/s (default 0.025)")
    parser.add_argument(
        "--fidelity",
        default="smoke",
        help="smoke (tests/smoke.py, the default) or a preset of config.yaml, its discs and shear",
    )
    parser.add_argument("--ratio", type=float, default=1.4, help="lambda (default 1.4)")
    parser.add_argument("--slip", type=float, default=0.2, help="slip (default 0.2)")
    parser.add_argument("--dampings", type=float, nargs="+", default=[0.0, 0.02, 0.05])
    parser.add_argument(
        "--drag-times",
        nargs="+",
        default=["none"],
        help="track_check.off_track_drag_time_ms values ('none': no drag)",
    )
    parser.add_argument(
        "--workdir", type=Path, default=None, help="keep the runs here (default: a temp folder)"
    )
    args = parser.parse_args()
    study = yaml.safe_load((REPOSITORY / "config.yaml").read_text())
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="track_damping_"))
    print(
        f"lambda {args.ratio:g}, slip {args.slip:g}, slip speed {args.speed:g} m/s, "
        f"{args.fidelity} discs; runs in {workdir}"
    )
    drag_times = [None if value.lower() in ("none", "null") else float(value) for value in args.drag_times]
    header = f"{'damping':>8}{'drag ms':>8}  {'outcome':<8}{'ejected':>8}{'CPU s':>7}"
    print(f"{header}  detail")
    for damping, drag in itertools.product(args.dampings, drag_times):
        if args.fidelity == "smoke":
            config = smoke_config(copy.deepcopy(study))
        else:
            config = copy.deepcopy(study)
            config["fidelity"] = args.fidelity
            config["track_check"].update(lambdas=[args.ratio], slips=[args.slip], periods_per_job=None)
        config["fidelity_presets"][args.fidelity].update(
            shear_speed_m_s=args.speed,
            shear_local_damping=damping,
            shear_ramp_mm=0.5,
            off_track_drag_time_ms=drag,  # the preset's own too
        )
        config["track_check"]["off_track_drag_time_ms"] = drag
        folder = workdir / f"v{args.speed:g}_d{damping:g}_drag{drag}"
        start = children_cpu_s()
        bed = run_in(
            folder / "bed", "grouser_bed.py.j2", track_check_bed_parameters(config, args.ratio, args.slip)
        )
        parameters = track_check_parameters(config, args.ratio, args.slip, str(bed["bed.yade.gz"]))
        case = f"{damping:>8g}{'none' if drag is None else f'{drag:g}':>8}"
        try:
            run = run_in(folder / "run", "track_check.py.j2", parameters, timeout_s=4 * 3600)
        except SceneFailed as failure:
            detail = str(failure).split("DPNC-FAILURE ")[-1][:90]
            cpu = children_cpu_s() - start
            print(f"{case}  {'failed':<8}{'':>8}{cpu:>7.0f}  {detail}", flush=True)
            continue
        summary = json.loads(Path(run["summary.json"]).read_text())
        cpu = children_cpu_s() - start
        series = pd.read_csv(run["series.csv"])
        steady = series[series["steady"] == 1.0]
        drag_figures = (
            f"  steady traction {steady['traction_n'].mean():.4g} N, drag on the bed "
            f"{steady['off_track_drag_n'].mean():.4g} N"
            if "off_track_drag_n" in steady
            else ""
        )
        print(f"{case}  {'passed':<8}{summary['ejected_discs']!s:>8}{cpu:>7.0f}{drag_figures}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
