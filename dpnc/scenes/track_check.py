"""The parameters of ``templates/track_check.py.j2`` (SI): a track segment at one lambda and
slip whose grousers enter one pitch apart, the DEM check of the dynamic traction (docs/model.md
section 5.4; docs/track-check.md)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from dpnc.config import format_wildcard
from dpnc.scenes.geometry import grouser_geometry, grouser_normal_stress
from dpnc.scenes.shared import (
    SceneFidelity,
    particle_parameters,
    scene_fidelity,
    track_blade_positions,
    track_pitches_in_contact,
    track_steady_periods,
)


def track_check_parameters(
    config: Mapping[str, Any],
    ratio: float,
    slip: float,
    bed_state: str,
    fidelity: SceneFidelity | None = None,
) -> dict[str, Any]:
    """Template parameters (SI) of the track check at one lambda and slip: the grousers of the
    grouser sweep's case at that lambda, sliding at the fidelity's shear speed (default: the
    config's preset), on the bed of :func:`dpnc.scenes.grouser_bed.track_check_bed_parameters`."""
    fidelity = scene_fidelity(config, fidelity)
    geometry = grouser_geometry(config, ratio)
    check = config["track_check"]
    return {
        "description": f"track check at lambda {format_wildcard(ratio)}, slip "
        f"{format_wildcard(slip)}, fidelity {fidelity.name}",
        "bed_state": str(bed_state),
        "grouser_ratio": geometry.ratio,
        "grouser_height_m": geometry.height,
        "grouser_spacing_m": geometry.spacing,
        "grouser_thickness_m": geometry.thickness,
        "pitches_in_contact": track_pitches_in_contact(config, ratio),
        "steady_periods": track_steady_periods(config, ratio),
        "margin_pitches": int(check["margin_pitches"]),
        "slip": float(slip),
        "blade_positions_m": track_blade_positions(config, ratio, slip),
        "slip_speed_m_s": fidelity.shear_speed_m_s,
        "records_per_period": int(check["records_per_period"]),
        "normal_stress_pa": grouser_normal_stress(config),
        "normal_stress_tolerance": float(config["dem_run"]["normal_stress_tolerance"]),
        **particle_parameters(config, fidelity),
        "output_csv": "series.csv",
        "output_summary": "summary.json",
    }
