"""The fidelity study's bookkeeping: which runs it makes, their errors, the preset chosen."""

import math

import numpy as np
import pandas as pd
import pytest

from dpnc.config import ConfigError, validate_config
from dpnc.fidelity import (
    KNOBS,
    FidelityStudy,
    RunRecord,
    failed_run,
    fidelity_direct_shear_parameters,
    fidelity_grouser_bed_parameters,
    inertial_number,
    ladder_table,
    pareto_front,
    preset_for_budget,
    preset_level,
    preset_table,
    seed_scatter_table,
)
from dpnc.scenes.direct_shear import direct_shear_parameters
from dpnc.scenes.shared import LABEL_PARAMETERS, SceneFidelity


@pytest.fixture
def study(study_config):
    return FidelityStudy.from_config(study_config)


def test_ladder_levels_differ_from_the_base_in_their_knob_only(study):
    for knob, ladder in study.ladders.items():
        for level in ladder:
            for other in KNOBS:
                if other != knob:
                    assert getattr(level, other) == getattr(study.base, other)


def test_a_level_shared_by_ladders_runs_once(study):
    names = list(study.levels("direct_shear"))
    assert len(names) == len(set(names))
    # the base level sits on every ladder that contains the base value, and in the presets
    assert study.base.name in names
    ladders_with_base = sum(study.base in ladder for ladder in study.ladders.values())
    assert ladders_with_base >= 2


def test_seed_replicates_are_direct_shear_only(study):
    direct, grouser = study.levels("direct_shear"), study.levels("grouser_shear")
    seeds = {level.packing_seed for level in direct.values()}
    assert seeds == set(
        study.seed_replicates[study.base.radius_scale][i].packing_seed
        for i in range(len(study.seed_replicates[study.base.radius_scale]))
    )
    assert {level.packing_seed for level in grouser.values()} == {study.base.packing_seed}


def test_beds_are_shared_by_runs_that_differ_in_how_they_shear(study):
    grouser = study.levels("grouser_shear")
    speed_levels = study.ladders["shear_speed_m_s"]
    assert len({study.bed_level(level).name for level in speed_levels}) == 1
    precisions = {study.bed_level(level).precision for level in grouser.values()}
    assert precisions == set(study.ladders["precision"][i].precision for i in range(2))
    assert len(study.beds()) < len(grouser)


def test_level_scene_parameters_carry_the_levels_knobs(study_config, study):
    level = study.ladders["local_damping"][0]
    parameters = fidelity_direct_shear_parameters(study_config, study, level)
    assert parameters["local_damping"] == level.local_damping
    assert parameters["normal_stress_pa"] == pytest.approx(1e3 * study.normal_stress_kpa)
    assert parameters["shear_speed_m_s"] == study.base.shear_speed_m_s
    fine = study.ladders["radius_scale"][-1]
    bed = fidelity_grouser_bed_parameters(study_config, fine)
    assert bed["radius_min_m"] == pytest.approx(
        1e-3 * study_config["direct_shear"]["radius_min_mm"] * fine.radius_scale
    )
    # the study config itself is left alone
    assert (
        direct_shear_parameters(study_config, 50)["local_damping"]
        == study_config["dem_soil"]["local_damping"]
    )


def test_a_presets_level_builds_the_presets_scene(config, study):
    """The level of a preset makes the scene the preset makes; only the labels (the level's
    name) differ. (A level damps its shear as it consolidates: the config does too here.)"""
    config["dem_soil"]["shear_local_damping"] = config["dem_soil"]["local_damping"]
    level = preset_level(config, "draft")
    by_level = fidelity_direct_shear_parameters(config, study, level)
    by_preset = direct_shear_parameters(
        config, study.normal_stress_kpa, SceneFidelity.from_preset(config, "draft"), level.packing_seed
    )
    labels = {"description", *LABEL_PARAMETERS}
    assert by_level["fidelity"] == level.name != by_preset["fidelity"]
    assert {key: value for key, value in by_level.items() if key not in labels} == {
        key: value for key, value in by_preset.items() if key not in labels
    }


