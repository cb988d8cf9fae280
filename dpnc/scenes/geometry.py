"""The grouser scenes' geometry and load (docs/model.md section 5.2), and the track check's shoes
in contact: quantities the scene builders use and the config's validation checks, so they sit
below ``dpnc.config`` (docs/layers.md) and take the config as a plain mapping, SI out.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from dpnc.vehicle import Vehicle

TRACK_CHECK_PITCHES = (2, 40)  # fewest and most shoes in contact of a track-check case


@dataclass(frozen=True)
class GrouserGeometry:
    """Grousers of one lambda at model scale: whole pitches fill the periodic bed (SI)."""

    ratio: float  # lambda = h / b
    height: float  # m
    spacing: float  # m
    count: int  # pitches in the bed's period
    thickness: float = 0.0  # m, of one grouser along the track

    @classmethod
    def for_ratio(
        cls, ratio: float, target_height: float, bed_length: float, thickness: float = 0.0
    ) -> GrouserGeometry:
        """The pitch count nearest to bed_length * lambda / target_height (at least two: the
        periodic cell takes no body longer than half its period); the height is then adjusted,
        lambda kept exactly."""
        count = max(2, int(round(bed_length * ratio / target_height)))
        spacing = bed_length / count
        return cls(
            ratio=float(ratio),
            height=ratio * spacing,
            spacing=spacing,
            count=count,
            thickness=float(thickness),
        )


def grouser_geometry(config: Mapping[str, Any], ratio: float) -> GrouserGeometry:
    grouser = config["grouser"]
    return GrouserGeometry.for_ratio(
        ratio,
        1e-3 * grouser["model_height_mm"],
        1e-3 * grouser["bed_length_mm"],
        1e-3 * float(grouser["grouser_thickness_mm"]),
    )


def grouser_normal_stress(config: Mapping[str, Any]) -> float:
    """Pa: the configured grouser normal stress, or the vehicle's mean ground pressure."""
    configured = config["grouser"]["normal_stress_kpa"]
    if configured is not None:
        return 1e3 * float(configured)
    return Vehicle.from_config(config["vehicle"]).mean_ground_pressure


def track_pitches_and_problem(config: Mapping[str, Any], ratio: float) -> tuple[int, str | None]:
    """n, the shoes in contact of the track check at one lambda: the whole number of pitches
    whose length n b is nearest track_check.contact_length_mm (the model's contact L = n b);
    and the config's problem with it, None if n is within TRACK_CHECK_PITCHES."""
    spacing = grouser_geometry(config, ratio).spacing
    length = 1e-3 * float(config["track_check"]["contact_length_mm"])
    pitches = max(1, round(length / spacing))
    low, high = TRACK_CHECK_PITCHES
    if low <= pitches <= high:
        return pitches, None
    return pitches, (
        f"config key 'track_check.contact_length_mm': {length * 1e3:g} mm is {pitches} "
        f"pitch(es) of {spacing * 1e3:.3g} mm at lambda {ratio:g} (accepted: a length "
        f"of {low} to {high} pitches at every lambda of track_check.lambdas)"
    )


def track_bed_length_from_periods(
    config: Mapping[str, Any], ratio: float, slip: float, periods: int
) -> float:
    """m: the periodic bed of a track check of ``periods`` periods at one lambda and slip: the
    contact, a margin of free bed at each end, and the (1 - i) b the track advances per entering
    grouser (every ground the track touches is fresh)."""
    spacing = grouser_geometry(config, ratio).spacing
    pitches = track_pitches_and_problem(config, ratio)[0]
    margin = int(config["track_check"]["margin_pitches"])
    return spacing * (2 * margin + pitches + (periods - 1) * (1.0 - float(slip)))
