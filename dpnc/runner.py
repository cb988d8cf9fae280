"""Run a rendered YADE scene: no network port, a set thread count, a timeout, atomic outputs.

YADE's ``yade`` launcher opens a Python console and an XML-RPC server on all interfaces; a scene
is therefore run with Debian's ``python3`` and the yade module path instead, which starts
neither.  The scene runs in a scratch folder next to its destination; its outputs are moved into
place only when it succeeded, so a failed, killed or timed-out run leaves nothing that looks
complete.  A failure raises :class:`SceneFailed` with a named reason.  A scene dies with the
process that started it (the kernel sends it SIGKILL when its parent dies, and SIGTERM to the
runner stops the scene's process group first), and a scratch folder that a killed run left
behind is removed by the next run in the same folder.
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

from dpnc.io import json_text

YADE_PYTHON = "/usr/bin/python3.11"
YADE_MODULE_DIRS = {
    "double": "/usr/lib/x86_64-linux-gnu/yade-double/py",
    "longdouble": "/usr/lib/x86_64-linux-gnu/yade-longdouble/py",
}
# Exit codes of the scenes' health monitor (templates/partials/health.py.j2).
FAILURE_REASONS = {
    3: "nan",
    4: "escaped_particles",
    5: "normal_stress_drift",
    6: "runaway_kinetic_energy",
    7: "consolidation_not_converged",
}
FAILURE_MARKER = "DPNC-FAILURE"
# Signals that stop a scene from outside (a cancelled job, Ctrl-C): reason "killed", not a
# result of the scene.  Other signals (a segmentation fault) are a "crash".
KILL_SIGNALS = {signal.SIGTERM, signal.SIGKILL, signal.SIGINT, signal.SIGHUP}
# Reasons that say nothing of the scene's parameters (the machine, or someone stopping the run):
# a study that records failures as results (a fidelity level, a calibration trial) raises them
NOT_A_RESULT = ("yade_missing", "killed", "unwritable_output")


class SceneFailed(RuntimeError):
    """A DEM scene did not finish; ``reason`` names why (see :data:`FAILURE_REASONS`)."""

    def __init__(self, reason: str, detail: str):
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail


def scene_environment(threads: int, precision: str = "double") -> dict[str, str]:
    """Environment of a scene process: the yade module path and an explicit thread count."""
    if precision not in YADE_MODULE_DIRS:
        raise ValueError(f"precision {precision!r} is not one of {', '.join(YADE_MODULE_DIRS)}")
    if int(threads) < 1:
        raise ValueError(f"threads must be >= 1, got {threads!r}")
    module_dir = YADE_MODULE_DIRS[precision]
    if not (Path(module_dir) / "yade").is_dir():
        raise SceneFailed(
            "yade_missing",
            f"{module_dir} holds no yade module: install Debian's yade package (make bootstrap)",
        )
    if not Path(YADE_PYTHON).is_file():
        raise SceneFailed(
            "yade_missing",
            f"{YADE_PYTHON}, the Python that runs Debian's yade, does "
            f"not exist: install Debian's yade package (make bootstrap)",
        )
    environment = {key: value for key, value in os.environ.items() if not key.startswith("PYTHON")}
    environment.update(
        PYTHONPATH=module_dir, OMP_NUM_THREADS=str(int(threads)), PYTHONUNBUFFERED="1", MPLBACKEND="Agg"
    )
    return environment


PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _die_with_parent() -> None:
    """In the child before exec: SIGKILL when the thread that started it ends (its job died)."""
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def start_scene(
    script: Path | str, workdir: Path | str, log_stream, threads: int = 1, precision: str = "double"
) -> subprocess.Popen:
    """Start ``script`` in ``workdir`` in its own process group, output to ``log_stream``; the
    scene is killed when the starting thread's process dies."""
    return subprocess.Popen(
        [YADE_PYTHON, str(Path(script).resolve())],
        cwd=str(workdir),
        env=scene_environment(threads, precision),
        stdout=log_stream,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
        preexec_fn=_die_with_parent,
    )


