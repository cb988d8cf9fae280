"""The scene runner: named failures, a timeout, and no output that looks complete after a failure.

These use tiny stand-in scripts (run by the same interpreter as the real scenes) so that each
failure mode is exercised in milliseconds; tests/test_dem.py runs the real scenes.
"""
import textwrap

import pytest

from dpnc.runner import (FAILURE_REASONS, SceneFailed, read_outcome, record_failed_run, run_scene,
                         run_scene_recording_failure)


def _script(tmp_path, body):
    path = tmp_path / "scene.py"
    path.write_text(textwrap.dedent(body))
    return path


def _outputs(tmp_path):
    return {"curve.csv": tmp_path / "out" / "curve.csv", "summary.json": tmp_path / "out" / "summary.json"}


def test_success_moves_outputs_into_place(tmp_path):
    script = _script(tmp_path, """
        import os
        open("curve.csv", "w").write("a\\n1\\n")
        open("summary.json", "w").write("{}")
        print("threads", os.environ["OMP_NUM_THREADS"])
    """)
    outputs = _outputs(tmp_path)
    run_scene(script, outputs, tmp_path / "scene.log", timeout_s=60, threads=3)
    assert outputs["curve.csv"].read_text() == "a\n1\n"
    assert "threads 3" in (tmp_path / "scene.log").read_text()
    assert not list((tmp_path / "out").glob(".scene-*")), "scratch folder left behind"


@pytest.mark.parametrize("code, reason", sorted(FAILURE_REASONS.items()))
def test_health_exit_codes_are_named_and_leave_nothing(tmp_path, code, reason):
    script = _script(tmp_path, f"""
        import sys
        open("curve.csv", "w").write("half a curve")
        print("DPNC-FAILURE {reason}: detail of the failure", file=sys.stderr)
        sys.exit({code})
    """)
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
    script = _script(tmp_path, """
        import time
        open("curve.csv", "w").write("partial")
        time.sleep(60)
    """)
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
    script = _script(tmp_path, """
        import sys
        open("curve.csv", "w").write("half a curve")
        print("DPNC-FAILURE normal_stress_drift: off by 6 %", file=sys.stderr)
        sys.exit(5)
    """)
    run = tmp_path / "runs" / "level"
    outcome = run_scene_recording_failure(script, run, ["curve.csv", "summary.json"],
                                          tmp_path / "scene.log", timeout_s=60)
    assert outcome["status"] == "failed" and outcome["reason"] == "normal_stress_drift"
    assert sorted(path.name for path in run.iterdir()) == ["outcome.json"]
    assert read_outcome(run) == outcome
    assert [path.name for path in (tmp_path / "runs").iterdir()] == ["level"]  # no staging left


def test_a_study_run_that_succeeds_holds_its_files(tmp_path):
    script = _script(tmp_path, """
        open("curve.csv", "w").write("a\\n1\\n")
        open("summary.json", "w").write("{}")
    """)
    run = tmp_path / "runs" / "level"
    run.mkdir(parents=True)
    (run / "stale.csv").write_text("from an older run")
    outcome = run_scene_recording_failure(script, run, ["curve.csv", "summary.json"],
                                          tmp_path / "scene.log", timeout_s=60)
    assert outcome["status"] == "ok" and outcome["wall_time_s"] > 0
    assert sorted(path.name for path in run.iterdir()) == ["curve.csv", "outcome.json", "summary.json"]


def test_a_failed_bed_is_recorded_as_the_reason(tmp_path):
    run = tmp_path / "runs" / "shear"
    record_failed_run(run, "bed_failed", "its bed timed out")
    assert read_outcome(run)["reason"] == "bed_failed"


def test_a_scene_killed_from_outside_is_not_a_result(tmp_path):
    script = _script(tmp_path, """
        import os, signal
        open("curve.csv", "w").write("half a curve")
        os.kill(os.getpid(), signal.SIGTERM)
    """)
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "killed" and "SIGTERM" in str(raised.value)
    run = tmp_path / "runs" / "level"
    with pytest.raises(SceneFailed):
        run_scene_recording_failure(script, run, ["curve.csv"], tmp_path / "scene2.log", timeout_s=60)
    assert not run.exists() and not list((tmp_path / "runs").iterdir())


def test_a_segmentation_fault_is_a_crash(tmp_path):
    script = _script(tmp_path, """
        import os, signal
        os.kill(os.getpid(), signal.SIGSEGV)
    """)
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, _outputs(tmp_path), tmp_path / "scene.log", timeout_s=60)
    assert raised.value.reason == "crash"
