"""Hardening (issue 26, point 5): every table the pipeline reads -- a scene's curve, a fits
table, a track-check series -- is checked when it is read, and bad data is refused with a
ValueError naming the file, the row and the column. Each defect is one of the issue's; the good
tables are synthetic (the repository ships no curves) with the columns the scenes and
:func:`dpnc.fitting.fits_table` write, and read exactly as before."""

from __future__ import annotations

import csv
import json
import logging
import math
import re
import runpy
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from dpnc.curves import DIRECT_SHEAR_COLUMNS, read_curve, read_scene_summary, read_table, summary_curve_rows
from dpnc.fitting import FITS_TAU_MAX_LIMIT_PA, fits_table, read_fits_table, track_laws_from_fits
from dpnc.io import write_json
from dpnc.track_check import read_track_series

REPO = Path(__file__).resolve().parent.parent
ROWS = 100
GROUSER_COLUMNS = (  # templates/grouser_shear.py.j2
    "shear_displacement_m",
    "shear_stress_pa",
    "shear_stress_fixed_base_pa",
    "normal_stress_pa",
    "sinkage_m",
    "unbalanced_force",
    "kinetic_energy_j",
    "intact_bonds",
    "time_s",
    "iteration",
)


def write_csv(path: Path, columns, rows) -> Path:
    """As the scenes' recorder writes (templates/partials/recorder.py.j2): repr of floats."""
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        writer.writerows([repr(float(row[name])) for name in columns] for row in rows)
    return path


def curve_rows(columns, rows=ROWS):
    """A DEM-like direct-shear or grouser-shear record: a rise to ~4 kPa over 5 mm at 25 kPa."""
    records = []
    for index in range(rows):
        j = 5e-5 * (index + 1)
        tau = 4e3 * -math.expm1(-j / 5e-4) + 300.0 * math.sin(7.0 * index)
        values = {
            "shear_displacement_m": j,
            "shear_stress_pa": tau,
            "shear_stress_moving_half_pa": tau + 500.0,
            "shear_stress_fixed_base_pa": tau - 80.0,
            "normal_stress_pa": 25e3 + 40.0 * math.cos(3.0 * index),
            "dilation_m": -1e-7 * index,
            "sinkage_m": 2e-6 * index,
            "unbalanced_force": 0.05 + 1e-3 * (index % 7),
            "kinetic_energy_j": 1e-6 * (1 + index % 5),
            "intact_bonds": 520 - index // 4,
            "time_s": 0.012 + 2.5e-4 * index,
            "iteration": 5324 + 123 * index,
        }
        records.append({name: values[name] for name in columns})
    return records


def write_curve(
    folder: Path, name="direct_shear_25kpa_seed1", columns=DIRECT_SHEAR_COLUMNS, normal_stress_pa=25e3
) -> Path:
    """A curve and, beside it, its summary (as results/<fidelity>/dem/ holds them), with the
    identity a direct-shear scene writes (templates/direct_shear.py.j2)."""
    curve = write_csv(folder / f"{name}.csv", columns, curve_rows(columns))
    (folder / f"{name}.json").write_text(
        json.dumps(
            {
                "curve_rows": ROWS,
                "particles": 900,
                "fidelity": "draft",
                "packing_seed": 1,
                "target_normal_stress_pa": normal_stress_pa,
            }
        )
    )
    return curve


FIT_PARAMETERS = {
    "janosi_hanamoto": {"tau_max_pa": 4.1e3, "K_m": 4.8e-4},
    "wong_peak": {"tau_max_pa": 3.9e3, "Kw_m": 1.9e-3},
    "wong_hump": {"tau_max_pa": 4.0e3, "Kw_m": 1.2e-3, "Kr": 0.9},
    "magic_formula": {"tau_max_pa": 4.0e3, "C": 1.4, "D_per_m": 900.0, "E": -0.8},
}
FIT_CURVES = ("grouser_shear_lambda0.4", "grouser_shear_lambda0.8")
FIT_RATIOS = {"grouser_shear_lambda0.4": 0.4, "grouser_shear_lambda0.8": 0.8}


