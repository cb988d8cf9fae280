"""The study configuration: validation against the schema, and the conversions to SI.

Every error names the config key and what it accepts, and all errors are reported at once,
before any job starts.  The config holds units in its key names (``sigma_kpa``, ``h_mm``);
the scenes' SI parameters are built in ``dpnc.scenes`` (docs/layers.md: the scene geometry this
validation checks sits below this module, the scene builders above it).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from dpnc.curves import RESIDUAL_FRACTION
from dpnc.scenes.estimates import estimated_shear_wall_time_s, scene_area_m2
from dpnc.scenes.geometry import (
    grouser_geometry,
    grouser_normal_stress,
    track_bed_length_from_periods,
    track_pitches_and_problem,
)

SCHEMA_PATH = Path(__file__).resolve().parent.parent / "workflow" / "schemas" / "config.schema.yaml"


class ConfigError(ValueError):
    """The configuration does not satisfy the schema; the message lists every problem."""


def load_schema(schema_path: Path | str = SCHEMA_PATH) -> dict:
    """The config schema (parsed once per path and process: 0.2 s of YAML; do not modify it)."""
    return _parsed_schema(str(Path(schema_path).resolve()))


@functools.lru_cache(maxsize=4)
def _parsed_schema(schema_path: str) -> dict:
    with open(schema_path) as stream:
        return yaml.safe_load(stream)


def _key_name(path) -> str:
    parts = []
    for part in path:
        if isinstance(part, int):
            parts.append(f"[{part}]")
        else:
            parts.append(("." if parts else "") + str(part))
    return "".join(parts) or "<top level>"


def _resolved(schema: Mapping[str, Any]) -> Mapping[str, Any]:
    """A schema node with its ``$ref`` (a path in the config schema, ``#/...``) followed."""
    while "$ref" in schema:
        node: Any = load_schema()
        for part in schema["$ref"].lstrip("#/").split("/"):
            node = node[part]
        schema = node
    return schema


def _accepted(schema: Mapping[str, Any]) -> str:
    """The accepted values of a schema node, in words (each alternative of a ``oneOf``: "null or
    number >= 0.0 and < 1.0")."""
    if "oneOf" in schema:
        alternatives = " or ".join(
            _accepted({key: value for key, value in _resolved(option).items() if key != "description"})
            for option in schema["oneOf"]
        )
        description = schema.get("description")
        return f"{alternatives}; {description}" if description else alternatives
    bounds = []
    if "minimum" in schema:
        bounds.append(f">= {schema['minimum']}")
    if "exclusiveMinimum" in schema:
        bounds.append(f"> {schema['exclusiveMinimum']}")
    if "maximum" in schema:
        bounds.append(f"<= {schema['maximum']}")
    if "exclusiveMaximum" in schema:
        bounds.append(f"< {schema['exclusiveMaximum']}")
    if "minItems" in schema:
        bounds.append(f"at least {schema['minItems']} item{'s' if schema['minItems'] != 1 else ''}")
    kind = schema.get("type", "value")
    if isinstance(kind, list):
        kind = " or ".join(kind)
    text = f"{kind} {' and '.join(bounds)}" if bounds else str(kind)
    if "enum" in schema:
        text = "one of " + ", ".join(repr(value) for value in schema["enum"])
    if "pattern" in schema:
        text = f"{text} matching {schema['pattern']}"
    description = schema.get("description")
    return f"{text}; {description}" if description else text


def _describe(error: jsonschema.ValidationError) -> str:
    key = _key_name(error.absolute_path)
    if error.validator == "oneOf" and error.instance is not None:
        # null or a list: a bad item of the list is named by its own key and range
        options = error.schema["oneOf"]
        deeper = [
            sub
            for sub in error.context or ()
            if _resolved(options[sub.schema_path[0]]).get("type") != "null"
            and len(sub.absolute_path) > len(error.absolute_path)
        ]
        if deeper:
            return _describe(jsonschema.exceptions.best_match(deeper))
    if error.validator == "required":
        missing = error.message.split("'")[1]
        child = error.schema.get("properties", {}).get(missing, {})
        return (
            f"missing config key '{_key_name([*error.absolute_path, missing])}' "
            f"(accepted: {_accepted(child)})"
        )
    if error.validator == "additionalProperties":
        known = sorted(error.schema.get("properties", {}))
        unknown = sorted(set(error.instance) - set(known))
        where = f" under '{key}'" if error.absolute_path else ""
        return (
            f"unknown config key{'s' if len(unknown) > 1 else ''} "
            f"{', '.join(repr(name) for name in unknown)}{where} "
            f"(accepted keys: {', '.join(known)})"
        )
    if "propertyNames" in error.schema_path:
        return (
            f"config key '{key}': the name {error.instance!r} is not accepted "
            f"(accepted: {_accepted(error.schema)})"
        )
    if error.validator in ("minItems", "maxItems", "uniqueItems", "minProperties"):
        return f"config key '{key}': {error.message} ({_accepted(error.schema)})"
    return f"config key '{key}': {error.instance!r} is not accepted (accepted: {_accepted(error.schema)})"


def section_problems(config: Mapping[str, Any], section: str) -> list[str]:
    """The schema's problems with one top-level ``section`` of a config that need not be whole
    (a tool that reads only that section); [] when it holds."""
    section_schema = {
        "type": "object",
        "required": [section],
        "properties": {section: load_schema()["properties"][section]},
    }
    return _schema_problems(config, section_schema)


def _schema_problems(config: Mapping[str, Any], schema: Mapping[str, Any]) -> list[str]:
    """``config``'s violations of ``schema``, described, in the order of their keys."""
    validator = jsonschema.Draft202012Validator(schema)
    return [
        _describe(error)
        for error in sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.absolute_path)))
    ]


