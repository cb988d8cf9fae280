"""The track check's analysis (dpnc.track_check) on synthetic series: periods, statistics, eq. 4."""

import math
from functools import partial

import numpy as np
import pandas as pd
import pytest
from track_series import RECORDS, SPACING, sawtooth, write_series

from dpnc.laws import janosi_hanamoto
from dpnc.track_check import (
    PERIODICITY_SIGNIFICANCE,
    compare_case,
    dem_statistics,
    law_for_ratio,
    mean_cycle_at_rows,
    peak_intervals,
    phase_locking,
    steady_cycles,
)


def test_the_peaks_of_a_sawtooth_are_one_pitch_apart():
    phase = np.arange(1, 4 * RECORDS + 1) * SPACING / RECORDS
    intervals = peak_intervals(phase, sawtooth(phase - 1e-9), SPACING)
    assert intervals.size == 2  # four periods: three peaks inside, the last one is the series' end
    assert intervals == pytest.approx(SPACING, abs=SPACING / RECORDS)


def test_noise_has_no_pitch_period():
    generator = np.random.default_rng(1)
    phase = np.arange(1, 4 * RECORDS + 1) * SPACING / RECORDS
    noise = 0.05 + 1e-3 * generator.standard_normal(phase.size)
    intervals = peak_intervals(phase, noise, SPACING)
    # peaks of noise stand out by a quarter of the range only by chance, and not a pitch apart
    assert intervals.size == 0 or not np.allclose(intervals, SPACING, atol=SPACING / RECORDS)


def _smooth_noise(generator, size, correlation_records=4.0):
    """Noise correlated over a few records (as the DEM's is), no period."""
    white = generator.standard_normal(size + 64)
    kernel = np.exp(-0.5 * (np.arange(-16, 17) / correlation_records) ** 2)
    return np.convolve(white, kernel / np.linalg.norm(kernel), mode="same")[32 : 32 + size]


def test_a_noisy_cycle_is_phase_locked():
    generator = np.random.default_rng(3)
    phase = np.arange(RECORDS) * SPACING / RECORDS
    cycles = np.array([sawtooth(phase) + 0.006 * _smooth_noise(generator, RECORDS) for _ in range(8)])
    mean, p_value = phase_locking(cycles)
    assert p_value < 0.01
    assert mean == pytest.approx(cycles.mean(axis=0))


def test_smooth_noise_is_not_taken_for_a_cycle():
    """Without a period the test's false alarms stay near its significance (a test that
    ignored the noise's correlation between records, as an ANOVA of phase bins does, would
    find a cycle in most of these)."""
    generator = np.random.default_rng(4)
    p_values = [
        phase_locking(
            0.2 + 0.02 * _smooth_noise(generator, 8 * RECORDS).reshape(8, RECORDS), shuffles=500, seed=trial
        )[1]
        for trial in range(60)
    ]
    assert np.mean(np.array(p_values) < PERIODICITY_SIGNIFICANCE) <= 0.15


def test_steady_cycles_are_the_steady_periods_in_phase_order(tmp_path):
    series = write_series(tmp_path, lambda u: sawtooth(u - 1e-9), steady=4)
    cycles = steady_cycles(series)
    assert cycles.shape == (4, RECORDS)
    assert np.all(np.diff(cycles, axis=1) > 0)  # the sawtooth rises through each period
    assert np.isnan(phase_locking(cycles[:1])[1])


def test_statistics_of_the_steady_cycle_and_the_coulomb_limit(tmp_path):
    series = write_series(tmp_path, lambda u: sawtooth(u - 1e-9))
    stats = dem_statistics(series, 4320.0, math.radians(3.76))
    assert stats["dem_period_m"] == pytest.approx(SPACING, abs=stats["dem_period_scatter_m"])
    assert stats["dem_min_n"] == pytest.approx(0.05, abs=1e-3)
    assert stats["dem_max_n"] == pytest.approx(0.07, abs=1e-3)
    assert stats["dem_cycle_max_n"] == pytest.approx(stats["dem_max_n"])  # no noise to average out
    assert stats["dem_periodicity_p"] < PERIODICITY_SIGNIFICANCE
    assert stats["dem_steady_periods"] == 3
    area = 3 * SPACING * 1e-3
    assert stats["coulomb_limit_n"] == pytest.approx(area * (4320.0 + 3567.0 * math.tan(math.radians(3.76))))


