"""The scale transfer (dpnc/scale_transfer.py, issue 28 point 4): its scenes scaled from the model
grouser's, its tables and exponents on synthetic records, and the config's checks."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from dpnc.config import ConfigError, validate_config
from dpnc.convergence import ConvergenceStudy
from dpnc.scale_transfer import (
    SIMILARITY_EXPONENTS,
    ScaleTransferStudy,
    deep_bed_check,
    scale_exponents,
    scale_table,
)


@pytest.fixture
def study(study_config):
    return ScaleTransferStudy.from_config(study_config)


def test_every_height_runs_on_every_seed_and_the_deeper_bed_at_the_first(study):
    runs = list(study.runs().values())
    assert len(runs) == (len(study.heights_mm) + 1) * len(study.seeds)
    assert len({run.name for run in runs}) == len(runs) and len({run.bed_name for run in runs}) == len(runs)
    deep = [run for run in runs if run.bed_depth_factor != 1.0]
    assert {run.bed_depth_factor for run in deep} == {study.deep_bed_factor}
    assert {run.grouser_scale for run in deep} == {study.heights_mm[0] / study.model_height_mm}


def test_the_model_height_scene_is_the_convergence_studys_own_run(study_config, study):
    """Same name, same scene digest: one record serves both studies."""
    model = study.run(study.model_height_mm, study.seeds[0])
    assert model.grouser_scale == 1.0 and "_x" not in model.name and "_deep" not in model.name
    convergence = ConvergenceStudy.from_config(study_config).runs(study_config)
    assert model.name in convergence
    assert model.scene_digest(study_config) == convergence[model.name].scene_digest(study_config)


def test_a_scaled_scene_scales_every_length_and_keeps_lambda_and_the_pitch_count(study_config, study):
    base = study.run(study.model_height_mm, 1)
    scaled = study.run(3.0 * study.model_height_mm, 1)
    assert scaled.grouser_scale == pytest.approx(3.0)
    small, large = base.parameters(study_config, "bed"), scaled.parameters(study_config, "bed")
    for key in (
        "grouser_height_m",
        "grouser_spacing_m",
        "grouser_thickness_m",
        "shear_distance_m",
        "shear_ramp_m",
    ):
        assert large[key] == pytest.approx(3.0 * small[key]), key
    assert (
        large["grouser_ratio"] == small["grouser_ratio"] and large["grouser_count"] == small["grouser_count"]
    )
    assert (
        large["radius_min_m"] == small["radius_min_m"]
        and large["shear_speed_m_s"] == small["shear_speed_m_s"]
    )
    small_bed, large_bed = base.bed_parameters(study_config), scaled.bed_parameters(study_config)
    assert large_bed["bed_length_m"] == pytest.approx(3.0 * small_bed["bed_length_m"])
    assert large_bed["bed_depth_m"] == pytest.approx(3.0 * small_bed["bed_depth_m"])
    assert scaled.scene_digest(study_config) != base.scene_digest(study_config)
    # the shear zone is the grouser height: at one speed the larger scene is slower in I
    assert scaled.inertial_number(study_config) == pytest.approx(base.inertial_number(study_config) / 3.0)


def test_the_deeper_bed_changes_only_the_depth(study_config, study):
    base = study.run(study.heights_mm[0], 1)
    deep = study.run(study.heights_mm[0], 1, study.deep_bed_factor)
    base_bed, deep_bed = base.bed_parameters(study_config), deep.bed_parameters(study_config)
    assert deep_bed["bed_depth_m"] == pytest.approx(study.deep_bed_factor * base_bed["bed_depth_m"])
    assert {k: v for k, v in deep_bed.items() if k != "bed_depth_m"} == {
        k: v for k, v in base_bed.items() if k != "bed_depth_m"
    }


def _records(study, k_omega_exponent: float, deep_shift: float, noise: float = 0.02) -> pd.DataFrame:
    """Synthetic records: K_omega and the peak displacement ~ h^k_omega_exponent, the stresses
    level; the deeper bed's tau_max shifted by deep_shift (relative)."""
    rng = np.random.default_rng(7)
    rows = []
    for name, run in study.runs().items():
        h = study.model_height_mm * run.grouser_scale
        factor = 1.0 + rng.normal(0.0, noise)
        tau_max = 3800.0 * factor * (1.0 + deep_shift if run.bed_depth_factor != 1.0 else 1.0)
        rows.append(
            {
                "run": name,
                "failure": "",
                "tau_max_pa": tau_max,
                "tau_res_pa": 900.0 * factor,
                "k_omega_m": 2e-4 * (h / 8.0) ** k_omega_exponent * factor,
                "peak_displacement_m": 1e-4 * (h / 8.0) ** k_omega_exponent * factor,
                "cpu_time_s": 300.0 * run.grouser_scale**3,
            }
        )
    return pd.DataFrame(rows)


