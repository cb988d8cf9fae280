"""Tests of the ``dpnc traction`` and ``dpnc track-check`` command lines."""

import json
import math
import re
import subprocess
import sys
from functools import partial
from pathlib import Path

import numpy as np
import pytest
import yaml
from track_series import RECORDS, SPACING, sawtooth, write_series

from dpnc import cli
from dpnc.config import load_config
from dpnc.laws import janosi_hanamoto, magic_formula
from dpnc.track_check import PERIODICITY_SIGNIFICANCE, dem_statistics
from dpnc.traction import dynamic_traction

# the study's soil and vehicle (Kunlong 500, Table 2), a short slip list
STUDY = load_config(Path(__file__).resolve().parent.parent / "config.yaml")
CONFIG = {
    "soil": {key: STUDY["soil"][key] for key in ("cohesion_kpa", "friction_angle_deg")},
    "vehicle": STUDY["vehicle"],
    "traction": {"slips": [0.05, 0.2, 0.5], "phases_per_period": 64, "fluctuation_limit": 0.1},
}
MAGIC = [
    "--law",
    "magic_formula",
    "--param",
    "tau_max=4554",
    "--param",
    "C=1.5",
    "--param",
    "D=200",
    "--param",
    "E=-0.5",
]


@pytest.fixture
def config_path(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(CONFIG))
    return path


def run_json(capsys, *arguments):
    assert cli.main(["traction", *arguments, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_rows_match_the_library(capsys, config_path):
    report = run_json(capsys, *MAGIC, "--slip", "0.1", "0.3", "--config", str(config_path))
    assert [row["slip"] for row in report["rows"]] == [0.1, 0.3]
    assert report["phases_per_period"] == 64
    law = partial(magic_formula, tau_max=4554.0, C=1.5, D=200.0, E=-0.5)
    expected = dynamic_traction(law, [0.1, 0.3], 2.75, 1.5, 0.21, phases=64)
    for row, mean, static, ratio in zip(report["rows"], expected.mean, expected.static, expected.ratio):
        assert row["mean_n"] == pytest.approx(mean, rel=1e-9)
        assert row["static_n"] == pytest.approx(static, rel=1e-9)
        assert row["ratio"] == pytest.approx(ratio, rel=1e-9)
    assert report["vehicle"]["submerged_weight_n"] == pytest.approx(14715.0)


def test_slips_and_phases_default_to_the_config(capsys, config_path):
    report = run_json(capsys, *MAGIC, "--config", str(config_path))
    assert [row["slip"] for row in report["rows"]] == CONFIG["traction"]["slips"]
    assert report["phases_per_period"] == 64


def test_tau_max_defaults_to_the_coulomb_strength_at_ground_pressure(capsys, config_path):
    report = run_json(
        capsys, "--law", "janosi_hanamoto", "--param", "K=0.02", "--slip", "0.2", "--config", str(config_path)
    )
    pressure = 14715.0 / 4.125
    tau_max = 4320.0 + pressure * math.tan(math.radians(3.76))
    assert report["params"]["tau_max"] == pytest.approx(tau_max)
    assert report["params"]["tau_max"] == pytest.approx(4554.0, abs=1.0)
    assert "c + p tan(phi)" in report["notes"][0]
    law = partial(janosi_hanamoto, tau_max=tau_max, K=0.02)
    expected = dynamic_traction(law, 0.2, 2.75, 1.5, 0.21, phases=64)
    assert report["rows"][0]["mean_n"] == pytest.approx(expected.mean, rel=1e-9)


def test_grouser_ratio_option_sets_the_spacing(capsys, config_path):
    report = run_json(capsys, *MAGIC, "--slip", "0.2", "--grouser-ratio", "1.3", "--config", str(config_path))
    assert report["vehicle"]["grouser_spacing_m"] == pytest.approx(0.13 / 1.3)
    assert report["vehicle"]["grouser_ratio"] == pytest.approx(1.3)


def test_text_table_has_one_row_per_slip(capsys, config_path):
    assert cli.main(["traction", *MAGIC, "--slip", "0.1", "0.2", "--config", str(config_path)]) == 0
    out = capsys.readouterr().out
    assert "Fd/Fs" in out and "Fs kN" in out and "Magic Formula (eq. 8)" in out
    table = out.split("Fd/Fs")[1].strip().splitlines()
    assert [line.split()[0] for line in table] == ["0.1", "0.2"]
    assert all(len(line.split()) == 7 for line in table)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--law", "bekker"], "--law: unknown shear law 'bekker'"),
        (MAGIC + ["--param", "K=0.02"], "--param K: magic_formula has no parameter 'K'"),
        (["--law", "magic_formula", "--param", "C=1.5", "--param", "D=200"], "needs E"),
        (
            ["--law", "magic_formula", "--param", "C=3", "--param", "D=200", "--param", "E=0"],
            r"--param C: C .*\[1, 2\]",
        ),
        (["--law", "janosi_hanamoto", "--param", "K=-1"], r"--param K: K .*\(0, inf\)"),
        (["--law", "janosi_hanamoto", "--param", "K=abc"], "--param K"),
        (["--law", "janosi_hanamoto", "--param", "K0.02"], "expected NAME=VALUE"),
        (["--law", "janosi_hanamoto", "--param", "K=1", "--param", "K=2"], "given twice"),
        (MAGIC + ["--slip", "1.5"], r"must be a slip, a number in \[0, 1\]"),
        (MAGIC + ["--phases", "0"], r"--phases: must be an integer in \[8, 100000\]"),
        (MAGIC + ["--phases", "1000000000"], r"--phases: must be an integer in \[8, 100000\]"),
        (MAGIC + ["--grouser-ratio", "-1"], r"--grouser-ratio: must be a grouser ratio h/b in \[0.1, 5\]"),
        (MAGIC + ["--grouser-ratio", "1e6"], r"--grouser-ratio: must be a grouser ratio h/b in \[0.1, 5\]"),
        (MAGIC + ["--grouser-ratio", "1e300"], r"--grouser-ratio: must be a grouser ratio h/b in \[0.1, 5\]"),
        (MAGIC + ["--grouser-ratio", "nan"], r"--grouser-ratio: must be a grouser ratio h/b in \[0.1, 5\]"),
    ],
)
def test_bad_input_exits_2_naming_the_parameter(capsys, config_path, arguments, message):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["traction", *arguments, "--config", str(config_path)])
    assert exit_info.value.code == 2
    assert re.search(message, capsys.readouterr().err)