SCRATCH_PREFIX = ".scene-"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_scratch(folder: Path) -> list[Path]:
    """Remove the scratch folders (``.scene-<pid>-*``) in ``folder`` whose runner process is
    gone (a job killed with SIGKILL); those of live runners are kept. Returns what it removed."""
    removed = []
    for scratch in folder.glob(f"{SCRATCH_PREFIX}*"):
        pid_text = scratch.name[len(SCRATCH_PREFIX) :].split("-", 1)[0]
        if scratch.is_dir() and pid_text.isdigit() and not _pid_alive(int(pid_text)):
            shutil.rmtree(scratch, ignore_errors=True)
            removed.append(scratch)
    return removed


class _Terminated(BaseException):
    """SIGTERM (or SIGHUP) reached the runner while a scene ran."""


@contextlib.contextmanager
def _terminate_raises() -> Iterator[None]:
    """In the main thread, SIGTERM and SIGHUP raise :class:`_Terminated` (so the scene's process
    group is stopped and the scratch removed) instead of ending the runner on the spot."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise _Terminated(signal.Signals(signum).name)

    previous = {signum: signal.signal(signum, handler) for signum in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)


def _stop(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    process.wait()


def failure_line(log_path: Path | str) -> str | None:
    """The last "DPNC-FAILURE <reason>: <detail>" line of a scene's log, None without one."""
    with open(log_path, errors="replace") as stream:
        lines = [line.strip() for line in stream if FAILURE_MARKER in line]
    return lines[-1] if lines else None


def _log_tail(log_path: Path, lines: int = 15) -> str:
    with open(log_path, errors="replace") as stream:
        return "".join(stream.readlines()[-lines:])


def run_scene(
    script: Path | str,
    outputs: Mapping[str, Path | str],
    log_path: Path | str,
    timeout_s: float,
    threads: int = 1,
    precision: str = "double",
) -> float:
    """Run a rendered scene and move its outputs into place; return the wall time in seconds.

    Parameters
    ----------
    script : path of the rendered scene.
    outputs : file name the scene writes in its working folder -> destination path.
    log_path : the scene's stdout and stderr go here (progress lines included).
    timeout_s : wall-clock limit, s; over it the scene is killed (reason ``"timeout"``).
    threads : OpenMP threads of the scene.
    precision : ``"double"`` or ``"longdouble"`` (Debian's yade-longdouble build).

    Raises
    ------
    SceneFailed
        With reason ``nan``, ``escaped_particles``, ``normal_stress_drift``,
        ``runaway_kinetic_energy``, ``consolidation_not_converged``, ``timeout``,
        ``missing_output``, ``killed`` (stopped by SIGTERM, SIGKILL, SIGINT or SIGHUP from
        outside, the scene's or the runner's), ``yade_missing`` (no yade build or interpreter),
        ``unwritable_output`` (the log or outputs cannot be written) or ``crash`` (any other
        non-zero exit).
    """
    if timeout_s <= 0:
        raise ValueError(f"timeout_s must be > 0, got {timeout_s!r}")
    log_path = Path(log_path)
    destinations = {name: Path(path) for name, path in outputs.items()}
    scratch_parent = next(iter(destinations.values())).parent if destinations else log_path.parent
    try:
        log_path.parent.mkdir(parents=True, exist_ok=True)
        for destination in destinations.values():
            destination.parent.mkdir(parents=True, exist_ok=True)
            destination.unlink(missing_ok=True)
        remove_stale_scratch(scratch_parent)
        workdir = Path(tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}{os.getpid()}-", dir=scratch_parent))
        log_stream = open(log_path, "w")
    except OSError as error:
        raise SceneFailed("unwritable_output", f"{script}: cannot write its outputs: {error}") from None
    start = time.monotonic()
    try:
        with log_stream, _terminate_raises():
            process = start_scene(script, workdir, log_stream, threads, precision)
            try:
                returncode = process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                _stop(process)
                raise SceneFailed("timeout", f"{script} ran over {timeout_s:.0f} s and was killed") from None
            except _Terminated as terminated:
                _stop(process)
                raise SceneFailed("killed", f"{script} was stopped: its runner got {terminated}") from None
            except BaseException:
                _stop(process)
                raise
        elapsed = time.monotonic() - start
        if returncode < 0 and -returncode in KILL_SIGNALS:
            raise SceneFailed("killed", f"{script} was stopped by signal {signal.Signals(-returncode).name}")
        if returncode != 0:
            reason = FAILURE_REASONS.get(returncode, "crash")
            detail = failure_line(log_path) or f"exit code {returncode}; log tail:\n{_log_tail(log_path)}"
            raise SceneFailed(reason, f"{script}: {detail}")
        missing = [name for name in destinations if not (workdir / name).is_file()]
        if missing:
            raise SceneFailed("missing_output", f"{script} exited 0 without writing {', '.join(missing)}")
        for name, destination in destinations.items():
            os.replace(workdir / name, destination)
        return elapsed
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