def write_fits(folder: Path) -> Path:
    """A track-shear fits table with the columns of :func:`dpnc.fitting.fits_table`."""
    rows = [
        {
            "curve": curve,
            "law": law,
            **params,
            "r2": 0.93,
            "rmse_pa": 210.0,
            "aic": 1200.5,
            "bic": 1210.2,
            "n_samples": ROWS,
            "at_bound": "K" if law == "janosi_hanamoto" else "",
        }
        for curve in FIT_CURVES
        for law, params in FIT_PARAMETERS.items()
    ]
    path = folder / "grouser_shear_fits.csv"
    identity = {
        "fidelity": "draft",
        "packing_seed": 1,
        "target_normal_stress_pa": 3567.0,
        "grouser_height_m": 0.008,
    }
    rows = [{**row, **identity, "grouser_ratio": FIT_RATIOS[row["curve"]]} for row in rows]
    columns = fits_table(
        {curve: {} for curve in FIT_CURVES},
        {
            curve: {
                **identity,
                "grouser_ratio": FIT_RATIOS[curve],
                "grouser_spacing_m": 0.008 / FIT_RATIOS[curve],
            }
            for curve in FIT_CURVES
        },
    ).columns
    pd.DataFrame(rows, columns=columns).to_csv(path, index=False)
    return path


PITCHES, PERIODS, RECORDS, SPACING = 3, 6, 16, 0.01
SERIES_COLUMNS = (  # templates/track_check.py.j2
    "period",
    "steady",
    "phase_m",
    "time_s",
    "traction_n",
    *(f"grouser_{slot + 1}_force_n" for slot in range(PITCHES)),
    *(f"grouser_{slot + 1}_normal_n" for slot in range(PITCHES)),
    "normal_stress_pa",
    "shoe_entering",
    "sinkage_m",
    "kinetic_energy_j",
    "intact_bonds",
    "iteration",
)


def write_track_series(folder: Path) -> tuple[Path, Path]:
    """A track-check series.csv / summary.json pair with every column the scene writes."""
    rows = []
    for period in range(PERIODS):
        for record in range(RECORDS):
            phase = (record + 1) * SPACING / RECORDS
            values = {
                "period": period,
                "steady": float(period >= PITCHES),
                "phase_m": phase,
                "time_s": period * SPACING + phase,
                "traction_n": 0.05 + 0.02 * record / RECORDS,
                "normal_stress_pa": 3567.0 + record,
                "shoe_entering": 1.0 if record < 2 else 0.0,
                "sinkage_m": 1e-6 * record,
                "kinetic_energy_j": 8e-7,
                "intact_bonds": 470.0,
                "iteration": 20000 + 150 * (period * RECORDS + record),
            }
            for slot in range(PITCHES):
                values[f"grouser_{slot + 1}_force_n"] = 0.02 - 0.01 * slot
                values[f"grouser_{slot + 1}_normal_n"] = 0.01 + 0.001 * slot
            rows.append(values)
    curve, summary = folder / "lambda0.8_slip0.2.csv", folder / "lambda0.8_slip0.2.json"
    write_csv(curve, SERIES_COLUMNS, rows)
    summary.write_text(
        json.dumps(
            {
                "grouser_ratio": 0.8,
                "slip": 0.2,
                "grouser_spacing_m": SPACING,
                "pitches_in_contact": PITCHES,
                "width_m": 1e-3,
                "normal_stress_pa": 3567.0,
                "track_speed_m_s": 1.0,
                "grouser_height_m": 0.008,
                "curve_rows": len(rows),
            }
        )
    )
    return curve, summary


# ---- editing a good table into a bad one --------------------------------------------------------


def lines_of(path: Path) -> list[str]:
    return path.read_text().splitlines()


def write_lines(path: Path, lines) -> None:
    path.write_text("\r\n".join(lines) + "\r\n")


