"""What the scene builders share (docs/model.md section 5): the one fidelity type every builder
takes, the soil's and the discs' parameters, the packing seed of a scene, the parameters that
only label a scene, and where the track check's grousers stand (its bed and its run place the
same ones).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from dpnc.config import ConfigError, same_ratio
from dpnc.scenes.geometry import grouser_geometry, track_bed_length_from_periods, track_pitches_and_problem

LABEL_PARAMETERS = ("fidelity", "bed_packing_seed")
"""Template parameters that only label a scene (written to its summary, so that the scene's
identity travels with its results) and change nothing in it: the bed's packing seed is also among
the bed's own parameters."""

UNSET_WHEN_NULL = (
    "consolidation_contact_friction",
    "packing_state",
    "residual_shear_speed_m_s",
    "residual_shear_from_m",
    "servo_stiffness_interval_steps",
)
"""Template parameters added after scenes had been recorded, whose null leaves a scene as it was
(the contact friction while consolidating, the packing a direct shear may load, the shear's
residual speed, how often the servo re-reads its stiffness): a scene's
digest leaves them out while they are null, so the records made before them still count."""

SOIL_KNOBS = (
    "local_damping",
    "shear_local_damping",
    "timestep_safety",
    "shear_ramp_mm",
    "residual_shear_speed_m_s",
    "residual_shear_from_mm",
    "monitor_interval_steps",
    "servo_stiffness_interval_steps",
)
"""The numerical knobs of ``dem_soil`` that a fidelity may set for its scenes (the fidelity
study's damping and time-step ladders, the convergence study's shear damping and ramp; the
residual speed, the time step, the servo's and recorder's interval and its stiffness reading,
cost levers a preset may set)."""


@dataclass(frozen=True)
class SceneFidelity:
    """How finely and how fast a scene runs, in SI: a preset's four knobs (docs/fidelity.md) and
    the numerical soil knobs, ``dem_soil``'s unless a study sets them (docs/model.md section 5)."""

    name: str  # labels the scene (its description and summary); changes nothing in it
    radius_scale: float  # of the config's direct_shear radii
    shear_speed_m_s: float
    shear_distance_m: float
    record_interval_m: float
    local_damping: float  # while consolidating
    shear_local_damping: float  # while shearing
    timestep_safety: float  # of YADE's stiffness time-step estimate
    shear_ramp_m: float  # the shear's start at constant acceleration (0: at once)
    # the speed of the curve's residual tail, from residual_shear_from_m of shear on (None: the
    # shear speed throughout)
    residual_shear_speed_m_s: float | None = None
    residual_shear_from_m: float | None = None
    # the track check's drag on the discs off the track, a preset's own (None: track_check's)
    off_track_drag_time_s: float | None = None
    # the servo, ramp and recorder every this many steps, and the servo's stiffness reading
    # every this many (None: at every call), dem_soil's unless a preset sets its own
    monitor_interval_steps: int = 1
    servo_stiffness_interval_steps: int | None = None

    @classmethod
    def from_preset(cls, config: Mapping[str, Any], name: str | None = None) -> SceneFidelity:
        """The preset ``name`` of ``fidelity_presets`` (default: the config's ``fidelity``) with
        the config's soil knobs, save those of SOIL_KNOBS a preset sets itself (its shear damping
        and ramp, residual speed, time step, servo interval and stiffness reading)."""
        name = config["fidelity"] if name is None else name
        return cls.from_knobs(config, name, config["fidelity_presets"][name])

    @classmethod
    def from_knobs(cls, config: Mapping[str, Any], name: str, knobs: Mapping[str, Any]) -> SceneFidelity:
        """A fidelity named ``name`` from knobs in the config's units and names: the four of
        ``dpnc.config.PRESET_KNOBS``, and any of SOIL_KNOBS, which replace ``dem_soil``'s (a
        null leaves ``dem_soil``'s)."""
        levels = {
            **{knob: config["dem_soil"][knob] for knob in SOIL_KNOBS},
            **{knob: value for knob, value in knobs.items() if value is not None},
        }
        return cls(
            name=str(name),
            radius_scale=float(levels["radius_scale"]),
            shear_speed_m_s=float(levels["shear_speed_m_s"]),
            shear_distance_m=1e-3 * float(levels["shear_distance_mm"]),
            record_interval_m=1e-3 * float(levels["record_interval_mm"]),
            local_damping=float(levels["local_damping"]),
            shear_local_damping=float(levels["shear_local_damping"]),
            timestep_safety=float(levels["timestep_safety"]),
            shear_ramp_m=1e-3 * float(levels["shear_ramp_mm"]),
            residual_shear_speed_m_s=_optional_float(levels.get("residual_shear_speed_m_s")),
            residual_shear_from_m=_optional_float(
                None
                if levels.get("residual_shear_from_mm") is None
                else 1e-3 * float(levels["residual_shear_from_mm"])
            ),
            off_track_drag_time_s=None
            if knobs.get("off_track_drag_time_ms") is None
            else 1e-3 * float(knobs["off_track_drag_time_ms"]),
            monitor_interval_steps=int(levels["monitor_interval_steps"]),
            servo_stiffness_interval_steps=_optional_int(levels.get("servo_stiffness_interval_steps")),
        )


