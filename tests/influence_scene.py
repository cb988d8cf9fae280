"""Running the shear-influence scene and checking its displacement fields (shared by
tests/test_influence_dem.py at smoke scale and validation/test_influence_range_full.py at the
study's size)."""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import pytest

from dpnc.config import format_wildcard
from dpnc.runner import run_scene
from dpnc.scenes import render_scene


def run_influence_scene(folder: Path, parameters: dict) -> tuple[dict, dict, list[Path], Path]:
    """Render and run the influence scene of ``parameters`` in ``folder``: (parameters,
    summary, the displacement fields in snapshot order, the summary's path)."""
    script = folder / "scene.py"
    script.write_text(render_scene("direct_shear.py.j2", parameters))
    fields = [
        f"displacement_{format_wildcard(1e3 * j)}mm.vtk" for j in parameters["snapshot_displacements_m"]
    ]
    outputs = {name: folder / name for name in ["curve.csv", "summary.json", *fields]}
    run_scene(script, outputs, folder / "scene.log", timeout_s=3600)
    summary = json.loads(outputs["summary.json"].read_text())
    return parameters, summary, [outputs[name] for name in fields], outputs["summary.json"]


def assert_fields_round_trip(parameters: dict, summary: dict, fields: list[Path]) -> None:
    """Every snapshot's VTK file reads back through meshio with one point per disc, its
    displacement and radius, at the wall displacement the summary gives."""
    assert [record["file"] for record in summary["snapshots"]] == [path.name for path in fields]
    for record, path in zip(summary["snapshots"], fields):
        mesh = meshio.read(path)
        assert len(mesh.points) == summary["particles"]
        assert mesh.point_data["displacement"].shape == (summary["particles"], 3)
        radius = mesh.point_data["radius"]
        assert radius.min() >= parameters["radius_min_m"] * (1 - 1e-9)
        assert radius.max() <= parameters["radius_max_m"] * (1 + 1e-9)
        assert record["shear_displacement_m"] == pytest.approx(record["target_displacement_m"], rel=0.01)
        assert record["wall_x_m"] == pytest.approx(record["shear_displacement_m"], rel=1e-6)
