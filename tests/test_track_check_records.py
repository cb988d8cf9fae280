"""Track-check records (dpnc.track_check_records): what names a case, the record of a finished
one, which cases are still missing, and ``dpnc track-check --records``. The record of a real
run, through Snakemake: tests/test_workflow.py."""

import copy
import json
import math

import pytest
from track_series import sawtooth, write_series

from dpnc.cli import main
from dpnc.io import write_json
from dpnc.track_check import dem_statistics
from dpnc.track_check_records import (
    case_digest,
    missing_track_cases,
    read_track_check_records,
    record_name,
    track_check_record,
)


@pytest.fixture
def config(study_config):
    config = copy.deepcopy(study_config)
    config["track_check"].update(lambdas=[0.8], slips=[0.2])  # the synthetic series' case
    return config


def _record(config, tmp_path, **kwargs):
    series = write_series(tmp_path, sawtooth)
    summary = {"wall_time_s": 60.0, "settle_steps": 100, "slide_steps": 1000, "particles": 900, "jobs": 2}
    return series, track_check_record(
        series, summary, config, 55.0, "abc123", "config0", "2026-12-23", **kwargs
    )


def test_a_case_is_named_by_its_scenes_not_by_how_its_run_is_split(config):
    digest = case_digest(config, 0.8, 0.2)
    split = copy.deepcopy(config)
    split["track_check"]["periods_per_job"] = 2
    assert case_digest(split, 0.8, 0.2) == digest
    assert case_digest(config, 0.8, 0.3) != digest  # another slip
    slower = copy.deepcopy(config)
    slower["fidelity_presets"][config["fidelity"]]["shear_speed_m_s"] /= 2
    assert case_digest(slower, 0.8, 0.2) != digest  # another speed of the preset
    stiffer = copy.deepcopy(config)
    stiffer["dem_soil"]["young_modulus_mpa"] *= 2
    assert case_digest(stiffer, 0.8, 0.2) != digest  # another soil
    assert record_name("quasi_static", 0.62, 0.1) == "quasi_static_lambda0.62_slip0.1"


def test_a_record_holds_the_case_its_figures_and_where_it_came_from(config, tmp_path):
    series, record = _record(config, tmp_path)
    assert record["case"] == f"{config['fidelity']}_lambda0.8_slip0.2"
    assert record["scene_digest"] == case_digest(config, 0.8, 0.2)
    assert (
        record["knobs"]["shear_speed_m_s"]
        == config["fidelity_presets"][config["fidelity"]]["shear_speed_m_s"]
    )
    assert record["cost"] == {
        "cpu_time_s": 55.0,
        "wall_time_s": 60.0,
        "settle_steps": 100,
        "slide_steps": 1000,
        "particles": 900,
        "jobs": 2,
    }
    cohesion = 1e3 * config["soil"]["cohesion_kpa"]
    assert record["figures"] == dem_statistics(series, cohesion, math.radians(record["friction_angle_deg"]))
    # written as strict JSON and read back as a table row
    path = tmp_path / "runs" / f"{record['case']}.json"
    write_json(path, record)
    table = read_track_check_records([path])
    assert len(table) == 1 and table.loc[0, "dem_mean_n"] == pytest.approx(record["figures"]["dem_mean_n"])
    assert table.loc[0, "jobs"] == 2 and table.loc[0, "commit"] == "abc123"


def test_only_cases_without_a_record_of_todays_scenes_are_missing(config, tmp_path):
    folder = tmp_path / "records"
    assert missing_track_cases(config, folder) == ["lambda0.8_slip0.2"]
    _, record = _record(config, tmp_path)
    path = folder / "runs" / f"{record['case']}.json"
    write_json(path, record)
    assert missing_track_cases(config, folder) == []
    other = copy.deepcopy(config)
    other["dem_soil"]["young_modulus_mpa"] *= 2  # the record is of another soil: it does not count
    assert missing_track_cases(other, folder) == ["lambda0.8_slip0.2"]
    other = copy.deepcopy(config)
    other["track_check"]["slips"] = [0.2, 0.3]
    assert missing_track_cases(other, folder) == ["lambda0.8_slip0.3"]


