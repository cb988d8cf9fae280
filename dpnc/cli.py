"""The ``dpnc`` command line.

``dpnc traction``: static and dynamic traction of the config's vehicle for a shear law given on
the command line, a what-if without any DEM run::

    dpnc traction --law magic_formula --param tau_max=4554 --param C=1.5 --param D=200 \\
        --param E=-0.5 --slip 0.1 0.2 --config config.yaml [--json]

Law parameters are in SI units (Pa, m, 1/m), named as in :mod:`dpnc.laws`. Without
``tau_max`` the Coulomb strength ``c + p tan(phi)`` at the vehicle's mean ground pressure is
used (config ``soil``). Slips and phases default to the config's ``traction`` section.

``dpnc track-check``: the steady-cycle figures of DEM track-check runs (the scene's series CSV,
its summary JSON beside it), as docs/track-check.md's tables give them: the periodicity
test's p, the period between peaks against b, the mean, the mean cycle's and the largest
record's maximum against the Coulomb limit ``A c + W tan(phi)`` (c, phi from config ``soil``)::

    dpnc track-check results/draft/dem/track_check/lambda0.62_slip0.1.csv [...] [--json]
    dpnc track-check --records validation/track_check   # the recorded cases, every fidelity

``dpnc convergence``: where the convergence study (``snakemake -j2 convergence``) stands: per
speed, the runs of the plan, those with a record in ``validation/convergence/runs`` and the
estimated wall time of those still missing; ``--missing`` prints the record targets of the
missing runs (fastest first; ``--speed`` for one speed) to hand to Snakemake, ``--tables``
rewrites the tables in ``validation/convergence`` from the records there::

    snakemake -j2 $(dpnc convergence --missing --speed 0.1)
    dpnc convergence --tables

Bad input exits with status 2 and a message naming the offending option, parameter or file.
``--json`` prints strict JSON: a figure that is undefined (NaN, e.g. the period of a series with
fewer than two peaks) is ``null``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from dpnc.config import section_problems, soil_strength
from dpnc.io import strict_json
from dpnc.laws import LAWS, get_law
from dpnc.track_check import dem_statistics, read_track_series
from dpnc.traction import coulomb_shear_strength, grouser_ratio_study, traction_table
from dpnc.vehicle import Vehicle

__all__ = ["main", "build_parser"]

_DEFAULT_PHASES = 256


def _dumps(report: Any) -> str:
    return json.dumps(strict_json(report), indent=2, allow_nan=False)


def _number_type(convert, accepts, description: str):
    """An argparse type: ``convert`` the text, then refuse it unless ``accepts(value)``; the
    message names what is accepted (``description``)."""

    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {description}, got {text!r}") from None
        if not accepts(value):
            raise argparse.ArgumentTypeError(f"must be {description}, got {text!r}")
        return value

    return parse


_slip = _number_type(float, lambda value: 0.0 <= value <= 1.0, "a slip, a number in [0, 1]")
# the config schema's ranges of traction.phases_per_period and grouser.lambdas
_phases = _number_type(
    int,
    lambda value: 8 <= value <= 100_000,
    "an integer in [8, 100000] (the range of traction.phases_per_period)",
)
_grouser_ratio = _number_type(
    float,
    lambda value: math.isfinite(value) and 0.1 <= value <= 5.0,
    "a grouser ratio h/b in [0.1, 5] (the range of grouser.lambdas)",
)


_damping = _number_type(
    float, lambda value: math.isfinite(value) and 0.0 <= value < 1.0, "a local damping in [0, 1)"
)
_positive_speed = _number_type(
    float, lambda value: math.isfinite(value) and 0.0 < value <= 1.0, "a shear speed in (0, 1] m/s"
)


def _parameter(text: str) -> tuple[str, str]:
    name, separator, value = text.partition("=")
    if not separator or not name.strip() or not value.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name.strip(), value.strip()


def build_parser() -> argparse.ArgumentParser:
    """The ``dpnc`` argument parser with its subcommands."""
    parser = argparse.ArgumentParser(
        prog="dpnc", description="Dynamic traction of a deep-sea polymetallic nodule collector."
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    what_if = commands.add_parser(
        "traction",
        help="static and dynamic traction for a given shear law (no DEM)",
        description=(
            "Static traction Fs (Song et al. 2023, eq. 3) and dynamic traction Fd over one "
            "grouser period (eq. 4) of the config's vehicle, for a shear law given here."
        ),
    )
    what_if.add_argument("--law", required=True, metavar="NAME", help=f"shear law: {', '.join(sorted(LAWS))}")
    what_if.add_argument(
        "--param",
        action="append",
        default=[],
        type=_parameter,
        metavar="NAME=VALUE",
        help="law parameter in SI units (Pa, m, 1/m); repeat for each parameter",
    )
    what_if.add_argument(
        "--slip", nargs="+", type=_slip, metavar="I", help="slips in [0, 1] (default: config)"
    )
    what_if.add_argument(
        "--config", default="config.yaml", type=Path, help="study config (default config.yaml)"
    )
    what_if.add_argument(
        "--phases", type=_phases, help="phases per grouser period, 8 to 100000 (default: config)"
    )
    what_if.add_argument(
        "--grouser-ratio",
        type=_grouser_ratio,
        metavar="LAMBDA",
        help="grouser ratio h/b in [0.1, 5]; sets the spacing b = h / LAMBDA (default: config's b)",
    )
    what_if.add_argument("--json", action="store_true", help="print JSON (SI units)")
    what_if.set_defaults(handler=_traction_command, command_parser=what_if)

    track = commands.add_parser(
        "track-check",
        help="steady-cycle figures of DEM track-check runs",
        description=(
            "Periodicity, period, mean and maxima of DEM track-check traction series against "
            "the Coulomb limit A c + W tan(phi) of the model's contact (issue 11)."
        ),
    )
    track.add_argument(
        "series",
        nargs="*",
        type=Path,
        metavar="SERIES.csv",
        help="a track-check series (results/<fidelity>/dem/track_check/lambda<l>_slip<i>.csv); "
        "its summary is the .json beside it",
    )
    track.add_argument(
        "--config",
        default="config.yaml",
        type=Path,
        help="study config whose soil gives c and phi (default config.yaml)",
    )
    track.add_argument(
        "--records",
        type=Path,
        metavar="FOLDER",
        help="instead of series, the cases recorded in FOLDER/runs (snakemake -j2 track_check_records; "
        "validation/track_check: the committed ones)",
    )
    track.add_argument("--json", action="store_true", help="print JSON (SI units)")
    track.set_defaults(handler=_track_check_command, command_parser=track)

    convergence = commands.add_parser(
        "convergence",
        help="where the convergence study stands; its missing runs; its tables so far",
        description="The convergence study's runs per speed: planned, recorded, missing (issue 27).",
    )
    convergence.add_argument(
        "--config", default="config.yaml", type=Path, help="study config (default config.yaml)"
    )
    convergence.add_argument(
        "--missing", action="store_true", help="print the record targets of the runs that have no record yet"
    )
    convergence.add_argument(
        "--speed", type=_positive_speed, metavar="M_S", help="only the runs at this shear speed, m/s"
    )
    convergence.add_argument(
        "--damping", type=_damping, metavar="D", help="only the runs at this local damping while shearing"
    )
    convergence.add_argument(
        "--case",
        metavar="NAME",
        help="only the runs of this case, e.g. direct_shear_25kpa or grouser_shear_lambda0.62",
    )
    convergence.add_argument(
        "--tables", action="store_true", help="rewrite validation/convergence's tables from its records"
    )
    convergence.set_defaults(handler=_convergence_command, command_parser=convergence)
    return parser


def _read_config(path: Path, parser: argparse.ArgumentParser, section: str = "vehicle") -> Mapping[str, Any]:
    try:
        config = yaml.safe_load(path.read_text())
    except OSError as error:
        parser.error(f"--config: cannot read {str(path)!r}: {error.strerror}")
    except yaml.YAMLError as error:
        parser.error(f"--config: {str(path)!r} is not valid YAML: {error}")
    if not isinstance(config, Mapping) or not isinstance(config.get(section), Mapping):
        parser.error(f"--config: {str(path)!r} has no {section!r} mapping")
    return config


def _default_tau_max(config: Mapping[str, Any], vehicle: Vehicle, parser: argparse.ArgumentParser) -> float:
    """Coulomb strength at the mean ground pressure from config ``soil``, Pa."""
    try:
        cohesion, friction_angle = soil_strength(config.get("soil"))
    except (TypeError, KeyError, ValueError):
        parser.error(
            "--param tau_max is missing and the config has no soil.cohesion_kpa and "
            "soil.friction_angle_deg to compute c + p tan(phi) from"
        )
    return coulomb_shear_strength(cohesion, friction_angle, vehicle.mean_ground_pressure)


def _law_parameters(
    args: argparse.Namespace,
    config: Mapping[str, Any],
    vehicle: Vehicle,
    parser: argparse.ArgumentParser,
) -> tuple[dict[str, float], list[str]]:
    """The law's parameters (SI) from ``--param``, checked, and notes on defaults used."""
    spec = LAWS[args.law]
    given: dict[str, str] = {}
    for name, value in args.param:
        if name not in spec.parameter_names:
            parser.error(
                f"--param {name}: {args.law} has no parameter {name!r}; "
                f"its parameters are {', '.join(spec.parameter_names)}"
            )
        if name in given:
            parser.error(f"--param {name}: given twice")
        given[name] = value
    notes = []
    if "tau_max" not in given:
        tau_max = _default_tau_max(config, vehicle, parser)
        given["tau_max"] = repr(tau_max)
        notes.append(f"tau_max = c + p tan(phi) = {tau_max:.0f} Pa (config soil)")
    missing = [name for name in spec.parameter_names if name not in given]
    if missing:
        parser.error(
            f"--param: {args.law} needs {', '.join(missing)} (all of {', '.join(spec.parameter_names)})"
        )
    params = {}
    for parameter in spec.parameters:
        try:
            params[parameter.name] = parameter.check(given[parameter.name])
        except ValueError as error:
            parser.error(f"--param {parameter.name}: {error}")
    return params, notes


