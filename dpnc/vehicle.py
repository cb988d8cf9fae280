"""The tracked vehicle: mass, track footprint and grousers (Song et al. 2023, Table 2).

:class:`Vehicle` holds one collector in SI units (kg, m) and derives the quantities the
traction models need: submerged weight, ground area, total track width, mean ground pressure,
grouser ratio ``lambda = h / b`` and the number of grousers in contact. It is built from the
config's ``vehicle`` mapping (masses in t, lengths in m, the unit in each key's name) by
:meth:`Vehicle.from_config`, which rejects a missing, unknown or unphysical key with a message
naming the key and its accepted range.

References
----------
Song, Y., Yin, S., Zhang, N., Lu, F., Cheng, Z. (2023). Dynamic Traction of Deep-Sea
Polymetallic Nodule Collector. J. Mar. Sci. Eng. 11, 146. Table 2 (Kunlong 500).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["GRAVITY", "Vehicle"]

GRAVITY = 9.81
"""Gravitational acceleration used for the submerged weight, m/s2 (docs/model.md section 1)."""

_KG_PER_T = 1000.0

# config key -> (Vehicle field, factor from the config unit to SI, config unit)
_CONFIG_KEYS: dict[str, tuple[str, float, str]] = {
    "mass_t": ("mass", _KG_PER_T, "t"),
    "displaced_mass_t": ("displaced_mass", _KG_PER_T, "t"),
    "track_length_m": ("track_length", 1.0, "m"),
    "track_width_m": ("track_width", 1.0, "m"),
    "track_count": ("track_count", 1.0, "-"),
    "grouser_height_m": ("grouser_height", 1.0, "m"),
    "grouser_spacing_m": ("grouser_spacing", 1.0, "m"),
}
_FIELD_UNITS = {
    "mass": "kg",
    "displaced_mass": "kg",
    "track_length": "m",
    "track_width": "m",
    "grouser_height": "m",
    "grouser_spacing": "m",
}


def _positive_real(name: str, value: Any, unit: str) -> float:
    """``value`` as a finite float > 0, or ValueError naming ``name`` and the range."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a real number in (0, inf) {unit}, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number in (0, inf) {unit}, got {value!r}") from None
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(f"{name} must be in (0, inf) {unit}, got {value!r}")
    return number


