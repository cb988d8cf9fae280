"""The curves that the DEM scenes write (CSV, one row per record interval, SI units): reading
them, and the figures read off them (peak, residual, displacement at the peak).

The readers check what they read (issue 26): :func:`read_csv_cells` the shape of a CSV (text,
header, one cell per column), :func:`read_numeric_csv` its numbers (finite, inside each
column's physical range, rows in order, as many as the scene's summary says), and every
refusal is a ValueError ``<file>, row <n>, column '<name>': <what is wrong> (accepted: ...)``.
:mod:`dpnc.fitting` (fits tables) and :mod:`dpnc.track_check` (track-check series) read their
tables with the same functions."""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from dpnc.laws import ParameterRange

DIRECT_SHEAR_COLUMNS = (
    "shear_displacement_m",
    "shear_stress_pa",
    "shear_stress_moving_half_pa",
    "normal_stress_pa",
    "dilation_m",
    "unbalanced_force",
    "kinetic_energy_j",
    "intact_bonds",
    "time_s",
    "iteration",
)


@dataclass(frozen=True)
class ShearCurve:
    """A shear stress - shear displacement curve with the figures recorded beside it (SI)."""

    name: str
    columns: dict[str, np.ndarray]

    @property
    def shear_displacement(self) -> np.ndarray:
        """m"""
        return self.columns["shear_displacement_m"]

    @property
    def shear_stress(self) -> np.ndarray:
        """Pa, read on the stationary half of the box."""
        return self.columns["shear_stress_pa"]

    @property
    def normal_stress(self) -> np.ndarray:
        """Pa"""
        return self.columns["normal_stress_pa"]


def read_curve(
    path: Path | str, required=("shear_displacement_m", "shear_stress_pa"), expected_rows: int | None = None
) -> ShearCurve:
    """Read a scene's curve CSV, checked by :func:`read_numeric_csv` (rows in increasing
    ``shear_displacement_m``); ``expected_rows``, when given, is the row count the scene wrote
    (its summary's ``curve_rows``: :func:`summary_curve_rows`). A bad file raises ValueError
    naming the file, the row and the column."""
    path = Path(path)
    cells, table = read_numeric_csv(
        path, required, order=("shear_displacement_m",), expected_rows=expected_rows
    )
    return ShearCurve(
        name=path.stem, columns={name: table[:, index] for index, name in enumerate(cells.header)}
    )


def summary_beside(curve_path: Path | str) -> Path | None:
    """The scene summary written with a curve, if there is one: ``<stem>.json`` beside it (the
    workflow's ``results/<fidelity>/dem/<name>.csv`` and ``.json``), else ``summary.json`` in
    the folder of a run's ``curve.csv`` or ``series.csv`` (the scene's own names)."""
    curve_path = Path(curve_path)
    candidates = [curve_path.with_suffix(".json")]
    if curve_path.name in ("curve.csv", "series.csv"):
        candidates.append(curve_path.parent / "summary.json")
    return next((candidate for candidate in candidates if candidate.is_file()), None)


def summary_curve_rows(curve_path: Path | str, summary_path: Path | str | None = None) -> int | None:
    """The ``curve_rows`` (rows the scene wrote) of a curve's summary, for
    ``read_curve(..., expected_rows=...)``; the summary is ``summary_path`` or the one
    :func:`summary_beside` the curve. None when there is no summary or it has no ``curve_rows``;
    ValueError naming the summary for one that is not JSON or a count that is not a whole
    number >= 0."""
    summary_path = summary_beside(curve_path) if summary_path is None else Path(summary_path)
    if summary_path is None:
        return None
    rows = read_summary(summary_path, {}).get("curve_rows")
    if rows is None:
        return None
    if isinstance(rows, bool) or not isinstance(rows, (int, float)) or not _is_whole(rows) or rows < 0:
        raise ValueError(
            f"{summary_path}, key 'curve_rows': {rows!r} is not a row count (accepted: a whole number >= 0)"
        )
    return int(rows)


# ---- validating summary reader ---------------------------------------------------------------


@dataclass(frozen=True)
class SummaryKey:
    """A key a reader needs from a scene's summary: ``holds(value)`` for a value inside its
    physical range, ``accepted`` that range in words; a ``name`` is text (a label such as the
    preset's name), else a finite number (not a bool)."""

    holds: Callable[[Any], bool]
    accepted: str
    name: bool = False