def _traction_settings(
    args: argparse.Namespace, config: Mapping[str, Any], parser: argparse.ArgumentParser
) -> tuple[list[float], int]:
    """Slips and phases per period: the options, else the config's ``traction`` section."""
    study = config.get("traction") or {}
    slips = args.slip if args.slip is not None else study.get("slips")
    if slips is None:
        parser.error("--slip is required when the config has no traction.slips")
    try:
        slips = [_slip(str(slip)) for slip in slips]
    except argparse.ArgumentTypeError as error:
        parser.error(f"config traction.slips: {error}")
    phases = args.phases if args.phases is not None else study.get("phases_per_period")
    if phases is None:
        phases = _DEFAULT_PHASES
    try:
        phases = _phases(str(phases))
    except argparse.ArgumentTypeError as error:
        parser.error(f"config traction.phases_per_period {error}")
    return slips, phases


def _text_report(
    vehicle: Vehicle,
    law_name: str,
    params: Mapping[str, float],
    notes: Sequence[str],
    phases: int,
    table: pd.DataFrame,
) -> str:
    spec = get_law(law_name)
    units = {parameter.name: parameter.unit for parameter in spec.parameters}
    parameter_text = ", ".join(
        f"{name} = {value:g}" + ("" if units[name] == "-" else f" {units[name]}")
        for name, value in params.items()
    )
    lines = [
        f"{vehicle.name}: L = {vehicle.track_length:g} m, B = {vehicle.total_width:g} m, "
        f"b = {vehicle.grouser_spacing:.4g} m (lambda = h/b = {vehicle.grouser_ratio:.3g}), "
        f"{vehicle.grousers_in_contact:.2f} grousers on the ground, W = "
        f"{vehicle.submerged_weight / 1000.0:.3f} kN",
        f"{spec.label} ({spec.equation}): {parameter_text}",
        *(f"  {note}" for note in notes),
        f"Fs: eq. 3; Fd: eq. 4 over one grouser period ({phases} phases)",
        "",
        f"{'slip':>6}{'Fs kN':>10}{'Fd mean kN':>12}{'Fd min kN':>11}{'Fd max kN':>11}"
        f"{'fluct. %':>10}{'Fd/Fs':>8}",
    ]
    for row in table.itertuples():
        lines.append(
            f"{row.slip:>6.3g}{row.static_n / 1e3:>10.3f}{row.mean_n / 1e3:>12.3f}"
            f"{row.min_n / 1e3:>11.3f}{row.max_n / 1e3:>11.3f}"
            f"{100.0 * row.fluctuation:>10.2f}{row.ratio:>8.4f}"
        )
    return "\n".join(lines)


