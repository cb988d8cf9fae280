"""The shear-influence scene at the study's size and draft fidelity: its displacement fields
and l(j). (tests/test_influence_dem.py runs the same scene at smoke scale.)"""

from __future__ import annotations

import numpy as np
import pytest
from influence_scene import assert_fields_round_trip, run_influence_scene

from dpnc.influence import influence_lengths, read_displacement_fields
from dpnc.scenes.direct_shear import influence_range_parameters
from dpnc.scenes.shared import SceneFidelity

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(12)]


@pytest.fixture(scope="module")
def influence_run(tmp_path_factory, study_config):
    """The draft influence scene (160 x 40 mm, snapshots at 1 and 5 mm), run once.

    The study's box, not a smaller one: in an 80 mm box the zone already spans the whole box
    at j = 1 mm, so l(j) could not grow."""
    parameters = influence_range_parameters(study_config, SceneFidelity.from_preset(study_config, "draft"))
    return run_influence_scene(tmp_path_factory.mktemp("influence_range"), parameters)


def test_the_fields_round_trip_through_meshio(influence_run):
    assert_fields_round_trip(*influence_run[:3])


def test_the_influence_length_grows_with_j_and_stays_in_the_box(
    influence_run, study_config, validation_record
):
    _, summary, fields, summary_path = influence_run
    settings = study_config["influence_range"]
    lengths = influence_lengths(
        read_displacement_fields(summary_path, fields), settings["threshold"], 1e-3 * settings["bin_width_mm"]
    )
    measured = lengths["influence_length_m"].to_numpy()
    config = dict(study_config, fidelity="draft")
    validation_record(
        config,
        {
            "shear_displacement_m": lengths["shear_displacement_m"].tolist(),
            "influence_length_m": measured.tolist(),
            "box_length_m": summary["box_length_m"],
            "particles": summary["particles"],
        },
    )
    assert measured[0] > 0
    assert np.all(np.diff(measured) > 0)
    assert measured[-1] < summary["box_length_m"]
