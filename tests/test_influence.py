"""The shear influence range: l(j) from synthetic displacement fields, the saturation fit and
the traction with and without it (pure functions, no DEM)."""

from __future__ import annotations

import json
import math
from functools import partial

import meshio
import numpy as np
import pandas as pd
import pytest

from dpnc.fitting import track_laws_from_fits
from dpnc.influence import (
    DisplacementField,
    InfluenceFit,
    fit_saturation,
    influence_length,
    influence_lengths,
    influence_traction_table,
    read_displacement_fields,
    saturation_length,
)
from dpnc.laws import janosi_hanamoto
from dpnc.vehicle import Vehicle

BOX_LENGTH = 0.16
SHEAR_PLANE = 0.02
SPACING = 0.5e-3  # m between the synthetic discs


def synthetic_field(j, profile, wall_x=None, lower_profile=None):
    """Discs on a grid filling a 160 x 40 mm box whose upper half is shifted by j; the upper
    discs move by profile(s) (m of m, s = distance from the pushing wall), the lower ones by
    lower_profile (default: not at all)."""
    wall_x = j if wall_x is None else wall_x
    xs = np.arange(0.5 * SPACING, BOX_LENGTH, SPACING)
    ys = np.arange(0.5 * SPACING, 2 * SHEAR_PLANE, SPACING)
    x, y = (grid.ravel() for grid in np.meshgrid(xs, ys))
    upper = y > SHEAR_PLANE
    x = np.where(upper, x + wall_x, x)
    s = x - wall_x
    moved = np.where(upper, profile(s), (lower_profile or (lambda s: 0.0 * s))(s))
    return DisplacementField(
        shear_displacement=j,
        wall_x=wall_x,
        shear_plane=SHEAR_PLANE,
        box_length=BOX_LENGTH,
        position=np.column_stack([x, y]),
        displacement=np.column_stack([moved, np.zeros_like(moved)]),
        radius=np.full(x.size, 0.2e-3),
    )


def step(j, length):
    return lambda s: np.where(s < length, j, 0.0)


@pytest.mark.parametrize("length", [0.012, 0.04, 0.1])
def test_a_zone_that_moves_with_the_wall_is_measured_to_its_edge(length):
    field = synthetic_field(2e-3, step(2e-3, length))
    assert influence_length(field, 0.1, 4e-3) == pytest.approx(length)


def test_the_length_is_rounded_up_to_the_strip_holding_the_edge():
    field = synthetic_field(2e-3, step(2e-3, 0.0101))
    assert influence_length(field, 0.1, 4e-3) == pytest.approx(0.012)


def test_the_threshold_sets_where_a_linear_decay_ends():
    j, reach = 5e-3, 0.1
    field = synthetic_field(j, lambda s: j * np.clip(1 - s / reach, 0, None))
    for threshold in (0.1, 0.5):
        measured = influence_length(field, threshold, 1e-3)
        assert abs(measured - (1 - threshold) * reach) <= 1e-3 + 1e-12


def test_a_rigid_upper_half_gives_the_box_length_and_a_still_one_zero():
    assert influence_length(synthetic_field(1e-3, lambda s: 1e-3 + 0 * s), 0.1, 4e-3) == pytest.approx(
        BOX_LENGTH
    )
    assert influence_length(synthetic_field(1e-3, lambda s: 0 * s), 0.1, 4e-3) == 0.0


def test_the_lower_half_does_not_count():
    field = synthetic_field(1e-3, step(1e-3, 0.02), lower_profile=lambda s: 1e-3 + 0 * s)
    assert influence_length(field, 0.1, 4e-3) == pytest.approx(0.02)


def test_the_zone_ends_at_the_first_still_strip_behind_the_wall():
    # moving, then a still strip at 20-24 mm, then moving again: only the first run counts
    field = synthetic_field(1e-3, lambda s: np.where((s >= 0.02) & (s < 0.024), 0.0, 1e-3))
    assert influence_length(field, 0.1, 4e-3) == pytest.approx(0.02)


