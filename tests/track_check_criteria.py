"""Issue 11, point 4, as assertions (shared by test_workflow and the track-check DEM tests): the
DEM track's traction is periodic with the grouser pitch and its cycle stays below the Coulomb
limit of its contact; and the track-check runs of a few cases through the study's Snakefile."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path

import yaml
from snakemake_output import run_snakemake

from dpnc.config import soil_strength
from dpnc.scenes.shared import track_steady_periods
from dpnc.track_check import PERIODICITY_SIGNIFICANCE, TrackSeries, dem_statistics, read_track_series


def assert_periodic_and_below_the_coulomb_limit(statistics: Mapping[str, float], spacing: float) -> None:
    """``statistics``: a case's ``dpnc.track_check.dem_statistics`` (or its row of
    ``track_check.csv``); ``spacing``: its grouser pitch b, m. Its steady periods are alike phase
    by phase, its peaks are b apart within their scatter, and its mean cycle's maximum is
    positive and below A c + W tan(phi)."""
    assert statistics["dem_periodicity_p"] < PERIODICITY_SIGNIFICANCE, statistics
    assert statistics["dem_peaks"] >= 2, statistics
    assert abs(statistics["dem_period_m"] - spacing) <= statistics["dem_period_scatter_m"], statistics
    assert 0 < statistics["dem_cycle_max_n"] < statistics["coulomb_limit_n"], statistics


def assert_every_record_below_the_coulomb_limit(statistics: Mapping[str, float]) -> None:
    """The largest single record of the steady periods, not only the mean cycle, is below
    A c + W tan(phi)."""
    assert 0 < statistics["dem_max_n"] < statistics["coulomb_limit_n"], statistics


def run_track_cases(
    workdir: Path, study_config: dict, fidelity: str, cases: Mapping[float, int | None], slip: float
) -> tuple[dict, dict[float, TrackSeries]]:
    """Run the study's track check at ``fidelity`` for ``cases`` (lambda -> steady periods; None:
    the study's) at ``slip`` in ``workdir``, the study's config otherwise. Returns the config and
    each lambda's series."""
    config = copy.deepcopy(study_config)
    config["fidelity"] = fidelity
    ratios = list(cases)
    assert set(ratios) <= set(config["track_check"]["lambdas"]), "the cases are the study's own"
    periods = [cases[ratio] or track_steady_periods(config, ratio) for ratio in ratios]
    config["track_check"].update({"lambdas": ratios, "slips": [slip], "steady_periods": periods})
    (workdir / "config.yaml").write_text(yaml.safe_dump(config))
    names = [f"results/{fidelity}/dem/track_check/lambda{ratio:g}_slip{slip:g}" for ratio in ratios]
    targets = [f"{name}.{extension}" for name in names for extension in ("csv", "json")]
    result = run_snakemake(workdir, "-j2", *targets, timeout=4 * 3600)
    assert result.returncode == 0, result.stderr[-3000:]
    return config, {
        ratio: read_track_series(workdir / f"{name}.csv", workdir / f"{name}.json")
        for ratio, name in zip(ratios, names)
    }


def soil_statistics(run: TrackSeries, config: Mapping) -> dict[str, float]:
    """``dem_statistics`` of ``run`` against the Coulomb limit of ``config``'s soil."""
    return dem_statistics(run, *soil_strength(config["soil"]))
