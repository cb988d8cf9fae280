"""The parameters of ``templates/direct_shear.py.j2`` (SI): the direct-shear scene
(docs/model.md section 5.1) and, in its own box with snapshot displacements, the shear-influence
scene (section 5.3)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from dpnc.config import ConfigError, format_wildcard
from dpnc.scenes.geometry import grouser_normal_stress
from dpnc.scenes.shared import (
    SceneFidelity,
    consolidation_friction,
    packing_seed_or_first,
    particle_parameters,
    scene_fidelity,
)


def direct_shear_parameters(
    config: Mapping[str, Any],
    normal_stress_kpa: float,
    fidelity: SceneFidelity | None = None,
    packing_seed: int | None = None,
    packing_state: str | None = None,
) -> dict[str, Any]:
    """Template parameters (SI) of the direct-shear scene at one normal stress, fidelity
    (default: the config's preset) and packing seed (default: the first of
    ``direct_shear.packing_seeds``); with ``packing_state`` (an absolute path) it loads that
    consolidated packing (:func:`direct_shear_packing_parameters`) instead of consolidating
    its own."""
    fidelity = scene_fidelity(config, fidelity)
    shear = config["direct_shear"]
    return {
        "description": f"direct shear at {format_wildcard(normal_stress_kpa)} kPa, fidelity {fidelity.name}",
        "fidelity": fidelity.name,
        "box_length_m": 1e-3 * float(shear["box_length_mm"]),
        "box_height_m": 1e-3 * float(shear["box_height_mm"]),
        "packing_seed": packing_seed_or_first(config, packing_seed),
        "packing_state": None if packing_state is None else str(packing_state),
        "normal_stress_pa": 1e3 * float(normal_stress_kpa),
        "normal_stress_tolerance": float(config["dem_run"]["normal_stress_tolerance"]),
        "shear_speed_m_s": fidelity.shear_speed_m_s,
        "shear_distance_m": fidelity.shear_distance_m,
        "record_interval_m": fidelity.record_interval_m,
        **particle_parameters(config, fidelity),
        "record_and_monitor": True,
        "snapshot_displacements_m": [],
        "output_csv": "curve.csv",
        "output_summary": "summary.json",
    }


PACKING_KEYS = (
    "box_length_m",
    "box_height_m",
    "radius_min_m",
    "radius_max_m",
    "particle_density_kg_m3",
    "packing_seed",
    "normal_stress_pa",
    "shear_distance_m",
    "young_modulus_pa",
    "stiffness_ratio",
    "rolling_stiffness",
    "rolling_friction",
    "local_damping",
    "timestep_safety",
    "monitor_interval_steps",
    "servo_stiffness_interval_steps",
)
"""The direct-shear parameters a consolidated packing depends on (templates/
direct_shear_packing.py.j2; its contact friction is the consolidation's)."""


def direct_shear_packing_parameters(
    config: Mapping[str, Any],
    normal_stress_kpa: float,
    fidelity: SceneFidelity | None = None,
    packing_seed: int | None = None,
) -> dict[str, Any]:
    """Template parameters (SI) of the consolidated packing that direct-shear runs at this
    normal stress, fidelity and seed can load (:func:`direct_shear_parameters` with
    ``packing_state``): everything a run's consolidation depends on, its contact friction
    :func:`dpnc.scenes.shared.consolidation_friction`, and not the bond strength, the contact
    friction of the shear or anything of the shear but the length its box's covers allow."""
    fidelity = scene_fidelity(config, fidelity)
    scene = direct_shear_parameters(config, normal_stress_kpa, fidelity, packing_seed)
    return {
        "description": f"direct-shear packing at {format_wildcard(normal_stress_kpa)} kPa, seed "
        f"{scene['packing_seed']}, fidelity {fidelity.name}",
        **{key: scene[key] for key in PACKING_KEYS},
        "consolidation_friction": consolidation_friction(config),
        "output_state": "packing.yade.gz",
        "output_summary": "summary.json",
    }


def influence_range_normal_stress(config: Mapping[str, Any]) -> float:
    """Pa: ``influence_range.normal_stress_kpa``, or (null) the grouser scenes' normal stress
    (:func:`dpnc.scenes.geometry.grouser_normal_stress`: by default the vehicle's mean ground
    pressure), so that the influence length and the track-shear laws it modifies share one
    stress."""
    configured = config["influence_range"]["normal_stress_kpa"]
    if configured is not None:
        return 1e3 * float(configured)
    return grouser_normal_stress(config)


def influence_snapshot_displacements(
    config: Mapping[str, Any], fidelity: SceneFidelity | None = None
) -> list[float]:
    """m: ``influence_range.snapshot_displacements_mm`` that the fidelity's shear distance
    reaches (the shear-influence scene shears as far as the direct-shear scenes), sorted."""
    fidelity = scene_fidelity(config, fidelity)
    snapshots = sorted(1e-3 * float(j) for j in config["influence_range"]["snapshot_displacements_mm"])
    return [j for j in snapshots if j <= fidelity.shear_distance_m * (1 + 1e-9)]


def influence_range_parameters(
    config: Mapping[str, Any], fidelity: SceneFidelity | None = None
) -> dict[str, Any]:
    """Template parameters (SI) of the shear-influence scene (docs/model.md section 5.3): the
    direct-shear scene in the ``influence_range`` box, writing displacement fields at the
    snapshot displacements the fidelity's shear distance reaches."""
    fidelity = scene_fidelity(config, fidelity)
    influence = config["influence_range"]
    parameters = direct_shear_parameters(config, 1e-3 * influence_range_normal_stress(config), fidelity)
    snapshots = influence_snapshot_displacements(config, fidelity)
    if not snapshots:
        raise ConfigError(
            f"config key 'influence_range.snapshot_displacements_mm': none of "
            f"{influence['snapshot_displacements_mm']!r} mm is reached by fidelity "
            f"{fidelity.name!r} (shear_distance_mm = {1e3 * fidelity.shear_distance_m:g})"
        )
    parameters.update(
        {
            "description": f"shear influence range, {influence['box_length_mm']:g} x "
            f"{influence['box_height_mm']:g} mm at "
            f"{1e-3 * parameters['normal_stress_pa']:.4g} kPa, fidelity {fidelity.name}",
            "box_length_m": 1e-3 * float(influence["box_length_mm"]),
            "box_height_m": 1e-3 * float(influence["box_height_mm"]),
            "snapshot_displacements_m": snapshots,
        }
    )
    return parameters
