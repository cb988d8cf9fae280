"""The schema refuses bad configs with a message naming the key and what it accepts."""

import copy
import math

import pytest
import yaml
from snakemake_output import job_counts, run_snakemake

from dpnc.config import (
    ConfigError,
    config_problems,
    format_wildcard,
    load_schema,
    soil_strength,
    validate_config,
)
from dpnc.laws import LAWS


def test_study_config_is_valid(study_config):
    validate_config(study_config)


def _set(config, dotted, value):
    *parents, last = dotted.split(".")
    node = config
    for key in parents:
        node = node[key]
    node[last] = value


def _delete(config, dotted):
    *parents, last = dotted.split(".")
    node = config
    for key in parents:
        node = node[key]
    del node[last]


# (change, the key the message must name, a fragment of the accepted range it must state)
BAD_VALUES = [
    ("soil.cohesion_kpa", "four", "soil.cohesion_kpa", "number"),
    ("soil.cohesion_kpa", -1.0, "soil.cohesion_kpa", ">= 0.0"),
    ("soil.friction_angle_deg", 60, "soil.friction_angle_deg", "<= 45.0"),
    ("direct_shear.normal_stresses_kpa", [50], "direct_shear.normal_stresses_kpa", "at least two"),
    ("direct_shear.normal_stresses_kpa", [25, 0], "direct_shear.normal_stresses_kpa[1]", ">= 0.1"),
    ("direct_shear.packing_seeds", [1, 1.5], "direct_shear.packing_seeds[1]", "integer"),
    ("direct_shear.packing_seeds", [], "direct_shear.packing_seeds", "non-empty"),
    ("grouser.lambdas", [0.4, 9.0], "grouser.lambdas[1]", "<= 5.0"),
    ("grouser.lambdas", "0.4", "grouser.lambdas", "array"),
    ("traction.slips", [0.1, 1.5], "traction.slips[1]", "<= 1.0"),
    ("traction.law", "pacejka", "traction.law", "one of 'janosi_hanamoto', 'wong_peak', 'wong_hump'"),
    ("traction.displacement_scale_exponent", 2.5, "traction.displacement_scale_exponent", "<= 2.0"),
    ("vehicle.track_count", 0, "vehicle.track_count", ">= 1"),
    ("vehicle.mass_t", 0, "vehicle.mass_t", "> 0.0"),
    ("dem_soil.local_damping", 1.0, "dem_soil.local_damping", "< 1.0"),
    ("dem_soil.timestep_safety", 1.5, "dem_soil.timestep_safety", "<= 1.0"),
    ("dem_run.threads", 0, "dem_run.threads", ">= 1"),
    ("fidelity_presets.draft.radius_scale", 10, "fidelity_presets.draft.radius_scale", "<= 4.0"),
    ("fidelity_presets.draft.shear_speed_m_s", 0, "fidelity_presets.draft.shear_speed_m_s", "> 0.0"),
    (
        "fidelity_presets.quasi_static.shear_local_damping",
        -0.1,
        "fidelity_presets.quasi_static.shear_local_damping",
        "null or number >= 0.0 and < 1.0",
    ),
    (
        "fidelity_presets.quasi_static.shear_ramp_mm",
        5.0,
        "fidelity_presets.quasi_static.shear_ramp_mm",
        "shorter than every preset's shear distance",
    ),
    (
        "convergence.grouser_record_interval_mm",
        0,
        "convergence.grouser_record_interval_mm",
        "null or number >= 0.001 and <= 1.0",
    ),
    ("fidelity", 3, "fidelity", "string"),
    ("fidelity", "fast", "fidelity", "draft, paper, quasi_static, slow_draft, standard"),
    ("direct_shear.radius_min_mm", 0.5, "direct_shear.radius_min_mm", "radius_max_mm"),
    ("vehicle.displaced_mass_t", 9.5, "vehicle.displaced_mass_t", "mass_t"),
    ("grouser.bed_depth_mm", 5.0, "grouser.bed_depth_mm", "model_height_mm"),
    ("grouser.lambdas", [0.4, 0.1], "grouser.lambdas[1]", "two pitches"),
    ("grouser.grouser_thickness_mm", 6.0, "grouser.lambdas[11]", "grouser_thickness_mm"),
    ("grouser.normal_stress_kpa", 0, "grouser.normal_stress_kpa", ">= 0.1"),
    ("dem_soil.monitor_interval_steps", 0, "dem_soil.monitor_interval_steps", "integer >= 1 and <= 20"),
    ("dem_soil.monitor_interval_steps", 2.5, "dem_soil.monitor_interval_steps", "integer"),
    (
        "dem_soil.servo_stiffness_interval_steps",
        0,
        "dem_soil.servo_stiffness_interval_steps",
        ">= 1 and <= 200",
    ),
    ("dem_soil.servo_stiffness_interval_steps", 500, "dem_soil.servo_stiffness_interval_steps", "<= 200"),
    ("dem_soil.servo_stiffness_interval_steps", 2.5, "dem_soil.servo_stiffness_interval_steps", "integer"),
    ("track_check.steady_periods", 1, "track_check.steady_periods", "integer or array >= 2 and <= 20"),
    ("track_check.steady_periods", [8, 21, 8], "track_check.steady_periods[1]", "<= 20"),
    ("track_check.steady_periods", [8, 20], "track_check.steady_periods", "one entry per lambda"),
    ("track_check.off_track_drag_time_ms", 0, "track_check.off_track_drag_time_ms", "number or null > 0.0"),
    (
        "fidelity_presets.quasi_static.off_track_drag_time_ms",
        0,
        "fidelity_presets.quasi_static.off_track_drag_time_ms",
        "number or null > 0.0",
    ),
]