def _non_finite_problems(value: Any, path: tuple = ()) -> list[str]:
    """NaN and +-inf anywhere in ``value``, by key (JSON Schema's bounds let NaN through)."""
    if isinstance(value, Mapping):
        return [
            problem for key, item in value.items() for problem in _non_finite_problems(item, (*path, key))
        ]
    if isinstance(value, (list, tuple)):
        return [
            problem
            for index, item in enumerate(value)
            for problem in _non_finite_problems(item, (*path, index))
        ]
    if isinstance(value, float) and not math.isfinite(value):
        return [f"config key '{_key_name(path)}': {value!r} is not accepted (accepted: a finite number)"]
    return []


# Config lists whose values name files and wildcards (format_wildcard): no two may name the same.
WILDCARD_LISTS = (
    ("direct_shear", "normal_stresses_kpa"),
    ("grouser", "lambdas"),
    ("track_check", "lambdas"),
    ("track_check", "slips"),
    ("influence_range", "snapshot_displacements_mm"),
    ("convergence", "direct_shear_normal_stresses_kpa"),
    ("convergence", "grouser_lambdas"),
    ("convergence", "shear_speeds_m_s"),
    ("convergence", "damping_ladder"),
)


NORMAL_STRESS_RANGE_KPA = (0.1, 1000.0)  # the schema's range of every normal stress

# Single values that become part of file names (the fidelity and convergence studies name a run
# by its knobs): each needs a file name at all.
WILDCARD_SCALARS = (
    ("dem_soil", "local_damping"),
    ("dem_soil", "timestep_safety"),
    ("convergence", "shear_ramp_mm"),
    ("convergence", "shear_local_damping"),
    ("convergence", "damping_ladder_speed_m_s"),
)
# A fidelity preset's knobs (every one of them names the fidelity study's runs, too).
PRESET_KNOBS = ("radius_scale", "shear_speed_m_s", "shear_distance_mm", "record_interval_mm")
# The shear knobs of dem_soil that a preset may set for itself (absent or null: dem_soil's); where
# set, they name the fidelity study's runs of that preset too.
PRESET_SHEAR_KNOBS = (
    "shear_local_damping",
    "shear_ramp_mm",
    "residual_shear_speed_m_s",
    "residual_shear_from_mm",
)
# The cost levers of dem_soil that a preset may set for itself (absent or null: dem_soil's;
# docs/convergence.md, "Cost levers"); where set, they name the fidelity study's runs too.
PRESET_LEVER_KNOBS = ("timestep_safety", "monitor_interval_steps", "servo_stiffness_interval_steps")


def _file_name_problem(key: str, value: Any) -> str | None:
    try:
        format_wildcard(value)
    except ValueError as error:
        return (
            f"config key '{key}': {error} (accepted: a value that 6 significant digits write "
            f"without an exponent, 1e-4 to 1e6, or 0)"
        )
    return None


def _wildcard_problems(config: Mapping[str, Any]) -> list[str]:
    """Each value of a WILDCARD_LISTS list has a file name of its own, and one at all; so has
    every WILDCARD_SCALARS value and every preset's knob."""
    scalars = [(f"{section}.{name}", config[section][name]) for section, name in WILDCARD_SCALARS]
    scalars += [
        (f"fidelity_presets.{preset}.{knob}", levels[knob])
        for preset, levels in config["fidelity_presets"].items()
        for knob in (*PRESET_KNOBS, *PRESET_SHEAR_KNOBS, *PRESET_LEVER_KNOBS)
        if levels.get(knob) is not None
    ]
    scalars += [
        (f"fidelity_study.ladders.{knob}[{index}]", value)
        for knob, values in config["fidelity_study"]["ladders"].items()
        if knob != "precision"
        for index, value in enumerate(values)
    ]
    problems = [problem for key, value in scalars if (problem := _file_name_problem(key, value))]
    for section, name in WILDCARD_LISTS:
        seen: dict[str, tuple[int, Any]] = {}
        for index, value in enumerate(config[section][name]):
            key = f"{section}.{name}[{index}]"
            if value is None:  # a value the config resolves (the grouser scenes' normal stress)
                continue
            if (problem := _file_name_problem(key, value)) is not None:
                problems.append(problem)
                continue
            text = format_wildcard(value)
            if text in seen:
                other, other_value = seen[text]
                problems.append(
                    f"config key '{key}': {value!r} and {section}.{name}[{other}] = "
                    f"{other_value!r} are both written {text!r} in file names, so one "
                    f"case would be dropped (accepted: values that differ in their "
                    f"first 6 significant digits)"
                )
            else:
                seen[text] = (index, value)
    return problems


