#!/usr/bin/env python3
"""How much slower than the records' machines a convergence record ran, read off its twin.

A grouser record at one record interval has a twin: the same scene (case, speed, damping, ramp,
seed) recorded at another interval, which costs the same CPU on the same machine (0.05 against
0.01 mm: 117/136, 241/222, 372/361 CPU-s at 0.1, 0.05, 0.025 m/s; docs/convergence.md,
2026-12-18). A record's CPU over its twin's is therefore the speed of the machine that ran it
against the twin's. Printed for every record with a twin; with ``--write``, a record made after
its twin, more than ``--above`` times slower (default 1.5: markedly slower) and without a
``machine_cpu_factor`` yet gets the ratio as its ``machine_cpu_factor`` and its bed's own ratio
as ``bed_machine_cpu_factor`` (the bed, shared by a seed's runs, ran at another time), which
``dpnc.cost.record_cpu_factors`` reads; both are noted under ``figures_added_later``. A
benchmark-like tool: it asserts nothing.

    .venv/bin/python benchmarks/convergence_machine_factor.py                 # print
    .venv/bin/python benchmarks/convergence_machine_factor.py --write         # and mark
"""

from __future__ import annotations

import argparse
import datetime
import json
import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from dpnc.convergence import RECORDS_FOLDER  # noqa: E402
from dpnc.cost import record_cpu_factors  # noqa: E402
from dpnc.io import write_json  # noqa: E402

INTERVAL = re.compile(r"_rec([0-9.]+)_")


def twins(folder: Path) -> list[tuple[Path, Path]]:
    """(record, its twin at another record interval) for every record that has one: the twin is
    the first other interval's record, in the order of the file names."""
    scenes: dict[str, list[Path]] = {}
    for path in sorted(folder.glob("*_rec*_*.json")):
        scenes.setdefault(INTERVAL.sub("_rec#_", path.name), []).append(path)
    return [
        (path, next(other for other in same if other != path))
        for same in scenes.values()
        if len(same) > 1
        for path in same
    ]


def _cpu_s(record: dict) -> float:
    """The record's CPU seconds brought to the records' machines by the factor it already has."""
    return float(record["figures"]["cpu_time_s"]) / record_cpu_factors(record)[0]


def _bed_ratio(record: dict, twin: dict) -> float | None:
    """The record's bed CPU over its twin's bed CPU (brought to the records' machines), or None
    where either has no bed."""
    bed, twin_bed = record["figures"].get("bed_cpu_time_s"), twin["figures"].get("bed_cpu_time_s")
    if not bed or not twin_bed:
        return None
    return float(bed) / (float(twin_bed) / record_cpu_factors(twin)[1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--folder", default=str(REPO / RECORDS_FOLDER / "runs"))
    parser.add_argument("--above", type=float, default=1.5, help="mark records slower (default 1.5)")
    parser.add_argument("--write", action="store_true", help="set machine_cpu_factor above --above")
    arguments = parser.parse_args()
    today = datetime.date.today().isoformat()
    for path, twin_path in twins(Path(arguments.folder)):
        record, twin = json.loads(path.read_text()), json.loads(twin_path.read_text())
        if record.get("failure") or twin.get("failure"):
            continue
        ratio = float(record["figures"]["cpu_time_s"]) / _cpu_s(twin)
        factor = record.get("machine_cpu_factor")
        action = ""
        newer = str(record.get("date", "")) > str(twin.get("date", ""))  # the earlier run is the reference
        if arguments.write and factor is None and newer and ratio > arguments.above:
            record["machine_cpu_factor"] = round(ratio, 2)
            added = record.setdefault("figures_added_later", {})
            added["machine_cpu_factor"] = (
                f"CPU seconds on the machine that ran it over those of its twin {twin_path.name} "
                f"(the same scene at another record interval, which costs the same): {ratio:.2f}, "
                f"by benchmarks/convergence_machine_factor.py, {today}"
            )
            bed_ratio = _bed_ratio(record, twin)
            if bed_ratio is not None:  # the shared bed ran at another time than the run
                record["bed_machine_cpu_factor"] = round(bed_ratio, 2)
                added["bed_machine_cpu_factor"] = (
                    f"its bed's CPU seconds over those of the twin's bed (the same bed scene): "
                    f"{bed_ratio:.2f}, by benchmarks/convergence_machine_factor.py, {today}"
                )
            write_json(path, record)
            action = "  -> machine_cpu_factor written"
        marked = f" (machine_cpu_factor {factor})" if factor is not None else ""
        print(
            f"{path.stem}: {record['figures']['cpu_time_s']:.0f} CPU-s against its twin's "
            f"{_cpu_s(twin):.0f}: {ratio:.2f}{marked}{action}"
        )


if __name__ == "__main__":
    main()