def set_cell(path: Path, row: int, column: str, text: str) -> None:
    """Row numbers as the refusals count them: the header is row 1."""
    lines = lines_of(path)
    cells = next(csv.reader([lines[row - 1]]))
    cells[next(csv.reader([lines[0]])).index(column)] = text
    lines[row - 1] = ",".join(cells)
    write_lines(path, lines)


def cut_mid_row(path: Path, row: int, cells_kept: int) -> str:
    """The file ends within ``row``, after ``cells_kept`` cells and half of the next one (an
    interrupted write); returns the name of the first missing column."""
    lines = lines_of(path)
    header = lines[0].split(",")
    cells = lines[row - 1].split(",")
    text = ",".join(cells[:cells_kept]) + "," + cells[cells_kept][: len(cells[cells_kept]) // 2]
    path.write_text("\r\n".join(lines[: row - 1] + [text]))
    return header[cells_kept + 1]


def insert_bytes(path: Path, row: int, column: str, junk: bytes) -> None:
    lines = path.read_bytes().split(b"\n")  # the scenes end lines in \r\n, pandas in \n
    header = lines[0].decode().rstrip("\r").split(",")
    cells = lines[row - 1].split(b",")
    index = header.index(column)
    cells[index] = cells[index][:3] + junk + cells[index][3:]
    lines[row - 1] = b",".join(cells)
    path.write_bytes(b"\n".join(lines))


def swap_rows(path: Path, first: int, second: int) -> None:
    lines = lines_of(path)
    lines[first - 1], lines[second - 1] = lines[second - 1], lines[first - 1]
    write_lines(path, lines)


def keep_rows(path: Path, rows: int) -> None:
    write_lines(path, lines_of(path)[: rows + 1])


def refusal(read, path: Path, row: int | None, column: str | None, *phrases: str) -> str:
    """Reading ``path`` raises ValueError naming the file, the row, the column and ``phrases``."""
    with pytest.raises(ValueError) as raised:
        read(path)
    message = str(raised.value)
    assert str(path) in message
    if row is not None:
        assert re.search(rf"\brow {row}\b", message), message
    if column is not None:
        assert f"column '{column}'" in message, message
    for phrase in phrases:
        assert phrase in message, message
    assert "(accepted: " in message, message
    return message


def read_checked_curve(path: Path):
    return read_curve(path, expected_rows=summary_curve_rows(path))


# ---- the defects every reader refuses alike ------------------------------------------------------


def read_series(path: Path):
    return read_track_series(path, path.with_suffix(".json"))


def write_series_csv(folder: Path) -> Path:
    return write_track_series(folder)[0]


@dataclass(frozen=True)
class Kind:
    """A kind of table: how to write a good one, how to read it, and a row and a number column
    of it for the defects."""

    write: Callable[[Path], Path]
    read: Callable[[Path], object]
    row: int
    column: str


KINDS = {
    "curve": Kind(write_curve, read_checked_curve, 51, "shear_stress_pa"),
    "fits table": Kind(write_fits, read_fits_table, 8, "tau_max_pa"),
    "track series": Kind(write_series_csv, read_series, 50, "traction_n"),
}
kinds = pytest.mark.parametrize("kind", sorted(KINDS))


@kinds
def test_a_table_truncated_mid_row_is_refused_naming_the_first_missing_column(tmp_path, kind):
    # numpy said "the number of columns changed from 10 to 9 at row 50" without naming the file
    table = KINDS[kind]
    path = table.write(tmp_path)
    missing = cut_mid_row(path, table.row, 3)
    refusal(table.read, path, table.row, missing, "missing", "cut mid-row")


@kinds
def test_a_text_cell_is_refused(tmp_path, kind):
    table = KINDS[kind]
    path = table.write(tmp_path)
    set_cell(path, table.row, table.column, "abc")
    refusal(table.read, path, table.row, table.column, "'abc' is not a number")


@kinds
@pytest.mark.parametrize("junk", [b"\xff\xfe\x9c", b"\xc3\x28", b"\x00\x00"])
def test_binary_bytes_are_refused(tmp_path, kind, junk):
    table = KINDS[kind]
    path = table.write(tmp_path)
    insert_bytes(path, table.row, table.column, junk)
    refusal(table.read, path, table.row, table.column, f"byte {junk[0]:#04x}", "not UTF-8 text")


@kinds
def test_an_extra_cell_is_refused(tmp_path, kind):
    table = KINDS[kind]
    path = table.write(tmp_path)
    lines = lines_of(path)
    lines[table.row - 1] += ",0.5,0.5"
    write_lines(path, lines)
    refusal(table.read, path, table.row, None, "2 more than the header", "the last named column is")


@kinds
@pytest.mark.parametrize("cell", ["nan", "NaN", "inf", "-Infinity", "1e999", ""])
def test_a_non_finite_or_empty_cell_is_refused(tmp_path, kind, cell):
    table = KINDS[kind]
    path = table.write(tmp_path)
    set_cell(path, table.row, table.column, cell)
    refusal(table.read, path, table.row, table.column, "not finite" if cell else "empty")


@kinds
def test_a_row_set_to_1e12_is_refused(tmp_path, kind):
    # a curve's passed through the calibration to c = -22,727,263 kPa and phi = 90 deg, exit 0
    table = KINDS[kind]
    path = table.write(tmp_path)
    set_cell(path, table.row, table.column, "1e12")
    refusal(table.read, path, table.row, table.column, "1e+12", "outside the physical range")


@kinds
def test_a_column_named_twice_is_refused(tmp_path, kind):
    table = KINDS[kind]
    path = table.write(tmp_path)
    lines = lines_of(path)
    header = lines[0].split(",")
    lines[0] = ",".join([header[0], header[0], *header[2:]])
    write_lines(path, lines)
    refusal(table.read, path, 1, header[0], "named twice, as columns 1 and 2")


# ---- curves ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name,columns",
    [("direct_shear_25kpa_seed1", DIRECT_SHEAR_COLUMNS), ("grouser_shear_lambda0.8", GROUSER_COLUMNS)],
)
def test_a_good_curve_reads_exactly_as_before(tmp_path, name, columns):
    path = write_curve(tmp_path, name, columns)
    curve = read_checked_curve(path)
    before = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)  # the reader until issue 26
    assert curve.name == name
    assert list(curve.columns) == list(columns)
    for index, column in enumerate(columns):
        np.testing.assert_array_equal(curve.columns[column], before[:, index])
    assert summary_curve_rows(path) == ROWS