def positive_key(accepted: str) -> SummaryKey:
    """A summary number that must be > 0 (``accepted``: the range in words, with the unit)."""
    return SummaryKey(lambda value: value > 0, accepted)


def whole_number_key(least: int) -> SummaryKey:
    """A summary count: a whole number >= ``least``."""
    return SummaryKey(lambda value: value >= least and _is_whole(value), f"a whole number >= {least}")


PRESET_NAME = SummaryKey(
    lambda value: re.fullmatch(r"[A-Za-z0-9_-]{1,64}", value) is not None,
    "a fidelity preset's name (letters, digits, _ and -)",
    name=True,
)
# What each scene's summary says it is (templates/direct_shear.py.j2, grouser_shear.py.j2): the
# scene's identity travels from the run to the report in these keys, never in a file name.
SCENE_SUMMARY_KEYS: dict[str, dict[str, SummaryKey]] = {
    "direct_shear": {
        "fidelity": PRESET_NAME,
        "packing_seed": whole_number_key(0),
        "target_normal_stress_pa": positive_key("> 0 Pa"),
        "curve_rows": whole_number_key(0),
    },
    "grouser_shear": {
        "fidelity": PRESET_NAME,
        "packing_seed": whole_number_key(0),
        "target_normal_stress_pa": positive_key("> 0 Pa"),
        "grouser_ratio": positive_key("h / b > 0"),
        "grouser_height_m": positive_key("> 0 m"),
        "grouser_spacing_m": positive_key("> 0 m"),
        "grouser_count": whole_number_key(2),
        "curve_rows": whole_number_key(0),
    },
}


def _non_finite_keys(value: Any, where: str = "") -> list[str]:
    """The key paths (``a.b[2]``) of the NaN and +-inf numbers in a parsed JSON document."""
    if isinstance(value, dict):
        return [
            found
            for key, item in value.items()
            for found in _non_finite_keys(item, f"{where}.{key}" if where else str(key))
        ]
    if isinstance(value, list):
        return [
            found for index, item in enumerate(value) for found in _non_finite_keys(item, f"{where}[{index}]")
        ]
    return [where] if isinstance(value, float) and not math.isfinite(value) else []


def read_summary(path: Path | str, keys: Mapping[str, SummaryKey]) -> dict[str, Any]:
    """A scene's summary (JSON), with each of ``keys`` present and inside its range.

    ValueError naming the file (and the key) for: bytes that are not UTF-8 JSON, a document
    that is not an object, a missing key, a value of the wrong type (text for a name, a finite
    number otherwise) or outside its range, and NaN or Infinity under any key (not JSON, though
    Python's json module reads them). Other keys are returned as they are."""
    path = Path(path)
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, ValueError) as error:
        raise ValueError(
            f"{path}: not a JSON summary ({error}) (accepted: the scene's summary.json, strict JSON)"
        ) from None
    if not isinstance(summary, dict):
        raise ValueError(
            f"{path}: a JSON {type(summary).__name__}, not an object (accepted: the scene's summary.json)"
        )
    for key, check in keys.items():
        if key not in summary:
            raise ValueError(
                f"{path}, key {key!r}: missing (accepted: the scene's summary.json, "
                f"which has it: rerun the scene if it predates the key)"
            )
        value = summary[key]
        if check.name:
            well_typed = isinstance(value, str)
        else:
            well_typed = (
                not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
            )
        if not well_typed:
            raise ValueError(
                f"{path}, key {key!r}: {value!r} is not "
                f"{'text' if check.name else 'a finite number'} (accepted: {check.accepted})"
            )
        if not check.holds(value):
            raise ValueError(
                f"{path}, key {key!r}: {value!r} is outside its physical range (accepted: {check.accepted})"
            )
    non_finite = _non_finite_keys(summary)
    if non_finite:
        raise ValueError(
            f"{path}, key {non_finite[0]!r}: NaN or infinity is not a finite number "
            f"(accepted: a finite number, or null where the scene has no value: JSON "
            f"cannot hold NaN)"
        )
    return summary