def test_the_start_up_is_left_out(tmp_path):
    # a start-up far above the steady cycle must not move the steady statistics
    series = write_series(tmp_path, lambda u: sawtooth(u - 1e-9) + (1.0 if u < 3 * SPACING else 0.0))
    stats = dem_statistics(series, 4320.0, math.radians(3.76))
    assert stats["dem_max_n"] == pytest.approx(0.07, abs=1e-3)
    assert stats["dem_whole_max_n"] > 1.0


def test_a_dem_series_equal_to_eq_4_compares_at_zero(tmp_path):
    law = partial(janosi_hanamoto, tau_max=5000.0, K=0.002)
    from dpnc.track_check import model_series

    probe = write_series(tmp_path, lambda u: 0.0 * u)
    series = write_series(tmp_path, lambda u: float(model_series(law, probe, np.array([u]))[0]))
    row = compare_case(series, law, 4320.0, math.radians(3.76), phases=RECORDS)
    assert row["dem_over_model"] == pytest.approx(0.0, abs=0.02)
    assert row["dem_ratio"] == pytest.approx(row["model_ratio"], rel=0.02)


def test_a_lambda_without_a_fit_is_refused_by_name():
    fits = pd.DataFrame([{"curve": "grouser_shear_lambda0.62", "grouser_ratio": 0.6, "law": "magic_formula"}])
    with pytest.raises(ValueError, match="lambda 0.62.*grouser.lambdas"):
        law_for_ratio(fits, "magic_formula", 0.62)


def test_each_lambda_gets_the_pitches_nearest_the_contact_length(study_config):
    import copy

    from dpnc.config import ConfigError, validate_config
    from dpnc.scenes.geometry import grouser_geometry
    from dpnc.scenes.shared import track_pitches_in_contact

    config = copy.deepcopy(study_config)
    length = 1e-3 * config["track_check"]["contact_length_mm"]
    for ratio in config["track_check"]["lambdas"]:
        pitches = track_pitches_in_contact(config, ratio)
        spacing = grouser_geometry(config, ratio).spacing
        assert abs(pitches * spacing - length) <= 0.5 * spacing + 1e-12
    assert track_pitches_in_contact(config, 1.4) > track_pitches_in_contact(config, 0.4)
    config["track_check"]["contact_length_mm"] = 10.0  # half a pitch at lambda 0.4
    with pytest.raises(ConfigError, match=r"track_check.contact_length_mm.*lambda 0.4.*2 to 40 pitches"):
        validate_config(config)


def test_the_mean_cycle_repeats_at_every_steady_row(tmp_path):
    generator = np.random.default_rng(5)
    series = write_series(
        tmp_path, lambda u: sawtooth(u - 1e-9) + 0.004 * generator.standard_normal(), steady=4
    )
    at_rows = mean_cycle_at_rows(series)
    assert list(at_rows.index) == list(series.steady.index)
    cycle = steady_cycles(series).mean(axis=0)
    by_record = at_rows.to_numpy().reshape(4, RECORDS)
    assert np.all(by_record == cycle)  # the same mean cycle in every steady period
    # noise averages out: the mean cycle is nearer the sawtooth than the records are
    truth = sawtooth(series.steady["unrolled_phase_m"].to_numpy() - 1e-9)
    assert np.abs(at_rows.to_numpy() - truth).mean() < np.abs(series.steady["traction_n"] - truth).mean()