def _json_report(
    vehicle: Vehicle,
    law_name: str,
    params: Mapping[str, float],
    notes: Sequence[str],
    phases: int,
    table: pd.DataFrame,
) -> str:
    columns = [
        "slip",
        "static_n",
        "mean_n",
        "min_n",
        "max_n",
        "q1_n",
        "median_n",
        "q3_n",
        "fluctuation",
        "ratio",
    ]
    report = {
        "vehicle": {
            **vehicle.to_config(),
            "submerged_weight_n": vehicle.submerged_weight,
            "mean_ground_pressure_pa": vehicle.mean_ground_pressure,
            "grouser_ratio": vehicle.grouser_ratio,
            "grousers_in_contact": vehicle.grousers_in_contact,
        },
        "law": law_name,
        "params": dict(params),
        "notes": list(notes),
        "phases_per_period": phases,
        "rows": table[columns].to_dict(orient="records"),
    }
    return _dumps(report)


def _traction_command(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.law not in LAWS:
        parser.error(f"--law: unknown shear law {args.law!r}; known laws: {', '.join(LAWS)}")
    config = _read_config(args.config, parser)
    try:
        vehicle = Vehicle.from_config(config["vehicle"])
    except ValueError as error:
        parser.error(f"--config {str(args.config)!r}: {error}")
    if args.grouser_ratio is not None:
        vehicle = vehicle.with_grouser_ratio(args.grouser_ratio)
    params, notes = _law_parameters(args, config, vehicle, parser)
    slips, phases = _traction_settings(args, config, parser)

    law = partial(LAWS[args.law].function, **params)
    cases = grouser_ratio_study({args.law: (vehicle.grouser_ratio, law)}, vehicle, slips, phases)
    table = traction_table(cases)
    report = _json_report if args.json else _text_report
    print(report(cases[0].vehicle, args.law, params, notes, phases, table))
    return 0


def _soil_strength(
    config: Mapping[str, Any], path: Path, parser: argparse.ArgumentParser
) -> tuple[float, float]:
    """c (Pa) and phi (rad) from config ``soil``, checked against the study schema's soil."""
    problems = section_problems(config, "soil")
    if problems:
        parser.error(f"--config {str(path)!r}: " + "; ".join(problems))
    return soil_strength(config["soil"])


# the steady-cycle columns both track-check tables print (series and records)
_STEADY_CYCLE_HEADER = (
    f"{'periods':>8}{'p':>9}{'period':>15}{'mean':>8}{'cycle max':>10}{'max':>8}{'limit':>8}"
)


def _steady_cycle_columns(row: dict) -> str:
    period = f"{1e3 * row['dem_period_m']:.1f} +- {1e3 * row['dem_period_scatter_m']:.1f}"
    return (
        f"{row['dem_steady_periods']:>8d}{row['dem_periodicity_p']:>9.2g}{period:>15}"
        f"{row['dem_mean_n']:>8.3f}{row['dem_cycle_max_n']:>10.3f}{row['dem_max_n']:>8.3f}"
        f"{row['coulomb_limit_n']:>8.3f}"
    )


def _track_check_records(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from dpnc.config import ConfigError, load_config
    from dpnc.curves import read_summary
    from dpnc.track_check_records import read_track_check_records, record_against_eq4

    if args.series:
        parser.error("give track-check series or --records FOLDER, not both")
    paths = sorted((args.records / "runs").glob("*.json"))
    if not paths:
        parser.error(f"--records {str(args.records)!r}: no records in {str(args.records / 'runs')!r}")
    try:
        config = load_config(args.config)
    except (OSError, ConfigError) as error:
        parser.error(f"--config: {error}")
    try:
        table = read_track_check_records(paths)
        against = [record_against_eq4(read_summary(path, {}), config) for path in paths]
    except (ValueError, KeyError) as error:
        parser.error(f"--records {str(args.records)!r}: {error}")
    if args.json:
        print(_dumps({"rows": table.to_dict(orient="records"), "against_eq4": against}))
        return 0
    print(f"{len(table)} records in {args.records / 'runs'}; forces in N per disc layer, lengths in mm")
    print(f"{'fidelity':>13}{'v m/s':>8}{'lambda':>7}{'slip':>6}{_STEADY_CYCLE_HEADER}{'CPU h':>7}  commit")
    for row in table.to_dict(orient="records"):
        print(
            f"{row['fidelity']:>13}{row['shear_speed_m_s']:>8.4g}{row['grouser_ratio']:>7.3g}"
            f"{row['slip']:>6.3g}{_steady_cycle_columns(row)}{row['cpu_time_s'] / 3600:>7.2f}"
            f"  {row['commit']}"
        )
    _print_against_eq4(against)
    return 0


def _print_against_eq4(rows: list[dict]) -> None:
    """The records beside eq. 4 from the grouser scene's convergence records at their preset
    (dpnc.track_check_records.record_against_eq4), each figure +- its standard error."""

    def pm(value: float, error: float, digits: int) -> str:
        return f"{value:.{digits}f} +- {error:.{digits}f}" if math.isfinite(error) else f"{value:.{digits}f}"

    print(
        "\nagainst eq. 4 from the grouser scene's records (validation/convergence; Wong's hump law of "
        "each seed; +- standard errors):"
    )
    print(
        f"{'case':>32}{'seeds':>6}{'v m/s':>8}{'DEM mean':>18}{'eq. 4 mean':>18}{'DEM / eq. 4':>16}"
        f"{'DEM Fd/Fs':>16}{'eq. 4 Fd/Fs':>16}"
    )
    for row in rows:
        if not row["grouser_seeds"]:
            print(f"{row['case']:>32}  no grouser record at its preset: run {row['grouser_run']}_s<seed>")
            continue
        print(
            f"{row['case']:>32}{len(row['grouser_seeds']):>6}{row['grouser_speed_m_s']:>8.4g}"
            f"{pm(row['dem_mean_n'], row['dem_mean_se_n'], 4):>18}"
            f"{pm(row['eq4_mean_n'], row['eq4_mean_se_n'], 4):>18}"
            f"{pm(row['dem_over_eq4'], row['dem_over_eq4_se'], 2):>16}"
            f"{pm(row['dem_fd_over_fs'], row['dem_fd_over_fs_se'], 2):>16}"
            f"{pm(row['eq4_fd_over_fs'], row['eq4_fd_over_fs_se'], 3):>16}"
        )


def _track_check_command(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.records is not None:
        return _track_check_records(args, parser)
    if not args.series:
        parser.error("give one or more track-check series, or --records FOLDER")
    config = _read_config(args.config, parser, "soil")
    cohesion, friction_angle = _soil_strength(config, args.config, parser)
    rows = []
    for curve in args.series:
        summary = curve.with_suffix(".json")
        for path in (curve, summary):
            if not path.is_file():
                parser.error(
                    f"{str(curve)!r}: no such file {str(path)!r} "
                    "(a track-check series and the summary JSON beside it)"
                )
        try:
            series = read_track_series(curve, summary)
        except (ValueError, KeyError) as error:
            parser.error(f"{str(curve)!r} is not a track-check series: {error}")
        rows.append(
            {
                "series": str(curve),
                "grouser_ratio": series.ratio,
                "slip": series.slip,
                "spacing_m": series.spacing,
                "pitches_in_contact": series.pitches_in_contact,
                **dem_statistics(series, cohesion, friction_angle),
            }
        )
    if args.json:
        print(
            _dumps(
                {"cohesion_pa": cohesion, "friction_angle_deg": math.degrees(friction_angle), "rows": rows}
            )
        )
        return 0
    print(
        f"c = {cohesion:g} Pa, phi = {math.degrees(friction_angle):g} deg ({args.config}); "
        "forces in N per disc layer, lengths in mm"
    )
    print(f"{'lambda':>7}{'slip':>6}{'b':>7}{_STEADY_CYCLE_HEADER}  series")
    for row in rows:
        print(
            f"{row['grouser_ratio']:>7.3g}{row['slip']:>6.3g}{1e3 * row['spacing_m']:>7.1f}"
            f"{_steady_cycle_columns(row)}  {row['series']}"
        )
    return 0


def _convergence_command(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from dpnc.config import ConfigError, load_config
    from dpnc.convergence import RECORDS_FOLDER, ConvergenceStudy, missing_runs, write_convergence_tables
    from dpnc.scenes.estimates import estimated_shear_wall_time_s, scene_area_m2

    try:
        config = load_config(args.config)
    except (OSError, ConfigError) as error:
        parser.error(f"--config: {error}")
    study = ConvergenceStudy.from_config(config)
    runs = study.runs(config)
    filters = (
        (
            "--speed",
            args.speed,
            lambda run: math.isclose(run.shear_speed_m_s, args.speed),
            f"speeds {', '.join(f'{speed:g}' for speed in study.speeds_m_s)}, damping ladder "
            f"{study.damping_ladder_speed_m_s:g}",
        ),
        (
            "--damping",
            args.damping,
            lambda run: math.isclose(run.shear_local_damping, args.damping, abs_tol=1e-12),
            f"{study.shear_local_damping:g} and the damping ladder "
            f"{', '.join(f'{level:g}' for level in study.damping_ladder)}",
        ),
        (
            "--case",
            args.case,
            lambda run: run.case_name == args.case,
            ", ".join(dict.fromkeys(run.case_name for run in runs.values())),
        ),
    )
    for option, value, keep, accepted in filters:
        if value is None:
            continue
        runs = {name: run for name, run in runs.items() if keep(run)}
        if not runs:
            parser.error(
                f"{option}: no run of the study (with the other options) has {value!r} (accepted: {accepted})"
            )
    records = RECORDS_FOLDER / "runs"
    missing = missing_runs(runs, records, config)
    if args.tables:
        paths = sorted(records.glob("*.json"))
        write_convergence_tables(
            config,
            paths,
            RECORDS_FOLDER / "ladders.csv",
            RECORDS_FOLDER / "extrapolation.csv",
            preset_check_path=RECORDS_FOLDER / "preset_check.csv",
        )
        print(
            f"wrote {RECORDS_FOLDER}/ladders.csv, extrapolation.csv and preset_check.csv "
            f"from {len(paths)} records"
        )
        return 0
    if args.missing:
        for name in missing:
            print(f"results/convergence/records/{name}.json")
        return 0
    preset = config["fidelity_presets"][config["convergence"]["base_preset"]]
    print(f"{'speed m/s':>10}{'runs':>6}{'recorded':>10}{'missing':>9}{'est. shear h':>14}")
    for speed in sorted({run.shear_speed_m_s for run in runs.values()}, reverse=True):
        at_speed = [name for name, run in runs.items() if run.shear_speed_m_s == speed]
        left = [name for name in at_speed if name in missing]
        hours = (
            sum(
                estimated_shear_wall_time_s(
                    config,
                    preset["radius_scale"],
                    preset["shear_distance_mm"],
                    runs[name].shear_ramp_mm,
                    speed,
                    scene_area_m2(config, runs[name].scene),
                )
                for name in left
            )
            / 3600
        )
        print(f"{speed:>10g}{len(at_speed):>6}{len(at_speed) - len(left):>10}{len(left):>9}{hours:>14.2f}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``dpnc`` command line; returns the exit status (argparse errors exit with 2)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args, args.command_parser)
    except BrokenPipeError:
        # the reader went away (``dpnc traction ... | head``): nothing is left to print to, and
        # the interpreter's flush of stdout at exit must not fail again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