def _positive_integer(name: str, value: Any) -> int:
    """``value`` as an int >= 1, or ValueError naming ``name`` and the range."""
    is_whole_number = (
        isinstance(value, numbers.Real) and not isinstance(value, bool) and float(value).is_integer()
    )
    if not (is_whole_number and value >= 1):
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Vehicle:
    """A tracked collector, SI units (Song et al. 2023, Table 2).

    Parameters
    ----------
    name : str
        Label for tables and figures.
    mass : float
        Mass in air ``M``, kg.
    displaced_mass : float
        Mass of the displaced sea water ``Mw``, kg; ``0 < Mw < M``.
    track_length : float
        Track ground contact length ``L``, m.
    track_width : float
        Width of one track, m.
    track_count : int
        Number of tracks (2 for Kunlong 500).
    grouser_height : float
        Grouser height ``h``, m.
    grouser_spacing : float
        Grouser spacing (pitch) ``b``, m.

    Raises
    ------
    ValueError
        If a length or mass is not finite and positive, ``track_count`` is not an integer
        >= 1, or ``displaced_mass >= mass`` (the vehicle would float).
    """

    name: str
    mass: float
    displaced_mass: float
    track_length: float
    track_width: float
    track_count: int
    grouser_height: float
    grouser_spacing: float

    def __post_init__(self) -> None:
        for field, unit in _FIELD_UNITS.items():
            object.__setattr__(self, field, _positive_real(field, getattr(self, field), unit))
        object.__setattr__(self, "track_count", _positive_integer("track_count", self.track_count))
        if self.displaced_mass >= self.mass:
            raise ValueError(
                f"displaced_mass must be in (0, mass = {self.mass:g}) kg so that the vehicle "
                f"sinks, got {self.displaced_mass:g} kg"
            )

    @classmethod
    def from_config(cls, mapping: Mapping[str, Any]) -> Vehicle:
        """Build a vehicle from the config's ``vehicle`` mapping.

        Parameters
        ----------
        mapping : Mapping
            Keys ``name`` (optional), ``mass_t``, ``displaced_mass_t`` (t),
            ``track_length_m``, ``track_width_m``, ``grouser_height_m``,
            ``grouser_spacing_m`` (m) and ``track_count``.

        Returns
        -------
        Vehicle
            The vehicle in SI units.

        Raises
        ------
        ValueError
            Naming the config key, for a missing or unknown key, a value outside its range
            (``(0, inf)``, ``track_count`` an integer >= 1) or
            ``displaced_mass_t >= mass_t``.
        """
        accepted = sorted(["name", *_CONFIG_KEYS])
        unknown = sorted(set(mapping) - set(accepted))
        missing = sorted(set(_CONFIG_KEYS) - set(mapping))
        if unknown or missing:
            raise ValueError(
                f"vehicle config: missing keys {missing}, unknown keys {unknown}; "
                f"accepted keys are {accepted}"
            )
        fields: dict[str, Any] = {"name": str(mapping.get("name", "vehicle"))}
        for key, (field, to_si, unit) in _CONFIG_KEYS.items():
            if field == "track_count":
                fields[field] = _positive_integer(f"vehicle.{key}", mapping[key])
            else:
                fields[field] = _positive_real(f"vehicle.{key}", mapping[key], unit) * to_si
        if fields["displaced_mass"] >= fields["mass"]:
            raise ValueError(
                f"vehicle.displaced_mass_t must be in (0, mass_t = {mapping['mass_t']}) t so "
                f"that the vehicle sinks, got {mapping['displaced_mass_t']}"
            )
        return cls(**fields)

    def to_config(self) -> dict[str, Any]:
        """The config mapping of this vehicle (inverse of :meth:`from_config`)."""
        mapping: dict[str, Any] = {"name": self.name}
        for key, (field, to_si, _unit) in _CONFIG_KEYS.items():
            value = getattr(self, field)
            mapping[key] = value if field == "track_count" else value / to_si
        return mapping

    def with_grouser_ratio(self, grouser_ratio: float) -> Vehicle:
        """The same vehicle with spacing ``b = h / lambda`` at the same grouser height.

        Parameters
        ----------
        grouser_ratio : float
            Grouser height to spacing ratio ``lambda = h / b``, dimensionless, > 0.

        Returns
        -------
        Vehicle
            A copy whose ``grouser_spacing`` is ``grouser_height / grouser_ratio``.
        """
        grouser_ratio = _positive_real("grouser_ratio", grouser_ratio, "-")
        return dataclasses.replace(self, grouser_spacing=self.grouser_height / grouser_ratio)

    @property
    def submerged_mass(self) -> float:
        """Mass in water ``M - Mw``, kg."""
        return self.mass - self.displaced_mass

    @property
    def submerged_weight(self) -> float:
        """Submerged weight ``W = (M - Mw) g``, N."""
        return self.submerged_mass * GRAVITY

    @property
    def total_width(self) -> float:
        """Total track width ``B`` (all tracks), m; the ``B`` of paper eq. 3 and 4."""
        return self.track_count * self.track_width

    @property
    def ground_area(self) -> float:
        """Track ground contact area ``A = B L``, m2 (Table 2: ``A = 2 L B``)."""
        return self.total_width * self.track_length

    @property
    def mean_ground_pressure(self) -> float:
        """Mean ground pressure ``p = W / A``, Pa."""
        return self.submerged_weight / self.ground_area

    @property
    def grouser_ratio(self) -> float:
        """Grouser height to spacing ratio ``lambda = h / b``, dimensionless."""
        return self.grouser_height / self.grouser_spacing

    @property
    def grousers_in_contact(self) -> float:
        """Mean number of grousers on the ground ``L / b``, dimensionless (not rounded)."""
        return self.track_length / self.grouser_spacing
