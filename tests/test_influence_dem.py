"""A real draft run of the shear-influence scene: its displacement fields and l(j)."""
from __future__ import annotations

import json

import meshio
import numpy as np
import pytest

from dpnc.config import format_wildcard, influence_range_parameters
from dpnc.influence import influence_lengths, read_displacement_fields
from dpnc.runner import run_scene
from dpnc.scenes import render_scene

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(12)]


@pytest.fixture(scope="module")
def influence_run(tmp_path_factory, study_config):
    """The draft influence scene (160 x 40 mm, snapshots at 1 and 5 mm), run once.

    The study's box, not a smaller one: in an 80 mm box the zone already spans the whole box
    at j = 1 mm, so l(j) could not grow."""
    tmp_path = tmp_path_factory.mktemp("influence_range")
    parameters = influence_range_parameters(study_config, "draft")
    script = tmp_path / "scene.py"
    script.write_text(render_scene("direct_shear.py.j2", parameters))
    fields = [f"displacement_{format_wildcard(1e3 * j)}mm.vtk"
              for j in parameters["snapshot_displacements_m"]]
    outputs = {name: tmp_path / name for name in ["curve.csv", "summary.json", *fields]}
    run_scene(script, outputs, tmp_path / "scene.log", timeout_s=3600)
    summary = json.loads(outputs["summary.json"].read_text())
    return parameters, summary, [outputs[name] for name in fields], outputs["summary.json"]


def test_the_fields_round_trip_through_meshio(influence_run):
    parameters, summary, fields, _ = influence_run
    assert [record["file"] for record in summary["snapshots"]] == [path.name for path in fields]
    for record, path in zip(summary["snapshots"], fields):
        mesh = meshio.read(path)
        assert len(mesh.points) == summary["particles"]
        assert mesh.point_data["displacement"].shape == (summary["particles"], 3)
        radius = mesh.point_data["radius"]
        assert radius.min() >= parameters["radius_min_m"] * (1 - 1e-9)
        assert radius.max() <= parameters["radius_max_m"] * (1 + 1e-9)
        assert record["shear_displacement_m"] == pytest.approx(record["target_displacement_m"],
                                                               rel=0.01)
        assert record["wall_x_m"] == pytest.approx(record["shear_displacement_m"], rel=1e-6)


def test_the_influence_length_grows_with_j_and_stays_in_the_box(influence_run, study_config):
    _, summary, fields, summary_path = influence_run
    settings = study_config["influence_range"]
    lengths = influence_lengths(read_displacement_fields(summary_path, fields),
                                settings["threshold"], 1e-3 * settings["bin_width_mm"])
    measured = lengths["influence_length_m"].to_numpy()
    assert measured[0] > 0
    assert np.all(np.diff(measured) > 0)
    assert measured[-1] < summary["box_length_m"]
