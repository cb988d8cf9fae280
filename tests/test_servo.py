"""The scenes' normal-stress servo (templates/partials/servo.py.j2) on a one-dimensional stand-in
for YADE: a plate on a spring whose rest length grows, as a dilating soil's does. No DEM: the
partial's class runs against stubs of the few YADE globals it reads (``O``, ``Vector3``)."""

from __future__ import annotations

import types

import pytest

from dpnc.scenes.render import template_environment

STIFFNESS_N_M = 1e5
TIMESTEP_S = 1e-6
TARGET_FORCE_N = 10.0
DILATION_SPEED_M_S = 0.02  # the plate must rise at this speed to keep its force


class Vector3(list):
    def __init__(self, *components):
        super().__init__(components)


def servo_on_a_dilating_spring(interval: int, steps: int):
    """The servo called every ``interval`` steps for ``steps`` steps; returns it and the force
    error (N) at the end."""
    plate = types.SimpleNamespace(y=-TARGET_FORCE_N / STIFFNESS_N_M, rest=0.0, vel=Vector3(0.0, 0.0, 0.0))
    contact = types.SimpleNamespace(
        isReal=True,
        phys=types.SimpleNamespace(kn=STIFFNESS_N_M),
        geom=types.SimpleNamespace(normal=Vector3(0.0, 1.0, 0.0)),
    )
    yade = types.SimpleNamespace(iter=0, dt=TIMESTEP_S)
    yade.forces = types.SimpleNamespace(
        f=lambda body: Vector3(0.0, STIFFNESS_N_M * (plate.rest - plate.y), 0.0)
    )
    yade.interactions = types.SimpleNamespace(withBody=lambda body: [contact])
    yade.bodies = {0: types.SimpleNamespace(state=plate)}
    namespace = {"O": yade, "Vector3": Vector3}
    exec(template_environment().get_template("partials/servo.py.j2").render(), namespace)  # noqa: S102
    servo = namespace["NormalStressServo"]([0], TARGET_FORCE_N, max_speed=1.0, interval=interval)
    for step in range(steps):
        if step % interval == 0:
            servo()
        plate.y += plate.vel[1] * TIMESTEP_S
        plate.rest += DILATION_SPEED_M_S * TIMESTEP_S
        yade.iter += 1
    return servo, STIFFNESS_N_M * (plate.rest - plate.y) - TARGET_FORCE_N


@pytest.mark.parametrize("interval", [2, 4])
def test_the_servos_integral_learns_a_dilation_at_the_same_rate_per_step_whatever_its_interval(interval):
    """Called every few steps (dem_soil.monitor_interval_steps, a cost lever), the servo's
    integral term learns the plate's steady speed over as many steps as the every-step servo,
    not interval^2 times as many: each call adds what interval calls would have."""
    steps = 400  # a fraction of the integral's time, 1 / integral_gain = 200 calls of every step
    every_step, _ = servo_on_a_dilating_spring(1, steps)
    every_few, _ = servo_on_a_dilating_spring(interval, steps)
    assert 0.2 * DILATION_SPEED_M_S < every_step.steady_speed < DILATION_SPEED_M_S
    assert every_few.steady_speed == pytest.approx(every_step.steady_speed, rel=0.1)


def test_the_servo_holds_a_dilating_soils_force_called_every_step_or_every_few():
    for interval in (1, 2, 4):
        servo, error = servo_on_a_dilating_spring(interval, 20000)
        assert servo.steady_speed == pytest.approx(DILATION_SPEED_M_S, rel=0.01), interval
        assert abs(error) < 1e-3 * TARGET_FORCE_N, interval