def read_scene_summary(curve_path: Path | str, scene: str) -> dict[str, Any]:
    """The summary of the ``scene`` that wrote a curve (:func:`summary_beside` it), read by
    :func:`read_summary` with the scene's :data:`SCENE_SUMMARY_KEYS`; ValueError naming the
    curve where there is none."""
    summary_path = summary_beside(curve_path)
    if summary_path is None:
        raise ValueError(
            f"{curve_path}: no scene summary beside it (accepted: the curve's "
            f"<name>.json, or summary.json in a run folder)"
        )
    return read_summary(summary_path, SCENE_SUMMARY_KEYS[scene])


# ---- validating CSV readers ------------------------------------------------------------------
# Row numbers are those of the file as a text editor or a spreadsheet shows it: the header is
# row 1, the first record row 2.


def table_error(
    path: Path | str, row: int | None, column: str | None, problem: str, accepted: str
) -> ValueError:
    """``<file>, row <n>, column '<name>': <problem> (accepted: <accepted>)``, without the row or
    the column where the defect has none."""
    where = (
        str(path)
        + ("" if row is None else f", row {row}")
        + ("" if column is None else f", column {column!r}")
    )
    return ValueError(f"{where}: {problem} (accepted: {accepted})")


@dataclass(frozen=True)
class CsvCells:
    """A CSV file checked for shape: UTF-8 text, a header of distinct names, and every row with
    one cell per column. ``rows`` pairs each row's number in the file with its cells (blank lines
    are skipped, as numpy and pandas skip them)."""

    path: Path
    text: str
    header: tuple[str, ...]
    rows: tuple[tuple[int, tuple[str, ...]], ...]

    def error(self, row: int | None, column: str | None, problem: str, accepted: str) -> ValueError:
        return table_error(self.path, row, column, problem, accepted)


def read_csv_cells(path: Path | str, required: Sequence[str] = ()) -> CsvCells:
    """Read a CSV as text cells, refusing (ValueError naming the file, the row and the column)
    bytes that are not UTF-8 text or a NUL byte (a binary file), a missing or empty header, a
    column named twice or not named, a missing ``required`` column, a row with more or fewer
    cells than the header (a file cut mid-row, an extra cell) and a file without rows."""
    path = Path(path)
    data = path.read_bytes()
    if b"\0" in data:
        raise _binary_error(path, data, data.index(b"\0"))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise _binary_error(path, data, error.start) from None
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        lines = [(reader.line_num, tuple(cells)) for cells in reader]
    except csv.Error as error:
        raise table_error(
            path,
            reader.line_num + 1,
            None,
            f"not CSV: {error}",
            "comma-separated cells, quoted where they hold a comma",
        ) from None
    if not lines or not lines[0][1]:
        raise table_error(path, 1, None, "no header", "a first row naming the columns")
    header = lines[0][1]
    for index, name in enumerate(header):
        if not name.strip():
            raise table_error(path, 1, None, f"column {index + 1} has no name", "a name for every column")
        if name in header[:index]:
            raise table_error(
                path,
                1,
                name,
                f"named twice, as columns {header.index(name) + 1} and {index + 1}",
                "each column named once",
            )
    missing = [name for name in required if name not in header]
    if missing:
        raise table_error(
            path,
            1,
            None,
            f"missing column(s) {', '.join(map(repr, missing))}",
            f"a header with {', '.join(required)}",
        )
    rows = tuple((number, cells) for number, cells in lines[1:] if cells)
    width = f"{len(header)} cells, one per column"
    for number, cells in rows:
        if len(cells) < len(header):
            raise table_error(
                path,
                number,
                header[len(cells)],
                f"missing: the row ends after {len(cells)} of the header's "
                f"{len(header)} columns (a file cut mid-row?)",
                width,
            )
        if len(cells) > len(header):
            raise table_error(
                path,
                number,
                None,
                f"{len(cells)} cells, {len(cells) - len(header)} more than the "
                f"header's columns (the last named column is {header[-1]!r})",
                width,
            )
    if not rows:
        raise table_error(path, 2, None, "no rows after the header", "one row per record")
    return CsvCells(path=path, text=text, header=header, rows=rows)


