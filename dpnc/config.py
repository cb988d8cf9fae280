"""The study configuration: validation against the schema, and the records the scenes need.

Every error names the config key and what it accepts, and all errors are reported at once,
before any job starts.  The config holds units in its key names (``sigma_kpa``, ``h_mm``);
the functions here convert to SI for the scenes.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema
import yaml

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


def _accepted(schema: Mapping[str, Any]) -> str:
    """The accepted values of a schema node, in words."""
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
PRESET_WILDCARDS = ("radius_scale", "shear_speed_m_s", "shear_distance_mm", "record_interval_mm")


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
        for knob in PRESET_WILDCARDS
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
    across keys."""
    schema = load_schema() if schema is None else schema
    non_finite = _non_finite_problems(config)
    named = tuple(problem.split(":")[0] + ":" for problem in non_finite)  # "config key '...':"
    problems = non_finite + [
        problem for problem in _schema_problems(config, schema) if not problem.startswith(named)
    ]
    if problems:
        return problems
    problems += _wildcard_problems(config)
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
    problems += _convergence_problems(config)
    check = config["track_check"]
    if isinstance(check["steady_periods"], list) and len(check["steady_periods"]) != len(check["lambdas"]):
        problems.append(
            f"config key 'track_check.steady_periods': {check['steady_periods']!r} has "
            f"{len(check['steady_periods'])} entries for {len(check['lambdas'])} lambdas "
            f"(accepted: one integer for every lambda, or one entry per lambda of "
            f"track_check.lambdas = {check['lambdas']!r}, in their order)"
        )
    for index, ratio in enumerate(check["lambdas"]):
        if not any(_same_ratio(ratio, swept) for swept in grouser["lambdas"]):
            problems.append(
                f"config key 'track_check.lambdas[{index}]': {ratio!r} is not one of "
                f"grouser.lambdas (accepted: a lambda of the grouser sweep, whose fitted "
                f"law the check compares; add {ratio!r} to grouser.lambdas)"
            )
        elif (problem := _track_pitches(config, ratio)[1]) is not None:
            problems.append(problem)
    ramp = config["dem_soil"]["shear_ramp_mm"]
    for name, preset in sorted(presets.items()):
        if ramp > 0 and ramp >= preset["shear_distance_mm"]:
            problems.append(
                f"config key 'dem_soil.shear_ramp_mm': {ramp!r} is not shorter than "
                f"fidelity_presets.{name}.shear_distance_mm = {preset['shear_distance_mm']!r} "
                f"(accepted: a ramp shorter than every preset's shear distance)"
            )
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


