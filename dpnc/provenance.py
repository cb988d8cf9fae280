"""Where a committed measurement came from: the source commit and the config, by hash.

The validation records (``validation/records``) and the convergence table
(``validation/convergence``) outlive the machine that measured them; each entry names the
commit of the code that ran and the config it ran with (stored once under ``configs/`` by the
first 12 hex digits of its SHA-256).
"""

from __future__ import annotations

import hashlib
import json
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path

import yaml

from dpnc.io import atomic_output, strict_json

REPOSITORY = Path(__file__).resolve().parent.parent


def source_commit(repository: Path | str = REPOSITORY, excluded: Sequence[str] = ()) -> str:
    """HEAD's hash, with "+uncommitted" when tracked files (outside the ``excluded`` paths,
    relative to the repository) differ from it; a sentence if it is not a git checkout."""

    def git(*arguments: str) -> str:
        return subprocess.run(
            ["git", "-C", str(repository), *arguments], capture_output=True, text=True, check=True
        ).stdout.strip()

    try:
        head = git("rev-parse", "HEAD")
        changed = git(
            "status",
            "--porcelain",
            "--untracked-files=no",
            "--",
            ".",
            *(f":(exclude){path}" for path in excluded),
        )
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + ("+uncommitted" if changed else "")


def json_digest(made: object) -> str:
    """12 hex digits of the SHA-256 of ``made`` as sorted-key JSON (other objects by str): the
    name of what a scene or a trial measures (convergence records, calibration trials)."""
    return hashlib.sha256(json.dumps(made, sort_keys=True, default=str).encode()).hexdigest()[:12]


def config_digest(config: Mapping) -> tuple[str, str]:
    """(first 12 hex digits of the SHA-256 of the config's YAML, that YAML)."""
    text = yaml.safe_dump(strict_json(config), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12], text


def store_config(config: Mapping, folder: Path | str) -> str:
    """Write ``config`` to ``folder/<digest>.yaml`` unless it is there; returns the digest."""
    digest, text = config_digest(config)
    path = Path(folder) / f"{digest}.yaml"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_output(path) as temporary:
            temporary.write_text(text)
    return digest