def test_the_command_prints_the_recorded_cases(config, tmp_path, capsys):
    _, record = _record(config, tmp_path)
    write_json(tmp_path / "records" / "runs" / f"{record['case']}.json", record)
    assert main(["track-check", "--records", str(tmp_path / "records")]) == 0
    out = capsys.readouterr().out
    assert "1 records in" in out and "abc123" in out and f"{record['figures']['dem_mean_n']:.3f}" in out
    assert "against eq. 4" in out and "no grouser record at its preset" in out  # none at lambda 0.8
    assert main(["track-check", "--records", str(tmp_path / "records"), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["rows"][0]["case"] == record["case"]
    assert printed["against_eq4"][0]["case"] == record["case"]
    for arguments, message in (
        (["--records", str(tmp_path / "empty")], "no records in"),
        (["--records", str(tmp_path / "records"), str(tmp_path / "lambda0.8_slip0.2.csv")], "not both"),
        ([], "or --records FOLDER"),
    ):
        with pytest.raises(SystemExit):
            main(["track-check", *arguments])
        assert message in capsys.readouterr().err


def _grouser_record(folder, document, config, seed, speed=None, tau_max=4000.0, failure=None, **changes):
    """A convergence record of the grouser scene at the record's preset, as the study writes it
    (its scene digest under ``config`` with ``changes`` to dem_soil: another soil's)."""
    from dpnc.track_check_records import grouser_run_at_record_preset

    run = grouser_run_at_record_preset(document, seed, speed)
    made_by = copy.deepcopy(config)
    made_by["dem_soil"].update(changes)
    figures = {"tau_max_pa": tau_max, "tau_res_pa": 0.25 * tau_max, "k_omega_m": 3e-4 * seed}
    write_json(
        folder / "runs" / f"{run.name}.json",
        {"scene_digest": run.scene_digest(made_by), "failure": failure, "figures": figures},
    )
    return figures


def test_a_record_stands_beside_eq4_of_the_grouser_records_at_its_preset(config, tmp_path):
    from functools import partial

    from dpnc.laws import wong_hump
    from dpnc.track_check_records import record_against_eq4
    from dpnc.traction import dynamic_traction

    _, record = _record(config, tmp_path)
    folder = tmp_path / "convergence"
    empty = record_against_eq4(record, config, folder)
    assert empty["grouser_seeds"] == [] and math.isnan(empty["dem_over_eq4"])
    assert empty["grouser_run"].startswith("grouser_shear_lambda0.8_")
    faster = max(config["convergence"]["shear_speeds_m_s"])
    _grouser_record(folder, record, config, 1, speed=faster)  # stands in while the own speed has none
    assert record_against_eq4(record, config, folder)["grouser_speed_m_s"] == faster
    figures = [
        _grouser_record(folder, record, config, seed, tau_max=3000.0 + 500 * seed) for seed in (1, 2, 3)
    ]
    _grouser_record(folder, record, config, 4, young_modulus_mpa=99.0)  # another soil's: left out
    _grouser_record(folder, record, config, 5, failure="escaped_particles")  # failed: left out
    row = record_against_eq4(record, config, folder)
    assert row["grouser_seeds"] == [1, 2, 3]
    assert row["grouser_speed_m_s"] == record["knobs"]["shear_speed_m_s"]
    means, statics = [], []
    for seed_figures in figures:
        law = partial(
            wong_hump,
            tau_max=seed_figures["tau_max_pa"],
            Kw=seed_figures["k_omega_m"],
            Kr=seed_figures["tau_res_pa"] / seed_figures["tau_max_pa"],
        )
        traction = dynamic_traction(
            law, record["slip"], record["contact_length_m"], record["width_m"], record["spacing_m"]
        )
        means.append(traction.mean)
        statics.append(traction.static)
    assert row["eq4_mean_n"] == pytest.approx(sum(means) / 3)
    spread = math.sqrt(sum((m - row["eq4_mean_n"]) ** 2 for m in means) / 2)
    assert row["eq4_mean_se_n"] == pytest.approx(spread / math.sqrt(3))
    dem = record["figures"]
    assert row["dem_mean_se_n"] == pytest.approx(
        dem["dem_period_mean_scatter_n"] / math.sqrt(dem["dem_steady_periods"])
    )
    assert row["dem_over_eq4"] == pytest.approx(dem["dem_mean_n"] / row["eq4_mean_n"])
    assert row["dem_fd_over_fs"] == pytest.approx(dem["dem_mean_n"] / (sum(statics) / 3))
    assert 0 < row["dem_over_eq4_se"] and 0 < row["eq4_fd_over_fs"] < 1.5
    # the same laws given by hand (a side config's grouser curves, which have no records) give
    # the same comparison, whatever the records folder holds
    given = record_against_eq4(
        record, config, tmp_path / "nothing", grouser_figures=list(zip((1, 2, 3), figures))
    )
    assert given["grouser_run"] == "given" and given["grouser_seeds"] == [1, 2, 3]
    for name in ("eq4_mean_n", "eq4_mean_se_n", "dem_over_eq4", "dem_fd_over_fs", "eq4_fd_over_fs"):
        assert given[name] == pytest.approx(row[name])
    # a record at another normal stress (a side config's lighter track) has no grouser record
    # at the config's stress to stand beside
    lighter = {**record, "normal_stress_pa": 0.5 * record["normal_stress_pa"]}
    assert record_against_eq4(lighter, config, folder)["grouser_seeds"] == []