def test_steady_periods_are_one_for_all_lambdas_or_one_per_lambda(study_config):
    import copy

    from dpnc.scenes.shared import track_check_bed_length, track_steady_periods
    from dpnc.scenes.track_check import track_check_parameters

    config = copy.deepcopy(study_config)
    config["track_check"].update({"lambdas": [0.4, 0.62, 1.4], "steady_periods": [8, 20, 6]})
    assert [track_steady_periods(config, ratio) for ratio in (0.4, 0.62, 1.4)] == [8, 20, 6]
    assert track_check_parameters(config, 0.62, 0.1, "bed.yade.gz")["steady_periods"] == 20
    longer = track_check_bed_length(config, 0.62, 0.1)
    config["track_check"]["steady_periods"] = 8  # one for every lambda
    assert track_check_parameters(config, 0.62, 0.1, "bed.yade.gz")["steady_periods"] == 8
    assert track_steady_periods(config, 1.4) == 8
    # twelve periods fewer: the bed is (1 - i) b shorter for each
    spacing = track_check_parameters(config, 0.62, 0.1, "bed.yade.gz")["grouser_spacing_m"]
    assert longer - track_check_bed_length(config, 0.62, 0.1) == pytest.approx(12 * 0.9 * spacing)


def test_a_track_check_that_cannot_slide_within_the_timeout_is_refused(study_config):
    import copy

    from dpnc.config import ConfigError, validate_config
    from dpnc.cost import CostModel, convergence_records, recorded_runs, work_from_parameters
    from dpnc.scenes.shared import SceneFidelity
    from dpnc.scenes.track_check import track_check_parameters

    config = copy.deepcopy(study_config)
    config["fidelity"] = "quasi_static"
    config["scale_transfer"]["fidelity"] = "draft"  # refused at 0.0125 m/s on its own
    config["fidelity_presets"]["quasi_static"]["shear_speed_m_s"] = 0.0125
    config["track_check"].update(
        {"lambdas": [0.4, 0.62], "slips": [0.1, 0.3], "steady_periods": 8, "periods_per_job": None}
    )
    with pytest.raises(ConfigError) as refusal:
        validate_config(config)
    message = str(refusal.value)
    # the speed's key, the case and the timeout are named; lambda 0.4 at slip 0.3 alone is too long
    assert "fidelity_presets.quasi_static.shear_speed_m_s" in message
    assert "lambda 0.4, slip 0.3" in message and "dem_run.timeout_min = 240" in message
    # and the largest split that fits: 420 min for 11 periods, so 6 a job (about 230 min)
    assert "track_check.periods_per_job 6 or fewer" in message
    assert "lambda 0.62" not in message and "slip 0.1" not in message
    # the estimate it refuses on is no lower than the measured-cost model's of the same run
    depth = 1e-3 * config["grouser"]["bed_depth_mm"]
    parameters = track_check_parameters(config, 0.4, 0.3, "bed", SceneFidelity.from_preset(config))
    model = CostModel(records=recorded_runs() + convergence_records(config))
    modelled_min = model.cpu_s(work_from_parameters("track_check.py.j2", parameters, depth)) / 60
    needed_min = float(message.split("need about ")[1].split(" min")[0])
    assert modelled_min > 240 and needed_min >= modelled_min
    config["dem_run"]["timeout_min"] = int(needed_min) + 1
    validate_config(config)  # fits a longer timeout
    config["dem_run"]["timeout_min"] = 240
    config["track_check"]["steady_periods"] = [3, 8]  # or with fewer periods at lambda 0.4
    validate_config(config)
    config["track_check"]["steady_periods"] = 8  # or split into jobs that each fit
    config["track_check"]["periods_per_job"] = 6
    validate_config(config)
    config["track_check"]["periods_per_job"] = 9  # but not into jobs too long (11 periods)
    with pytest.raises(ConfigError, match="9 of its 11 periods a job"):
        validate_config(config)


def test_the_figure_draws_a_panel_per_case(tmp_path):
    from dpnc.track_check import track_check_table
    from dpnc.track_check_figures import plot_track_check

    law = partial(janosi_hanamoto, tau_max=5000.0, K=0.002)
    series = write_series(tmp_path, lambda u: sawtooth(u - 1e-9))
    table = track_check_table([compare_case(series, law, 4320.0, math.radians(3.76), phases=RECORDS)])
    path = tmp_path / "track_check_dem_and_model.png"
    plot_track_check([(series, law)], table, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
    with pytest.raises(KeyError):  # a case missing from the table is not drawn from nothing
        plot_track_check([(series, law)], table.assign(case="other"), tmp_path / "other.png")
