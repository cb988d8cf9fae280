"""Issue 11, point 4, record by record: the DEM track check of Kunlong 500's lambda (0.62) at
slip 0.1 with the study's steady periods, at `slow_draft` (draft's discs at a quarter of its
shear speed, 0.05 m/s).

At draft (validation/test_track_check_draft.py) the mean cycle stays below A c + W tan(phi)
but single records do not: at 0.2 m/s the shear of the soft bed at the track's 3.6 kPa is not
quasi-static, and the excess is rate resistance (docs/track-check.md). At slow_draft every record
is below the limit, so this asserts it for the largest one. Its own file, so that pytest's
workers run it beside the draft cases (about 18 CPU-minutes, the bed included)."""

import pytest
from track_check_criteria import (
    assert_every_record_below_the_coulomb_limit,
    assert_periodic_and_below_the_coulomb_limit,
    run_track_cases,
    soil_statistics,
)

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(20)]

FIDELITY = "slow_draft"
SLIP = 0.1
RATIO = 0.62


@pytest.fixture(scope="module")
def slow_track_run(tmp_path_factory, study_config):
    """The slow_draft track-check run of RATIO at SLIP: (config, series)."""
    config, series = run_track_cases(
        tmp_path_factory.mktemp("track_check_slow_dem"), study_config, FIDELITY, {RATIO: None}, SLIP
    )
    return config, series[RATIO]


def test_the_traction_is_periodic_and_every_record_below_the_coulomb_limit(slow_track_run, validation_record):
    """Its steady periods are alike phase by phase, its peaks a pitch b apart within their
    scatter, and its largest record (not only its mean cycle) below A c + W tan(phi)."""
    config, run = slow_track_run
    statistics = soil_statistics(run, config)
    validation_record(config, {"grouser_spacing_m": run.spacing, **statistics})
    assert_periodic_and_below_the_coulomb_limit(statistics, run.spacing)
    assert_every_record_below_the_coulomb_limit(statistics)
