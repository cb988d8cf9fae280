#!/usr/bin/env python3
"""Does the track check keep its free surface with little or no local damping while it slides?

Runs the tiny study's track-check case (tests/smoke.py: lambda 1.4, slip 0.2, 422 discs, 9
periods) at the given slip speed with each local damping while sliding (from a 0.5 mm ramp)
and prints, per damping, whether the run passed, the discs it ejected off the free surface
(the scene allows 0.5 % of the bed) and its CPU seconds. A benchmark prints; it asserts nothing.

    .venv/bin/python benchmarks/track_check_damping.py --speed 0.025 --dampings 0 0.02 0.05
"""

from __future__ import annotations

import argparse
import copy
import json
import resource
import sys
import tempfile
from pathlib import Path

import yaml

REPOSITORY = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPOSITORY / "tests"))

from draft_scenes import run_in  # noqa: E402
from smoke import smoke_config  # noqa: E402

from dpnc.runner import SceneFailed  # noqa: E402
from dpnc.scenes.grouser_bed import track_check_bed_parameters  # noqa: E402
from dpnc.scenes.track_check import track_check_parameters  # noqa: E402

RATIO, SLIP = 1.4, 0.2


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=0.025, help="slip speed, m/s (default 0.025)")
    parser.add_argument("--dampings", type=float, nargs="+", default=[0.0, 0.02, 0.05])
    parser.add_argument(
        "--workdir", type=Path, default=None, help="keep the runs here (default: a temp folder)"
    )
    args = parser.parse_args()
    study = yaml.safe_load((REPOSITORY / "config.yaml").read_text())
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="track_damping_"))
    print(f"lambda {RATIO}, slip {SLIP}, slip speed {args.speed} m/s, smoke discs; runs in {workdir}")
    print(f"{'damping':>8}  {'outcome':<18}{'ejected':>8}{'CPU s':>8}  detail")
    for damping in args.dampings:
        config = smoke_config(copy.deepcopy(study))
        config["fidelity_presets"]["smoke"].update(
            shear_speed_m_s=args.speed, shear_local_damping=damping, shear_ramp_mm=0.5
        )
        folder = workdir / f"v{args.speed:g}_d{damping:g}"
        start = children_cpu_s()
        bed = run_in(folder / "bed", "grouser_bed.py.j2", track_check_bed_parameters(config, RATIO, SLIP))
        parameters = track_check_parameters(config, RATIO, SLIP, str(bed["bed.yade.gz"]))
        try:
            run = run_in(folder / "run", "track_check.py.j2", parameters)
        except SceneFailed as failure:
            detail = str(failure).split("DPNC-FAILURE ")[-1][:90]
            print(f"{damping:>8g}  {'failed':<18}{'':>8}{children_cpu_s() - start:>8.0f}  {detail}")
            continue
        summary = json.loads(Path(run["summary.json"]).read_text())
        ejected = summary.get("ejected_discs", "?")
        print(f"{damping:>8g}  {'passed':<18}{ejected!s:>8}{children_cpu_s() - start:>8.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