def test_bad_or_missing_config_exits_2(capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["traction", *MAGIC, "--config", str(tmp_path / "absent.yaml")])
    assert exit_info.value.code == 2
    assert "--config: cannot read" in capsys.readouterr().err

    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**CONFIG, "vehicle": {**CONFIG["vehicle"], "mass_t": 0}}))
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["traction", *MAGIC, "--config", str(bad)])
    assert exit_info.value.code == 2
    assert "vehicle.mass_t must be in (0, inf) t" in capsys.readouterr().err


def test_missing_tau_max_without_soil_exits_2(capsys, tmp_path):
    path = tmp_path / "no_soil.yaml"
    path.write_text(yaml.safe_dump({"vehicle": CONFIG["vehicle"]}))
    with pytest.raises(SystemExit) as exit_info:
        cli.main(
            [
                "traction",
                "--law",
                "janosi_hanamoto",
                "--param",
                "K=0.02",
                "--slip",
                "0.1",
                "--config",
                str(path),
            ]
        )
    assert exit_info.value.code == 2
    assert "--param tau_max is missing" in capsys.readouterr().err


def test_module_runs_as_a_program(config_path):
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "dpnc.cli",
            "traction",
            *MAGIC,
            "--slip",
            "0.2",
            "--json",
            "--config",
            str(config_path),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert completed.returncode == 0, completed.stderr
    assert json.loads(completed.stdout)["rows"][0]["slip"] == 0.2


def test_a_reader_that_goes_away_ends_the_command_without_a_traceback(config_path):
    """``dpnc traction ... | head``: the closed pipe ends the command with status 1 and no
    BrokenPipeError traceback (the output, tens of kB, is written well after the close)."""
    slips = [f"{slip:.2f}" for slip in np.arange(0.01, 1.0, 0.01)]
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "dpnc.cli",
            "traction",
            *MAGIC,
            "--json",
            "--config",
            str(config_path),
            "--slip",
            *slips,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    process.stdout.close()
    stderr = process.stderr.read()
    assert process.wait(timeout=120) == 1
    assert "Traceback" not in stderr and "BrokenPipeError" not in stderr, stderr


# dpnc track-check: the steady-cycle figures of track-check runs


@pytest.fixture
def soil_config_path(tmp_path):
    path = tmp_path / "soil.yaml"
    path.write_text(yaml.safe_dump({"soil": STUDY["soil"]}))
    return path