def config_problems(config: Mapping[str, Any], schema: Mapping[str, Any] | None = None) -> list[str]:
    """Every problem of ``config``: non-finite numbers and schema violations, then the checks
    across keys (:func:`_cross_key_problems`)."""
    schema = load_schema() if schema is None else schema
    non_finite = _non_finite_problems(config)
    named = tuple(problem.split(":")[0] + ":" for problem in non_finite)  # "config key '...':"
    problems = non_finite + [
        problem for problem in _schema_problems(config, schema) if not problem.startswith(named)
    ]
    if problems:
        return problems
    return _cross_key_problems(config, schema)


def _cross_key_problems(
    config: Mapping[str, Any], schema: Mapping[str, Any], search_corners: bool = True
) -> list[str]:
    """The checks across the keys of a config that passed the schema; with ``search_corners``,
    also those of the study run with the calibration's searched parameters at the corners of
    their bounds (:func:`_search_corner_problems`)."""
    problems = _wildcard_problems(config)
    presets = config["fidelity_presets"]
    if config["fidelity"] not in presets:
        problems.append(
            f"config key 'fidelity': {config['fidelity']!r} is not a preset "
            f"(accepted: one of {', '.join(sorted(presets))}, the keys of fidelity_presets)"
        )
    shear = config["direct_shear"]
    if shear["radius_min_mm"] > shear["radius_max_mm"]:
        problems.append(
            f"config key 'direct_shear.radius_min_mm': {shear['radius_min_mm']!r} "
            f"is above radius_max_mm = {shear['radius_max_mm']!r} "
            f"(accepted: 0 < radius_min_mm <= radius_max_mm)"
        )
    grouser = config["grouser"]
    if grouser["bed_depth_mm"] <= grouser["model_height_mm"]:
        problems.append(
            f"config key 'grouser.bed_depth_mm': {grouser['bed_depth_mm']!r} is not "
            f"deeper than model_height_mm = {grouser['model_height_mm']!r} (accepted: "
            f"bed_depth_mm > model_height_mm, so the grousers stay in the bed)"
        )
    for index, ratio in enumerate(grouser["lambdas"]):
        problems += _grouser_ratio_problems(f"grouser.lambdas[{index}]", ratio, grouser)
    study = config["fidelity_study"]
    problems += _grouser_ratio_problems("fidelity_study.grouser_lambda", study["grouser_lambda"], grouser)
    for key, name in [
        ("base_preset", study["base_preset"]),
        *((f"presets[{index}]", name) for index, name in enumerate(study["presets"])),
    ]:
        if name not in presets:
            problems.append(
                f"config key 'fidelity_study.{key}': {name!r} is not a preset "
                f"(accepted: one of {', '.join(sorted(presets))}, the keys of fidelity_presets)"
            )
    problems += _calibrate_problems(config, schema)
    if search_corners and not problems:
        problems += _search_corner_problems(config, schema)
    problems += _convergence_problems(config)
    problems += _scale_transfer_problems(config)
    problems += _track_check_timeout_problems(config)
    problems += _track_check_free_surface_problems(config)
    problems += _operating_strength_problems(config)
    check = config["track_check"]
    if isinstance(check["steady_periods"], list) and len(check["steady_periods"]) != len(check["lambdas"]):
        problems.append(
            f"config key 'track_check.steady_periods': {check['steady_periods']!r} has "
            f"{len(check['steady_periods'])} entries for {len(check['lambdas'])} lambdas "
            f"(accepted: one integer for every lambda, or one entry per lambda of "
            f"track_check.lambdas = {check['lambdas']!r}, in their order)"
        )
    for index, ratio in enumerate(check["lambdas"]):
        if not any(same_ratio(ratio, swept) for swept in grouser["lambdas"]):
            problems.append(
                f"config key 'track_check.lambdas[{index}]': {ratio!r} is not one of "
                f"grouser.lambdas (accepted: a lambda of the grouser sweep, whose fitted "
                f"law the check compares; add {ratio!r} to grouser.lambdas)"
            )
        elif (problem := track_pitches_and_problem(config, ratio)[1]) is not None:
            problems.append(problem)
    for name, preset in sorted(presets.items()):
        ramp = preset_shear_knob(config, name, "shear_ramp_mm")
        if ramp > 0 and ramp >= preset["shear_distance_mm"]:
            key = (
                "dem_soil.shear_ramp_mm"
                if preset.get("shear_ramp_mm") is None
                else f"fidelity_presets.{name}.shear_ramp_mm"
            )
            problems.append(
                f"config key '{key}': {ramp!r} is not shorter than "
                f"fidelity_presets.{name}.shear_distance_mm = {preset['shear_distance_mm']!r} "
                f"(accepted: a ramp shorter than every preset's shear distance it applies to)"
            )
    problems += _residual_speed_problems(config)
    vehicle = config["vehicle"]
    if vehicle["displaced_mass_t"] < vehicle["mass_t"] and config["grouser"]["normal_stress_kpa"] is None:
        pressure_kpa = 1e-3 * grouser_normal_stress(config)
        if not NORMAL_STRESS_RANGE_KPA[0] <= pressure_kpa <= NORMAL_STRESS_RANGE_KPA[1]:
            problems.append(
                f"config key 'vehicle': its mean ground pressure {pressure_kpa:.6g} kPa (the "
                f"grouser scenes' normal stress, from mass_t, displaced_mass_t, "
                f"track_length_m, track_width_m and track_count) is outside "
                f"[{NORMAL_STRESS_RANGE_KPA[0]:g}, {NORMAL_STRESS_RANGE_KPA[1]:g}] kPa (accepted: "
                f"a vehicle whose pressure a DEM scene can hold, or grouser.normal_stress_kpa set)"
            )
    if vehicle["displaced_mass_t"] >= vehicle["mass_t"]:
        problems.append(
            f"config key 'vehicle.displaced_mass_t': {vehicle['displaced_mass_t']!r} "
            f"is not below mass_t = {vehicle['mass_t']!r} (accepted: 0 < "
            f"displaced_mass_t < mass_t, so that the vehicle rests on the seabed)"
        )
    return problems


