"""A real run of the shear-influence scene at smoke scale: its displacement fields round-trip
through meshio. (validation/test_influence_range_full.py runs it at the study's size and checks
that l(j) grows.)"""

from __future__ import annotations

import pytest
from influence_scene import assert_fields_round_trip, run_influence_scene

from dpnc.scenes.direct_shear import influence_range_parameters

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(1)]


@pytest.fixture(scope="module")
def influence_run(tmp_path_factory, tiny_config):
    """The smoke influence scene (40 x 10 mm, snapshots at 0.5 and 1 mm), run once."""
    return run_influence_scene(
        tmp_path_factory.mktemp("influence_range"), influence_range_parameters(tiny_config)
    )


def test_the_fields_round_trip_through_meshio(influence_run):
    parameters, summary, fields, _ = influence_run
    assert len(fields) == 2
    assert_fields_round_trip(parameters, summary, fields)
