#!/usr/bin/env python3
"""A track-check record beside eq. 4 from grouser curves given by hand.

`dpnc track-check --records` sets each record beside eq. 4 from the grouser scene's convergence
records at the record's preset. A diagnosis run of a side config (the track at another normal
stress, say) has no such records: this script fits Wong's hump law to each grouser curve given
(every seed's own law, as the records' figures are) and prints the same comparison, DEM / eq. 4
and Fd / Fs with their standard errors (dpnc.track_check_records.record_against_eq4). It prints;
it asserts nothing.

    .venv/bin/python benchmarks/track_check_against_curves.py \
        --record results/qs_half_stress/track_check/records/lambda1.4_slip0.1.json \
        --curves results/qs_half_stress/dem/grouser_shear_lambda1.4_seed{1,2,3}.csv
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPOSITORY))

from dpnc.config import load_config  # noqa: E402
from dpnc.convergence import hump_law_figures  # noqa: E402
from dpnc.curves import read_curve, read_scene_summary  # noqa: E402
from dpnc.track_check_records import record_against_eq4  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--record", required=True, help="a track-check record (JSON)")
    parser.add_argument("--curves", nargs="+", required=True, help="grouser shear curves (CSV)")
    parser.add_argument("--config", default=str(REPOSITORY / "config.yaml"))
    args = parser.parse_args(argv)
    document = json.loads(Path(args.record).read_text())
    figures = []
    for path in args.curves:
        summary = read_scene_summary(path, "grouser_shear")
        curve_figures = hump_law_figures(read_curve(path))
        figures.append((int(summary["packing_seed"]), curve_figures))
        print(
            f"{Path(path).name}: seed {figures[-1][0]}, normal stress "
            f"{1e-3 * float(summary['target_normal_stress_pa']):.3f} kPa, tau_max "
            f"{1e-3 * curve_figures['tau_max_pa']:.3f} kPa, tau_res {1e-3 * curve_figures['tau_res_pa']:.3f} "
            f"kPa, K_omega {1e3 * curve_figures['k_omega_m']:.3f} mm"
        )
    row = record_against_eq4(document, load_config(args.config), grouser_figures=figures)
    print(f"{document['case']} at {1e-3 * float(document['normal_stress_pa']):.3f} kPa:")
    for name, value in row.items():
        print(f"  {name}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
