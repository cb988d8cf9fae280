"""The strength where the vehicle works (dpnc/operating_strength.py, issue 28 point 3): its runs,
its table and line on synthetic records, and the config's checks."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pandas as pd
import pytest

from dpnc.config import ConfigError, soil_strength, validate_config
from dpnc.convergence import ConvergenceStudy
from dpnc.io import json_text
from dpnc.operating_strength import OperatingStrengthStudy, describe_line, operating_line, strength_table
from dpnc.scenes.geometry import grouser_normal_stress


@pytest.fixture
def study(study_config):
    return OperatingStrengthStudy.from_config(study_config)


def test_every_stress_runs_on_every_seed_and_null_is_the_grouser_stress(study_config, study):
    runs = study.runs()
    assert len(runs) == len(study.normal_stresses_kpa) * len(study.seeds) >= 15
    assert study.normal_stresses_kpa[0] == pytest.approx(1e-3 * grouser_normal_stress(study_config))
    assert {run.scene for run in runs.values()} == {"direct_shear"} and len(study.seeds) >= 5


def test_the_grouser_stress_shares_the_convergence_studys_records(study_config, study):
    convergence = ConvergenceStudy.from_config(study_config).runs(study_config)
    shared = [name for name in study.runs() if name in convergence]
    assert shared, "the candidate's runs at the grouser stress are the convergence study's"
    for name in shared:
        assert study.runs()[name].scene_digest(study_config) == convergence[name].scene_digest(study_config)


def _records(study, soil, bias: float, scatter: float) -> pd.DataFrame:
    """Each run's peak: the target's strength times (1 + bias), with a relative scatter."""
    cohesion, friction = soil_strength(soil)
    rng = np.random.default_rng(11)
    return pd.DataFrame(
        [
            {
                "run": name,
                "failure": "",
                "peak_moving_average_pa": (cohesion + 1e3 * run.case * math.tan(friction))
                * (1 + bias + rng.normal(0.0, scatter)),
            }
            for name, run in study.runs().items()
        ]
    )


@pytest.mark.parametrize(
    "bias, scatter, verdict",
    [(0.0, 0.005, "within"), (0.3, 0.005, "outside"), (-0.3, 0.005, "outside"), (0.05, 0.1, "unresolved")],
)
def test_the_verdict_is_the_interval_against_the_tolerance_band(study_config, study, bias, scatter, verdict):
    soil = study_config["soil"]
    table = strength_table(study, _records(study, soil, bias, scatter), soil, tolerance=0.05)
    assert len(table) == len(study.normal_stresses_kpa) and (table["seeds"] == len(study.seeds)).all()
    assert set(table["verdict"]) == {verdict}
    assert table["error_relative"].to_numpy() == pytest.approx(bias, abs=0.05 + 2 * scatter)
    assert (table["peak_low_pa"] <= table["peak_mean_pa"]).all() and (
        table["peak_mean_pa"] <= table["peak_high_pa"]
    ).all()


def test_a_failed_run_is_left_out_and_one_seed_is_unresolved(study_config, study):
    soil = study_config["soil"]
    records = _records(study, soil, 0.0, 0.005)
    one_seed = records[records["run"].str.endswith("_s1")].copy()
    table = strength_table(study, one_seed, soil, tolerance=0.05)
    assert (table["seeds"] == 1).all() and set(table["verdict"]) == {"unresolved"}
    records.loc[0, "failure"] = "normal_stress_drift"
    assert strength_table(study, records, soil, tolerance=0.05)["seeds"].sum() == len(records) - 1


def test_the_operating_line_recovers_the_target_and_is_strict_json(study_config, study):
    soil = study_config["soil"]
    line = operating_line(study, _records(study, soil, 0.0, 0.001), soil)
    assert line["cohesion_pa"] == pytest.approx(1e3 * soil["cohesion_kpa"], rel=0.02)
    assert line["friction_angle_deg"] == pytest.approx(soil["friction_angle_deg"], abs=0.5)
    assert line["runs"] == len(study.runs())
    json.loads(json_text(line))
    assert "against the target's" in describe_line(line)
    few = _records(study, soil, 0.0, 0.001).iloc[:1]
    empty = operating_line(study, few, soil)
    assert empty["cohesion_pa"] is None and "no line yet" in describe_line(empty)
    json.loads(json_text(empty))


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("fidelity", "nonesuch", r"operating_strength\.fidelity.*'nonesuch' is not a preset"),
        ("shear_speed_m_s", 1e-5, r"operating_strength\.normal_stresses_kpa.*beyond dem_run\.timeout_min"),
        ("shear_ramp_mm", 7.0, r"operating_strength\.shear_ramp_mm.*not shorter than"),
    ],
)
def test_bad_operating_strength_input_is_refused_naming_the_key(study_config, key, value, message):
    config = copy.deepcopy(study_config)
    config["operating_strength"][key] = value
    with pytest.raises(ConfigError, match=message):
        validate_config(config)
