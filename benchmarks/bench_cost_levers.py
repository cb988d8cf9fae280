#!/usr/bin/env python3
"""Cost levers of the convergence study's scenes (issue 27, point 5), side by side with today's.

For each case and lever set, runs the convergence study's scene (its discs, ramp and shear
knobs) on each packing seed and prints the CPU seconds per run (a grouser run's bed apart),
tau_max, tau_res and K_omega of Wong's hump law, and how far the lever's seed mean is from
today's in units of the difference's standard error (|mean difference| / sqrt(s1^2/n1 + s2^2/n2)):
a lever is kept only where that stays within 2, at fewer CPU seconds.  As the lever's runs
share today's packings, the seed-by-seed (paired) shift is printed too: a shift the seeds'
scatter hides.  Today's runs are read from the records in validation/convergence/runs where they
exist (same knobs), else run here; with `today_rerun` among the levers, today's scene run here is
what the others are measured against (records were timed beside other jobs).  A run or packing
already in --workdir is reused with its CPU.  A benchmark prints figures; it asserts nothing.

    .venv/bin/python benchmarks/bench_cost_levers.py                                  # the defaults
    .venv/bin/python benchmarks/bench_cost_levers.py --cases direct_shear_3.56727kpa --seeds 1 2 3 \\
        --levers today timestep0.8 monitor2 timestep0.8_monitor2 --speed 0.025
    .venv/bin/python benchmarks/bench_cost_levers.py --cases grouser_shear_lambda0.62 \\
        --levers today residual0.025 residual0.05 --speed 0.0125
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import resource
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from dpnc.config import load_config  # noqa: E402
from dpnc.convergence import QUANTITIES, RECORDS_FOLDER, ConvergenceStudy, measure  # noqa: E402
from dpnc.curves import read_curve, read_summary  # noqa: E402
from dpnc.runner import SceneFailed, run_scene  # noqa: E402
from dpnc.scenes import render_scene  # noqa: E402
from dpnc.scenes.direct_shear import direct_shear_packing_parameters, direct_shear_parameters  # noqa: E402

# lever name -> the dem_soil keys it sets
LEVERS = {
    "today": {},
    "timestep0.8": {"timestep_safety": 0.8},
    "monitor2": {"monitor_interval_steps": 2},
    "monitor4": {"monitor_interval_steps": 4},
    "timestep0.8_monitor2": {"timestep_safety": 0.8, "monitor_interval_steps": 2},
    "both": {"timestep_safety": 0.8, "monitor_interval_steps": 4},
    # a direct shear on the case's consolidated packing (templates/direct_shear_packing.py.j2),
    # made once per normal stress and seed for every rung: its CPU goes to the bed column
    "packing": {},
    "packing_timestep0.8": {"timestep_safety": 0.8},
    "packing_timestep0.8_monitor2": {"timestep_safety": 0.8, "monitor_interval_steps": 2},
    # the servo's contact stiffness (most of its call) re-read every 20th step only
    "stiffness20": {"servo_stiffness_interval_steps": 20},
    "packing_timestep0.8_monitor2_stiffness20": {
        "timestep_safety": 0.8,
        "monitor_interval_steps": 2,
        "servo_stiffness_interval_steps": 20,
    },
}
PACKING_LEVERS = (
    "packing",
    "packing_timestep0.8",
    "packing_timestep0.8_monitor2",
    "packing_timestep0.8_monitor2_stiffness20",
)
# lever name -> the template parameters it sets beside its dem_soil keys: the boundary speeds up
# for the curve's residual tail from 1.5 mm of shear on (past the grouser and 3.6 kPa direct-shear
# peaks, K_omega 0.15-0.55 mm; the change, over the 0.5 mm ramp, ends before the last fifth that
# tau_res is read from), so the peak is sheared at the rung's speed and the tail faster
RESIDUAL_LEVERS = {
    f"residual{speed:g}": {"residual_shear_speed_m_s": speed, "residual_shear_from_m": 1.5e-3}
    for speed in (0.025, 0.05)
}
LEVERS.update({name: {} for name in RESIDUAL_LEVERS})
LEVERS["timestep0.8_residual0.05"] = {"timestep_safety": 0.8}
RESIDUAL_LEVERS["timestep0.8_residual0.05"] = RESIDUAL_LEVERS["residual0.05"]
# today's scene run here rather than read from its record: the machine's speed against the records'
LEVERS["today_rerun"] = {}
# lever name -> the run's own knobs it sets: not a cost lever but an accuracy check (a finer
# record interval resolves the grouser curve's early peak, which K_omega is read from)
RUN_LEVERS = {"record0.01": {"record_interval_mm": 0.01}, "record0.005": {"record_interval_mm": 0.005}}
LEVERS.update({name: {} for name in RUN_LEVERS})
TEMPLATES = {"direct_shear": "direct_shear.py.j2", "grouser_shear": "grouser_shear.py.j2"}
# lever name -> (text, replacement) in the rendered run: today's scene as it was before a lever
# that is now always on (the contacts' rotations skipped without a moment law, 2026-12-24), so
# that its saving is measured side by side; its curve is today's to the last digit
SCENE_PATCHES = {
    "rotations_updated": (
        "Ig2_Sphere_Sphere_ScGeom6D(updateRotations=moment_law)",
        "Ig2_Sphere_Sphere_ScGeom6D(updateRotations=True)",
    )
}
LEVERS.update({name: {} for name in SCENE_PATCHES})


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run(
    template: str, parameters: dict, folder: Path, outputs: list[str], patch: tuple[str, str] | None = None
) -> tuple[dict[str, Path], float]:
    """Run the scene in ``folder`` (or reuse the run a previous call finished there); returns
    its files and CPU seconds.  A named failure raises SceneFailed."""
    files = {name: folder / name for name in outputs}
    cost = folder / "cpu_time_s.json"
    if cost.exists() and all(path.exists() for path in files.values()):
        return files, json.loads(cost.read_text())
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / "scene.py"
    scene = render_scene(template, parameters)
    if patch is not None:
        if patch[0] not in scene:
            raise SystemExit(f"{template} no longer holds {patch[0]!r}: mend SCENE_PATCHES")
        scene = scene.replace(patch[0], patch[1])
    script.write_text(scene)
    before = _children_cpu_s()
    run_scene(script, files, folder / "scene.log", timeout_s=6 * 3600, threads=1)
    cpu = _children_cpu_s() - before
    cost.write_text(json.dumps(cpu))
    return files, cpu


def _recorded(run) -> dict | None:
    path = REPO / RECORDS_FOLDER / "runs" / f"{run.name}.json"
    if not path.exists():
        return None
    document = read_summary(path, {})  # strict JSON
    return None if document["failure"] else document["figures"]


def measure_lever(config: dict, run, lever: str, workdir: Path) -> dict:
    """One run's figures (and its bed's CPU, for a grouser run) with the lever's dem_soil keys."""
    if lever == "today" and (figures := _recorded(run)) is not None:
        return {**figures, "source": "record"}
    lever_config = copy.deepcopy(config)
    lever_config["dem_soil"].update(LEVERS[lever])
    run = replace(run, **RUN_LEVERS.get(lever, {}))
    folder = workdir / lever / run.name
    bed_cpu = 0.0
    if lever in PACKING_LEVERS and run.scene == "direct_shear":
        fidelity = run.scene_fidelity(lever_config)
        packing_folder = workdir / lever / f"{run.case_name}_packing_s{run.packing_seed}"
        _, bed_cpu = _run(  # or the packing an earlier call made, with its CPU
            "direct_shear_packing.py.j2",
            direct_shear_packing_parameters(lever_config, run.case, fidelity, run.packing_seed),
            packing_folder,
            ["packing.yade.gz", "summary.json"],
        )
        parameters = direct_shear_parameters(
            lever_config,
            run.case,
            fidelity,
            run.packing_seed,
            packing_state=str((packing_folder / "packing.yade.gz").resolve()),
        )
    else:
        bed_state = None
        if run.scene == "grouser_shear":
            bed_folder = workdir / lever / run.bed_name
            _, bed_cpu = _run(
                "grouser_bed.py.j2",
                run.bed_parameters(lever_config),
                bed_folder,
                ["bed.yade.gz", "summary.json"],
            )
            bed_state = str(bed_folder / "bed.yade.gz")
        parameters = {**run.parameters(lever_config, bed_state), **RESIDUAL_LEVERS.get(lever, {})}
    files, cpu = _run(
        TEMPLATES[run.scene], parameters, folder, ["curve.csv", "summary.json"], SCENE_PATCHES.get(lever)
    )
    summary = read_summary(files["summary.json"], {})
    return {
        **measure(
            run, lever_config, read_curve(files["curve.csv"]), summary, cpu, summary["wall_time_s"], bed_cpu
        ),
        "source": "run",
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--config", default=str(REPO / "config.yaml"))
    parser.add_argument("--cases", nargs="+", default=["direct_shear_3.56727kpa", "grouser_shear_lambda0.62"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    parser.add_argument("--levers", nargs="+", default=list(LEVERS), choices=list(LEVERS))
    parser.add_argument("--speed", type=float, default=0.1, help="shear speed, m/s (default 0.1)")
    parser.add_argument("--workdir", help="keep the runs here (default: a temporary folder)")
    parser.add_argument(
        "--against",
        choices=list(LEVERS),
        help="the lever the others are measured against (default: today_rerun where it runs, else today)",
    )
    arguments = parser.parse_args()
    config = load_config(arguments.config)
    study = ConvergenceStudy.from_config(config)
    runs = {
        (run.case_name, run.packing_seed): run
        for run in study.runs(config).values()
        if math.isclose(run.shear_speed_m_s, arguments.speed)
        and run.shear_local_damping == study.shear_local_damping
    }
    missing = [case for case in arguments.cases if not any(key[0] == case for key in runs)]
    if missing:
        parser.error(
            f"--cases: {', '.join(missing)} not in the convergence study at {arguments.speed:g} m/s "
            f"(cases: {', '.join(sorted({key[0] for key in runs}))})"
        )
    workdir = Path(arguments.workdir) if arguments.workdir else Path(tempfile.mkdtemp(prefix="bench_levers_"))
    print(f"runs in {workdir}; speed {arguments.speed:g} m/s, seeds {arguments.seeds}")
    print(
        f"{'case':<28}{'lever':<26}{'CPU s/run':>10}{'bed CPU s':>10}{'speed-up':>9}"
        + "".join(f"{q.split('_')[0] + '_' + q.split('_')[1]:>16}{'|d|/se':>8}" for q in QUANTITIES)
    )
    # the levers' speed-ups and distances are against today's scene rerun here where it is one of
    # them (the machine's speed now: records were timed beside other jobs), else its records
    baseline = arguments.against or ("today_rerun" if "today_rerun" in arguments.levers else "today")
    if baseline not in arguments.levers:
        parser.error(f"--against {baseline}: not one of --levers")
    levers = sorted(arguments.levers, key=lambda lever: lever != baseline)  # the baseline first
    print(f"against: {baseline}")
    for case in arguments.cases:
        today = None
        today_by_seed = {}
        for lever in levers:
            # every seed runs; a failed one is named and the figures are those of the others,
            # which a lever that fails on any seed does not make a saving of
            by_seed = {}
            for seed in arguments.seeds:
                try:
                    by_seed[seed] = measure_lever(config, runs[(case, seed)], lever, workdir)
                except SceneFailed as failure:
                    print(
                        f"{case:<28}{lever:<26}seed {seed} failed: {failure.reason}: "
                        f"{failure.detail.splitlines()[-1]}",
                        flush=True,
                    )
            if len(by_seed) < len(arguments.seeds):
                print(
                    f"{case:<28}{lever:<26}{len(arguments.seeds) - len(by_seed)} of "
                    f"{len(arguments.seeds)} seeds failed; the figures below are the other seeds'"
                )
            if len(by_seed) < 2:
                continue
            values = list(by_seed.values())
            if lever == baseline:
                today, today_by_seed = values, by_seed
            cpu = float(np.mean([v["cpu_time_s"] for v in values]))
            bed = float(np.mean([v["bed_cpu_time_s"] for v in values]))
            speed_up = (float(np.mean([v["cpu_time_s"] for v in today])) / cpu) if today else math.nan
            cells = []
            for quantity in QUANTITIES:
                scale = 1e3 if quantity == "k_omega_m" else 1e-3
                sample = np.array([v[quantity] for v in values])
                cell = f"{scale * sample.mean():.3g} +- {scale * sample.std(ddof=1):.2g}"
                distance = math.nan
                if today and lever != baseline:
                    base = np.array([v[quantity] for v in today])
                    error = math.sqrt(sample.var(ddof=1) / sample.size + base.var(ddof=1) / base.size)
                    distance = abs(sample.mean() - base.mean()) / error if error > 0 else math.inf
                cells.append(f"{cell:>16}{distance:>8.2f}")
            print(
                f"{case:<28}{lever:<26}{cpu:>10.1f}{bed:>10.1f}{speed_up:>9.2f}" + "".join(cells), flush=True
            )
            if all("curve_peak_displacement_m" in v for v in values):  # records before 2026-12-21 lack it
                at_peak = " ".join(f"{1e3 * v['curve_peak_displacement_m']:.2f}" for v in values)
                print(f"{'':<54}displacement at the moving-average peak, mm, seed by seed: {at_peak}")
            seed_peaks = " ".join(f"{seed}: {1e-3 * v['tau_max_pa']:.2f}" for seed, v in by_seed.items())
            print(f"{'':<54}tau_max, kPa, seed by seed: {seed_peaks}")
            shared = [seed for seed in by_seed if seed in today_by_seed]
            if today and lever != baseline and len(shared) > 1:
                # the lever's run and today's share each seed's packing: their differences, seed
                # by seed, show a shift that the seeds' scatter hides (mean +- its standard error)
                shifts = []
                for quantity in QUANTITIES:
                    scale = 1e3 if quantity == "k_omega_m" else 1e-3
                    paired = scale * np.array(
                        [by_seed[seed][quantity] - today_by_seed[seed][quantity] for seed in shared]
                    )
                    error = paired.std(ddof=1) / math.sqrt(paired.size)
                    shifts.append(f"{quantity.rsplit('_', 1)[0]} {paired.mean():+.3g} +- {error:.2g}")
                print(f"{'':<54}paired shift against today (kPa, mm): {', '.join(shifts)}")


if __name__ == "__main__":
    main()