OUTCOME_FILE = "outcome.json"


@contextlib.contextmanager
def _run_folder(directory: Path | str) -> Iterator[Path]:
    """Yield a staging folder next to ``directory``; on success it replaces ``directory`` in one
    rename, on an exception it is removed and ``directory`` is left as it was."""
    directory = Path(directory)
    directory.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{directory.name}.", dir=directory.parent))
    try:
        yield staging
        if directory.exists():
            shutil.rmtree(directory)
        os.rename(staging, directory)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _write_outcome(folder: Path, outcome: dict) -> dict:
    (folder / OUTCOME_FILE).write_text(json_text(outcome))
    return outcome


def record_failed_run(directory: Path | str, reason: str, detail: str) -> dict:
    """Write a run folder that holds only its outcome, a named failure (whole or not at all)."""
    with _run_folder(directory) as staging:
        return _write_outcome(staging, {"status": "failed", "reason": reason, "detail": detail})


def run_scene_recording_failure(
    script: Path | str,
    directory: Path | str,
    file_names: Sequence[str],
    log_path: Path | str,
    timeout_s: float,
    threads: int = 1,
    precision: str = "double",
) -> dict:
    """Run a scene whose failure is itself a result (a level of the fidelity study).

    On success ``directory`` holds the scene's ``file_names`` and ``outcome.json``
    (``{"status": "ok", "wall_time_s": ...}``); on a named failure (:class:`SceneFailed`) it
    holds only ``outcome.json`` with ``"status": "failed"``, the reason and the detail, and no
    file that could pass for a result (:func:`run_scene` moves none on a failure).  The folder
    appears whole or not at all.  A missing yade build and a run killed from outside are not
    results of the level: they raise, and no folder appears.  Returns the outcome.
    """
    with _run_folder(directory) as staging:
        try:
            wall_time = run_scene(
                script, {name: staging / name for name in file_names}, log_path, timeout_s, threads, precision
            )
        except SceneFailed as failure:
            if failure.reason in NOT_A_RESULT:
                raise  # not a result of the level: no outcome is written
            with open(log_path, "a") as log:
                print(f"scene failed, reason {failure.reason}: {failure.detail}", file=log)
            return _write_outcome(
                staging, {"status": "failed", "reason": failure.reason, "detail": failure.detail}
            )
        return _write_outcome(staging, {"status": "ok", "wall_time_s": wall_time})


def read_outcome(directory: Path | str) -> dict:
    """The outcome of a run folder written by :func:`run_scene_recording_failure`."""
    return json.loads((Path(directory) / OUTCOME_FILE).read_text())