def test_a_preset_with_its_own_shear_knobs_is_its_scene_and_says_so_in_its_name(config, study):
    """quasi_static's level shears undamped from its ramp as the preset does (dem_soil's shear
    damping differs) and names both; draft's name, which sets neither, is as it always was."""
    config["dem_soil"].update(shear_local_damping=0.3, shear_ramp_mm=0.2)
    level = preset_level(config, "quasi_static")
    assert "_sd0_ramp0.5_" in level.name
    assert (
        "_sd" not in preset_level(config, "draft").name and "_ramp" not in preset_level(config, "draft").name
    )
    by_level = fidelity_direct_shear_parameters(config, study, level)
    by_preset = direct_shear_parameters(
        config, study.normal_stress_kpa, SceneFidelity.from_preset(config, "quasi_static"), level.packing_seed
    )
    labels = {"description", *LABEL_PARAMETERS}
    assert by_level["shear_local_damping"] == 0.0 and by_level["shear_ramp_m"] == pytest.approx(5e-4)
    assert {key: value for key, value in by_level.items() if key not in labels} == {
        key: value for key, value in by_preset.items() if key not in labels
    }


def test_a_presets_own_residual_speed_reaches_its_scenes_and_its_name(config, study):
    """A preset may shear its residual tail faster (a cost lever): its scenes get the speed and
    where it starts, its fidelity-study level names them, and a preset without one keeps its name
    and shears at one speed."""
    config["fidelity_presets"]["quasi_static"].update(
        residual_shear_speed_m_s=0.05, residual_shear_from_mm=1.5
    )
    validate_config(config)
    level = preset_level(config, "quasi_static")
    assert "_ramp0.5_res0.05from1.5_" in level.name
    scene = fidelity_direct_shear_parameters(config, study, level)
    assert (scene["residual_shear_speed_m_s"], scene["residual_shear_from_m"]) == (
        0.05,
        pytest.approx(1.5e-3),
    )
    by_preset = direct_shear_parameters(
        config, study.normal_stress_kpa, SceneFidelity.from_preset(config, "quasi_static"), level.packing_seed
    )
    assert by_preset["residual_shear_speed_m_s"] == 0.05
    draft = fidelity_direct_shear_parameters(config, study, preset_level(config, "draft"))
    assert "_res" not in preset_level(config, "draft").name and draft["residual_shear_speed_m_s"] is None


def test_half_a_presets_residual_speed_is_refused_naming_the_presets_key(config):
    config["fidelity_presets"]["quasi_static"]["residual_shear_speed_m_s"] = 0.05
    with pytest.raises(
        ConfigError,
        match="config key 'fidelity_presets.quasi_static.residual_shear_from_mm': null while "
        "fidelity_presets.quasi_static.residual_shear_speed_m_s = 0.05",
    ):
        validate_config(config)


