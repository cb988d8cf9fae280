"""The parameters of ``templates/grouser_shear.py.j2`` (SI): a grouser plate of one lambda
dragged over a periodic bed (docs/model.md section 5.2)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from dpnc.config import format_wildcard
from dpnc.scenes.geometry import grouser_geometry, grouser_normal_stress
from dpnc.scenes.shared import SceneFidelity, packing_seed_or_first, particle_parameters, scene_fidelity


def grouser_shear_parameters(
    config: Mapping[str, Any],
    ratio: float,
    bed_state: str,
    fidelity: SceneFidelity | None = None,
    packing_seed: int | None = None,
) -> dict[str, Any]:
    """Template parameters (SI) of the grouser track-shear scene at one lambda and fidelity
    (default: the config's preset), on the bed of ``packing_seed`` (see
    :func:`dpnc.scenes.grouser_bed.grouser_bed_parameters`)."""
    fidelity = scene_fidelity(config, fidelity)
    geometry = grouser_geometry(config, ratio)
    return {
        "description": f"grouser shear at lambda {format_wildcard(ratio)}, fidelity {fidelity.name}",
        "fidelity": fidelity.name,
        "bed_state": str(bed_state),
        "bed_packing_seed": packing_seed_or_first(config, packing_seed),
        "grouser_ratio": geometry.ratio,
        "grouser_height_m": geometry.height,
        "grouser_spacing_m": geometry.spacing,
        "grouser_count": geometry.count,
        "grouser_thickness_m": geometry.thickness,
        "normal_stress_pa": grouser_normal_stress(config),
        "normal_stress_tolerance": float(config["dem_run"]["normal_stress_tolerance"]),
        "shear_speed_m_s": fidelity.shear_speed_m_s,
        "shear_distance_m": fidelity.shear_distance_m,
        "record_interval_m": fidelity.record_interval_m,
        **particle_parameters(config, fidelity),
        "output_csv": "curve.csv",
        "output_summary": "summary.json",
    }