def test_a_few_stray_discs_do_not_end_the_zone():
    field = synthetic_field(1e-3, step(1e-3, 0.04))
    stray = np.flatnonzero(
        (field.position[:, 1] > SHEAR_PLANE) & (field.position[:, 0] - field.wall_x < 0.01)
    )[::5]
    field.displacement[stray] = 0.0
    assert influence_length(field, 0.1, 4e-3) == pytest.approx(0.04)


@pytest.mark.parametrize(
    "threshold, width, j", [(0.0, 4e-3, 1e-3), (1.5, 4e-3, 1e-3), (0.1, 0.0, 1e-3), (0.1, 4e-3, 0.0)]
)
def test_bad_arguments_are_refused(threshold, width, j):
    field = synthetic_field(1e-3, step(1e-3, 0.02))
    field = DisplacementField(
        j, field.wall_x, field.shear_plane, field.box_length, field.position, field.displacement, field.radius
    )
    with pytest.raises(ValueError):
        influence_length(field, threshold, width)


def test_the_fit_recovers_a_saturation_curve():
    j = np.array([1e-3, 5e-3, 10e-3, 15e-3])
    fit = fit_saturation(j, saturation_length(j, 0.06, 4e-3))
    assert fit.l_max == pytest.approx(0.06, rel=1e-5)
    assert fit.j_l == pytest.approx(4e-3, rel=1e-5)
    assert fit.saturated and fit.points == 4 and fit.rmse < 1e-8


def test_two_saturating_points_are_fitted_exactly():
    j = np.array([1e-3, 5e-3])
    lengths = np.array([0.02, 0.05])
    fit = fit_saturation(j, lengths)
    assert fit(j) == pytest.approx(lengths, rel=1e-6)
    assert fit.saturated


def test_linear_growth_is_flagged_as_no_plateau():
    j = np.array([1e-3, 2e-3, 4e-3])
    fit = fit_saturation(j, 10 * j)
    assert not fit.saturated
    assert fit(j) == pytest.approx(10 * j, rel=0.02)


@pytest.mark.parametrize(
    "j, lengths",
    [
        ([1e-3, 1e-3], [0.01, 0.02]),
        ([0.0, 1e-3], [0.0, 0.01]),
        ([1e-3, 2e-3], [0.0, 0.0]),
        ([1e-3, 2e-3], [0.01, np.nan]),
    ],
)
def test_the_fit_refuses_what_it_cannot_fit(j, lengths):
    with pytest.raises(ValueError):
        fit_saturation(j, lengths)


def test_scaling_keeps_the_shape():
    fit = InfluenceFit(l_max=0.05, j_l=3e-3, rmse=0.0, points=4, saturated=True)
    big = fit.scaled(16.0)
    j = np.linspace(0, 0.2, 7)
    assert big(j) == pytest.approx(16.0 * fit(j / 16.0))


def test_fields_round_trip_through_meshio(tmp_path):
    """The reader takes what the scene writes: legacy VTK vertices with radius and displacement."""
    field = synthetic_field(1e-3, step(1e-3, 0.03))
    points = np.column_stack([field.position, np.zeros(len(field.radius))])
    cells = [("vertex", np.arange(len(field.radius)).reshape(-1, 1))]
    displacement = np.column_stack([field.displacement, np.zeros(len(field.radius))])
    meshio.write_points_cells(
        tmp_path / "displacement_1mm.vtk",
        points,
        cells,
        point_data={"radius": field.radius, "displacement": displacement},
        binary=False,
    )
    summary = {
        "box_length_m": BOX_LENGTH,
        "snapshots": [
            {
                "file": "displacement_1mm.vtk",
                "shear_displacement_m": 1e-3,
                "wall_x_m": field.wall_x,
                "shear_plane_m": SHEAR_PLANE,
            }
        ],
    }
    (tmp_path / "summary.json").write_text(pd.Series(summary).to_json())
    (read,) = read_displacement_fields(tmp_path / "summary.json", [tmp_path / "displacement_1mm.vtk"])
    assert read.position == pytest.approx(field.position)
    assert influence_lengths([read], 0.1, 4e-3)["influence_length_m"].iloc[0] == pytest.approx(0.032)


@pytest.fixture
def vehicle(study_config):
    return Vehicle.from_config(study_config["vehicle"])