def _calibrate_problems(config: Mapping[str, Any], schema: Mapping[str, Any]) -> list[str]:
    """The searched bounds are ordered and inside the dem_soil key's own range; the fidelities
    are presets."""
    problems = []
    settings, presets = config["calibrate"], config["fidelity_presets"]
    soil_schema = schema["properties"]["dem_soil"]["properties"]
    for name, (lower, upper) in settings["parameters"].items():
        key = f"calibrate.parameters.{name}"
        if not lower < upper:
            problems.append(
                f"config key '{key}': [{lower!r}, {upper!r}] is not an interval "
                f"(accepted: [lower, upper] with lower < upper)"
            )
        validator = jsonschema.Draft202012Validator(soil_schema[name])
        for bound in (lower, upper):
            if not validator.is_valid(bound):
                problems.append(
                    f"config key '{key}': bound {bound!r} is outside dem_soil.{name}'s "
                    f"range (accepted: {_accepted(soil_schema[name])})"
                )
    for key in ("explore_fidelity", "confirm_fidelity"):
        name = settings[key]
        if name is not None and name not in presets:
            problems.append(
                f"config key 'calibrate.{key}': {name!r} is not a preset "
                f"(accepted: one of {', '.join(sorted(presets))}"
                f"{', or null' if key == 'confirm_fidelity' else ''})"
            )
    if settings["confirm_candidates"] > settings["confirm_trials"]:
        problems.append(
            f"config key 'calibrate.confirm_trials': {settings['confirm_trials']!r} is below "
            f"confirm_candidates = {settings['confirm_candidates']!r} (accepted: "
            f"confirm_trials >= confirm_candidates)"
        )
    return problems


def _search_corner_problems(config: Mapping[str, Any], schema: Mapping[str, Any]) -> list[str]:
    """A calibrated set goes into the study (``calibrate.use_calibrated``), so every set the
    search may try must leave the study runnable: a stiffer soil, for one, takes smaller time
    steps, and a track-check job or the scale transfer's largest scene can outgrow
    ``dem_run.timeout_min``. Checked at each corner of the searched bounds (the time estimates
    grow monotonically with each parameter), before a trial runs rather than when the search
    reaches that corner."""
    bounds = config["calibrate"]["parameters"]
    names = list(bounds)
    failing = []
    for corner in itertools.product((0, 1), repeat=len(names)):
        values = {name: float(bounds[name][side]) for name, side in zip(names, corner)}
        # the bounds passed the schema (_calibrate_problems), so the corner needs only the
        # checks across keys
        cornered = {**config, "dem_soil": {**config["dem_soil"], **values}}
        found = _cross_key_problems(cornered, schema, search_corners=False)
        if found:
            failing.append((values, found[0]))
    if not failing:
        return []
    values, problem = failing[0]
    at = ", ".join(f"{name} = {value:g}" for name, value in values.items())
    return [
        f"config key 'calibrate.parameters': the search may try {at} ({len(failing)} of the "
        f"{2 ** len(names)} corners of its bounds fail), and the study with that set is refused: "
        f"{problem} (accepted: bounds within which the study stays runnable; narrow "
        f"calibrate.parameters or change the key named)"
    ]