def test_unsorted_rows_and_a_repeated_displacement_are_refused(tmp_path):
    path = write_curve(tmp_path)
    swap_rows(path, 30, 31)
    refusal(
        read_curve,
        path,
        31,
        "shear_displacement_m",
        "not in order",
        "on row 30",
        "strictly increasing shear_displacement_m",
    )
    path = write_curve(tmp_path)
    lines = lines_of(path)
    lines[44] = lines[43]
    write_lines(path, lines)
    refusal(read_curve, path, 45, "shear_displacement_m", "not in order")


def test_a_curve_row_set_to_1e12_throughout_is_refused_at_its_displacement(tmp_path):
    path = write_curve(tmp_path)
    lines = lines_of(path)
    lines[49] = ",".join(["1e12"] * len(DIRECT_SHEAR_COLUMNS))
    write_lines(path, lines)
    refusal(read_curve, path, 50, "shear_displacement_m", "outside the physical range", "[-1, 1] m")


@pytest.mark.parametrize(
    "kind,column,value,accepted",
    [
        ("curve", "shear_stress_pa", "-2e8", "[-1e+08, 1e+08] Pa"),
        ("curve", "dilation_m", "-2.5", "[-1, 1] m"),
        ("curve", "kinetic_energy_j", "-1e-6", "[0, inf) J"),
        ("curve", "intact_bonds", "12.5", "a whole number"),
        ("curve", "iteration", "-1.0", "[0, inf)"),
        ("track series", "traction_n", "-1e9", "[-1e+08, 1e+08] N"),
        ("track series", "steady", "0.5", "0 (no) or 1 (yes)"),
        ("track series", "period", "2.5", "a whole number"),
        ("track series", "shoe_entering", "1.5", "[0, 1]"),
    ],
)
def test_a_value_outside_its_columns_range_is_refused(tmp_path, kind, column, value, accepted):
    table = KINDS[kind]
    path = table.write(tmp_path)
    set_cell(path, 40, column, value)
    refusal(table.read, path, 40, column, "outside the physical range", accepted)


