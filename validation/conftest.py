"""The validations' fixtures: the study's config, the draft grouser bed, and the record each
validation leaves in validation/records/ (its figures, outcome, commit and config)."""

from __future__ import annotations

import datetime
import json
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest
from draft_scenes import run_in
from study_fixtures import REPO, config, pytest_collection_modifyitems, study_config  # noqa: F401

from dpnc.curves import read_summary
from dpnc.io import atomic_output, strict_json
from dpnc.provenance import source_commit, store_config
from dpnc.scenes.grouser_bed import grouser_bed_parameters
from dpnc.scenes.shared import SceneFidelity

# One JSON file per validation (its module's name without "test_"), one entry per test; the
# configs the entries came from, by the first 12 hex digits of their SHA-256.
RECORDS = Path(os.environ.get("DPNC_VALIDATION_RECORDS", Path(__file__).resolve().parent / "records"))
CONFIGS = RECORDS / "configs"
OUTCOME = pytest.StashKey[str]()
MODULE_START = pytest.StashKey[float]()


@pytest.fixture(scope="session")
def grouser_bed(tmp_path_factory, study_config):
    """The draft periodic bed, prepared once for every grouser case: (state path, summary)."""
    outputs = run_in(
        tmp_path_factory.mktemp("grouser_bed"),
        "grouser_bed.py.j2",
        grouser_bed_parameters(study_config, SceneFidelity.from_preset(study_config, "draft")),
    )
    return outputs["bed.yade.gz"], read_summary(outputs["summary.json"], {})


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call):
    report = (yield).get_result()
    if report.when == "call" or (report.when == "setup" and report.outcome != "passed"):
        item.stash[OUTCOME] = report.outcome


def pytest_runtest_setup(item: pytest.Item) -> None:
    module = item.getparent(pytest.Module)
    if MODULE_START not in module.stash:
        module.stash[MODULE_START] = time.time()


def _write_atomically(path: Path, text: str) -> None:
    with atomic_output(path) as temporary:
        temporary.write_text(text)


def validation_name(item: pytest.Item) -> str:
    return Path(item.fspath).stem.removeprefix("test_")


@pytest.fixture
def validation_record(request):
    """``validation_record(config, figures)``: the figures this test measured and the config
    they came from. After the test they go, with its outcome, the date, the commit and the time
    since its file's first test started, into validation/records/<validation>.json (the entry of
    this test replaced, the others kept)."""
    recorded: dict[str, Any] = {}

    def record(config: Mapping, figures: Mapping[str, Any]) -> None:
        recorded.update(config=config, figures=figures)

    yield record
    if not recorded:
        return
    item = request.node
    start = item.getparent(pytest.Module).stash.get(MODULE_START, time.time())
    fidelity = recorded["config"]["fidelity"]
    entry = {
        "outcome": item.stash.get(OUTCOME, "unknown"),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": source_commit(excluded=["validation/records"]),
        "config": f"configs/{store_config(recorded['config'], CONFIGS)}.yaml",
        "fidelity": fidelity,
        "fidelity_preset": recorded["config"]["fidelity_presets"][fidelity],
        "wall_time_since_file_start_s": round(time.time() - start, 1),
        "figures": strict_json(recorded["figures"]),
    }
    name = validation_name(item)
    path = RECORDS / f"{name}.json"
    document = json.loads(path.read_text()) if path.exists() else {"validation": name, "tests": {}}
    document["tests"][item.name] = entry
    document["tests"] = dict(sorted(document["tests"].items()))
    _write_atomically(path, json.dumps(document, indent=2, allow_nan=False) + "\n")
