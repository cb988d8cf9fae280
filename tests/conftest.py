"""The fast tier's fixtures: the repository's config, the smoke-scale study of the workflow
tests (tests/smoke.py) and its grouser bed."""

from __future__ import annotations

import json

import pytest
from draft_scenes import run_in
from smoke import smoke_config
from study_fixtures import config, pytest_collection_modifyitems, study_config  # noqa: F401

from dpnc.scenes.grouser_bed import grouser_bed_parameters


@pytest.fixture(scope="session")
def tiny_config(study_config) -> dict:
    """The study at smoke scale (tests/smoke.py). Copy before editing."""
    return smoke_config(study_config)


@pytest.fixture(scope="session")
def grouser_bed(tmp_path_factory, tiny_config):
    """The smoke periodic bed, prepared once for every grouser case: (state path, summary)."""
    outputs = run_in(
        tmp_path_factory.mktemp("grouser_bed"), "grouser_bed.py.j2", grouser_bed_parameters(tiny_config)
    )
    return outputs["bed.yade.gz"], json.loads(outputs["summary.json"].read_text())
