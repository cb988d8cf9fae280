"""Issue 11, point 4, at the study's own cases: the DEM track check at draft fidelity for the
smallest lambda of the check (0.4) and Kunlong 500's (0.62) at slip 0.1, and the largest (1.4)
at slip 0.2 with 8 steady periods (the case the tiny study checked before the fast tier ran it
at smoke scale). Only the DEM runs are targeted: periodicity and the Coulomb limit need no
fitted law.

Lambda 0.4 runs the study's steady periods. Lambda 0.62's cycle is small against the discs'
noise (a range of 0.04 N against 0.03 N per record): 8 or 12 steady periods do not show it
(p 0.34 and 0.11 on their beds), 20 do. So it runs 20, the schema's most."""

import pytest
from snakemake_output import assert_dem_runs_recorded
from track_check_criteria import assert_periodic_and_below_the_coulomb_limit, run_track_cases, soil_statistics

from dpnc.scenes.shared import track_steady_periods

pytestmark = [pytest.mark.dem, pytest.mark.wall_minutes(30)]

# slip -> {lambda: steady periods (None: the study's)}
CASES = {0.1: {0.4: None, 0.62: 20}, 0.2: {1.4: 8}}
RUNS = [(slip, ratio) for slip, periods in CASES.items() for ratio in periods]


@pytest.fixture(scope="module")
def track_runs(tmp_path_factory, study_config):
    """The draft track-check runs of CASES: {slip: (results folder, config, {lambda: series})}."""
    runs = {}
    for slip, periods in CASES.items():
        workdir = tmp_path_factory.mktemp(f"track_check_draft_slip{slip:g}")
        config, series = run_track_cases(workdir, study_config, "draft", periods, slip)
        runs[slip] = (workdir / "results/draft", config, series)
    return runs


def test_each_case_records_its_configured_steady_periods(track_runs):
    for slip, (results, config, series) in track_runs.items():
        assert_dem_runs_recorded(
            results, [f"run_track_check_lambda{ratio:g}_slip{slip:g}" for ratio in series]
        )
        for ratio, run in series.items():
            assert run.steady["period"].nunique() == track_steady_periods(config, ratio), ratio


@pytest.mark.parametrize("slip, ratio", RUNS, ids=[f"lambda{ratio:g}_slip{slip:g}" for slip, ratio in RUNS])
def test_the_traction_is_periodic_with_the_grouser_pitch_and_below_the_coulomb_limit(
    track_runs, slip, ratio, validation_record
):
    """Its steady periods are alike phase by phase, its peaks are a pitch b apart within their
    scatter, and its mean cycle stays below A c + W tan(phi) of the model's contact."""
    _, config, series = track_runs[slip]
    run = series[ratio]
    statistics = soil_statistics(run, config)
    validation_record(config, {"grouser_spacing_m": run.spacing, **statistics})
    assert_periodic_and_below_the_coulomb_limit(statistics, run.spacing)