def read_table(path: Path | str, required: Sequence[str] = ()) -> pd.DataFrame:
    """A table the pipeline wrote (CSV) as :func:`pandas.read_csv` reads it, checked by
    :func:`read_csv_cells` (shape, ``required`` columns) and refusing a cell that reads as NaN
    or infinity (``nan``, ``inf``; a value a table does not have is an empty cell), naming the
    file, the row and the column. For the study's own tables that no kind-specific reader
    covers (traction, trend, fidelity and convergence tables)."""
    cells = read_csv_cells(path, required)
    for row, values in cells.rows:
        for name, cell in zip(cells.header, values):
            try:
                number = float(cell)
            except ValueError:
                continue
            if not math.isfinite(number):
                raise cells.error(
                    row,
                    name,
                    f"{cell!r} is not a finite number",
                    "a finite number, or an empty cell for no value",
                )
    return pd.read_csv(io.StringIO(cells.text))


def _binary_error(path: Path, data: bytes, offset: int) -> ValueError:
    """The refusal of a byte that is not text, at its row and (past the header) column."""
    row = data.count(b"\n", 0, offset) + 1
    column = None
    if row > 1:
        header = next(csv.reader([data[: data.index(b"\n")].decode("utf-8", "replace")]), [])
        index = data[data.rfind(b"\n", 0, offset) + 1 : offset].count(b",")
        column = header[index] if index < len(header) else None
    return table_error(
        path,
        row,
        column,
        f"byte {data[offset]:#04x} at offset {offset} is not UTF-8 text (a binary or corrupted file)",
        "a CSV of UTF-8 text",
    )


_DECIMAL = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


def cell_number(cells: CsvCells, row: int, column: str, cell: str) -> float:
    """A cell as a finite float, or ValueError naming the file, the row and the column: a cell
    that is not a decimal number (text, empty, ``1_000``) or is not finite (nan, inf, 1e999)."""
    text = cell.strip()
    if not _DECIMAL.fullmatch(text):
        try:
            value = float(text)
        except ValueError:
            value = 0.0
        if math.isfinite(value):
            problem = "empty" if not text else f"{cell!r} is not a number"
            raise cells.error(row, column, problem, "a decimal number such as 0.0125 or -1.5e3")
    value = float(text)
    if not math.isfinite(value):
        raise cells.error(row, column, f"{cell!r} is not finite", "a finite number")
    return value


def check_in_range(
    cells: CsvCells, row: int, column: str, value: float, accepted: ParameterRange, whole: bool = False
) -> float:
    """``value`` if it is inside ``accepted`` (and a whole number when ``whole``), else
    ValueError naming the file, the row, the column and the range."""
    unit = "" if accepted.unit == "-" else f" {accepted.unit}"
    if not accepted.contains(value) or (whole and not _is_whole(value)):
        range_text = f"{accepted.describe()}{unit}" + (", a whole number" if whole else "")
        raise cells.error(
            row,
            column,
            f"{value:.12g}{unit} is outside the physical range",
            f"{range_text}: {accepted.meaning}",
        )
    return value


def _is_whole(value: float) -> bool:
    return math.isfinite(value) and float(value).is_integer()


# Physical ranges of the columns the scenes write (templates/*.py.j2), by name, else by the unit
# of the name's suffix; a column that none names is only checked for finite numbers. The ranges
# are wide on purpose: a refusal must mean a broken file, never an unusual soil. The study's
# stresses are kPa (normal stresses 25-100 kPa, shear peaks below 1 MPa), its lengths mm (boxes
# and beds of 20-160 mm, shears of 5-15 mm, sinkage and dilation below a box height), its forces
# those of such stresses on a contact of at most a box (below 1 N on the 1 mm discs): 1e8 Pa,
# 1 m and 1e8 N (1e8 Pa on 1 m^2) are a thousand times beyond any of them, and still far below a
# corrupted cell (1e12, bytes read as a number).
_STRESS_RANGE = ParameterRange(
    "stress", "Pa", -1e8, 1e8, True, True, "a boundary stress of the study, kPa-scale"
)
_LENGTH_RANGE = ParameterRange(
    "length", "m", -1.0, 1.0, True, True, "a displacement or position of the study, mm-scale"
)
_FORCE_RANGE = ParameterRange(
    "force", "N", -1e8, 1e8, True, True, "a force of the study: 1e8 Pa on 1 m^2 at most"
)
_NON_NEGATIVE = ParameterRange("non-negative", "-", 0.0, math.inf, True, False, "a non-negative quantity")
_FRACTION = ParameterRange("fraction", "-", 0.0, 1.0, True, True, "a fraction of an interval")
_COUNT = ParameterRange("count", "-", 0.0, math.inf, True, False, "a count")
_FLAG = ParameterRange("flag", "-", 0.0, 1.0, True, True, "0 (no) or 1 (yes)")
_UNIT_RANGES = {"_pa": _STRESS_RANGE, "_m": _LENGTH_RANGE, "_n": _FORCE_RANGE}
# name: (range, whole number)
COLUMN_RANGES: dict[str, tuple[ParameterRange, bool]] = {
    "kinetic_energy_j": (replace(_NON_NEGATIVE, unit="J", meaning="a kinetic energy"), False),
    "time_s": (replace(_NON_NEGATIVE, unit="s", meaning="the scene's time"), False),
    "unbalanced_force": (replace(_NON_NEGATIVE, meaning="YADE's unbalanced force ratio"), False),
    "intact_bonds": (_COUNT, True),
    "iteration": (_COUNT, True),
    "period": (_COUNT, True),
    "steady": (_FLAG, True),
    "shoe_entering": (_FRACTION, False),
}


