"""Atomic outputs: a file appears complete or not at all, whatever happens to the writer."""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any


@contextlib.contextmanager
def atomic_output(path: os.PathLike | str) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success move it onto ``path`` in one step.

    The temporary file keeps ``path``'s suffix, so writers that pick the format from the name
    (matplotlib, pandas) behave as for ``path``.  On an exception it is removed and ``path`` is
    left as it was.
    """
    destination = Path(path)
    destination.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary_name = tempfile.mkstemp(
        prefix=f".{destination.stem}.", suffix=destination.suffix, dir=destination.parent
    )
    os.close(handle)
    temporary = Path(temporary_name)
    # mkstemp creates the file for its owner only; a result file gets the usual permissions
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)
    try:
        yield temporary
        os.replace(temporary, destination)
    finally:
        temporary.unlink(missing_ok=True)


def strict_json(value: Any) -> Any:
    """``value`` ready for strict JSON: every float JSON cannot hold (NaN, +-inf) as None, numpy
    scalars as Python numbers, mapping keys as strings."""
    if isinstance(value, Mapping):
        return {str(key): strict_json(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(item) for item in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(data: Any) -> str:
    """``data`` as indented, strict JSON (a value JSON cannot hold, NaN or +-inf, is null)."""
    return json.dumps(strict_json(data), indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_json(path: os.PathLike | str, data: Any) -> None:
    """Write ``data`` as indented strict JSON (see ``json_text``), atomically."""
    with atomic_output(path) as temporary:
        temporary.write_text(json_text(data))


def configure_logging(log_path: os.PathLike | str | None) -> None:
    """Send the ``logging`` records of a rule script to its Snakemake log (and to stderr)."""
    import logging

    handlers: list[logging.Handler] = [logging.StreamHandler()]
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        handlers.append(logging.FileHandler(log_path, mode="w"))
    logging.basicConfig(
        level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s", handlers=handlers, force=True
    )