@pytest.mark.parametrize("kind,rows", [("curve", ROWS), ("track series", PERIODS * RECORDS)])
def test_a_table_cut_to_30_of_the_rows_its_summary_says_is_refused(tmp_path, kind, rows):
    table = KINDS[kind]
    path = table.write(tmp_path)
    keep_rows(path, 30)
    if kind == "curve":
        assert len(read_curve(path).shear_stress) == 30  # without the summary: a good, short curve
    refusal(table.read, path, 32, None, "ends after 30 rows", f"says {rows} (curve_rows)")


def test_more_rows_than_the_summary_says_are_refused(tmp_path):
    path = write_curve(tmp_path)
    (tmp_path / "direct_shear_25kpa_seed1.json").write_text(json.dumps({"curve_rows": 90}))
    refusal(read_checked_curve, path, 92, None, "10 row(s) beyond the 90")


def test_the_summary_of_a_runs_curve_csv_is_its_summary_json(tmp_path):
    path = write_csv(tmp_path / "curve.csv", DIRECT_SHEAR_COLUMNS, curve_rows(DIRECT_SHEAR_COLUMNS))
    assert summary_curve_rows(path) is None
    (tmp_path / "summary.json").write_text(json.dumps({"curve_rows": ROWS}))
    assert summary_curve_rows(path) == ROWS
    (tmp_path / "summary.json").write_text(json.dumps({"curve_rows": "many"}))
    with pytest.raises(ValueError, match=r"summary\.json, key 'curve_rows': 'many' is not a row count"):
        summary_curve_rows(path)
    (tmp_path / "summary.json").write_bytes(b"\x89PNG\r\n")
    with pytest.raises(ValueError, match=r"summary\.json: not a JSON summary"):
        summary_curve_rows(path)


def test_a_missing_column_no_header_and_no_rows_are_refused(tmp_path):
    path = write_csv(
        tmp_path / "curve.csv",
        ("shear_displacement_m", "normal_stress_pa"),
        curve_rows(("shear_displacement_m", "normal_stress_pa")),
    )
    refusal(read_curve, path, 1, None, "missing column(s) 'shear_stress_pa'")
    path.write_text("")
    refusal(read_curve, path, 1, None, "no header")
    path.write_text(",".join(DIRECT_SHEAR_COLUMNS) + "\r\n")
    refusal(read_curve, path, 2, None, "no rows")


# ---- fits tables ---------------------------------------------------------------------------------


def test_a_good_fits_table_reads_exactly_as_before(tmp_path):
    path = write_fits(tmp_path)
    table = read_fits_table(path, curves=FIT_CURVES)
    pd.testing.assert_frame_equal(table, pd.read_csv(path), check_exact=True)
    laws = track_laws_from_fits(table, "magic_formula", 0.008)
    assert sorted(laws) == sorted(FIT_CURVES)
    assert laws["grouser_shear_lambda0.8"][0] == pytest.approx(0.8)


def test_a_missing_parameter_column_is_refused_naming_the_law(tmp_path):
    path = write_fits(tmp_path)
    pd.read_csv(path).drop(columns="E").to_csv(path, index=False)  # was KeyError: 'E'
    refusal(read_fits_table, path, 5, "E", "law 'magic_formula' needs it", "tau_max_pa, C, D_per_m, E")


def test_tau_max_of_1e30_is_refused(tmp_path):
    # it gave a traction of 2.8e30 N
    path = write_fits(tmp_path)
    set_cell(path, 9, "tau_max_pa", "1e30")
    refusal(
        read_fits_table,
        path,
        9,
        "tau_max_pa",
        "outside the physical range",
        f"[0, {FITS_TAU_MAX_LIMIT_PA:g}] Pa: peak shear stress",
    )


