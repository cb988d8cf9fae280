"""The parameters of ``templates/grouser_bed.py.j2`` (SI): the periodic soil bed of the grouser
sweep (docs/model.md section 5.2) and, longer and with the run's grousers in place, the track
check's bed."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from dpnc.config import format_wildcard
from dpnc.scenes.geometry import grouser_geometry, grouser_normal_stress
from dpnc.scenes.shared import (
    SceneFidelity,
    packing_seed_or_first,
    particle_parameters,
    scene_fidelity,
    track_blade_positions,
    track_check_bed_length,
)


def grouser_bed_parameters(
    config: Mapping[str, Any], fidelity: SceneFidelity | None = None, packing_seed: int | None = None
) -> dict[str, Any]:
    """Template parameters (SI) of the periodic soil bed that every lambda shears on (one per
    packing seed of the grouser sweep, ``grouser.packing_seeds``), at ``fidelity`` (default: the
    config's preset)."""
    fidelity = scene_fidelity(config, fidelity)
    grouser = config["grouser"]
    return {
        "description": f"grouser bed, fidelity {fidelity.name}",
        "bed_length_m": 1e-3 * float(grouser["bed_length_mm"]),
        "bed_depth_m": 1e-3 * float(grouser["bed_depth_mm"]),
        "packing_seed": packing_seed_or_first(config, packing_seed),
        "normal_stress_pa": grouser_normal_stress(config),
        **particle_parameters(config, fidelity),
        "blade_positions_m": [],
        "blade_height_m": 0.0,
        "blade_thickness_m": 0.0,
        "output_state": "bed.yade.gz",
        "output_summary": "summary.json",
    }


def track_check_bed_parameters(
    config: Mapping[str, Any], ratio: float, slip: float, fidelity: SceneFidelity | None = None
) -> dict[str, Any]:
    """Template parameters (SI) of the track check's bed at one lambda and slip: the grouser-bed
    scene in a longer cell, consolidated with the run's grousers in place."""
    fidelity = scene_fidelity(config, fidelity)
    geometry = grouser_geometry(config, ratio)
    parameters = grouser_bed_parameters(config, fidelity)
    parameters.update(
        {
            "description": f"track-check bed at lambda {format_wildcard(ratio)}, slip "
            f"{format_wildcard(slip)}, fidelity {fidelity.name}",
            "bed_length_m": track_check_bed_length(config, ratio, slip),
            "blade_positions_m": track_blade_positions(config, ratio, slip),
            "blade_height_m": geometry.height,
            "blade_thickness_m": geometry.thickness,
        }
    )
    return parameters
