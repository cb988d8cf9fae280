"""Tests of dpnc.vehicle: Kunlong 500 derived quantities and config validation."""

from pathlib import Path

import pytest
import yaml

from dpnc.vehicle import GRAVITY, Vehicle

# Song et al. (2023), Table 2, in the config's units.
KUNLONG_500 = {
    "name": "Kunlong 500",
    "mass_t": 9.50,
    "displaced_mass_t": 8.00,
    "track_length_m": 2.75,
    "track_width_m": 0.75,
    "track_count": 2,
    "grouser_height_m": 0.13,
    "grouser_spacing_m": 0.21,
}


@pytest.fixture
def kunlong():
    return Vehicle.from_config(KUNLONG_500)


def test_kunlong_submerged_weight_and_ground_pressure_match_model_md(kunlong):
    assert kunlong.submerged_mass == pytest.approx(1500.0)
    assert kunlong.submerged_weight == pytest.approx(14715.0)
    assert kunlong.mean_ground_pressure / 1000.0 == pytest.approx(3.567, abs=5e-4)


def test_kunlong_footprint_and_grousers(kunlong):
    assert kunlong.total_width == pytest.approx(1.5)
    assert kunlong.ground_area == pytest.approx(4.125)
    assert kunlong.grouser_ratio == pytest.approx(0.62, abs=5e-3)
    assert kunlong.grousers_in_contact == pytest.approx(2.75 / 0.21)
    assert not kunlong.grousers_in_contact.is_integer()


def test_config_units_are_converted_to_si(kunlong):
    assert kunlong.mass == pytest.approx(9500.0)
    assert kunlong.displaced_mass == pytest.approx(8000.0)
    assert kunlong.submerged_weight == pytest.approx((9500.0 - 8000.0) * GRAVITY)


def test_to_config_round_trips(kunlong):
    assert Vehicle.from_config(kunlong.to_config()) == kunlong


def test_project_config_vehicle_is_valid():
    config_path = Path(__file__).resolve().parents[1] / "config.yaml"
    config = yaml.safe_load(config_path.read_text())
    vehicle = Vehicle.from_config(config["vehicle"])
    assert vehicle.submerged_weight > 0.0


def test_with_grouser_ratio_keeps_height_and_sets_spacing(kunlong):
    sparse = kunlong.with_grouser_ratio(0.4)
    assert sparse.grouser_height == kunlong.grouser_height
    assert sparse.grouser_spacing == pytest.approx(0.13 / 0.4)
    assert sparse.grouser_ratio == pytest.approx(0.4)
    assert sparse.track_length == kunlong.track_length
    with pytest.raises(ValueError, match="grouser_ratio"):
        kunlong.with_grouser_ratio(0.0)


def test_vehicle_is_frozen(kunlong):
    with pytest.raises(AttributeError):
        kunlong.mass = 1.0


@pytest.mark.parametrize(
    "key",
    [
        "mass_t",
        "displaced_mass_t",
        "track_length_m",
        "track_width_m",
        "grouser_height_m",
        "grouser_spacing_m",
    ],
)
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "wide", True])
def test_non_positive_or_non_numeric_values_name_the_key_and_range(key, bad):
    mapping = {**KUNLONG_500, key: bad}
    with pytest.raises(ValueError, match=rf"vehicle\.{key}.*\(0, inf\)"):
        Vehicle.from_config(mapping)


@pytest.mark.parametrize("bad", [0, -2, 1.5, "two", True])
def test_track_count_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match=r"vehicle\.track_count.*integer >= 1"):
        Vehicle.from_config({**KUNLONG_500, "track_count": bad})


def test_integral_float_track_count_is_accepted():
    assert Vehicle.from_config({**KUNLONG_500, "track_count": 2.0}).track_count == 2


@pytest.mark.parametrize("displaced", [9.5, 10.0])
def test_displaced_mass_at_or_above_mass_is_rejected(displaced):
    with pytest.raises(ValueError, match=r"displaced_mass_t.*\(0, mass_t = 9.5\)"):
        Vehicle.from_config({**KUNLONG_500, "displaced_mass_t": displaced})


def test_missing_and_unknown_keys_are_named():
    mapping = {key: value for key, value in KUNLONG_500.items() if key != "track_width_m"}
    mapping["track_width_mm"] = 750.0
    with pytest.raises(ValueError, match=r"missing keys \['track_width_m'\].*track_width_mm"):
        Vehicle.from_config(mapping)


def test_direct_construction_is_validated_in_si():
    with pytest.raises(ValueError, match=r"grouser_spacing must be in \(0, inf\) m"):
        Vehicle("v", 9500.0, 8000.0, 2.75, 0.75, 2, 0.13, 0.0)
    with pytest.raises(ValueError, match="displaced_mass"):
        Vehicle("v", 9500.0, 9600.0, 2.75, 0.75, 2, 0.13, 0.21)
