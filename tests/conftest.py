"""Shared fixtures: the repository's config, and a place for scene runs."""
from __future__ import annotations

import copy
from pathlib import Path

import pytest

from dpnc.config import load_config

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def study_config() -> dict:
    return load_config(REPO / "config.yaml")


@pytest.fixture
def config(study_config) -> dict:
    """A fresh, mutable copy of the study config."""
    return copy.deepcopy(study_config)