@pytest.mark.parametrize(
    "row,column,value,accepted",
    [
        (5, "E", "1.0", "(-inf, 1)"),
        (5, "C", "2.5", "[1, 2]"),
        (4, "Kr", "0", "(0, 1]"),
        (2, "K_m", "-1e-3", "(0, inf) m"),
        (5, "tau_max_pa", "-10", "[0, 1e+08] Pa"),
    ],
)
def test_a_parameter_outside_the_laws_range_is_refused_with_the_range(tmp_path, row, column, value, accepted):
    path = write_fits(tmp_path)
    set_cell(path, row, column, value)
    refusal(read_fits_table, path, row, column, "outside the physical range", accepted)


def test_an_unknown_law_or_curve_and_a_repeated_fit_are_refused(tmp_path):
    path = write_fits(tmp_path)
    set_cell(path, 3, "law", "wong")
    refusal(read_fits_table, path, 3, "law", "'wong' is not a shear law", "janosi_hanamoto, magic_formula")
    path = write_fits(tmp_path)
    refusal(
        lambda p: read_fits_table(p, curves=FIT_CURVES[:1]),
        path,
        6,
        "curve",
        "'grouser_shear_lambda0.8' is not a curve of this study",
    )
    set_cell(path, 8, "law", "wong_peak")  # lambda 0.8's wong_hump row: its wong_peak is row 7
    refusal(read_fits_table, path, 8, "law", "fitted with wong_peak again (first on row 7)")


def test_unsorted_fits_rows_are_read_as_they_stand(tmp_path):
    """A fits table has no order: rows are looked up by curve and law."""
    path = write_fits(tmp_path)
    swap_rows(path, 2, 9)
    pd.testing.assert_frame_equal(read_fits_table(path), pd.read_csv(path))


def test_a_bad_grouser_ratio_or_metric_is_refused(tmp_path):
    path = write_fits(tmp_path)
    assert read_fits_table(path)["grouser_ratio"].tolist() == [0.4] * 4 + [0.8] * 4
    set_cell(path, 6, "grouser_ratio", "-0.8")
    refusal(read_fits_table, path, 6, "grouser_ratio", "outside its physical range")
    path = write_fits(tmp_path)
    set_cell(path, 3, "grouser_height_m", "")
    read_fits_table(path)  # an empty identity cell is read where the reader does not need it
    refusal(partial(read_fits_table, identity=("grouser_height_m",)), path, 3, "grouser_height_m", "empty")
    path = write_fits(tmp_path)
    set_cell(path, 4, "r2", "good")
    refusal(read_fits_table, path, 4, "r2", "'good' is not a number")


# ---- track-check series --------------------------------------------------------------------------


def test_a_good_series_reads_exactly_as_before(tmp_path):
    curve, summary = write_track_series(tmp_path)
    series = read_track_series(curve, summary)
    before = pd.read_csv(curve)
    before["unrolled_phase_m"] = before["period"] * SPACING + before["phase_m"]
    pd.testing.assert_frame_equal(series.frame, before, check_exact=True)
    assert (series.ratio, series.pitches_in_contact, series.spacing) == (0.8, PITCHES, SPACING)


def test_the_shipped_synthetic_series_still_reads(tmp_path):
    from track_series import sawtooth, write_series

    series = write_series(tmp_path, sawtooth)
    assert len(series.frame) == 6 * 32


def test_unsorted_series_rows_are_refused(tmp_path):
    curve = write_series_csv(tmp_path)
    swap_rows(curve, 20, 21)  # within a period
    refusal(
        read_series, curve, 21, "phase_m", "not in order", "strictly increasing phase_m where period is equal"
    )
    curve = write_series_csv(tmp_path)
    swap_rows(curve, 2, 2 + RECORDS)  # a later period's row first
    refusal(read_series, curve, 3, "period", "not in order")