def column_range(name: str) -> tuple[ParameterRange, bool] | None:
    """The physical range of a scene's CSV column and whether it holds whole numbers; None for
    a column without one."""
    if name in COLUMN_RANGES:
        return COLUMN_RANGES[name]
    suffix = next((suffix for suffix in _UNIT_RANGES if name.endswith(suffix)), None)
    return None if suffix is None else (_UNIT_RANGES[suffix], False)


def read_numeric_csv(
    path: Path | str,
    required: Sequence[str] = (),
    order: Sequence[str] = (),
    expected_rows: int | None = None,
) -> tuple[CsvCells, np.ndarray]:
    """A scene's CSV of numbers as its cells and a float array, one row per record.

    Besides the shape checks of :func:`read_csv_cells` it refuses (ValueError naming the file,
    the row and the column) a cell that is not a finite number, a value outside its column's
    physical range (:func:`column_range`), rows out of strictly increasing order of the
    ``order`` columns that the file has (compared as a tuple: the first, then the next where
    the first is equal) and, when ``expected_rows`` is given, another number of rows.
    """
    cells = read_csv_cells(path, required)
    ranges = [column_range(name) for name in cells.header]
    table = np.empty((len(cells.rows), len(cells.header)))
    for index, (row, values) in enumerate(cells.rows):
        for position, (name, cell) in enumerate(zip(cells.header, values)):
            value = cell_number(cells, row, name, cell)
            if ranges[position] is not None:
                check_in_range(cells, row, name, value, *ranges[position])
            table[index, position] = value
    keys = [name for name in order if name in cells.header]
    if keys:
        _check_order(cells, table, keys)
    if expected_rows is not None and len(cells.rows) != expected_rows:
        count = len(cells.rows)
        if count < expected_rows:
            row, problem = (
                cells.rows[-1][0] + 1,
                (f"missing: the file ends after {count} rows, its summary says {expected_rows} (curve_rows)"),
            )
        else:
            row, problem = (
                cells.rows[expected_rows][0],
                (f"{count - expected_rows} row(s) beyond the {expected_rows} its summary says (curve_rows)"),
            )
        raise cells.error(row, None, problem, f"the {expected_rows} rows the scene wrote")
    return cells, table


def _check_order(cells: CsvCells, table: np.ndarray, keys: Sequence[str]) -> None:
    positions = [cells.header.index(name) for name in keys]
    accepted = f"rows in strictly increasing {keys[-1]}"
    if len(keys) > 1:
        accepted = (
            f"rows in increasing {', '.join(keys[:-1])}, and in strictly increasing "
            f"{keys[-1]} where {' and '.join(keys[:-1])} {'is' if len(keys) == 2 else 'are'} "
            f"equal"
        )
    for index in range(1, table.shape[0]):
        for depth, position in enumerate(positions):
            before, value = table[index - 1, position], table[index, position]
            if value > before:
                break
            if value < before or depth == len(positions) - 1:
                raise cells.error(
                    cells.rows[index][0],
                    keys[depth],
                    f"{value:.12g} after {before:.12g} on row "
                    f"{cells.rows[index - 1][0]}: the rows are not in order",
                    accepted,
                )


