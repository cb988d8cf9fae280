"""Hardening (issue 26): no code or path from the config, no NaN, no value lost to a file name's
rounding, no YAML key silently overwritten. Each case is one that a new user's bad input
reached; each asserts that the refusal names the key, and the injection cases that the text
stays text."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import pytest
from snakemake_output import run_snakemake

from dpnc.config import ConfigError, load_config, validate_config
from dpnc.scenes import TEMPLATES_DIR, render_scene
from dpnc.scenes.direct_shear import direct_shear_parameters
from dpnc.scenes.shared import SceneFidelity

REPO = Path(__file__).resolve().parent.parent

INJECTION = 'x""";__import__("os").system("touch pwned");"""'
BAD_NAMES = [INJECTION, "../../../escape", "", "a/b", "a.b", "with space", "x\n", "{{ x }}", "x" * 65]


@pytest.mark.parametrize("name", BAD_NAMES)
def test_a_preset_name_that_is_not_a_plain_name_is_refused_naming_the_key(config, name):
    config["fidelity_presets"][name] = dict(config["fidelity_presets"]["draft"])
    config["fidelity"] = name
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    assert "config key 'fidelity_presets': the name" in str(raised.value)
    assert "config key 'fidelity'" in str(raised.value)


@pytest.mark.parametrize(
    "key",
    [
        "fidelity_study.base_preset",
        "fidelity_study.presets[0]",
        "calibrate.explore_fidelity",
        "calibrate.confirm_fidelity",
    ],
)
def test_every_key_that_names_a_preset_takes_only_plain_names(config, key):
    section, name = key.split(".")
    if name.endswith("[0]"):
        config[section][name[:-3]][0] = "../escape"
    else:
        config[section][name] = "../escape"
    with pytest.raises(ConfigError, match=re.escape(f"config key '{key}'")):
        validate_config(config)


def test_a_description_with_python_in_it_stays_a_string_of_the_scene(study_config, tmp_path):
    """The scene's description is a literal constant, not docstring text: whatever it holds,
    the rendered scene parses to the same statements and reads it back as given."""
    parameters = direct_shear_parameters(study_config, 50, SceneFidelity.from_preset(study_config, "draft"))
    plain = ast.parse(render_scene("direct_shear.py.j2", parameters))
    parameters["description"] = INJECTION
    tree = ast.parse(render_scene("direct_shear.py.j2", parameters))
    assert [type(node) for node in tree.body] == [type(node) for node in plain.body]
    assert INJECTION not in ast.get_docstring(tree)
    description = next(
        node.value
        for node in tree.body
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "DESCRIPTION"
    )
    assert ast.literal_eval(description) == INJECTION
    calls = [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "__import__"
    ]
    assert not calls


def test_a_template_expression_without_the_literal_filter_is_refused(tmp_path):
    (tmp_path / "scene.py.j2").write_text('"""{{ description }}"""\nX = {{ x | py }}\n')
    with pytest.raises(TypeError, match="without the py filter"):
        render_scene("scene.py.j2", {"description": INJECTION, "x": 1.0}, templates_dir=tmp_path)
    (tmp_path / "fine.py.j2").write_text("X = {{ x | py }}\n")
    assert render_scene("fine.py.j2", {"x": 1.0}, templates_dir=tmp_path) == "X = 1.0\n"


@pytest.mark.parametrize("template", sorted(path.name for path in TEMPLATES_DIR.glob("*.py.j2")))
def test_every_scene_template_emits_values_only_through_the_filter(template):
    """Static check of the shipped templates and partials: every {{ ... }} ends in | py."""
    for source in [TEMPLATES_DIR / template, *sorted((TEMPLATES_DIR / "partials").glob("*.j2"))]:
        text = source.read_text()
        start = 0
        while (opening := text.find("{{", start)) >= 0:
            closing = text.index("}}", opening)
            assert text[opening:closing].rstrip().endswith("| py"), (source.name, text[opening : closing + 2])
            start = closing


# --- NaN, infinity, values that collide in file names ----------------------------------------


@pytest.mark.parametrize(
    "section, key, value, named",
    [
        ("soil", "cohesion_kpa", math.nan, "soil.cohesion_kpa"),
        ("soil", "friction_angle_deg", math.inf, "soil.friction_angle_deg"),
        ("dem_soil", "local_damping", -math.inf, "dem_soil.local_damping"),
        ("direct_shear", "normal_stresses_kpa", [25, math.nan], "direct_shear.normal_stresses_kpa[1]"),
        ("traction", "slips", [0.1, math.inf], "traction.slips[1]"),
    ],
)
def test_nan_and_infinity_are_refused_naming_the_key(config, section, key, value, named):
    config[section][key] = value
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    assert (
        f"config key '{named}': {value[-1] if isinstance(value, list) else value!r} is not accepted "
        f"(accepted: a finite number)" in str(raised.value)
    )
    assert str(raised.value).count(f"'{named}'") == 1  # once, not again by the schema's bounds


@pytest.mark.parametrize(
    "section, key, values",
    [
        ("direct_shear", "normal_stresses_kpa", [25.0000001, 25.0000002, 50]),
        ("grouser", "lambdas", [0.4, 0.40000001, 1.4]),
        ("track_check", "slips", [0.1, 0.10000002]),
        ("influence_range", "snapshot_displacements_mm", [1, 1.0000001]),
    ],
)
def test_two_values_written_alike_in_file_names_are_refused_naming_both(config, section, key, values):
    config[section][key] = values
    if section == "grouser":
        config["track_check"]["lambdas"] = [0.4]
    with pytest.raises(ConfigError) as raised:
        validate_config(config)
    message = str(raised.value)
    assert f"config key '{section}.{key}[1]': {values[1]!r} and {section}.{key}[0] = {values[0]!r}" in message
    assert "one case would be dropped" in message


def test_a_normal_stress_too_small_for_the_study_is_refused_by_the_schema(config):
    config["direct_shear"]["normal_stresses_kpa"] = [1e-9, 50]
    with pytest.raises(
        ConfigError,
        match=re.escape(
            "config key 'direct_shear.normal_stresses_kpa[0]': 1e-09 is not accepted (accepted: number >= 0.1"
        ),
    ):
        validate_config(config)


# --- YAML: a key written twice, a syntax error -------------------------------------------------


def test_a_key_written_twice_is_refused_with_both_lines(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text((REPO / "config.yaml").read_text() + "\nfidelity: draft\n")
    with pytest.raises(
        ConfigError,
        match=r"line \d+, column 1: found the key 'fidelity' a second time "
        r"\(first on line 7\)",
    ):
        load_config(path)


def test_a_yaml_syntax_error_is_refused_with_its_line(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text("soil:\n  cohesion_kpa: [4\n")
    with pytest.raises(ConfigError, match=re.escape(f"{path}, line 3, column 1: expected ','")):
        load_config(path)


def test_the_workflow_refuses_a_key_written_twice_before_any_job(tmp_path):
    (tmp_path / "config.yaml").write_text((REPO / "config.yaml").read_text() + "\nfidelity: draft\n")
    result = run_snakemake(tmp_path, "-n", "all", timeout=300)
    assert result.returncode != 0
    assert "found the key 'fidelity' a second time" in result.stdout + result.stderr
    assert not (tmp_path / "results").exists()


# --- the start of shear (issue 27, point 1) ----------------------------------------------------


def test_a_ramp_as_long_as_a_presets_shear_is_refused_naming_both(config):
    config["dem_soil"]["shear_ramp_mm"] = config["fidelity_presets"]["draft"]["shear_distance_mm"]
    with pytest.raises(
        ConfigError,
        match=re.escape(
            "config key 'dem_soil.shear_ramp_mm': 5.0 is not shorter "
            "than fidelity_presets.draft.shear_distance_mm = 5.0"
        ),
    ):
        validate_config(config)


@pytest.mark.parametrize(
    "key, value, accepted",
    [
        ("shear_local_damping", -0.1, ">= 0.0 and < 1.0"),
        ("shear_local_damping", 1.0, ">= 0.0 and < 1.0"),
        ("shear_ramp_mm", -1.0, ">= 0.0"),
    ],
)
def test_a_negative_shear_damping_or_ramp_is_refused_naming_the_key(config, key, value, accepted):
    config["dem_soil"][key] = value
    with pytest.raises(
        ConfigError,
        match=re.escape(
            f"config key 'dem_soil.{key}': {value!r} is not accepted (accepted: number {accepted}"
        ),
    ):
        validate_config(config)


# --- the residual speed, a cost lever (issue 27, point 5) ----------------------------------------


def test_a_residual_speed_without_where_it_starts_is_refused_naming_both(config):
    config["dem_soil"].update(residual_shear_speed_m_s=0.05, shear_ramp_mm=0.5)
    with pytest.raises(
        ConfigError,
        match=re.escape(
            "config key 'dem_soil.residual_shear_from_mm': null while "
            "dem_soil.residual_shear_speed_m_s = 0.05 (accepted: both null, or both set"
        ),
    ):
        validate_config(config)


def test_a_residual_speed_without_a_ramp_to_change_over_is_refused(config):
    config["dem_soil"].update(residual_shear_speed_m_s=0.05, residual_shear_from_mm=1.5)
    with pytest.raises(
        ConfigError,
        match=re.escape(
            "config key 'dem_soil.residual_shear_speed_m_s': 0.05 needs a ramp to change speed over, "
            "and fidelity_presets.draft shears with shear_ramp_mm = 0.0"
        ),
    ):
        validate_config(config)


@pytest.mark.parametrize("start_mm", [0.2, 3.8])
def test_a_residual_change_inside_the_start_ramp_or_the_residual_window_is_refused(config, start_mm):
    """draft shears 5 mm: with a 0.5 mm ramp the change may start from 0.5 mm on and must end
    (0.5 mm later) by 4 mm, where the last fifth, tau_res's window, begins."""
    config["dem_soil"].update(
        residual_shear_speed_m_s=0.05, residual_shear_from_mm=start_mm, shear_ramp_mm=0.5
    )
    with pytest.raises(
        ConfigError,
        match=re.escape(
            f"config key 'dem_soil.residual_shear_from_mm': {start_mm!r} is outside [0.5, 3.5] for "
            f"fidelity_presets.draft"
        ),
    ):
        validate_config(config)


@pytest.mark.parametrize("key", ["residual_shear_speed_m_s", "residual_shear_from_mm"])
def test_a_residual_speed_or_start_at_zero_is_refused_naming_the_key(config, key):
    config["dem_soil"][key] = 0.0
    with pytest.raises(ConfigError, match=re.escape(f"config key 'dem_soil.{key}': 0.0 is not accepted")):
        validate_config(config)


def test_a_residual_change_the_presets_allow_passes(config):
    config["dem_soil"].update(residual_shear_speed_m_s=0.05, residual_shear_from_mm=1.5, shear_ramp_mm=0.5)
    validate_config(config)
