"""Fixtures and hooks shared by the fast tier (tests/conftest.py) and the validations
(validation/conftest.py): the repository's config, and the order in which the files run."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from dpnc.config import load_config

REPO = Path(__file__).resolve().parent.parent


def _file_wall_minutes(item: pytest.Item) -> float:
    marker = item.get_closest_marker("wall_minutes")
    return float(marker.args[0]) if marker else 0.0


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The longest files (marker ``wall_minutes``) first, the order otherwise kept. The
    pytest-xdist workers of make test and make validate take whole files in this order
    (``--dist loadfile --no-loadscope-reorder``), so that the longest DEM files start at once
    instead of last (by default xdist sends the files with the most tests first, and those are
    quick)."""
    items.sort(key=lambda item: -_file_wall_minutes(item))


@pytest.fixture(scope="session")
def study_config() -> dict:
    return load_config(REPO / "config.yaml")


@pytest.fixture
def config(study_config) -> dict:
    """A fresh, mutable copy of the study config."""
    return copy.deepcopy(study_config)
