"""The scene runner: named failures, a timeout, and no output that looks complete after a failure.

These use tiny stand-in scripts (run by the same interpreter as the real scenes) so that each
failure mode is exercised in milliseconds; tests/test_dem.py runs the real scenes.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import dpnc.runner
from dpnc.runner import (
    FAILURE_REASONS,
    SceneFailed,
    read_outcome,
    record_failed_run,
    run_scene,
    run_scene_recording_failure,
)


def _script(tmp_path, body):
    path = tmp_path / "scene.py"
    path.write_text(textwrap.dedent(body))
    return path


def _outputs(tmp_path):
    return {"curve.csv": tmp_path / "out" / "curve.csv", "summary.json": tmp_path / "out" / "summary.json"}


def test_success_moves_outputs_into_place(tmp_path):
    script = _script(
        tmp_path,
        """
        import os
        open("curve.csv", "w").write("a\\n1\\n")
        open("summary.json", "w").write("{}")
        print("threads", os.environ["OMP_NUM_THREADS"])
    """,
    )
    outputs = _outputs(tmp_path)
    run_scene(script, outputs, tmp_path / "scene.log", timeout_s=60, threads=3)
    assert outputs["curve.csv"].read_text() == "a\n1\n"
    assert "threads 3" in (tmp_path / "scene.log").read_text()
    assert not list((tmp_path / "out").glob(".scene-*")), "scratch folder left behind"


@pytest.mark.parametrize("code, reason", sorted(FAILURE_REASONS.items()))
def test_health_exit_codes_are_named_and_leave_nothing(tmp_path, code, reason):
    script = _script(
        tmp_path,
        f"""
        import sys
        open("curve.csv", "w").write("half a curve")
        print("DPNC-FAILURE {reason}: detail of the failure", file=sys.stderr)
        sys.exit({code})
    """,
    )
    outputs = _outputs(tmp_path)
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, outputs, tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == reason
    assert "detail of the failure" in str(raised.value)
    assert not any(path.exists() for path in outputs.values())


def test_an_uncaught_exception_is_a_crash(tmp_path):
    script = _script(tmp_path, "raise RuntimeError('boom')\n")
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "crash"
    assert "boom" in str(raised.value)


def test_timeout_kills_the_scene_and_leaves_nothing(tmp_path):
    script = _script(
        tmp_path,
        """
        import time
        open("curve.csv", "w").write("partial")
        time.sleep(60)
    """,
    )
    outputs = _outputs(tmp_path)
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, outputs, tmp_path / "scene.log", timeout_s=1.0)
    assert raised.value.reason == "timeout"
    assert not any(path.exists() for path in outputs.values())


def test_a_stale_output_is_removed_before_the_run(tmp_path):
    outputs = _outputs(tmp_path)
    outputs["curve.csv"].parent.mkdir(parents=True)
    outputs["curve.csv"].write_text("from an earlier run")
    script = _script(tmp_path, "import sys; sys.exit(4)\n")
    with pytest.raises(SceneFailed):
        run_scene(script, outputs, tmp_path / "scene.log", timeout_s=60)
    assert not outputs["curve.csv"].exists()


def test_exit_zero_without_outputs_is_a_failure(tmp_path):
    script = _script(tmp_path, "open('curve.csv', 'w').write('x')\n")
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "missing_output"
    assert not (tmp_path / "out" / "curve.csv").exists()


def test_bad_arguments_are_refused_before_running(tmp_path):
    script = _script(tmp_path, "raise SystemExit('must not run')\n")
    with pytest.raises(ValueError, match="precision"):
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60, precision="half")
    with pytest.raises(ValueError, match="timeout_s"):
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=0)


def test_a_study_run_records_a_named_failure_and_no_result(tmp_path):
    script = _script(
        tmp_path,
        """
        import sys
        open("curve.csv", "w").write("half a curve")
        print("DPNC-FAILURE normal_stress_drift: off by 6 %", file=sys.stderr)
        sys.exit(5)
    """,
    )
    run = tmp_path / "runs" / "level"
    outcome = run_scene_recording_failure(
        script, run, ["curve.csv", "summary.json"], tmp_path / "scene.log", timeout_s=60
    )
    assert outcome["status"] == "failed" and outcome["reason"] == "normal_stress_drift"
    assert sorted(path.name for path in run.iterdir()) == ["outcome.json"]
    assert read_outcome(run) == outcome
    assert [path.name for path in (tmp_path / "runs").iterdir()] == ["level"]  # no staging left


def test_a_study_run_that_succeeds_holds_its_files(tmp_path):
    script = _script(
        tmp_path,
        """
        open("curve.csv", "w").write("a\\n1\\n")
        open("summary.json", "w").write("{}")
    """,
    )
    run = tmp_path / "runs" / "level"
    run.mkdir(parents=True)
    (run / "stale.csv").write_text("from an older run")
    outcome = run_scene_recording_failure(
        script, run, ["curve.csv", "summary.json"], tmp_path / "scene.log", timeout_s=60
    )
    assert outcome["status"] == "ok" and outcome["wall_time_s"] > 0
    assert sorted(path.name for path in run.iterdir()) == ["curve.csv", "outcome.json", "summary.json"]


def test_a_failed_bed_is_recorded_as_the_reason(tmp_path):
    run = tmp_path / "runs" / "shear"
    record_failed_run(run, "bed_failed", "its bed timed out")
    assert read_outcome(run)["reason"] == "bed_failed"


def test_a_scene_killed_from_outside_is_not_a_result(tmp_path):
    script = _script(
        tmp_path,
        """
        import os, signal
        open("curve.csv", "w").write("half a curve")
        os.kill(os.getpid(), signal.SIGTERM)
    """,
    )
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "killed" and "SIGTERM" in str(raised.value)
    run = tmp_path / "runs" / "level"
    with pytest.raises(SceneFailed):
        run_scene_recording_failure(script, run, ["curve.csv"], tmp_path / "scene2.log", timeout_s=60)
    assert not run.exists() and not list((tmp_path / "runs").iterdir())


def test_a_segmentation_fault_is_a_crash(tmp_path):
    script = _script(
        tmp_path,
        """
        import os, signal
        os.kill(os.getpid(), signal.SIGSEGV)
    """,
    )
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "crash"


# --- a scene dies with its job (issue 26, point 6) -----------------------------------------

RUNNER = """
import sys
from pathlib import Path
from dpnc.runner import SceneFailed, run_scene
folder = Path(sys.argv[1])
try:
    run_scene(folder / "scene.py", {"curve.csv": folder / "out" / "curve.csv"}, folder / "scene.log",
              timeout_s=120)