def test_track_check_prints_each_series_statistics(capsys, tmp_path, soil_config_path):
    folders = [tmp_path / "periodic", tmp_path / "noise"]
    for folder in folders:
        folder.mkdir()
    noise = np.random.default_rng(3).normal(0.06, 0.01, size=10_000)
    series = [
        write_series(folders[0], lambda u: sawtooth(u - 1e-9)),
        write_series(folders[1], lambda u: noise[int(round(u / SPACING * RECORDS))], steady=6),
    ]
    paths = [str(folder / "lambda0.8_slip0.2.csv") for folder in folders]
    cohesion, friction_angle = (
        1e3 * STUDY["soil"]["cohesion_kpa"],
        math.radians(STUDY["soil"]["friction_angle_deg"]),
    )

    assert cli.main(["track-check", *paths, "--config", str(soil_config_path), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [row["series"] for row in rows] == paths
    for row, run in zip(rows, series):
        expected = dem_statistics(run, cohesion, friction_angle)
        for key in ("dem_periodicity_p", "dem_cycle_max_n", "dem_max_n", "coulomb_limit_n", "dem_mean_n"):
            assert row[key] == pytest.approx(expected[key], nan_ok=True), key
    assert rows[0]["dem_periodicity_p"] < PERIODICITY_SIGNIFICANCE < rows[1]["dem_periodicity_p"]

    assert cli.main(["track-check", *paths, "--config", str(soil_config_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "c = 4320 Pa, phi = 3.76 deg" in lines[0]
    assert len(lines) == 2 + len(paths)
    limit = f"{rows[0]['coulomb_limit_n']:.3f}"
    assert limit in lines[2] and lines[2].endswith(paths[0])


def test_track_check_json_is_strict_an_undefined_period_is_null(capsys, tmp_path, soil_config_path):
    """A series without two cycle peaks (a constant traction) has no period: null, not NaN."""
    run = write_series(tmp_path, lambda u: 0.06 + 0.0 * u)
    assert math.isnan(dem_statistics(run, 4320.0, math.radians(3.76))["dem_period_m"])

    assert (
        cli.main(
            [
                "track-check",
                str(tmp_path / "lambda0.8_slip0.2.csv"),
                "--config",
                str(soil_config_path),
                "--json",
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "NaN" not in text
    row = json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in the JSON"))["rows"][0]
    assert row["dem_period_m"] is None
    assert row["dem_mean_n"] == pytest.approx(0.06)


def test_track_check_bad_input_exits_2_naming_it(capsys, tmp_path, soil_config_path):
    write_series(tmp_path, lambda u: sawtooth(u - 1e-9))
    curve = tmp_path / "lambda0.8_slip0.2.csv"
    (tmp_path / "lambda0.8_slip0.2.json").unlink()
    bad_soil = tmp_path / "bad_soil.yaml"
    bad_soil.write_text(yaml.safe_dump({"soil": {**STUDY["soil"], "friction_angle_deg": 60}}))
    no_soil = tmp_path / "no_soil.yaml"
    no_soil.write_text(yaml.safe_dump({"vehicle": CONFIG["vehicle"]}))
    cases = [
        ([str(curve), "--config", str(soil_config_path)], r"no such file '.*lambda0\.8_slip0\.2\.json'"),
        ([str(curve), "--config", str(bad_soil)], r"'soil\.friction_angle_deg': 60 is not accepted"),
        ([str(curve), "--config", str(no_soil)], r"has no 'soil' mapping"),
    ]
    for arguments, message in cases:
        with pytest.raises(SystemExit) as exit_info:
            cli.main(["track-check", *arguments])
        assert exit_info.value.code == 2
        assert re.search(message, capsys.readouterr().err), message


# ---- dpnc convergence -----------------------------------------------------------------------


@pytest.fixture
def convergence_folder(tmp_path, monkeypatch):
    """A work folder with the study's config and a record for the first run of the plan."""
    from dpnc.convergence import ConvergenceStudy

    (tmp_path / "config.yaml").write_text(yaml.safe_dump(STUDY))
    monkeypatch.chdir(tmp_path)
    runs = ConvergenceStudy.from_config(STUDY).runs(STUDY)
    first = next(iter(runs.values()))
    records = tmp_path / "validation/convergence/runs"
    records.mkdir(parents=True)
    (records / f"{first.name}.json").write_text(
        json.dumps(
            {
                "run": first.name,
                "knobs": {"scene": first.scene, "case": first.case},
                "scene_digest": first.scene_digest(STUDY),
                "inertial_number": 1e-3,
                "figures": None,
                "failure": {"reason": "timeout"},
                "commit": "x",
            }
        )
    )
    return runs, first


def test_convergence_lists_the_missing_runs_fastest_first(capsys, convergence_folder):
    runs, first = convergence_folder
    assert cli.main(["convergence", "--missing"]) == 0
    targets = capsys.readouterr().out.split()
    assert len(targets) == len(runs) - 1
    assert f"results/convergence/records/{first.name}.json" not in targets
    assert targets[0].startswith("results/convergence/records/") and targets[0].endswith(".json")
    speeds = [runs[Path(target).stem].shear_speed_m_s for target in targets]
    assert speeds == sorted(speeds, reverse=True)


def test_convergence_filters_by_case_speed_and_damping(capsys, convergence_folder):
    runs, _ = convergence_folder
    assert (
        cli.main(
            [
                "convergence",
                "--missing",
                "--case",
                "grouser_shear_lambda0.62",
                "--damping",
                "0",
                "--speed",
                "0.025",
            ]
        )
        == 0
    )
    targets = capsys.readouterr().out.split()
    assert [Path(target).stem for target in targets] == [
        name
        for name, run in runs.items()
        if run.case_name == "grouser_shear_lambda0.62"
        and run.shear_local_damping == 0
        and run.shear_speed_m_s == 0.025
    ]
    assert len(targets) == len(STUDY["convergence"]["packing_seeds"])


def test_convergence_status_counts_recorded_runs(capsys, convergence_folder):
    runs, first = convergence_folder
    assert cli.main(["convergence", "--speed", str(first.shear_speed_m_s)]) == 0
    lines = capsys.readouterr().out.splitlines()
    at_speed = sum(run.shear_speed_m_s == first.shear_speed_m_s for run in runs.values())
    assert lines[1].split()[:4] == [f"{first.shear_speed_m_s:g}", str(at_speed), "1", str(at_speed - 1)]


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--speed", "0.3"], "--speed: no run of the study"),
        (["--speed", "-1"], "a shear speed in (0, 1] m/s"),
        (["--damping", "1"], "a local damping in [0, 1)"),
        (["--case", "direct_shear_7kpa"], "accepted: direct_shear_3.56727kpa, direct_shear_25kpa"),
    ],
)
def test_convergence_bad_options_exit_2_naming_them(capsys, convergence_folder, arguments, message):
    with pytest.raises(SystemExit) as raised:
        cli.main(["convergence", *arguments])
    assert raised.value.code == 2
    assert message in capsys.readouterr().err


def test_convergence_tables_come_from_the_records_there(capsys, convergence_folder):
    import pandas as pd

    _, first = convergence_folder
    assert cli.main(["convergence", "--tables"]) == 0
    assert "from 1 records" in capsys.readouterr().out
    ladders = pd.read_csv("validation/convergence/ladders.csv")
    assert ladders["seeds_failed"].sum() >= 1
    row = ladders[
        (ladders["case"] == first.case_name) & (ladders["shear_speed_m_s"] == first.shear_speed_m_s)
    ]
    assert "timeout" in set(row["failures"].dropna())


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("grouser_spacing_m", float("nan"), "is not a finite number"),
        ("grouser_spacing_m", None, "is not a finite number"),
        ("grouser_spacing_m", [0.01], "is not a finite number"),
        ("grouser_spacing_m", 0.0, "outside its physical range (accepted: > 0 m)"),
        ("slip", -0.1, "outside its physical range (accepted: a slip in [0, 1])"),
        ("width_m", -1e-3, "outside its physical range (accepted: > 0 m)"),
        ("pitches_in_contact", 2.5, "a whole number >= 1"),
    ],
)
def test_track_check_refuses_a_summary_outside_its_physical_range(
    capsys, tmp_path, soil_config_path, key, value, message
):
    """Issue 26, point 7: a summary value that is not a number, or one outside its physical
    range, exits 2 naming the summary and the key."""
    write_series(tmp_path, sawtooth)
    summary_path = tmp_path / "lambda0.8_slip0.2.json"
    summary = json.loads(summary_path.read_text())
    summary[key] = value
    summary_path.write_text(json.dumps(summary))
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["track-check", str(tmp_path / "lambda0.8_slip0.2.csv"), "--config", str(soil_config_path)])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert f"key {key!r}" in error and message in error