def scene_fidelity(config: Mapping[str, Any], fidelity: SceneFidelity | None) -> SceneFidelity:
    """A builder's fidelity: ``fidelity``, or by default the config's preset."""
    if fidelity is None:
        return SceneFidelity.from_preset(config)
    if not isinstance(fidelity, SceneFidelity):
        raise TypeError(
            f"a scene's fidelity is a SceneFidelity, not {fidelity!r} (a preset by name: "
            f"SceneFidelity.from_preset(config, {fidelity!r}))"
        )
    return fidelity


def dem_soil_parameters(config: Mapping[str, Any], fidelity: SceneFidelity) -> dict[str, float]:
    """The bonded-soil micro-parameters in SI, keyed as the scene templates name them, with the
    fidelity's numerical knobs."""
    soil = config["dem_soil"]
    return {
        "young_modulus_pa": 1e6 * float(soil["young_modulus_mpa"]),
        "stiffness_ratio": float(soil["stiffness_ratio"]),
        "contact_friction": float(soil["contact_friction"]),
        "consolidation_contact_friction": _optional_float(soil["consolidation_contact_friction"]),
        "bond_strength_pa": 1e3 * float(soil["bond_strength_kpa"]),
        "rolling_stiffness": float(soil["rolling_stiffness"]),
        "rolling_friction": float(soil["rolling_friction"]),
        "local_damping": fidelity.local_damping,
        "shear_local_damping": fidelity.shear_local_damping,
        "shear_ramp_m": fidelity.shear_ramp_m,
        "residual_shear_speed_m_s": fidelity.residual_shear_speed_m_s,
        "residual_shear_from_m": fidelity.residual_shear_from_m,
        "timestep_safety": fidelity.timestep_safety,
        "monitor_interval_steps": fidelity.monitor_interval_steps,
        "servo_stiffness_interval_steps": fidelity.servo_stiffness_interval_steps,
    }


def _optional_float(value: Any) -> float | None:
    return None if value is None else float(value)


def _optional_int(value: Any) -> int | None:
    return None if value is None else int(value)


def consolidation_friction(config: Mapping[str, Any]) -> float:
    """The contact friction the config's packings consolidate with: ``dem_soil.
    consolidation_contact_friction``, or (null) its ``contact_friction``."""
    soil = config["dem_soil"]
    configured = soil["consolidation_contact_friction"]
    return float(soil["contact_friction"] if configured is None else configured)


def particle_parameters(config: Mapping[str, Any], fidelity: SceneFidelity) -> dict[str, Any]:
    """The discs (the config's radii at the fidelity's scale, their density) and the soil."""
    shear = config["direct_shear"]
    return {
        "radius_min_m": 1e-3 * float(shear["radius_min_mm"]) * fidelity.radius_scale,
        "radius_max_m": 1e-3 * float(shear["radius_max_mm"]) * fidelity.radius_scale,
        "particle_density_kg_m3": float(shear["particle_density_kg_m3"]),
        **dem_soil_parameters(config, fidelity),
    }


def packing_seed_or_first(config: Mapping[str, Any], packing_seed: int | None) -> int:
    """A scene's packing seed: ``packing_seed``, or by default the first of
    ``direct_shear.packing_seeds`` (the studies with one packing: fidelity, convergence, track
    check)."""
    return int(config["direct_shear"]["packing_seeds"][0] if packing_seed is None else packing_seed)


def track_pitches_in_contact(config: Mapping[str, Any], ratio: float) -> int:
    """n, the shoes in contact of the track check at one lambda: the whole number of pitches
    whose length n b is nearest track_check.contact_length_mm (the model's contact L = n b)."""
    pitches, problem = track_pitches_and_problem(config, ratio)
    if problem:
        raise ConfigError(problem)
    return pitches


def track_steady_periods(config: Mapping[str, Any], ratio: float) -> int:
    """Periods the track check records after its start-up at one lambda: track_check.
    steady_periods, or, when that is a list, its entry at the lambda's place in
    track_check.lambdas."""
    check = config["track_check"]
    periods = check["steady_periods"]
    if not isinstance(periods, list):
        return int(periods)
    for index, checked in enumerate(check["lambdas"]):
        if same_ratio(ratio, checked):
            return int(periods[index])
    raise ConfigError(
        f"lambda {ratio:g} is not one of track_check.lambdas ({check['lambdas']!r}), "
        f"so config key 'track_check.steady_periods' has no entry for it"
    )


def _track_periods(config: Mapping[str, Any], ratio: float) -> int:
    return track_pitches_in_contact(config, ratio) + track_steady_periods(config, ratio)


def track_check_bed_length(config: Mapping[str, Any], ratio: float, slip: float) -> float:
    """m: the periodic bed of the track check at one lambda and slip
    (:func:`dpnc.scenes.geometry.track_bed_length_from_periods` of its periods)."""
    return track_bed_length_from_periods(config, ratio, slip, _track_periods(config, ratio))


def track_blade_positions(config: Mapping[str, Any], ratio: float, slip: float) -> list[float]:
    """m: x of every grouser of a track-check run, in the order they enter: the initial shoes
    front first (the rear one's plate starts margin_pitches pitches into the cell), then one
    per later period, (1 - i) b ahead of the one before (in the soil's frame the front advances
    b - i b per period)."""
    check = config["track_check"]
    spacing = grouser_geometry(config, ratio).spacing
    pitches = track_pitches_in_contact(config, ratio)
    front = (int(check["margin_pitches"]) + pitches) * spacing
    initial = [front - slot * spacing for slot in range(pitches)]
    later = [
        front + period * (1.0 - float(slip)) * spacing for period in range(1, _track_periods(config, ratio))
    ]
    return initial + later