@pytest.mark.parametrize("key, value, named_key, accepted", BAD_VALUES)
def test_bad_value_names_key_and_range(config, key, value, named_key, accepted):
    _set(config, key, value)
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    message = str(raised.value)
    assert f"'{named_key}'" in message
    assert accepted in message


def test_the_traction_law_is_a_fitted_law_magic_formula_by_default():
    """traction.law names a law of dpnc.laws.LAWS (the schema lists them all); a config without
    it keeps the Magic Formula the rules used before the key."""
    law = load_schema()["properties"]["traction"]["properties"]["law"]
    assert law["enum"] == list(LAWS)
    assert law["default"] == "magic_formula"


@pytest.mark.parametrize("section", ["", "soil", "fidelity_presets.draft", "dem_soil"])
def test_unknown_key_is_named_with_the_accepted_keys(config, section):
    target = config
    for key in filter(None, section.split(".")):
        target = target[key]
    target["surprise_kpa"] = 1.0
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    assert "unknown config key 'surprise_kpa'" in str(raised.value)
    assert "accepted keys" in str(raised.value)


@pytest.mark.parametrize("key", ["soil.cohesion_kpa", "vehicle", "fidelity", "dem_run.timeout_min"])
def test_missing_key_is_named(config, key):
    _delete(config, key)
    with pytest.raises(ConfigError, match=f"missing config key '{key}'"):
        validate_config(config)


def test_every_problem_is_reported_at_once(config):
    config["soil"]["cohesion_kpa"] = -1
    config["vehicle"]["track_count"] = 0
    assert len(config_problems(config)) == 2


def test_soil_strength_is_si(study_config):
    """c in Pa and phi in rad: at 10 kPa the Coulomb strength of the target soil is c + 10 kPa tan(phi)."""
    soil = {**study_config["soil"], "cohesion_kpa": 2.5, "friction_angle_deg": 45.0}
    cohesion, friction_angle = soil_strength(soil)
    assert cohesion == pytest.approx(2500.0)
    assert cohesion + 10e3 * math.tan(friction_angle) == pytest.approx(12500.0)


@pytest.mark.parametrize(
    "value, text", [(25, "25"), (25.0, "25"), (12.5, "12.5"), (0.1 + 0.2, "0.3"), (1.4, "1.4")]
)
def test_wildcard_format(value, text):
    assert format_wildcard(value) == text


def _snakemake(tmp_path, *arguments):
    return run_snakemake(tmp_path, "-n", "-j1", *arguments, timeout=300)


def test_workflow_refuses_a_bad_config_before_any_job(tmp_path, study_config):
    bad = copy.deepcopy(study_config)
    bad["soil"]["friction_angle_deg"] = 90
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(bad))
    result = _snakemake(tmp_path, "all")
    assert result.returncode != 0
    output = result.stdout + result.stderr
    assert "soil.friction_angle_deg" in output and "<= 45.0" in output
    assert "Job stats" not in output
    assert not (tmp_path / "results").exists()