@pytest.mark.parametrize(
    "key, value, fragment",
    [
        ("base_preset", "quick", "fidelity_study.base_preset"),
        ("presets", ["draft", "fine"], "fidelity_study.presets[1]"),
        ("grouser_lambda", 0.05, "fidelity_study.grouser_lambda"),
    ],
)
def test_bad_study_keys_are_named(config, key, value, fragment):
    config["fidelity_study"][key] = value
    with pytest.raises(ConfigError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        validate_config(config)


@pytest.mark.parametrize(
    "knob, value, fragment",
    [
        ("precision", ["double", "single"], "'double', 'longdouble'"),
        ("timestep_safety", [0.5, 1.5], "<= 1.0"),
        ("radius_scale", [2.0], "at least 2 items"),
    ],
)
def test_bad_ladders_are_named(config, knob, value, fragment):
    config["fidelity_study"]["ladders"][knob] = value
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    assert f"fidelity_study.ladders.{knob}" in str(raised.value)
    assert fragment in str(raised.value)


def _records(study, tau_of_level):
    records = {}
    for scene in ("direct_shear", "grouser_shear"):
        for name, level in study.levels(scene).items():
            tau = tau_of_level(level)
            records[(scene, name)] = RunRecord(
                scene=scene,
                level=level,
                particles=int(1000 / level.radius_scale**2),
                cpu_time_s=10.0 / level.radius_scale**3 / level.shear_speed_m_s,
                wall_time_s=1.0,
                bed_cpu_time_s=0.0,
                tau_max_pa=tau,
                tau_res_pa=0.5 * tau,
                k_omega_m=1e-3,
                inertial_number=1e-3,
            )
    return records


def test_errors_are_against_the_last_level_of_each_ladder(study):
    # tau_max grows by 100 Pa per unit of radius scale above the finest; seeds add +-10 Pa
    finest = study.ladders["radius_scale"][-1].radius_scale
    records = _records(
        study, lambda level: 5000.0 + 100.0 * (level.radius_scale - finest) + 10.0 * (level.packing_seed - 2)
    )
    table = ladder_table(study, records)
    radius = table[(table["scene"] == "direct_shear") & (table["knob"] == "radius_scale")]
    assert radius["reference"].tolist()[-1]
    assert radius["error"].iloc[-1] == 0.0
    coarse = radius.iloc[0]
    expected = 100.0 * (float(coarse["value"]) - finest) / 5000.0
    assert coarse["error_tau_max"] == pytest.approx(expected)  # seed means cancel the +-10 Pa
    assert coarse["seeds"] == len(study.seed_replicates[finest])
    speed = table[(table["scene"] == "grouser_shear") & (table["knob"] == "shear_speed_m_s")]
    assert (speed["error"] == 0.0).all()  # tau here does not depend on the speed


def test_seed_scatter_is_the_spread_over_seeds(study):
    records = _records(study, lambda level: 5000.0 + 10.0 * level.packing_seed)
    scatter = seed_scatter_table(study, records)
    seeds = [level.packing_seed for level in study.seed_replicates[study.base.radius_scale]]
    expected = pd.Series([5000.0 + 10.0 * s for s in seeds]).std()
    assert scatter["tau_max_pa_std"].tolist() == pytest.approx([expected] * len(scatter))


def _preset_records(study, **named):
    """Records in which every preset but the reference is 30 % off, save those named; other
    levels are exact."""
    reference = list(study.presets)[-1]
    errors = {name: named.get(name, 0.0 if name == reference else 0.3) for name in study.presets}
    names = {level.name: name for name, level in study.presets.items()}
    return _records(study, lambda level: 5000.0 * (1 + errors.get(names.get(level.name), 0.0)))


def test_budget_picks_the_cheapest_preset_within_it(study):
    presets = preset_table(study, _preset_records(study, standard=0.05))
    assert presets.loc[presets["preset"] == "paper", "error"].tolist() == [0.0, 0.0]
    assert preset_for_budget(presets, 0.10)["preset"] == "standard"
    assert preset_for_budget(presets, 0.5)["preset"] == "draft"
    assert preset_for_budget(presets, 0.01)["preset"] is None


def test_pareto_front_keeps_runs_nothing_beats():
    cost = [1.0, 2.0, 3.0, 4.0, 5.0]
    error = [0.5, 0.6, 0.2, 0.2, 0.0]
    assert pareto_front(cost, error).tolist() == [0, 2, 4]
    assert pareto_front([1.0, 2.0], [math.nan, 0.1]).tolist() == [1]


def test_inertial_number_falls_with_the_speed():
    slow = inertial_number(0.05, 5e-4, 2650.0, 5e4, 0.02)
    fast = inertial_number(0.2, 5e-4, 2650.0, 5e4, 0.02)
    assert fast == pytest.approx(4 * slow)
    assert slow == pytest.approx(0.05 / 0.02 * 5e-4 * math.sqrt(2650.0 / 5e4))


def test_a_failed_run_is_a_row_with_its_reason_and_no_error(study):
    records = _preset_records(study, draft=0.0, standard=0.02)
    draft = study.presets["draft"]
    records[("grouser_shear", draft.name)] = failed_run(
        "grouser_shear", draft, "normal_stress_drift", (12.0, 12.0)
    )
    presets = preset_table(study, records)
    row = presets[(presets["preset"] == "draft") & (presets["scene"] == "grouser_shear")].iloc[0]
    assert row["failure"] == "normal_stress_drift" and math.isnan(row["error"])
    # draft's direct shear is exact here, yet a failed grouser run keeps draft out of any budget
    assert preset_for_budget(presets, 0.1)["preset"] == "standard"
    table = ladder_table(study, records)
    assert table.loc[table["level"] == draft.name, "failure"].eq("normal_stress_drift").any()


def test_a_failed_seed_is_left_out_of_the_seed_mean(study):
    records = _records(study, lambda level: 5000.0 + 100.0 * level.packing_seed)
    first, *others = study.seed_replicates[study.base.radius_scale]
    records[("direct_shear", first.name)] = failed_run("direct_shear", first, "nan", (1.0, 1.0))
    scatter = seed_scatter_table(study, records)
    row = scatter[scatter["radius_scale"] == study.base.radius_scale].iloc[0]
    assert row["seeds"] == len(others)
    assert row["tau_max_pa_mean"] == pytest.approx(
        np.mean([5000.0 + 100.0 * level.packing_seed for level in others])
    )
    table = ladder_table(study, records)
    ladder_row = table[
        (table["scene"] == "direct_shear")
        & (table["knob"] == "radius_scale")
        & (table["value"] == str(study.base.radius_scale))
    ].iloc[0]
    assert ladder_row["seeds"] == len(others)  # the failed seed is neither in the mean nor counted