def _convergence_problems(config: Mapping[str, Any]) -> list[str]:
    """The base preset exists and its shear outlasts the ramp; the ladders go coarse to fine;
    the lambdas give beds that hold them."""
    problems = []
    study, presets = config["convergence"], config["fidelity_presets"]
    base = study["base_preset"]
    if base not in presets:
        problems.append(
            f"config key 'convergence.base_preset': {base!r} is not a preset "
            f"(accepted: one of {', '.join(sorted(presets))}, the keys of fidelity_presets)"
        )
    elif study["shear_ramp_mm"] >= presets[base]["shear_distance_mm"]:
        problems.append(
            f"config key 'convergence.shear_ramp_mm': {study['shear_ramp_mm']!r} is not "
            f"shorter than fidelity_presets.{base}.shear_distance_mm = "
            f"{presets[base]['shear_distance_mm']!r} (accepted: 0 <= shear_ramp_mm < the "
            f"base preset's shear distance)"
        )
    for key, order in (("shear_speeds_m_s", "fastest first"), ("damping_ladder", "most damped first")):
        values = study[key]
        if any(later >= earlier for earlier, later in zip(values, values[1:])):
            problems.append(
                f"config key 'convergence.{key}': {values!r} is not in falling order "
                f"(accepted: {order}, each below the one before)"
            )
    grouser = config["grouser"]
    for index, ratio in enumerate(study["grouser_lambdas"]):
        problems += _grouser_ratio_problems(f"convergence.grouser_lambdas[{index}]", ratio, grouser)
    for target_key, cases_key in (
        ("target_direct_shear_normal_stresses_kpa", "direct_shear_normal_stresses_kpa"),
        ("target_grouser_lambdas", "grouser_lambdas"),
        ("past_target_direct_shear_normal_stresses_kpa", "target_direct_shear_normal_stresses_kpa"),
        ("past_target_grouser_lambdas", "target_grouser_lambdas"),
    ):
        for index, value in enumerate(study[target_key]):
            if value not in study[cases_key]:
                what = "a target case" if cases_key.startswith("target") else "a case"
                problems.append(
                    f"config key 'convergence.{target_key}[{index}]': {value!r} is not {what} "
                    f"(accepted: one of convergence.{cases_key} = {study[cases_key]!r})"
                )
    for index, seed in enumerate(study["extra_packing_seeds"]):
        if seed in study["packing_seeds"]:
            problems.append(
                f"config key 'convergence.extra_packing_seeds[{index}]': {seed!r} is one of "
                f"convergence.packing_seeds = {study['packing_seeds']!r} (accepted: a seed that "
                f"every rung does not run on already)"
            )
    if bool(study["extra_packing_seeds"]) != (study["extra_seeds_from_speed_m_s"] is not None):
        given, other = (
            ("extra_packing_seeds", "extra_seeds_from_speed_m_s")
            if study["extra_packing_seeds"]
            else ("extra_seeds_from_speed_m_s", "extra_packing_seeds")
        )
        problems.append(
            f"config key 'convergence.{other}': {study[other]!r} while convergence.{given} = "
            f"{study[given]!r} (accepted: both set, the extra seeds and the speed at and below which "
            f"they run, or [] and null)"
        )
    if base in presets and not problems:
        preset = presets[base]
        areas = [scene_area_m2(config, "direct_shear")] * bool(study["direct_shear_normal_stresses_kpa"]) + [
            scene_area_m2(config, "grouser_shear")
        ] * bool(study["grouser_lambdas"])
        timeout_s = 60.0 * config["dem_run"]["timeout_min"]
        for key, speeds in (
            ("shear_speeds_m_s", study["shear_speeds_m_s"]),
            ("damping_ladder_speed_m_s", [study["damping_ladder_speed_m_s"]]),
        ):
            for index, speed in enumerate(speeds):
                needed = max(
                    (
                        estimated_shear_wall_time_s(
                            config,
                            preset["radius_scale"],
                            preset["shear_distance_mm"],
                            study["shear_ramp_mm"],
                            speed,
                            area,
                        )
                        for area in areas
                    ),
                    default=0.0,
                )
                if needed > timeout_s:
                    name = f"{key}[{index}]" if key == "shear_speeds_m_s" else key
                    problems.append(
                        f"config key 'convergence.{name}': {speed!r} m/s needs about "
                        f"{needed / 60:.0f} min of shear, beyond dem_run.timeout_min = "
                        f"{config['dem_run']['timeout_min']!r} (accepted: a speed whose "
                        f"run fits the timeout; raise dem_run.timeout_min or shorten "
                        f"fidelity_presets.{base}.shear_distance_mm)"
                    )
    return problems