def test_a_missing_series_column_is_refused(tmp_path):
    curve = write_series_csv(tmp_path)
    pd.read_csv(curve).drop(columns="steady").to_csv(curve, index=False)
    refusal(read_series, curve, 1, None, "missing column(s) 'steady'")


def test_a_summary_without_a_key_the_check_needs_is_refused(tmp_path):
    curve, summary = write_track_series(tmp_path)
    record = json.loads(summary.read_text())
    del record["width_m"]
    summary.write_text(json.dumps(record))
    with pytest.raises(ValueError, match=re.escape(f"{summary}, key 'width_m': missing")):
        read_track_series(curve, summary)


# ---- scene summaries: what the scene was (issue 30, point 3) --------------------------------------


def test_a_scene_summary_gives_the_scenes_identity(tmp_path):
    curve = write_curve(tmp_path, "any_name_at_all", normal_stress_pa=75e3)
    summary = read_scene_summary(curve, "direct_shear")
    assert (summary["target_normal_stress_pa"], summary["packing_seed"], summary["fidelity"]) == (
        75e3,
        1,
        "draft",
    )


@pytest.mark.parametrize(
    "key, value, phrase",
    [
        ("target_normal_stress_pa", None, "missing"),
        ("target_normal_stress_pa", -25e3, "outside its physical range (accepted: > 0 Pa)"),
        ("target_normal_stress_pa", "25", "is not a finite number"),
        ("packing_seed", 1.5, "a whole number >= 0"),
        ("packing_seed", True, "is not a finite number"),
        ("fidelity", 3, "is not text"),
        ("fidelity", "../x", "a fidelity preset's name"),
        ("particles", float("nan"), "NaN or infinity is not a finite number"),
        ("curve_rows", float("inf"), "is not a finite number"),
    ],
)
def test_a_bad_scene_summary_is_refused_naming_the_key(tmp_path, key, value, phrase):
    curve = write_curve(tmp_path)
    path = curve.with_suffix(".json")
    summary = json.loads(path.read_text())
    if value is None:
        del summary[key]
    else:
        summary[key] = value
    path.write_text(json.dumps(summary))  # Python writes NaN and Infinity, which are not JSON
    with pytest.raises(ValueError) as raised:
        read_scene_summary(curve, "direct_shear")
    assert f"{path}, key {key!r}" in str(raised.value) and phrase in str(raised.value)
    assert "(accepted: " in str(raised.value)


def test_a_curve_without_its_summary_is_refused_naming_the_curve(tmp_path):
    curve = write_curve(tmp_path)
    curve.with_suffix(".json").unlink()
    with pytest.raises(ValueError, match=re.escape(f"{curve}: no scene summary beside it")):
        read_scene_summary(curve, "direct_shear")


@pytest.mark.parametrize("cell", ["inf", "-Infinity", "nan"])
def test_a_study_table_with_a_non_finite_cell_is_refused(tmp_path, cell):
    """The report's other tables (traction, trend, fidelity, convergence): an empty cell is a
    missing value, a NaN or an infinity written out is refused naming the cell."""
    path = tmp_path / "traction.csv"
    pd.DataFrame({"curve": ["a", "b"], "mean_n": [1.0, None], "fluctuation": [0.1, 0.2]}).to_csv(
        path, index=False
    )
    assert read_table(path, ("curve",))["mean_n"].isna().tolist() == [False, True]
    set_cell(path, 3, "fluctuation", cell)
    refusal(read_table, path, 3, "fluctuation", "is not a finite number")


def test_json_outputs_are_strict_json(tmp_path):
    """Issue 26, point 3: a NaN or infinity is written as null, never as NaN."""
    path = tmp_path / "out.json"
    write_json(path, {"a": float("nan"), "b": [1.0, float("-inf")], "c": np.float64(2.5)})
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"a": None, "b": [1.0, None], "c": 2.5}


