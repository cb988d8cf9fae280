"""Scene rendering: strict parameters, literal values, standalone scripts."""

import ast

import jinja2
import pytest

from dpnc.config import direct_shear_parameters
from dpnc.scenes import python_literal, render_scene, template_sources


@pytest.fixture
def parameters(study_config):
    return direct_shear_parameters(study_config, 50, "draft")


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
