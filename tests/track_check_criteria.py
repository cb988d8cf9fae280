"""Issue 11, point 4, as one assertion (shared by test_workflow and test_track_check_dem): the
DEM track's traction is periodic with the grouser pitch and its cycle stays below the Coulomb
limit of its contact."""
from __future__ import annotations

from typing import Mapping

from dpnc.track_check import PERIODICITY_SIGNIFICANCE


def assert_periodic_and_below_the_coulomb_limit(statistics: Mapping[str, float], spacing: float) -> None:
    """``statistics``: a case's ``dpnc.track_check.dem_statistics`` (or its row of
    ``track_check.csv``); ``spacing``: its grouser pitch b, m. Its steady periods are alike phase
    by phase, its peaks are b apart within their scatter, and its mean cycle's maximum is
    positive and below A c + W tan(phi)."""
    assert statistics["dem_periodicity_p"] < PERIODICITY_SIGNIFICANCE, statistics
    assert statistics["dem_peaks"] >= 2, statistics
    assert abs(statistics["dem_period_m"] - spacing) <= statistics["dem_period_scatter_m"], statistics
    assert 0 < statistics["dem_cycle_max_n"] < statistics["coulomb_limit_n"], statistics