def _residual_speed_problems(config: Mapping[str, Any]) -> list[str]:
    """A residual speed and where it starts go together (dem_soil's, or a preset's own), and for
    every preset the change starts after the start's ramp and ends before the residual window
    (the last RESIDUAL_FRACTION of the shear), over a ramp above 0 (a change at once sends the
    stress wave the ramp avoids)."""
    pair = ("residual_shear_speed_m_s", "residual_shear_from_mm")
    problems = []
    sections = [("dem_soil", config["dem_soil"])]
    sections += [
        (f"fidelity_presets.{name}", preset) for name, preset in sorted(config["fidelity_presets"].items())
    ]
    for section, knobs in sections:
        speed, start = (knobs.get(knob) for knob in pair)
        if (speed is None) != (start is None):
            null, other = pair[::-1] if start is None else pair
            problems.append(
                f"config key '{section}.{null}': null while {section}.{other} = {knobs[other]!r} "
                f"(accepted: both null, or both set: the residual speed, m/s, and the shear, mm, "
                f"from which the boundary changes to it)"
            )
    if problems:
        return problems
    for name, preset in sorted(config["fidelity_presets"].items()):
        speed, start = (preset_shear_knob(config, name, knob) for knob in pair)
        if speed is None:
            continue
        key = "dem_soil" if preset.get(pair[0]) is None else f"fidelity_presets.{name}"
        ramp = preset_shear_knob(config, name, "shear_ramp_mm")
        window = (1.0 - RESIDUAL_FRACTION) * preset["shear_distance_mm"]
        if ramp <= 0:
            problems.append(
                f"config key '{key}.residual_shear_speed_m_s': {speed!r} needs a ramp to change "
                f"speed over, and fidelity_presets.{name} shears with shear_ramp_mm = {ramp!r} "
                f"(accepted: a residual speed with a shear_ramp_mm above 0 for every preset it "
                f"applies to, or null)"
            )
        elif not ramp <= start <= window - ramp:
            problems.append(
                f"config key '{key}.residual_shear_from_mm': {start!r} is outside "
                f"[{ramp:g}, {window - ramp:g}] for fidelity_presets.{name} (accepted: from the end "
                f"of the start's ramp, shear_ramp_mm = {ramp:g}, to where the change, another "
                f"{ramp:g} mm, ends at the residual window, the last {RESIDUAL_FRACTION:.0%} of its "
                f"shear_distance_mm = {preset['shear_distance_mm']!r})"
            )
    return problems


def same_ratio(ratio: float, other: float) -> bool:
    """Two lambdas of the config are the same one (as written, up to float rounding)."""
    return math.isclose(float(ratio), float(other), rel_tol=0, abs_tol=1e-9)


def preset_shear_knob(config: Mapping[str, Any], preset: str, knob: str) -> Any:
    """A preset's ``shear_local_damping``, ``shear_ramp_mm`` or residual speed knob: its own, or
    (absent or null) ``dem_soil``'s."""
    value = config["fidelity_presets"].get(preset, {}).get(knob)
    return config["dem_soil"][knob] if value is None else value


def study_shear_knobs(config: Mapping[str, Any], section: str) -> dict[str, Any]:
    """The fidelity of a study section with ``fidelity``, ``shear_speed_m_s``,
    ``shear_local_damping`` and ``shear_ramp_mm`` keys, and perhaps ``record_interval_mm`` (the
    scale transfer, the operating strength): its preset's name and knobs (null: the study's
    fidelity), the record interval and shear speed (null or absent: the preset's), damping and
    ramp (null: the preset's, where it sets them, else dem_soil's)."""
    study = config[section]
    name = config["fidelity"] if study["fidelity"] is None else study["fidelity"]
    preset = config["fidelity_presets"].get(name, {})

    def knob(key: str, default: Any) -> Any:
        """The section's key, or ``default`` where it is null or the section has no such key."""
        return default if study.get(key) is None else study[key]

    return {
        "preset": name,
        "radius_scale": preset.get("radius_scale"),
        "shear_distance_mm": preset.get("shear_distance_mm"),
        "record_interval_mm": knob("record_interval_mm", preset.get("record_interval_mm")),
        "shear_speed_m_s": knob("shear_speed_m_s", preset.get("shear_speed_m_s")),
        "shear_local_damping": knob(
            "shear_local_damping", preset_shear_knob(config, name, "shear_local_damping")
        ),
        "shear_ramp_mm": knob("shear_ramp_mm", preset_shear_knob(config, name, "shear_ramp_mm")),
    }


def _study_shear_problems(
    config: Mapping[str, Any], section: str, largest: Mapping[str, tuple[float, float]]
) -> list[str]:
    """A study section's preset exists, its ramp is shorter than the preset's shear distance,
    and its largest scenes shear within the timeout: ``largest`` maps a key of the section to
    (packed area m2, length scale) of the scene it makes largest."""
    knobs, presets = study_shear_knobs(config, section), config["fidelity_presets"]
    if knobs["preset"] not in presets:
        return [
            f"config key '{section}.fidelity': {knobs['preset']!r} is not a preset (accepted: null, "
            f"the study's fidelity, or one of {', '.join(sorted(presets))}, the keys of fidelity_presets)"
        ]
    problems = []
    if knobs["shear_ramp_mm"] >= knobs["shear_distance_mm"]:
        problems.append(
            f"config key '{section}.shear_ramp_mm': {knobs['shear_ramp_mm']!r} is not shorter than "
            f"fidelity_presets.{knobs['preset']}.shear_distance_mm = {knobs['shear_distance_mm']!r} "
            f"(accepted: a ramp shorter than the shear distance)"
        )
    timeout_min = config["dem_run"]["timeout_min"]
    for key, (area, size) in largest.items():
        needed = estimated_shear_wall_time_s(
            config,
            knobs["radius_scale"],
            knobs["shear_distance_mm"] * size,
            knobs["shear_ramp_mm"] * size,
            knobs["shear_speed_m_s"],
            area,
        )
        if needed > 60.0 * timeout_min:
            problems.append(
                f"config key '{section}.{key}': its largest scene needs about {needed / 60:.0f} min "
                f"of shear at fidelity {knobs['preset']!r}, beyond dem_run.timeout_min = "
                f"{timeout_min!r} (accepted: a scene whose run fits the timeout; make it smaller "
                f"or faster, or raise dem_run.timeout_min)"
            )
    return problems


