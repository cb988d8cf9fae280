"""A scene's cost before it runs: its time step, its discs and the wall time of its shear (a
bound for the config's timeout check, the convergence command's table and dpnc.cost's model).
Below ``dpnc.config`` (docs/layers.md): the config is read as a plain mapping, SI out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

# YADE's stiffness time stepper took 0.22 of the single-disc estimate sqrt(m / kn) times the
# safety factor, and one core moved 3.6e5 to 6.7e5 particle-steps a second (draft direct shear
# at 3.6 and 100 kPa, the other core busy; validation/convergence, 2026-12-17).
TIMESTEP_FRACTION_OF_DISC_ESTIMATE = 0.22
PARTICLE_STEPS_PER_S = 5e5
PACKING_FRACTION = 0.84


def scene_area_m2(config: Mapping[str, Any], scene: str) -> float:
    """The packed area of a scene: the direct-shear box or the periodic grouser bed, m2."""
    if scene == "direct_shear":
        return 1e-6 * config["direct_shear"]["box_length_mm"] * config["direct_shear"]["box_height_mm"]
    return 1e-6 * config["grouser"]["bed_length_mm"] * config["grouser"]["bed_depth_mm"]


def estimated_timestep_s(
    radius_min_m: float,
    radius_max_m: float,
    particle_density_kg_m3: float,
    young_modulus_pa: float,
    timestep_safety: float,
) -> float:
    """The time step a scene will take: TIMESTEP_FRACTION_OF_DISC_ESTIMATE of the lightest
    disc's sqrt(m / kn) (thickness the mean diameter), times the safety factor."""
    disc_estimate = math.sqrt(
        particle_density_kg_m3 * math.pi * radius_min_m * (radius_min_m + radius_max_m) / young_modulus_pa
    )
    return TIMESTEP_FRACTION_OF_DISC_ESTIMATE * timestep_safety * disc_estimate


def estimated_particles(radius_min_m: float, radius_max_m: float, area_m2: float) -> float:
    """Discs that pack ``area_m2`` at PACKING_FRACTION (the templates' particle_count)."""
    disc_area = math.pi * (radius_min_m**2 + radius_min_m * radius_max_m + radius_max_m**2) / 3.0
    return PACKING_FRACTION * area_m2 / disc_area


def shear_duration_s(
    shear_distance_m: float,
    shear_speed_m_s: float,
    shear_ramp_m: float = 0.0,
    residual_shear_speed_m_s: float | None = None,
    residual_shear_from_m: float | None = None,
) -> float:
    """Seconds of simulated time the shear takes (templates/partials/ramp.py.j2): the ramp from
    rest at constant acceleration (twice its length at full speed), the shear speed to the
    residual's change, the change over the ramp's length at constant acceleration, then the
    residual speed to the end."""
    if residual_shear_speed_m_s is None:
        return (shear_distance_m + shear_ramp_m) / shear_speed_m_s
    assert residual_shear_from_m is not None, "a residual speed comes with the shear where it starts"
    return (
        (residual_shear_from_m + shear_ramp_m) / shear_speed_m_s
        + 2.0 * shear_ramp_m / (shear_speed_m_s + residual_shear_speed_m_s)
        + (shear_distance_m - residual_shear_from_m - shear_ramp_m) / residual_shear_speed_m_s
    )


def estimated_shear_wall_time_s(
    config: Mapping[str, Any],
    radius_scale: float,
    shear_distance_mm: float,
    shear_ramp_mm: float,
    shear_speed_m_s: float,
    area_m2: float,
) -> float:
    """Seconds of wall time for one core to shear a packing of ``area_m2`` (the scene's box or
    bed) by ``shear_distance_mm`` at ``shear_speed_m_s`` after a ramp of ``shear_ramp_mm``."""
    shear, soil = config["direct_shear"], config["dem_soil"]
    radius_min = 1e-3 * shear["radius_min_mm"] * radius_scale
    radius_max = 1e-3 * shear["radius_max_mm"] * radius_scale
    timestep = estimated_timestep_s(
        radius_min,
        radius_max,
        shear["particle_density_kg_m3"],
        1e6 * soil["young_modulus_mpa"],
        soil["timestep_safety"],
    )
    # at one speed: the scenes this estimates (the convergence study's, the scale transfer's, the
    # operating strength's) keep one, whatever dem_soil's residual speed (dpnc.convergence)
    duration = shear_duration_s(1e-3 * shear_distance_mm, shear_speed_m_s, 1e-3 * shear_ramp_mm)
    return duration / timestep * estimated_particles(radius_min, radius_max, area_m2) / PARTICLE_STEPS_PER_S