def test_the_fits_table_carries_each_curves_identity_from_its_summary(tmp_path, root_logging):
    """fit_laws writes the scene's lambda and normal stress from the summary, whatever the
    curve's file is called."""
    curves = [
        write_curve(tmp_path, name, normal_stress_pa=sigma)
        for name, sigma in (("first", 25e3), ("second", 100e3))
    ]
    output = SimpleNamespace(
        table=tmp_path / "fits.csv", fig_classical=tmp_path / "f8.png", fig_magic=tmp_path / "f9.png"
    )
    run_script(
        "fit_laws",
        input=SimpleNamespace(curves=[str(path) for path in curves]),
        wildcards=SimpleNamespace(kind="direct_shear"),
        params=SimpleNamespace(seed=0),
        output=output,
        log=[str(tmp_path / "log.txt")],
    )
    table = read_fits_table(output.table, identity=("target_normal_stress_pa",))
    stress = table.groupby("curve")["target_normal_stress_pa"].first()
    assert stress.to_dict() == {"first": 25e3, "second": 100e3}
    assert set(table["fidelity"]) == {"draft"}


# ---- the workflow scripts refuse them too --------------------------------------------------------


@pytest.fixture
def root_logging():
    """The scripts configure the root logger: put it back."""
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    yield
    for handler in root.handlers:
        if handler not in handlers:
            handler.close()
    root.handlers[:], root.level = handlers, level


def run_script(name: str, **snakemake) -> None:
    runpy.run_path(
        str(REPO / "workflow" / "scripts" / f"{name}.py"),
        init_globals={"snakemake": SimpleNamespace(**snakemake)},
    )


def calibration_params(config) -> SimpleNamespace:
    """The params of rule calibration_check (workflow/rules/direct_shear.smk)."""
    soil, calibration = config["soil"], config["calibration"]
    return SimpleNamespace(
        cohesion_kpa=soil["cohesion_kpa"],
        friction_angle_deg=soil["friction_angle_deg"],
        peak_window_mm=calibration["peak_window_mm"],
        cohesion_tolerance=calibration["cohesion_tolerance"],
        friction_angle_tolerance_deg=calibration["friction_angle_tolerance_deg"],
    )


@pytest.mark.parametrize(
    "defect,where",
    [
        (lambda path: set_cell(path, 50, "shear_stress_pa", "1e12"), "row 50, column 'shear_stress_pa'"),
        (lambda path: keep_rows(path, 30), "row 32: missing: the file ends after 30"),
    ],
    ids=["a row set to 1e12", "cut to 30 of its 100 rows"],
)
def test_the_calibration_check_refuses_a_bad_curve_naming_it(tmp_path, config, root_logging, defect, where):
    stresses = [25, 50, 75, 100]
    curves = [
        write_curve(tmp_path, f"direct_shear_{sigma}kpa_seed1", normal_stress_pa=1e3 * sigma)
        for sigma in stresses
    ]
    defect(curves[2])
    output = SimpleNamespace(
        peaks=tmp_path / "peaks.csv", check=tmp_path / "check.json", figure=tmp_path / "figure.png"
    )
    with pytest.raises(ValueError, match=re.escape(f"{curves[2]}, {where}")):
        run_script(
            "calibration_check",
            input=SimpleNamespace(curves=[str(path) for path in curves]),
            params=calibration_params(config),
            output=output,
            log=[str(tmp_path / "log.txt")],
        )
    assert not output.check.exists()


def test_the_traction_study_refuses_tau_max_of_1e30(tmp_path, config, root_logging):
    fits = write_fits(tmp_path)
    set_cell(fits, 9, "tau_max_pa", "1e30")
    params = {
        "vehicle": config["vehicle"],
        "slips": [0.2],
        "phases": 16,
        "fluctuation_limit": 0.1,
        "law": "magic_formula",
    }
    with pytest.raises(ValueError, match=re.escape(f"{fits}, row 9, column 'tau_max_pa'")):
        run_script(
            "traction_study",
            input=SimpleNamespace(fits=str(fits)),
            params=SimpleNamespace(**params, get=params.get),
            output=SimpleNamespace(),
            log=[str(tmp_path / "log.txt")],
        )