def _track_job_wall_time_s(
    config: Mapping[str, Any], preset: Mapping[str, Any], period_slide_mm: float, bed_m2: float, periods: int
) -> float:
    """The estimated wall time of a track-check job of ``periods`` periods of ``period_slide_mm``
    of slide, after a ramp of one period (half its slide at full speed), on a bed of ``bed_m2``."""
    slide_mm = periods * period_slide_mm
    return estimated_shear_wall_time_s(
        config, preset["radius_scale"], slide_mm, 0.5 * period_slide_mm, preset["shear_speed_m_s"], bed_m2
    )


# The least local damping while sliding that kept the track check's free surface without the drag
# off the track (the smoke case at 0.025 m/s: 0 and 0.02 failed by escaped_particles, 0.05
# passed; docs/track-check.md, "Undamped at quasi_static")
TRACK_CHECK_LEAST_DAMPING = 0.05


def _track_check_free_surface_problems(config: Mapping[str, Any]) -> list[str]:
    """A track check that slides with less damping than TRACK_CHECK_LEAST_DAMPING has the drag
    off the track (track_check.off_track_drag_time_ms, or its preset's own): without it discs
    leave the free surface and the run fails by escaped_particles, hours in."""
    name = config["fidelity"]
    preset = config["fidelity_presets"].get(name)
    if preset is None:
        return []  # refused with its own message
    damping = preset_shear_knob(config, name, "shear_local_damping")
    drag = preset.get("off_track_drag_time_ms")
    drag = config["track_check"]["off_track_drag_time_ms"] if drag is None else drag
    if damping >= TRACK_CHECK_LEAST_DAMPING or drag is not None:
        return []
    return [
        f"config key 'track_check.off_track_drag_time_ms': null while fidelity {name!r} slides the "
        f"track check with a local damping of {damping:g} (accepted: a relaxation time in ms, 1 "
        f"is tested, or fidelity_presets.{name}.off_track_drag_time_ms, or a shear damping of "
        f"{TRACK_CHECK_LEAST_DAMPING:g} or more): undamped, discs leave its free surface and the "
        f"run fails by escaped_particles"
    ]


def _track_check_timeout_problems(config: Mapping[str, Any]) -> list[str]:
    """Each job of a track-check case slides within dem_run.timeout_min at the study's
    fidelity: its periods (all of the run's, the start-up's and the steady ones, or
    track_check.periods_per_job) of i b of slide at the preset's speed, after a ramp of one
    period (half its slide at full speed), on the run's whole bed (the estimate is a little
    above dpnc.cost's measured-based one: 1.13 times it at quasi_static's discs)."""
    name, check = config["fidelity"], config["track_check"]
    preset = config["fidelity_presets"].get(name)
    periods_list = check["steady_periods"]
    if preset is None or (isinstance(periods_list, list) and len(periods_list) != len(check["lambdas"])):
        return []  # refused with its own message
    depth = 1e-3 * float(config["grouser"]["bed_depth_mm"])
    timeout_min = config["dem_run"]["timeout_min"]
    problems = []
    for index, ratio in enumerate(check["lambdas"]):
        pitches, problem = track_pitches_and_problem(config, ratio)
        if problem is not None or not any(same_ratio(ratio, swept) for swept in config["grouser"]["lambdas"]):
            continue
        periods = pitches + int(periods_list[index] if isinstance(periods_list, list) else periods_list)
        job_periods = min(periods, check["periods_per_job"] or periods)
        job = (
            f"{job_periods} of its {periods} periods a job" if job_periods < periods else f"{periods} periods"
        )
        spacing = grouser_geometry(config, ratio).spacing
        for slip in check["slips"]:
            bed_m2 = track_bed_length_from_periods(config, ratio, slip, periods) * depth
            period_slide_mm = 1e3 * float(slip) * spacing
            job_wall_time_s = functools.partial(
                _track_job_wall_time_s, config, preset, period_slide_mm, bed_m2
            )
            needed = job_wall_time_s(job_periods)
            if needed <= 60.0 * timeout_min:
                continue
            fitting = [n for n in range(1, job_periods) if job_wall_time_s(n) <= 60.0 * timeout_min]
            split = (
                f"track_check.periods_per_job {max(fitting)} or fewer"
                if fitting
                else "no track_check.periods_per_job short enough (one period is too long)"
            )
            problems.append(
                f"config key 'fidelity_presets.{name}.shear_speed_m_s': {preset['shear_speed_m_s']!r} "
                f"m/s (fidelity {name!r}) makes the track check at lambda {ratio:g}, slip {slip:g} "
                f"need about {needed / 60:.0f} min a job ({job}, "
                f"{job_periods * period_slide_mm:.0f} mm of slide), beyond "
                f"dem_run.timeout_min = {timeout_min!r} (accepted: a track-check job that slides "
                f"within the timeout: {split}, a longer dem_run.timeout_min, or fewer "
                f"track_check.steady_periods or track_check.slips)"
            )
    return problems


