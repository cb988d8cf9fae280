"""Shared fixtures: the repository's config, the tiny draft config of the workflow tests and
the draft grouser bed of the DEM tests."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from dpnc.config import grouser_bed_parameters, load_config
from draft_scenes import run_in

REPO = Path(__file__).resolve().parent.parent


def _file_wall_minutes(item: pytest.Item) -> float:
    marker = item.get_closest_marker("wall_minutes")
    return float(marker.args[0]) if marker else 0.0


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The longest files (marker ``wall_minutes``) first, the order otherwise kept. make test's
    pytest-xdist workers take whole files in this order (``--dist loadfile
    --no-loadscope-reorder``), so that the longest DEM files start at once instead of last (by
    default xdist sends the files with the most tests first, and those are quick)."""
    items.sort(key=lambda item: -_file_wall_minutes(item))


@pytest.fixture(scope="session")
def study_config() -> dict:
    return load_config(REPO / "config.yaml")


@pytest.fixture
def config(study_config) -> dict:
    """A fresh, mutable copy of the study config."""
    return copy.deepcopy(study_config)


@pytest.fixture(scope="session")
def tiny_config(study_config) -> dict:
    """The study at draft fidelity on a tiny scale: two stresses, one seed, two lambdas, an
    80 x 20 mm influence box (a quarter of the discs of the study's), a fidelity study of two
    knobs and two presets, a track check of one case (lambda 1.4, the smallest bed). Copy
    before editing."""
    config = copy.deepcopy(study_config)
    config["fidelity"] = "draft"
    config["direct_shear"]["normal_stresses_kpa"] = [25, 75]
    config["direct_shear"]["packing_seeds"] = [1]
    config["grouser"]["lambdas"] = [0.4, 1.4]
    config["influence_range"]["box_length_mm"] = 80.0
    config["influence_range"]["box_height_mm"] = 20.0
    # the fidelity study on two knobs and two presets: a coarser preset under draft
    config["fidelity_presets"]["coarse"] = {"radius_scale": 3.0, "shear_speed_m_s": 0.4,
                                            "shear_distance_mm": 3.0, "record_interval_mm": 0.05}
    config["fidelity_study"].update({"ladders": {"radius_scale": [3.0, 2.0], "timestep_safety": [0.8, 0.5]},
                                     "packing_seeds": [1, 2], "presets": ["coarse", "draft"]})
    config["track_check"].update({"lambdas": [1.4], "slips": [0.2], "steady_periods": 8})
    return config


@pytest.fixture(scope="session")
def grouser_bed(tmp_path_factory, study_config):
    """The draft periodic bed, prepared once for every grouser case: (state path, summary)."""
    outputs = run_in(tmp_path_factory.mktemp("grouser_bed"), "grouser_bed.py.j2",
                     grouser_bed_parameters(study_config, "draft"))
    return outputs["bed.yade.gz"], json.loads(outputs["summary.json"].read_text())
