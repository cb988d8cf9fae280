"""The scenes: their parameters (SI, from the config and one fidelity; dpnc.scenes' builders)
and their rendering (strict parameters, literal values, standalone scripts)."""

import ast
import copy

import jinja2
import pytest

from dpnc.config import PRESET_KNOBS, ConfigError, validate_config
from dpnc.scenes import python_literal, render_scene, template_sources
from dpnc.scenes.direct_shear import (
    PACKING_KEYS,
    direct_shear_packing_parameters,
    direct_shear_parameters,
    influence_range_parameters,
)
from dpnc.scenes.geometry import GrouserGeometry, grouser_normal_stress
from dpnc.scenes.grouser_bed import grouser_bed_parameters, track_check_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters
from dpnc.scenes.shared import LABEL_PARAMETERS, SOIL_KNOBS, SceneFidelity
from dpnc.scenes.track_check import track_check_parameters
from dpnc.vehicle import Vehicle


@pytest.fixture
def draft(study_config):
    return SceneFidelity.from_preset(study_config, "draft")


@pytest.fixture
def parameters(study_config, draft):
    return direct_shear_parameters(study_config, 50, draft)


def every_scene(config, fidelity):
    """(template, parameters) of one case of every builder at ``fidelity``."""
    ratio, slip = config["track_check"]["lambdas"][0], config["track_check"]["slips"][0]
    return {
        "direct shear": ("direct_shear.py.j2", direct_shear_parameters(config, 25, fidelity)),
        "direct-shear packing": (
            "direct_shear_packing.py.j2",
            direct_shear_packing_parameters(config, 25, fidelity),
        ),
        "influence range": ("direct_shear.py.j2", influence_range_parameters(config, fidelity)),
        "grouser bed": ("grouser_bed.py.j2", grouser_bed_parameters(config, fidelity)),
        "grouser shear": ("grouser_shear.py.j2", grouser_shear_parameters(config, ratio, "/bed", fidelity)),
        "track-check bed": ("grouser_bed.py.j2", track_check_bed_parameters(config, ratio, slip, fidelity)),
        "track check": ("track_check.py.j2", track_check_parameters(config, ratio, slip, "/bed", fidelity)),
    }


def test_a_user_preset_is_the_scenes_fidelity(config):
    config["fidelity_presets"]["quick"] = dict(config["fidelity_presets"]["draft"], radius_scale=3)
    config["fidelity"] = "quick"
    validate_config(config)
    fidelity = SceneFidelity.from_preset(config)
    assert fidelity.name == "quick"
    assert fidelity.radius_scale == 3.0 and isinstance(fidelity.radius_scale, float)


def test_a_preset_in_si_with_the_configs_soil_knobs(study_config, draft):
    preset, soil = study_config["fidelity_presets"]["draft"], study_config["dem_soil"]
    assert draft.shear_speed_m_s == preset["shear_speed_m_s"]
    assert draft.shear_distance_m == pytest.approx(1e-3 * preset["shear_distance_mm"])
    assert draft.record_interval_m == pytest.approx(1e-3 * preset["record_interval_mm"])
    assert draft.shear_ramp_m == pytest.approx(1e-3 * soil["shear_ramp_mm"])
    assert (draft.local_damping, draft.shear_local_damping, draft.timestep_safety) == (
        soil["local_damping"],
        soil["shear_local_damping"],
        soil["timestep_safety"],
    )


def test_a_preset_may_shear_with_its_own_damping_and_ramp(study_config):
    """quasi_static shears undamped from a 0.5 mm ramp whatever dem_soil says, and consolidates
    with dem_soil's damping; a null in a preset leaves dem_soil's."""
    config = copy.deepcopy(study_config)
    config["dem_soil"].update(shear_local_damping=0.3, shear_ramp_mm=0.2)
    preset = config["fidelity_presets"]["quasi_static"]
    fidelity = SceneFidelity.from_preset(config, "quasi_static")
    assert fidelity.shear_local_damping == preset["shear_local_damping"] != 0.3
    assert fidelity.shear_ramp_m == pytest.approx(1e-3 * preset["shear_ramp_mm"])
    assert fidelity.local_damping == config["dem_soil"]["local_damping"]
    parameters = direct_shear_parameters(config, 25.0, fidelity, 1)
    assert parameters["shear_local_damping"] == preset["shear_local_damping"]
    preset.update(shear_local_damping=None, shear_ramp_mm=None)
    validate_config(config)
    fidelity = SceneFidelity.from_preset(config, "quasi_static")
    assert (fidelity.shear_local_damping, fidelity.shear_ramp_m) == (0.3, pytest.approx(2e-4))


def test_a_studys_knobs_replace_the_soil_knobs_they_name(study_config):
    knobs = {knob: study_config["fidelity_presets"]["draft"][knob] for knob in PRESET_KNOBS}
    fidelity = SceneFidelity.from_knobs(study_config, "level", {**knobs, "shear_local_damping": 0.07})
    assert fidelity.shear_local_damping == 0.07
    assert fidelity.local_damping == study_config["dem_soil"]["local_damping"]
    assert SceneFidelity.from_knobs(study_config, "draft", knobs) == SceneFidelity.from_preset(
        study_config, "draft"
    )