def test_workflow_refuses_an_unknown_fidelity(tmp_path, study_config):
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(study_config))
    result = _snakemake(tmp_path, "all", "--config", "fidelity=fastest")
    assert result.returncode != 0
    assert "'fastest' is not a preset" in result.stdout + result.stderr


def test_dry_run_lists_the_expected_jobs(tmp_path, study_config):
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(study_config))
    result = _snakemake(tmp_path, "all", "--config", "fidelity=draft")
    assert result.returncode == 0, result.stderr
    counts = job_counts(result.stdout)
    stresses = len(study_config["direct_shear"]["normal_stresses_kpa"]) * len(
        study_config["direct_shear"]["packing_seeds"]
    )
    assert counts["render_direct_shear"] == stresses
    assert counts["run_direct_shear"] == stresses
    assert counts["calibration_check"] == 1
    assert counts["fit_laws"] == 2  # direct shear and grouser shear
    seeds = len(study_config["grouser"]["packing_seeds"])
    ratios = len(study_config["grouser"]["lambdas"])
    assert counts["render_grouser_shear"] == ratios * seeds  # every lambda on every seed's bed
    assert counts["run_grouser_shear"] == ratios * seeds
    assert counts["run_grouser_bed"] == seeds
    assert counts["traction_study"] == 1
    for rule in ("render_influence_range", "run_influence_range", "influence_range", "influence_traction"):
        assert counts[rule] == 1
    first_seed = study_config["direct_shear"]["packing_seeds"][0]
    assert f"results/draft/dem/direct_shear_25kpa_seed{first_seed}.csv" in result.stdout


@pytest.mark.parametrize(
    "key, value",
    [("influence_range.normal_stress_kpa", 1e-9), ("fidelity_study.direct_shear_normal_stress_kpa", 0.01)],
)
def test_every_normal_stress_has_the_same_range(config, key, value):
    section, name = key.split(".")
    config[section][name] = value
    with pytest.raises(ConfigError, match=f"config key '{key}'.*>= 0.1"):
        validate_config(config)


def test_a_vehicle_whose_ground_pressure_no_scene_can_hold_is_refused(config):
    config["vehicle"]["track_length_m"] = 1e-12
    with pytest.raises(ConfigError, match="config key 'vehicle': its mean ground pressure .* is outside"):
        validate_config(config)
    config["grouser"]["normal_stress_kpa"] = 3.6  # the pressure is then not the scenes' stress
    validate_config(config)


def test_values_that_name_files_need_a_file_name(config):
    config["dem_soil"]["local_damping"] = 1e-240
    config["fidelity_study"]["ladders"]["shear_speed_m_s"][0] = 1e-240
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    assert "config key 'dem_soil.local_damping'" in str(raised.value)
    assert "config key 'fidelity_study.ladders.shear_speed_m_s[0]'" in str(raised.value)


def test_an_undamped_track_check_without_the_drag_is_refused(config):
    """Without the drag off the track an undamped slide loses discs off the free surface and
    fails hours in (docs/track-check.md): refused before any job, naming the key."""
    config["fidelity"] = "quasi_static"
    config["fidelity_presets"]["quasi_static"]["off_track_drag_time_ms"] = None
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    message = str(raised.value)
    assert "'track_check.off_track_drag_time_ms'" in message and "local damping of 0" in message
    config["track_check"]["off_track_drag_time_ms"] = 1.0  # the section's drag does
    validate_config(config)
    config["track_check"]["off_track_drag_time_ms"] = None
    config["fidelity_presets"]["quasi_static"]["shear_local_damping"] = 0.05  # so does damping
    validate_config(config)


def test_search_bounds_the_study_could_not_run_are_refused_before_a_trial(config):
    """A calibrated set goes into the study, so a search whose corner (here a soil four times
    stiffer, whose smaller time step makes the scale transfer's largest scene outlast the
    timeout) the study could not run is refused up front, naming the bounds and the reason,
    not when the search reaches that corner."""
    config["calibrate"]["parameters"]["young_modulus_mpa"] = [2.0, 20.0]
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    message = str(raised.value)
    assert "config key 'calibrate.parameters'" in message and "young_modulus_mpa = 20" in message
    assert "'scale_transfer.grouser_scales'" in message and "timeout" in message
    config["calibrate"]["parameters"]["young_modulus_mpa"] = [2.0, 5.0]  # the committed soil's at most
    validate_config(config)