def test_geometric_similarity_is_recognised_and_a_departure_measured(study):
    similar = scale_exponents(study, _records(study, 1.0, 0.0)).set_index("quantity")
    for quantity, expected in SIMILARITY_EXPONENTS.items():
        assert similar.loc[quantity, "exponent"] == pytest.approx(expected, abs=0.1)
        assert similar.loc[quantity, "similar"]
    weaker = scale_exponents(study, _records(study, 0.5, 0.0)).set_index("quantity")
    assert weaker.loc["k_omega_m", "exponent"] == pytest.approx(0.5, abs=0.1)
    assert not weaker.loc["k_omega_m", "similar"] and weaker.loc["tau_res_pa", "similar"]


def test_the_table_gives_each_size_its_seed_mean_and_scatter(study):
    table = scale_table(study, _records(study, 1.0, 0.0))
    assert len(table) == len(study.heights_mm) + 1
    assert (table["seeds"] == len(study.seeds)).all()
    standard = table[table["bed_depth_factor"] == 1.0].sort_values("grouser_height_mm")
    ratio = standard["k_omega_m_mean"].iloc[-1] / standard["k_omega_m_mean"].iloc[0]
    assert ratio == pytest.approx(study.heights_mm[-1] / study.heights_mm[0], rel=0.1)


def test_a_deeper_bed_that_moves_the_curve_beyond_the_scatter_is_flagged(study):
    alike = deep_bed_check(study, _records(study, 1.0, 0.0)).set_index("quantity")
    assert alike.loc["tau_max_pa", "beyond_scatter"] == False  # noqa: E712 (a bool, not None)
    shifted = deep_bed_check(study, _records(study, 1.0, 0.3)).set_index("quantity")
    assert shifted.loc["tau_max_pa", "beyond_scatter"] == True  # noqa: E712
    assert shifted.loc["tau_max_pa", "difference_in_standard_errors"] > 2.0


def test_a_size_without_records_is_left_out_and_one_seed_has_no_scatter(study):
    records = _records(study, 1.0, 0.0)
    one_seed = records[records["run"].str.endswith("_s1")]
    table = scale_table(study, one_seed)
    assert (table["seeds"] == 1).all() and table["tau_max_pa_std"].isna().all()
    assert deep_bed_check(study, one_seed)["beyond_scatter"].isna().all()


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("fidelity", "nonesuch", r"scale_transfer\.fidelity.*'nonesuch' is not a preset"),
        (
            "grouser_heights_mm",
            [8.0, 100.0],
            r"scale_transfer\.grouser_heights_mm.*beyond dem_run\.timeout_min",
        ),
        ("shear_ramp_mm", 6.0, r"scale_transfer\.shear_ramp_mm.*not shorter than"),
        ("grouser_lambda", 0.05, r"scale_transfer\.grouser_lambda.*too long for bed_length_mm"),
        ("deep_bed_factor", 1.0, r"scale_transfer.deep_bed_factor"),
    ],
)
def test_bad_scale_transfer_input_is_refused_naming_the_key(study_config, key, value, message):
    config = copy.deepcopy(study_config)
    config["scale_transfer"][key] = value
    with pytest.raises(ConfigError, match=message):
        validate_config(config)