# The shear's cost before it runs (a bound for the timeout check): YADE's stiffness time stepper
# took 0.22 of the single-disc estimate sqrt(m / kn) times the safety factor, and one core moved
# 3.6e5 to 6.7e5 particle-steps a second (draft direct shear at 3.6 and 100 kPa, the other core
# busy; validation/convergence, 2026-12-17).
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
    # the constant-acceleration ramp takes as long as twice its length at full speed
    duration = 1e-3 * (shear_distance_mm + shear_ramp_mm) / shear_speed_m_s
    return duration / timestep * estimated_particles(radius_min, radius_max, area_m2) / PARTICLE_STEPS_PER_S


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
    ):
        for index, value in enumerate(study[target_key]):
            if value not in study[cases_key]:
                problems.append(
                    f"config key 'convergence.{target_key}[{index}]': {value!r} is not a case "
                    f"(accepted: one of convergence.{cases_key} = {study[cases_key]!r})"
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


def _same_ratio(ratio: float, other: float) -> bool:
    """Two lambdas of the config are the same one (as written, up to float rounding)."""
    return math.isclose(float(ratio), float(other), rel_tol=0, abs_tol=1e-9)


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


@dataclass(frozen=True)
class FidelityPreset:
    """A speed-accuracy preset of the DEM scenes, SI units."""

    name: str
    radius_scale: float
    shear_speed: float  # m/s
    shear_distance: float  # m
    record_interval: float  # m

    @classmethod
    def from_config(cls, config: Mapping[str, Any], name: str | None = None) -> FidelityPreset:
        name = config["fidelity"] if name is None else name
        preset = config["fidelity_presets"][name]
        return cls(
            name=name,
            radius_scale=float(preset["radius_scale"]),
            shear_speed=float(preset["shear_speed_m_s"]),
            shear_distance=1e-3 * float(preset["shear_distance_mm"]),
            record_interval=1e-3 * float(preset["record_interval_mm"]),
        )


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


def dem_soil_parameters(config: Mapping[str, Any]) -> dict[str, float]:
    """The bonded-soil micro-parameters in SI, keyed as the scene templates name them."""
    soil = config["dem_soil"]
    return {
        "young_modulus_pa": 1e6 * float(soil["young_modulus_mpa"]),
        "stiffness_ratio": float(soil["stiffness_ratio"]),
        "contact_friction": float(soil["contact_friction"]),
        "bond_strength_pa": 1e3 * float(soil["bond_strength_kpa"]),
        "rolling_stiffness": float(soil["rolling_stiffness"]),
        "rolling_friction": float(soil["rolling_friction"]),
        "local_damping": float(soil["local_damping"]),
        "shear_local_damping": float(soil["shear_local_damping"]),
        "shear_ramp_m": 1e-3 * float(soil["shear_ramp_mm"]),
        "timestep_safety": float(soil["timestep_safety"]),
        "monitor_interval_steps": int(soil["monitor_interval_steps"]),
    }


LABEL_PARAMETERS = ("fidelity", "bed_packing_seed")
"""Template parameters that only label a scene (written to its summary, so that the scene's
identity travels with its results) and change nothing in it: the bed's packing seed is also among
the bed's own parameters."""


def direct_shear_parameters(
    config: Mapping[str, Any],
    normal_stress_kpa: float,
    fidelity: str | None = None,
    packing_seed: int | None = None,
) -> dict[str, Any]:
    """Template parameters (SI) of the direct-shear scene at one normal stress and packing
    seed (default: the first of ``direct_shear.packing_seeds``)."""
    preset = FidelityPreset.from_config(config, fidelity)
    shear = config["direct_shear"]
    return {
        "description": f"direct shear at {format_wildcard(normal_stress_kpa)} kPa, fidelity {preset.name}",
        "fidelity": preset.name,
        "box_length_m": 1e-3 * float(shear["box_length_mm"]),
        "box_height_m": 1e-3 * float(shear["box_height_mm"]),
        "packing_seed": int(shear["packing_seeds"][0] if packing_seed is None else packing_seed),
        "normal_stress_pa": 1e3 * float(normal_stress_kpa),
        "normal_stress_tolerance": float(config["dem_run"]["normal_stress_tolerance"]),
        "shear_speed_m_s": preset.shear_speed,
        "shear_distance_m": preset.shear_distance,
        "record_interval_m": preset.record_interval,
        **_particle_parameters(config, preset),
        "record_and_monitor": True,
        "snapshot_displacements_m": [],
        "output_csv": "curve.csv",
        "output_summary": "summary.json",
    }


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
    from dpnc.vehicle import Vehicle

    return Vehicle.from_config(config["vehicle"]).mean_ground_pressure


def _particle_parameters(config: Mapping[str, Any], preset: FidelityPreset) -> dict[str, Any]:
    shear = config["direct_shear"]
    return {
        "radius_min_m": 1e-3 * float(shear["radius_min_mm"]) * preset.radius_scale,
        "radius_max_m": 1e-3 * float(shear["radius_max_mm"]) * preset.radius_scale,
        "particle_density_kg_m3": float(shear["particle_density_kg_m3"]),
        **dem_soil_parameters(config),
    }


def _bed_seed(config: Mapping[str, Any], packing_seed: int | None) -> int:
    """A grouser bed's packing seed: ``packing_seed``, or by default the first of
    ``direct_shear.packing_seeds`` (the studies with one bed: fidelity, convergence, track check)."""
    return int(config["direct_shear"]["packing_seeds"][0] if packing_seed is None else packing_seed)


def grouser_bed_parameters(
    config: Mapping[str, Any], fidelity: str | None = None, packing_seed: int | None = None
) -> dict[str, Any]:
    """Template parameters (SI) of the periodic soil bed that every lambda shears on (one per
    packing seed of the grouser sweep, ``grouser.packing_seeds``)."""
    preset = FidelityPreset.from_config(config, fidelity)
    grouser = config["grouser"]
    return {
        "description": f"grouser bed, fidelity {preset.name}",
        "bed_length_m": 1e-3 * float(grouser["bed_length_mm"]),
        "bed_depth_m": 1e-3 * float(grouser["bed_depth_mm"]),
        "packing_seed": _bed_seed(config, packing_seed),
        "normal_stress_pa": grouser_normal_stress(config),
        **_particle_parameters(config, preset),
        "blade_positions_m": [],
        "blade_height_m": 0.0,
        "blade_thickness_m": 0.0,
        "output_state": "bed.yade.gz",
        "output_summary": "summary.json",
    }


def grouser_shear_parameters(
    config: Mapping[str, Any],
    ratio: float,
    bed_state: str,
    fidelity: str | None = None,
    packing_seed: int | None = None,
) -> dict[str, Any]:
    """Template parameters (SI) of the grouser track-shear scene at one lambda, on the bed of
    ``packing_seed`` (see :func:`grouser_bed_parameters`)."""
    preset = FidelityPreset.from_config(config, fidelity)
    geometry = grouser_geometry(config, ratio)
    return {
        "description": f"grouser shear at lambda {format_wildcard(ratio)}, fidelity {preset.name}",
        "fidelity": preset.name,
        "bed_state": str(bed_state),
        "bed_packing_seed": _bed_seed(config, packing_seed),
        "grouser_ratio": geometry.ratio,
        "grouser_height_m": geometry.height,
        "grouser_spacing_m": geometry.spacing,
        "grouser_count": geometry.count,
        "grouser_thickness_m": geometry.thickness,
        "normal_stress_pa": grouser_normal_stress(config),
        "normal_stress_tolerance": float(config["dem_run"]["normal_stress_tolerance"]),
        "shear_speed_m_s": preset.shear_speed,
        "shear_distance_m": preset.shear_distance,
        "record_interval_m": preset.record_interval,
        **_particle_parameters(config, preset),
        "output_csv": "curve.csv",
        "output_summary": "summary.json",
    }


TRACK_CHECK_PITCHES = (2, 40)  # fewest and most shoes in contact of a track-check case


def _track_pitches(config: Mapping[str, Any], ratio: float) -> tuple[int, str | None]:
    """n for the track check at one lambda (see track_pitches_in_contact) and the problem with
    it, None if it is within TRACK_CHECK_PITCHES."""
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


def track_pitches_in_contact(config: Mapping[str, Any], ratio: float) -> int:
    """n, the shoes in contact of the track check at one lambda: the whole number of pitches
    whose length n b is nearest track_check.contact_length_mm (the model's contact L = n b)."""
    pitches, problem = _track_pitches(config, ratio)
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
        if _same_ratio(ratio, checked):
            return int(periods[index])
    raise ConfigError(
        f"lambda {ratio:g} is not one of track_check.lambdas ({check['lambdas']!r}), "
        f"so config key 'track_check.steady_periods' has no entry for it"
    )


def _track_periods(config: Mapping[str, Any], ratio: float) -> int:
    return track_pitches_in_contact(config, ratio) + track_steady_periods(config, ratio)


def track_check_bed_length(config: Mapping[str, Any], ratio: float, slip: float) -> float:
    """m: the periodic bed of the track check at one lambda and slip: the contact, a margin of
    free bed at each end, and the (1 - i) b the track advances per entering grouser."""
    check = config["track_check"]
    spacing = grouser_geometry(config, ratio).spacing
    return spacing * (
        2 * int(check["margin_pitches"])
        + track_pitches_in_contact(config, ratio)
        + (_track_periods(config, ratio) - 1) * (1.0 - float(slip))
    )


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


def track_check_bed_parameters(
    config: Mapping[str, Any], ratio: float, slip: float, fidelity: str | None = None
) -> dict[str, Any]:
    """Template parameters (SI) of the track check's bed at one lambda and slip: the grouser-bed
    scene in a longer cell, consolidated with the run's grousers in place."""
    geometry = grouser_geometry(config, ratio)
    parameters = grouser_bed_parameters(config, fidelity)
    parameters.update(
        {
            "description": f"track-check bed at lambda {format_wildcard(ratio)}, slip "
            f"{format_wildcard(slip)}, fidelity {FidelityPreset.from_config(config, fidelity).name}",
            "bed_length_m": track_check_bed_length(config, ratio, slip),
            "blade_positions_m": track_blade_positions(config, ratio, slip),
            "blade_height_m": geometry.height,
            "blade_thickness_m": geometry.thickness,
        }
    )
    return parameters


def track_check_parameters(
    config: Mapping[str, Any], ratio: float, slip: float, bed_state: str, fidelity: str | None = None
) -> dict[str, Any]:
    """Template parameters (SI) of the track check at one lambda and slip: the grousers of the
    grouser sweep's case at that lambda, sliding at the fidelity's shear speed."""
    preset = FidelityPreset.from_config(config, fidelity)
    geometry = grouser_geometry(config, ratio)
    check = config["track_check"]
    return {
        "description": f"track check at lambda {format_wildcard(ratio)}, slip "
        f"{format_wildcard(slip)}, fidelity {preset.name}",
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
        "slip_speed_m_s": preset.shear_speed,
        "records_per_period": int(check["records_per_period"]),
        "normal_stress_pa": grouser_normal_stress(config),
        "normal_stress_tolerance": float(config["dem_run"]["normal_stress_tolerance"]),
        **_particle_parameters(config, preset),
        "output_csv": "series.csv",
        "output_summary": "summary.json",
    }


def influence_range_normal_stress(config: Mapping[str, Any]) -> float:
    """Pa: ``influence_range.normal_stress_kpa``, or (null) the grouser scenes' normal stress
    (:func:`grouser_normal_stress`: by default the vehicle's mean ground pressure), so that the
    influence length and the track-shear laws it modifies share one stress."""
    configured = config["influence_range"]["normal_stress_kpa"]
    if configured is not None:
        return 1e3 * float(configured)
    return grouser_normal_stress(config)


def influence_snapshot_displacements(config: Mapping[str, Any], fidelity: str | None = None) -> list[float]:
    """m: ``influence_range.snapshot_displacements_mm`` that the fidelity's shear distance
    reaches (the shear-influence scene shears as far as the direct-shear scenes), sorted."""
    preset = FidelityPreset.from_config(config, fidelity)
    snapshots = sorted(1e-3 * float(j) for j in config["influence_range"]["snapshot_displacements_mm"])
    return [j for j in snapshots if j <= preset.shear_distance * (1 + 1e-9)]


def influence_range_parameters(config: Mapping[str, Any], fidelity: str | None = None) -> dict[str, Any]:
    """Template parameters (SI) of the shear-influence scene (docs/model.md section 5.3): the
    direct-shear scene in the ``influence_range`` box, writing displacement fields at the
    snapshot displacements the fidelity's shear distance reaches."""
    influence = config["influence_range"]
    parameters = direct_shear_parameters(config, 1e-3 * influence_range_normal_stress(config), fidelity)
    snapshots = influence_snapshot_displacements(config, fidelity)
    if not snapshots:
        preset = FidelityPreset.from_config(config, fidelity)
        raise ConfigError(
            f"config key 'influence_range.snapshot_displacements_mm': none of "
            f"{influence['snapshot_displacements_mm']!r} mm is reached by fidelity "
            f"{preset.name!r} (shear_distance_mm = {1e3 * preset.shear_distance:g})"
        )
    parameters.update(
        {
            "description": f"shear influence range, {influence['box_length_mm']:g} x "
            f"{influence['box_height_mm']:g} mm at "
            f"{1e-3 * parameters['normal_stress_pa']:.4g} kPa, fidelity "
            f"{FidelityPreset.from_config(config, fidelity).name}",
            "box_length_m": 1e-3 * float(influence["box_length_mm"]),
            "box_height_m": 1e-3 * float(influence["box_height_mm"]),
            "snapshot_displacements_m": snapshots,
        }
    )
    return parameters