except SceneFailed as failure:
    print("FAILED", failure.reason, flush=True)
    sys.exit(9)
"""
SLOW_SCENE = """
import os, time
open(os.path.join(os.environ["SCENE_MARKS"], "scene.pid"), "w").write(str(os.getpid()))
open("curve.csv", "w").write("half a curve")
time.sleep(60)
open("curve.csv", "w").write("a whole curve")
"""


def _start_runner(tmp_path):
    """A runner process (as a Snakemake job runs one) running a scene that sleeps a minute;
    returns it and the scene's pid once the scene has started."""
    (tmp_path / "scene.py").write_text(SLOW_SCENE)
    environment = dict(os.environ, SCENE_MARKS=str(tmp_path))
    runner = subprocess.Popen(
        [sys.executable, "-c", RUNNER, str(tmp_path)], env=environment, stdout=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 30
    while not (tmp_path / "scene.pid").exists():
        assert time.monotonic() < deadline and runner.poll() is None, "the scene did not start"
        time.sleep(0.05)
    time.sleep(0.2)
    return runner, int((tmp_path / "scene.pid").read_text())


def _gone(pid, within_s=10.0):
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        try:  # a zombie whose parent (init) has not reaped it yet is gone too
            if open(f"/proc/{pid}/stat").read().split(")")[-1].split()[0] == "Z":
                return True
        except OSError:
            return True
        time.sleep(0.05)
    return False


def test_a_scene_dies_when_its_runner_is_killed(tmp_path):
    runner, scene_pid = _start_runner(tmp_path)
    runner.send_signal(signal.SIGKILL)
    runner.wait(timeout=10)
    assert _gone(scene_pid), "the scene ran on after its runner was killed"
    assert not (tmp_path / "out" / "curve.csv").exists()


def test_sigterm_to_the_runner_stops_the_scene_and_removes_its_scratch(tmp_path):
    runner, scene_pid = _start_runner(tmp_path)
    runner.send_signal(signal.SIGTERM)
    output, _ = runner.communicate(timeout=20)
    assert "FAILED killed" in output and runner.returncode == 9
    assert _gone(scene_pid)
    assert not (tmp_path / "out" / "curve.csv").exists()
    assert not list((tmp_path / "out").glob(".scene-*")), "scratch folder left behind"


def test_a_stale_scratch_folder_is_removed_by_the_next_run(tmp_path):
    runner, _ = _start_runner(tmp_path)
    runner.send_signal(signal.SIGKILL)
    runner.wait(timeout=10)
    stale = list((tmp_path / "out").glob(".scene-*"))
    assert stale, "SIGKILL leaves the scratch folder (nothing can remove it then)"
    live = tmp_path / "out" / f".scene-{os.getpid()}-live"  # a live runner's: kept
    live.mkdir()
    script = _script(tmp_path, 'open("curve.csv", "w").write("a\\n1\\n")\n')
    run_scene(script, {"curve.csv": tmp_path / "out" / "curve.csv"}, tmp_path / "scene2.log", timeout_s=60)
    assert not any(path.exists() for path in stale)
    assert live.is_dir()


def test_a_missing_yade_interpreter_is_named(tmp_path, monkeypatch):
    monkeypatch.setattr(dpnc.runner, "YADE_PYTHON", str(tmp_path / "no-python3"))
    with pytest.raises(SceneFailed) as raised:
        run_scene(_script(tmp_path, "pass\n"), _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "yade_missing" and "no-python3" in str(raised.value)
    assert not list((tmp_path / "out").glob(".scene-*"))


def test_a_module_folder_without_yade_is_named(tmp_path, monkeypatch):
    (tmp_path / "empty-py").mkdir()
    monkeypatch.setitem(dpnc.runner.YADE_MODULE_DIRS, "double", str(tmp_path / "empty-py"))
    with pytest.raises(SceneFailed) as raised:
        run_scene(_script(tmp_path, "pass\n"), _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "yade_missing" and "holds no yade module" in str(raised.value)


def test_an_output_folder_that_cannot_be_written_is_a_named_failure(tmp_path):
    (tmp_path / "results").write_text("a file where the results folder should be")
    outputs = {"curve.csv": tmp_path / "results" / "dem" / "curve.csv"}
    with pytest.raises(SceneFailed) as raised:
        run_scene(_script(tmp_path, "pass\n"), outputs, tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "unwritable_output"
    assert "cannot write its outputs" in str(raised.value) and len(str(raised.value).splitlines()) == 1