def test_a_presets_own_cost_levers_reach_its_scenes_and_no_others(study_config):
    """A preset may set the time step, the servo's interval and its stiffness reading for
    itself (issue 27 point 5's levers); the other presets' scenes keep dem_soil's."""
    config = copy.deepcopy(study_config)
    levers = {"timestep_safety": 0.8, "monitor_interval_steps": 2, "servo_stiffness_interval_steps": 20}
    config["fidelity_presets"]["quasi_static"].update(levers)
    validate_config(config)
    own = direct_shear_parameters(config, 25, SceneFidelity.from_preset(config, "quasi_static"))
    assert {key: own[key] for key in levers} == levers
    for name in ("draft", "standard"):
        assert direct_shear_parameters(
            config, 25, SceneFidelity.from_preset(config, name)
        ) == direct_shear_parameters(study_config, 25, SceneFidelity.from_preset(study_config, name))
    config["fidelity_presets"]["quasi_static"]["monitor_interval_steps"] = 0
    with pytest.raises(ConfigError, match="fidelity_presets.quasi_static.monitor_interval_steps"):
        validate_config(config)


def test_every_builder_takes_every_knob_of_its_fidelity(study_config, draft):
    changed = SceneFidelity.from_knobs(
        study_config,
        "changed",
        {
            "radius_scale": 2 * draft.radius_scale,
            "shear_speed_m_s": 0.5 * draft.shear_speed_m_s,
            "shear_distance_mm": 1e3 * draft.shear_distance_m,
            "record_interval_mm": 1e3 * draft.record_interval_m,
            "local_damping": 0.11,
            "shear_local_damping": 0.07,
            "timestep_safety": 0.3,
            "shear_ramp_mm": 0.25,
            "monitor_interval_steps": 3,
            "servo_stiffness_interval_steps": 20,
        },
    )
    for name, (_, parameters) in every_scene(study_config, changed).items():
        levers = (parameters["monitor_interval_steps"], parameters["servo_stiffness_interval_steps"])
        assert levers == (3, 20), name
        base = dict(every_scene(study_config, draft)[name][1])
        assert parameters["radius_min_m"] == pytest.approx(2 * base["radius_min_m"]), name
        speed = parameters.get("shear_speed_m_s", parameters.get("slip_speed_m_s"))
        if speed is not None:
            assert speed == pytest.approx(0.5 * draft.shear_speed_m_s), name
        assert (parameters["local_damping"], parameters["timestep_safety"]) == (0.11, 0.3), name
        if name != "direct-shear packing":  # a packing is never sheared
            assert (parameters["shear_local_damping"], parameters["shear_ramp_m"]) == (0.07, 0.25e-3), name
        assert "fidelity changed" in parameters["description"], name


def test_a_fidelity_by_name_is_refused_with_the_way_to_build_one(study_config):
    with pytest.raises(TypeError, match=r"SceneFidelity.from_preset\(config, 'draft'\)"):
        direct_shear_parameters(study_config, 25, "draft")


def test_the_labels_are_the_fidelitys_name_and_the_beds_seed(study_config, draft):
    shear = grouser_shear_parameters(study_config, 0.4, "/bed", draft, packing_seed=7)
    assert {name: shear[name] for name in LABEL_PARAMETERS} == {"fidelity": "draft", "bed_packing_seed": 7}
    assert set(SOIL_KNOBS) <= set(study_config["dem_soil"])


@pytest.mark.parametrize(
    "case", ["direct shear", "direct-shear packing", "influence range", "grouser shear", "track check"]
)
def test_every_scene_renders_with_its_builders_parameters(study_config, draft, case):
    template, parameters = every_scene(study_config, draft)[case]
    tree = ast.parse(render_scene(template, parameters))
    assigned = {
        node.targets[0].id: ast.literal_eval(node.value)
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.targets[0], ast.Name)
        and isinstance(node.value, ast.Constant)
    }
    assert assigned["NORMAL_STRESS"] == parameters["normal_stress_pa"]


def test_rendered_scene_is_python_with_its_parameters_on_top(parameters):
    source = render_scene("direct_shear.py.j2", parameters)
    tree = ast.parse(source)
    constants = {
        node.targets[0].id: ast.literal_eval(node.value)
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.targets[0], ast.Name)
        and node.targets[0].id.isupper()
        and isinstance(node.value, ast.Constant)
    }
    assert constants["NORMAL_STRESS"] == parameters["normal_stress_pa"]
    assert constants["BOND_STRENGTH"] == parameters["bond_strength_pa"]
    assert constants["RADIUS_MAX"] == parameters["radius_max_m"]
    # parameters come before the first function definition
    first_def = next(index for index, node in enumerate(tree.body) if isinstance(node, ast.FunctionDef))
    parameter_lines = [
        index
        for index, node in enumerate(tree.body)
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "NORMAL_STRESS"
    ]
    assert parameter_lines[0] < first_def


