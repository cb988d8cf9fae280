"""A config fuzzer (issue 26): every mutation of one leaf of the study's config (a number, string,
boolean or null anywhere in it, list items included) is either a valid study, whose every
scene's parameters can be built, or a refusal (ConfigError) that names a config key -- never
another exception."""

from __future__ import annotations

import copy
import math
import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from study_fixtures import REPO

from dpnc.config import ConfigError, load_config, validate_config
from dpnc.convergence import ConvergenceStudy
from dpnc.fidelity import FidelityStudy
from dpnc.scenes.direct_shear import direct_shear_parameters, influence_range_parameters
from dpnc.scenes.geometry import grouser_normal_stress
from dpnc.scenes.grouser_bed import grouser_bed_parameters
from dpnc.scenes.grouser_shear import grouser_shear_parameters
from dpnc.scenes.track_check import track_check_parameters

STUDY = load_config(REPO / "config.yaml")
NAMED_KEY = re.compile(r"(config key|missing config key|unknown config key)")


def _leaves(value, path=()):
    """Every leaf path of a nested config (mappings and lists walked)."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaves(item, (*path, key))
    elif isinstance(value, list) and value:
        for index, item in enumerate(value):
            yield from _leaves(item, (*path, index))
    else:
        yield path


LEAVES = sorted(_leaves(STUDY), key=str)

# values a user might type, or a file might hold: extremes, wrong types, non-finite numbers
VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 0.0, -0.0, 1e-9, 1e-300, 1e300, -1, 0.5, 2, 100, 1e6]),
    st.text(max_size=12),
    st.sampled_from(["", "../x", "a b", "draft", "x\n", "{{ 1 }}"]),
    st.lists(st.floats(min_value=-10, max_value=100), max_size=3),
    st.just({}),
    st.just({"a": 1}),
)


def _set(config, path, value):
    node = config
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value


def _every_scene(config):
    """Build the parameters of every scene of the study (what the workflow does at parse time)."""
    for stress in config["direct_shear"]["normal_stresses_kpa"]:
        for seed in config["direct_shear"]["packing_seeds"]:
            direct_shear_parameters(config, stress, packing_seed=seed)
    grouser_bed_parameters(config)
    for ratio in config["grouser"]["lambdas"]:
        grouser_shear_parameters(config, ratio, "/bed.yade.gz")
    for ratio in config["track_check"]["lambdas"]:
        for slip in config["track_check"]["slips"]:
            track_check_parameters(config, ratio, slip, "/bed.yade.gz")
    influence_range_parameters(config)
    grouser_normal_stress(config)
    study = FidelityStudy.from_config(config)
    study.levels("direct_shear"), study.levels("grouser_shear"), study.beds()
    convergence = ConvergenceStudy.from_config(config)
    for run in convergence.runs(config).values():
        run.parameters(config, "/bed.yade.gz")
        assert math.isfinite(run.inertial_number(config))


def test_the_study_config_builds_every_scene():
    _every_scene(copy.deepcopy(STUDY))


@settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(path=st.sampled_from(LEAVES), value=VALUES)
def test_a_mutated_leaf_is_a_valid_study_or_a_named_refusal(path, value):
    config = copy.deepcopy(STUDY)
    _set(config, path, value)
    try:
        validate_config(config)
    except ConfigError as error:
        message = str(error)
        assert NAMED_KEY.search(message), message
        return
    _every_scene(config)