def _scale_transfer_problems(config: Mapping[str, Any]) -> list[str]:
    """The scale transfer's fidelity (:func:`_study_shear_problems`: its largest scene, every
    length times the largest scale, and the deeper bed) and its lambda, which the bed must hold."""
    study, grouser = config["scale_transfer"], config["grouser"]
    scale, first = max(study["grouser_scales"]), study["grouser_scales"][0]
    bed = scene_area_m2(config, "grouser_shear")
    largest = {
        "grouser_scales": (bed * scale**2, scale),
        "deep_bed_factor": (bed * first**2 * study["deep_bed_factor"], first),
    }
    return _study_shear_problems(config, "scale_transfer", largest) + _grouser_ratio_problems(
        "scale_transfer.grouser_lambda", study["grouser_lambda"], grouser
    )


def _operating_strength_problems(config: Mapping[str, Any]) -> list[str]:
    """The operating strength's fidelity (:func:`_study_shear_problems`, the direct-shear box)."""
    box = scene_area_m2(config, "direct_shear")
    return _study_shear_problems(config, "operating_strength", {"normal_stresses_kpa": (box, 1.0)})


def _grouser_ratio_problems(key: str, ratio: float, grouser: Mapping[str, Any]) -> list[str]:
    """A lambda must give a pitch that the periodic bed holds twice and that is wider than a
    grouser."""
    problems = []
    spacing = grouser["model_height_mm"] / ratio
    if grouser["bed_length_mm"] / spacing < 1.5:
        problems.append(
            f"config key '{key}': {ratio!r} gives a pitch of "
            f"{spacing:.3g} mm, too long for bed_length_mm = "
            f"{grouser['bed_length_mm']!r} (accepted: model_height_mm / lambda "
            f"<= bed_length_mm / 1.5, so the bed holds two pitches; lengthen the "
            f"bed or raise lambda)"
        )
    if spacing <= grouser["grouser_thickness_mm"]:
        problems.append(
            f"config key '{key}': {ratio!r} gives a pitch of "
            f"{spacing:.3g} mm, no wider than grouser_thickness_mm = "
            f"{grouser['grouser_thickness_mm']!r} (accepted: lambda < "
            f"model_height_mm / grouser_thickness_mm)"
        )
    return problems


def validate_config(config: Mapping[str, Any], schema: Mapping[str, Any] | None = None) -> None:
    """Raise :class:`ConfigError` listing every problem of ``config``; return quietly if none."""
    problems = config_problems(config, schema)
    if problems:
        raise ConfigError("invalid configuration:\n  - " + "\n  - ".join(problems))


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a key written twice in one mapping (plain YAML keeps the
    last one silently)."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    "while reading a mapping",
                    node.start_mark,
                    f"found the key {key!r} a second time (first on line {seen[key] + 1})",
                    key_node.start_mark,
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


def read_config_file(path: Path | str) -> Any:
    """The YAML of a config file, unvalidated; a syntax error or a duplicate key is a
    :class:`ConfigError` naming the file and the line."""
    try:
        with open(path) as stream:
            return yaml.load(stream, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f", line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error)
        raise ConfigError(f"{path}{where}: {problem}") from None


def load_config(path: Path | str) -> dict:
    """Read and validate a YAML config file."""
    config = read_config_file(path)
    if not isinstance(config, dict):
        raise ConfigError(f"{path}: the configuration must be a mapping of keys to values")
    validate_config(config)
    return config


def format_wildcard(value: float) -> str:
    """A number as it appears in file names: ``25`` not ``25.0``, ``0.3`` not ``0.30000000000000004``."""
    text = f"{float(value):.6g}"
    if "e" in text or not math.isfinite(float(value)):
        raise ValueError(f"{value!r} is too large or too small for a file name")
    return text


def soil_strength(soil: Mapping[str, Any]) -> tuple[float, float]:
    """The target soil's Mohr-Coulomb strength from a config's ``soil`` section: cohesion c in Pa
    and friction angle phi in rad."""
    return 1e3 * float(soil["cohesion_kpa"]), math.radians(float(soil["friction_angle_deg"]))