def test_rendered_scene_imports_only_yade_and_the_standard_library(parameters):
    tree = ast.parse(render_scene("direct_shear.py.j2", parameters))
    modules = {
        alias.name.split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    }
    modules |= {node.module.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert modules <= {"csv", "json", "math", "os", "sys", "time", "yade"}


def test_the_shared_partials_are_inlined(parameters):
    source = render_scene("direct_shear.py.j2", parameters)
    for piece in (
        "class NormalStressServo",
        "class SceneFailure",
        "class CurveRecorder",
        "def install_bonds",
    ):
        assert source.count(piece) == 1


@pytest.mark.parametrize("missing", ["normal_stress_pa", "bond_strength_pa", "output_csv"])
def test_missing_parameter_fails_to_render(parameters, missing):
    del parameters[missing]
    with pytest.raises(jinja2.UndefinedError, match=missing):
        render_scene("direct_shear.py.j2", parameters)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), object()])
def test_values_that_would_not_read_back_are_refused(value):
    with pytest.raises((ValueError, TypeError)):
        python_literal(value)


def test_template_sources_list_the_partials():
    names = {path.name for path in template_sources("direct_shear.py.j2")}
    assert {
        "direct_shear.py.j2",
        "bonded_soil.py.j2",
        "servo.py.j2",
        "health.py.j2",
        "recorder.py.j2",
    } <= names


def test_scene_parameters_are_si(study_config, parameters):
    preset = study_config["fidelity_presets"]["draft"]
    assert direct_shear_parameters(study_config, 25)["normal_stress_pa"] == 25e3
    assert parameters["radius_max_m"] == pytest.approx(
        1e-3 * study_config["direct_shear"]["radius_max_mm"] * preset["radius_scale"]
    )
    assert parameters["shear_distance_m"] == pytest.approx(1e-3 * preset["shear_distance_mm"])
    assert parameters["young_modulus_pa"] == pytest.approx(
        1e6 * study_config["dem_soil"]["young_modulus_mpa"]
    )


@pytest.mark.parametrize("ratio", [0.4, 0.62, 0.75, 1.0, 1.4, 2.0])
def test_grouser_geometry_keeps_lambda_and_fills_the_period(ratio):
    geometry = GrouserGeometry.for_ratio(ratio, target_height=8e-3, bed_length=80e-3)
    assert geometry.height / geometry.spacing == pytest.approx(ratio)
    assert geometry.count * geometry.spacing == pytest.approx(80e-3)
    assert geometry.count >= 2
    # the nearest whole pitch count: the height is within half a pitch of the target
    assert abs(geometry.height - 8e-3) <= 0.5 * ratio * 80e-3 / geometry.count + 1e-12


def test_grouser_normal_stress_defaults_to_the_ground_pressure(config):
    config["grouser"]["normal_stress_kpa"] = None
    assert grouser_normal_stress(config) == pytest.approx(
        Vehicle.from_config(config["vehicle"]).mean_ground_pressure
    )
    config["grouser"]["normal_stress_kpa"] = 10.0
    assert grouser_normal_stress(config) == pytest.approx(10e3)


def test_grouser_scene_parameters(study_config, draft):
    parameters = grouser_shear_parameters(study_config, 0.4, "/some/bed.yade.gz", draft)
    assert parameters["grouser_height_m"] / parameters["grouser_spacing_m"] == pytest.approx(0.4)
    assert parameters["bed_state"] == "/some/bed.yade.gz"


def test_a_packing_is_made_of_what_a_runs_consolidation_depends_on(study_config, draft):
    """The packing a direct shear loads has the run's discs, box, stress, seed and soil, its
    consolidation friction, and nothing of the bond strength or of the shear's friction."""
    run = direct_shear_parameters(study_config, 50, draft, packing_seed=2)
    packing = direct_shear_packing_parameters(study_config, 50, draft, packing_seed=2)
    assert {key: packing[key] for key in PACKING_KEYS} == {key: run[key] for key in PACKING_KEYS}
    assert packing["consolidation_friction"] == run["contact_friction"]  # null: the contact friction
    config = copy.deepcopy(study_config)
    config["dem_soil"].update(
        consolidation_contact_friction=0.0, contact_friction=0.04, bond_strength_kpa=30.0
    )
    other = direct_shear_packing_parameters(config, 50, draft, packing_seed=2)
    assert other == {**packing, "consolidation_friction": 0.0}
    assert render_scene("direct_shear_packing.py.j2", other) != render_scene(
        "direct_shear_packing.py.j2", packing
    )
    assert (
        direct_shear_parameters(config, 50, draft, packing_state="/p.yade.gz")["packing_state"]
        == "/p.yade.gz"
    )
    assert run["packing_state"] is None and run["consolidation_contact_friction"] is None