def moving_average(x: np.ndarray, y: np.ndarray, window: float) -> np.ndarray:
    """Centred moving average of y(x) over a window of width ``window`` (units of x).

    x must be increasing.  Near the ends the window is cut short.  Cumulative sums make it
    O(n) for any window.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1 or x.size == 0:
        raise ValueError("x and y must be 1-D arrays of the same, non-zero length")
    if window < 0:
        raise ValueError(f"window must be >= 0, got {window!r}")
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must be strictly increasing")
    cumulative = np.concatenate([[0.0], np.cumsum(y)])
    # widened by a rounding margin so that a point exactly half a window away is always inside
    half = 0.5 * window + 1e-9 * (x[-1] - x[0])
    low = np.searchsorted(x, x - half, side="left")
    high = np.searchsorted(x, x + half, side="right")
    return (cumulative[high] - cumulative[low]) / (high - low)


def peak_shear_stress(
    shear_displacement: np.ndarray, shear_stress: np.ndarray, window: float
) -> tuple[float, float]:
    """Peak of a curve: the maximum of its moving average over ``window`` (m).

    Returns (peak shear stress in Pa, shear displacement at the peak in m).  The window keeps
    single-record force spikes of a small DEM sample from being read as the soil's strength.
    """
    smooth = moving_average(shear_displacement, shear_stress, window)
    index = int(np.argmax(smooth))
    return float(smooth[index]), float(np.asarray(shear_displacement)[index])


PEAK_SMOOTHING_RECORDS = 5
"""Records a curve's running mean spans where its peak is located: enough that one record's force
spike does not move the peak, few enough that an early brittle peak stays where it is."""


def displacement_at_curve_peak(
    shear_displacement: np.ndarray, shear_stress: np.ndarray, records: int = PEAK_SMOOTHING_RECORDS
) -> float:
    """The shear displacement (m) at a curve's peak, as the paper reads K_omega off a curve (Fig. 7):
    the maximum of the curve's centred running mean over ``records`` consecutive records.

    Not the displacement at :func:`peak_shear_stress`'s maximum: that moving average's window is
    cut short at the curve's start, so a curve whose brittle peak comes within half a window of
    the start (the grouser scene's, at about 0.12 mm, against a 0.6 mm window) has its smoothed
    maximum at the first record, wherever the peak is.
    """
    if int(records) < 1:
        raise ValueError(f"records must be >= 1, got {records!r}")
    j = np.asarray(shear_displacement, dtype=float)
    # the centred moving average over record indices: ``records`` of them (cut short at the ends)
    smooth = moving_average(np.arange(j.size, dtype=float), shear_stress, int(records) - 1)
    return float(j[int(np.argmax(smooth))])


# the share of a curve's end whose mean is its residual shear stress, tau_res
RESIDUAL_FRACTION = 0.2


@dataclass(frozen=True)
class CurveFeatures:
    """What the paper reads off a track-shear curve (Fig. 7): peak, residual, and K_omega."""

    peak_shear_stress: float  # Pa, tau_max
    residual_shear_stress: float  # Pa, tau_res
    displacement_at_peak: float  # m, K_omega (Wong's shear deformation modulus)


def curve_features(
    shear_displacement: np.ndarray,
    shear_stress: np.ndarray,
    window: float,
    residual_fraction: float = RESIDUAL_FRACTION,
) -> CurveFeatures:
    """tau_max and K_omega from the moving average over ``window`` (m), tau_res as the mean of
    the last ``residual_fraction`` of the shear displacement."""
    if not 0 < residual_fraction <= 1:
        raise ValueError(f"residual_fraction must be in (0, 1], got {residual_fraction!r}")
    j = np.asarray(shear_displacement, dtype=float)
    tau = np.asarray(shear_stress, dtype=float)
    peak, at_peak = peak_shear_stress(j, tau, window)
    tail = j >= j[0] + (1 - residual_fraction) * (j[-1] - j[0])
    return CurveFeatures(
        peak_shear_stress=peak, residual_shear_stress=float(tau[tail].mean()), displacement_at_peak=at_peak
    )
