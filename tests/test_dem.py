"""Real YADE runs of the direct-shear scene and the grouser bed at smoke scale (tests/smoke.py;
seconds each)."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from draft_scenes import run_in, scene_outputs

from dpnc.curves import read_curve
from dpnc.runner import SceneFailed, run_scene
from dpnc.scenes import render_scene
from dpnc.scenes.direct_shear import direct_shear_packing_parameters, direct_shear_parameters
from dpnc.scenes.geometry import grouser_normal_stress
from dpnc.scenes.grouser_shear import grouser_shear_parameters

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(1)]

HEALTH_REASONS = {"nan", "escaped_particles", "normal_stress_drift", "runaway_kinetic_energy"}


def listening_socket_inodes() -> set[str]:
    """Inodes of every TCP/UDP socket of this machine in the LISTEN (or unconnected UDP) state."""
    inodes = set()
    for table, listen_state in (("tcp", "0A"), ("tcp6", "0A"), ("udp", "07"), ("udp6", "07")):
        try:
            lines = Path(f"/proc/net/{table}").read_text().splitlines()[1:]
        except FileNotFoundError:
            continue
        for line in lines:
            fields = line.split()
            if fields[3] == listen_state:
                inodes.add(fields[9])
    return inodes


def socket_inodes_of(pid: int) -> set[str]:
    inodes = set()
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[len("socket:[") : -1])
    except FileNotFoundError:
        pass
    return inodes


def listening_ports_of(pid: int) -> set[str]:
    return socket_inodes_of(pid) & listening_socket_inodes()


def pids_running(script: Path) -> list[int]:
    pids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                cmdline = Path(f"/proc/{entry}/cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if str(script).encode() in cmdline:
                pids.append(int(entry))
    return pids


def test_the_port_probe_sees_a_listening_process():
    """Control: the probe used below does find a process that listens."""
    listener = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import socket, time; s = socket.socket(); s.bind(('0.0.0.0', 0)); "
            "s.listen(); print('ready', flush=True); time.sleep(30)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert listener.stdout.readline().strip() == "ready"
        assert listening_ports_of(listener.pid)
    finally:
        listener.kill()
        listener.wait()


def render(tmp_path: Path, parameters: dict, name: str = "scene.py") -> Path:
    script = tmp_path / name
    script.write_text(render_scene("direct_shear.py.j2", parameters))
    return script


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory, tiny_config):
    """One smoke direct-shear run at 50 kPa, watched for listening sockets while it runs."""
    tmp_path = tmp_path_factory.mktemp("smoke_direct_shear")
    parameters = direct_shear_parameters(tiny_config, 50)
    script = render(tmp_path, parameters)
    outputs = {"curve.csv": tmp_path / "curve.csv", "summary.json": tmp_path / "summary.json"}
    failure = []

    def run():
        try:
            run_scene(script, outputs, tmp_path / "scene.log", timeout_s=600, threads=1)
        except Exception as error:  # reported by the tests
            failure.append(error)

    thread = threading.Thread(target=run)
    thread.start()
    probes, ports = 0, set()
    while thread.is_alive():
        for pid in pids_running(script):
            ports |= listening_ports_of(pid)
            probes += 1
        time.sleep(0.2)
    thread.join()
    return {
        "parameters": parameters,
        "outputs": outputs,
        "failure": failure,
        "probes": probes,
        "ports": ports,
        "log": (tmp_path / "scene.log").read_text(),
    }


def test_smoke_run_succeeds(smoke_run):
    assert not smoke_run["failure"], smoke_run["failure"]


def test_the_contacts_rotations_go_uncomputed_where_no_moment_law_reads_them(tmp_path, smoke_run):
    """Without rolling stiffness the cohesive law reads no twist or bending, so the geometry
    skips them (some 7 % of a run's CPU): the smoke run with them computed shears the same
    curve to the last digit."""
    assert smoke_run["parameters"]["rolling_stiffness"] == 0.0
    scene = render_scene("direct_shear.py.j2", smoke_run["parameters"])
    skipped = "Ig2_Sphere_Sphere_ScGeom6D(updateRotations=moment_law)"
    assert skipped in scene and "moment_law = ROLLING_STIFFNESS > 0" in scene
    script = tmp_path / "scene.py"
    script.write_text(scene.replace(skipped, "Ig2_Sphere_Sphere_ScGeom6D(updateRotations=True)"))
    outputs = {"curve.csv": tmp_path / "curve.csv", "summary.json": tmp_path / "summary.json"}
    run_scene(script, outputs, tmp_path / "scene.log", timeout_s=600, threads=1)
    assert outputs["curve.csv"].read_text() == smoke_run["outputs"]["curve.csv"].read_text()


def test_no_port_is_open_during_a_run(smoke_run):
    assert smoke_run["probes"] >= 5, "the scene process was not observed while it ran"
    assert smoke_run["ports"] == set()


def test_normal_stress_holds_and_the_peak_is_positive(smoke_run):
    curve = read_curve(smoke_run["outputs"]["curve.csv"])
    target = smoke_run["parameters"]["normal_stress_pa"]
    assert np.all(np.abs(curve.normal_stress - target) <= 0.05 * target)
    assert curve.shear_stress.max() > 0
    assert curve.shear_displacement[-1] == pytest.approx(
        smoke_run["parameters"]["shear_distance_m"], rel=0.02
    )


def test_the_run_reports_progress_and_a_summary(smoke_run):
    assert "100.0 % done" in smoke_run["log"]
    summary = json.loads(smoke_run["outputs"]["summary.json"].read_text())
    assert summary["bonds_installed"] > summary["particles"]  # a bonded, coordinated packing
    assert summary["curve_rows"] == len(read_curve(smoke_run["outputs"]["curve.csv"]).shear_stress)


def test_a_time_step_far_above_critical_is_a_named_failure(tmp_path, tiny_config):
    parameters = direct_shear_parameters(tiny_config, 50)
    parameters["timestep_safety"] = 20.0  # 20 x the critical time step: the schema refuses it
    script = render(tmp_path, parameters)
    outputs = {"curve.csv": tmp_path / "curve.csv", "summary.json": tmp_path / "summary.json"}
    with pytest.raises(SceneFailed) as raised:
        run_scene(script, outputs, tmp_path / "scene.log", timeout_s=600)
    assert raised.value.reason in HEALTH_REASONS
    assert not any(path.exists() for path in outputs.values())


def test_a_normal_stress_off_its_tolerance_is_a_named_failure(tmp_path, tiny_config):
    """The health monitor's drift check in the real scene: a tolerance no servo holds."""
    parameters = direct_shear_parameters(tiny_config, 50)
    parameters["normal_stress_tolerance"] = 1e-6
    with pytest.raises(SceneFailed) as raised:
        run_in(tmp_path, "direct_shear.py.j2", parameters, timeout_s=600)
    assert raised.value.reason == "normal_stress_drift"
    assert "off its target 50.000 kPa by more than 0.0 %" in raised.value.detail
    assert not any(path.exists() for path in scene_outputs(parameters, tmp_path).values())


def test_the_bed_is_consolidated_with_a_fixed_base(grouser_bed):
    _, summary = grouser_bed
    assert summary["fixed_base_particles"] > 0
    assert 0 < summary["surface_m"] < 2 * summary["bed_length_m"]


def test_the_long_double_engine_runs_a_scene(tmp_path, tiny_config):
    """The runner's other precision: Debian's yade-longdouble module runs the same scene (its
    agreement with double at the study's size is a validation: stability_extremes)."""
    parameters = direct_shear_parameters(tiny_config, 50)
    outputs = run_in(tmp_path, "direct_shear.py.j2", parameters, precision="longdouble", timeout_s=600)
    curve = read_curve(outputs["curve.csv"])
    target = parameters["normal_stress_pa"]
    assert np.all(np.abs(curve.normal_stress - target) <= parameters["normal_stress_tolerance"] * target)
    assert curve.shear_stress.max() > 0


def test_shearing_without_damping_from_a_ramped_start_is_healthy_and_drags_less(
    tmp_path, tiny_config, smoke_run
):
    """dem_soil.shear_local_damping = 0 and a ramped start (issue 27, point 1) reach the scene: it
    runs without a health failure, its records stay RECORD_INTERVAL apart through the ramp, and
    the moving half reads less above the stationary one than with the default damping."""
    config = copy.deepcopy(tiny_config)
    config["dem_soil"].update(shear_local_damping=0.0, shear_ramp_mm=0.3)
    parameters = direct_shear_parameters(config, 50)
    outputs = run_in(tmp_path, "direct_shear.py.j2", parameters, timeout_s=600)
    curve = read_curve(outputs["curve.csv"])
    spacing = np.diff(np.concatenate([[0.0], curve.shear_displacement]))
    assert spacing == pytest.approx(parameters["record_interval_m"], rel=0.05)
    summary = json.loads(outputs["summary.json"].read_text())
    damped = json.loads(smoke_run["outputs"]["summary.json"].read_text())
    assert (summary["shear_local_damping"], summary["shear_ramp_m"]) == (0.0, 3e-4)
    assert (damped["shear_local_damping"], damped["shear_ramp_m"]) == (0.2, 0.0)
    assert 0 < summary["moving_minus_stationary_mean_pa"] < damped["moving_minus_stationary_mean_pa"]


def test_a_residual_speed_shears_the_tail_faster_on_schedule(tmp_path, tiny_config):
    """dem_soil.residual_shear_speed_m_s (a cost lever, issue 27 point 5) reaches the scene: the
    box's moving half shears at the shear speed to residual_shear_from_mm, changes over the ramp,
    then runs at the residual speed (the records' displacement over their time), the records stay
    RECORD_INTERVAL apart through both changes, and the shear takes the schedule's time."""
    config = copy.deepcopy(tiny_config)
    config["dem_soil"].update(shear_ramp_mm=0.1, residual_shear_speed_m_s=0.4, residual_shear_from_mm=0.3)
    parameters = direct_shear_parameters(config, 25)
    assert (parameters["residual_shear_speed_m_s"], parameters["residual_shear_from_m"]) == (0.4, 3e-4)
    outputs = run_in(tmp_path, "direct_shear.py.j2", parameters, timeout_s=600)
    curve = read_curve(outputs["curve.csv"])
    rows = np.genfromtxt(outputs["curve.csv"], delimiter=",", names=True)
    spacing = np.diff(np.concatenate([[0.0], curve.shear_displacement]))
    assert spacing == pytest.approx(parameters["record_interval_m"], rel=0.05)
    speed = np.diff(rows["shear_displacement_m"]) / np.diff(rows["time_s"])
    middle = rows["shear_displacement_m"][1:]
    before = (middle > 0.15e-3) & (middle <= 0.3e-3)
    after = middle > 0.45e-3
    assert speed[before] == pytest.approx(0.2, rel=0.03)
    assert speed[after] == pytest.approx(0.4, rel=0.03)
    summary = json.loads(outputs["summary.json"].read_text())
    assert (summary["residual_shear_speed_m_s"], summary["residual_shear_from_m"]) == (0.4, 3e-4)
    # the schedule's 3.83 ms against 5.5 ms at one speed: 0.4 mm at 0.2 m/s with the ramp, the
    # change's 0.1 mm at 0.3 m/s on average, 0.6 mm at 0.4 m/s
    shear_time = summary["shear_steps"] * summary["timestep_s"]
    assert shear_time == pytest.approx(0.4e-3 / 0.2 + 0.1e-3 / 0.3 + 0.6e-3 / 0.4, rel=0.03)


def _smoke_scene_with(tmp_path, tiny_config, smoke_run, key, value, rendered):
    """The smoke scene with one dem_soil key changed: it must render `rendered`, hold its normal
    stress (beside its health check), shear the whole distance in the every-step run's steps.
    Returns its summary and the every-step run's."""
    config = copy.deepcopy(tiny_config)
    config["dem_soil"][key] = value
    parameters = direct_shear_parameters(config, 50)
    assert rendered in render_scene("direct_shear.py.j2", parameters)
    outputs = run_in(tmp_path, "direct_shear.py.j2", parameters, timeout_s=600)
    curve = read_curve(outputs["curve.csv"])
    assert np.max(np.abs(curve.normal_stress - 50e3)) < parameters["normal_stress_tolerance"] * 50e3
    assert curve.shear_displacement[-1] == pytest.approx(parameters["shear_distance_m"], rel=0.02)
    summary = json.loads(outputs["summary.json"].read_text())
    every_step = json.loads(smoke_run["outputs"]["summary.json"].read_text())
    assert summary["shear_steps"] == pytest.approx(every_step["shear_steps"], rel=0.05)
    return summary, every_step


def test_the_monitor_every_few_steps_holds_the_stress_in_fewer_calls(tmp_path, tiny_config, smoke_run):
    """dem_soil.monitor_interval_steps (issue 27, point 5): the servo, ramp and means run every
    4th step (the PyRunner's period), the servo's gain scaled; the scene still holds its normal
    stress (its health check) and shears the same distance in the same steps."""
    summary, every_step = _smoke_scene_with(
        tmp_path, tiny_config, smoke_run, "monitor_interval_steps", 4, "iterPeriod=interval"
    )
    assert summary["servo_calls"] < 0.3 * every_step["servo_calls"]


def test_the_servo_reading_its_stiffness_every_few_steps_holds_the_stress(tmp_path, tiny_config, smoke_run):
    """dem_soil.servo_stiffness_interval_steps (issue 27, point 5): the servo re-reads its plate's
    contact stiffness every 20th step only (its count of readings says so); the scene still holds
    its normal stress through the consolidation and the shear, and shears the same distance in the
    same steps as the every-call run."""
    summary, every_call = _smoke_scene_with(
        tmp_path,
        tiny_config,
        smoke_run,
        "servo_stiffness_interval_steps",
        20,
        "SERVO_STIFFNESS_INTERVAL = 20",
    )
    assert every_call["servo_stiffness_readings"] == every_call["servo_calls"] > 0.99 * every_call["steps"]
    # and at every call while the plate touches nothing: the consolidation's first steps
    assert summary["servo_stiffness_readings"] < summary["servo_calls"] / 20 + 200


@pytest.fixture(scope="module")
def loaded_packing_run(tmp_path_factory, tiny_config, smoke_run):
    """The smoke run's scene on a packing consolidated once by templates/direct_shear_packing.py.j2
    (the calibration's trials share theirs so: issue 29, point 1)."""
    tmp_path = tmp_path_factory.mktemp("loaded_packing")
    packing = run_in(
        tmp_path / "packing", "direct_shear_packing.py.j2", direct_shear_packing_parameters(tiny_config, 50)
    )
    parameters = direct_shear_parameters(tiny_config, 50, packing_state=str(packing["packing.yade.gz"]))
    return packing, run_in(tmp_path / "shear", "direct_shear.py.j2", parameters, timeout_s=600)


def test_a_run_on_a_loaded_packing_shears_what_consolidating_itself_would(loaded_packing_run, smoke_run):
    """The same discs, box, servo state and steps: the curve of the run that consolidated its own
    packing, to the round-off of the saved state (the last digits of the peak)."""
    packing, outputs = loaded_packing_run
    own = read_curve(smoke_run["outputs"]["curve.csv"])
    loaded = read_curve(outputs["curve.csv"])
    summary = json.loads(outputs["summary.json"].read_text())
    own_summary = json.loads(smoke_run["outputs"]["summary.json"].read_text())
    assert summary["packing_loaded"] is True and own_summary["packing_loaded"] is False
    assert summary["consolidation_steps"] == own_summary["consolidation_steps"]
    assert summary["particles"] == own_summary["particles"]
    assert loaded.shear_stress.max() == pytest.approx(own.shear_stress.max(), rel=1e-6)
    assert loaded.shear_stress[:5] == pytest.approx(own.shear_stress[:5], rel=1e-6)


def test_a_packing_of_other_micro_parameters_is_refused(tmp_path, tiny_config, loaded_packing_run):
    packing, _ = loaded_packing_run
    config = copy.deepcopy(tiny_config)
    config["dem_soil"]["young_modulus_mpa"] *= 2
    parameters = direct_shear_parameters(config, 50, packing_state=str(packing["packing.yade.gz"]))
    with pytest.raises(SceneFailed) as raised:
        run_in(tmp_path, "direct_shear.py.j2", parameters, timeout_s=600)
    assert "young_modulus_pa" in raised.value.detail and "prepare the packing again" in raised.value.detail
    assert not any(path.exists() for path in scene_outputs(parameters, tmp_path).values())


def test_a_packing_consolidated_without_friction_is_sheared_at_the_contact_friction(tmp_path, tiny_config):
    """dem_soil.consolidation_contact_friction: the packing no longer depends on the contact
    friction (two frictions, one packing), and the shear runs at each one's own."""
    config = copy.deepcopy(tiny_config)
    config["dem_soil"]["consolidation_contact_friction"] = 0.0
    packing = run_in(
        tmp_path / "packing", "direct_shear_packing.py.j2", direct_shear_packing_parameters(config, 50)
    )
    peaks = {}
    for friction in (0.0, 0.3):
        config["dem_soil"]["contact_friction"] = friction
        assert direct_shear_packing_parameters(config, 50)["consolidation_friction"] == 0.0
        parameters = direct_shear_parameters(config, 50, packing_state=str(packing["packing.yade.gz"]))
        outputs = run_in(tmp_path / f"shear_{friction}", "direct_shear.py.j2", parameters, timeout_s=600)
        peaks[friction] = read_curve(outputs["curve.csv"]).shear_stress.max()
    assert peaks[0.3] > 1.05 * peaks[0.0]  # the friction of the shear is the contact friction


def test_a_grouser_bed_is_sheared_at_the_contact_friction_it_was_not_consolidated_with(
    tmp_path, tiny_config, grouser_bed
):
    """The grouser scenes load their bed with the consolidation's friction and shear at the
    contact friction (templates/partials/bonded_soil.py.j2, install_bonds): the shared smoke bed
    consolidated at the study's contact friction, sheared at another."""
    bed_state, _ = grouser_bed
    config = copy.deepcopy(tiny_config)
    consolidated_with = config["dem_soil"]["contact_friction"]
    config["dem_soil"].update(consolidation_contact_friction=consolidated_with, contact_friction=0.3)
    outputs = run_in(
        tmp_path / "shear",
        "grouser_shear.py.j2",
        grouser_shear_parameters(config, 1.4, str(bed_state)),
        timeout_s=600,
    )
    curve = read_curve(outputs["curve.csv"])
    assert curve.shear_stress.max() > 0
    # the plate's reading split (issue 28, point 3): the smooth plate between the grousers takes
    # no shear, the grousers' faces all of it; the soil below the tips bears the normal stress
    columns = curve.columns
    assert columns["shear_stress_between_grousers_pa"] == pytest.approx(
        0.0, abs=1e-6 * curve.shear_stress.max()
    )
    assert columns["shear_stress_grouser_faces_pa"] == pytest.approx(curve.shear_stress, rel=1e-9)
    target = grouser_normal_stress(config)
    assert np.median(columns["tip_plane_normal_stress_pa"]) == pytest.approx(target, rel=0.3)
    assert np.median(columns["tip_plane_shear_stress_pa"]) > 0
    # without it, the scene expects a bed consolidated at 0.3 and refuses this one by name
    config["dem_soil"]["consolidation_contact_friction"] = None
    with pytest.raises(SceneFailed) as raised:
        run_in(
            tmp_path / "refused",
            "grouser_shear.py.j2",
            grouser_shear_parameters(config, 1.4, str(bed_state)),
            timeout_s=600,
        )
    assert "frictionAngle" in raised.value.detail and "prepare the bed again" in raised.value.detail