def test_the_influence_range_lowers_the_traction_of_a_rising_law(vehicle):
    law = partial(janosi_hanamoto, tau_max=4.5e3, K=0.02)
    laws = {"lambda0.6": (0.6, law), "lambda1.2": (1.2, law)}
    fit = InfluenceFit(l_max=0.15, j_l=0.05, rmse=0.0, points=4, saturated=True)
    table = influence_traction_table(laws, vehicle, [0.05, 0.2], 64, fit)
    assert list(table["grouser_ratio"]) == [0.6, 0.6, 1.2, 1.2]
    assert np.all(table["mean_influence_n"] < table["mean_n"])
    assert np.all(table["influence_change"] < 0)
    assert table["influence_change"].to_numpy() == pytest.approx(
        table["mean_influence_n"] / table["mean_n"] - 1
    )


def test_laws_are_read_from_the_fits_table_and_scaled(vehicle):
    fits = pd.DataFrame(
        {
            "curve": ["grouser_bed_seed2_case"],
            "grouser_ratio": [0.8],
            "grouser_height_m": [0.008],
            "law": ["janosi_hanamoto"],
            "tau_max_pa": [4e3],
            "K_m": [1e-3],
        }
    )
    laws = track_laws_from_fits(fits, "janosi_hanamoto", 0.13)
    ratio, law = laws["grouser_bed_seed2_case"]  # lambda and h from the table, not the name
    assert ratio == 0.8
    assert law(np.array([0.13 / 0.008 * 1e-3])) == pytest.approx(4e3 * (1 - math.exp(-1)))
    with pytest.raises(ValueError, match="magic_formula"):
        track_laws_from_fits(fits, "magic_formula", 0.13)
    with pytest.raises(ValueError, match="no grouser_height_m column"):
        track_laws_from_fits(fits.drop(columns="grouser_height_m"), "janosi_hanamoto", 0.13)


def test_the_snapshots_are_clipped_to_the_fidelity(study_config):
    from dpnc.scenes.direct_shear import influence_range_parameters
    from dpnc.scenes.geometry import grouser_normal_stress
    from dpnc.scenes.shared import SceneFidelity

    draft = influence_range_parameters(study_config, SceneFidelity.from_preset(study_config, "draft"))
    assert draft["snapshot_displacements_m"] == pytest.approx([1e-3, 5e-3])
    paper = SceneFidelity.from_preset(study_config, "paper")
    assert influence_range_parameters(study_config, paper)["snapshot_displacements_m"] == pytest.approx(
        [1e-3, 5e-3, 10e-3, 15e-3]
    )
    assert (draft["box_length_m"], draft["box_height_m"]) == pytest.approx((0.16, 0.04))
    assert draft["normal_stress_pa"] == pytest.approx(grouser_normal_stress(study_config))


def test_a_set_normal_stress_and_no_reachable_snapshot(config):
    from dpnc.config import ConfigError
    from dpnc.scenes.direct_shear import direct_shear_parameters, influence_range_parameters
    from dpnc.scenes.shared import SceneFidelity

    draft = SceneFidelity.from_preset(config, "draft")
    config["influence_range"]["normal_stress_kpa"] = 10
    assert influence_range_parameters(config, draft)["normal_stress_pa"] == pytest.approx(1e4)
    config["influence_range"]["snapshot_displacements_mm"] = [20]
    with pytest.raises(ConfigError, match="snapshot_displacements_mm"):
        influence_range_parameters(config, draft)
    assert direct_shear_parameters(config, 50, draft)["snapshot_displacements_m"] == []


def test_the_fit_is_read_back_from_its_json_record():
    fit = InfluenceFit(l_max=0.03, j_l=0.002, rmse=1e-4, points=4, saturated=True)
    record = json.loads(
        json.dumps(
            {
                "l_max_m": fit.l_max,
                "j_l_m": fit.j_l,
                "rmse_m": fit.rmse,
                "points": fit.points,
                "saturated": fit.saturated,
                "threshold": 0.5,
            }
        )
    )  # as rule influence_range writes it
    assert InfluenceFit.from_record(record) == fit
