"""A synthetic track-check series on disk, as the scene writes it (series CSV and summary JSON),
for the tests of dpnc.track_check and of the ``dpnc track-check`` command."""

import json

import numpy as np
import pandas as pd

from dpnc.track_check import read_track_series

SPACING = 0.01
RECORDS = 32


def write_series(folder, force_of_phase, pitches=3, steady=3, slip=0.2):
    """A series.csv / summary.json pair as the scene writes them."""
    rows = []
    for period in range(pitches + steady):
        for record in range(RECORDS):
            phase = (record + 1) * SPACING / RECORDS
            rows.append(
                {
                    "period": period,
                    "steady": float(period >= pitches),
                    "phase_m": phase,
                    "time_s": (period * SPACING + phase) / 1.0,
                    "traction_n": force_of_phase(period * SPACING + phase),
                }
            )
    curve, summary = folder / "lambda0.8_slip0.2.csv", folder / "lambda0.8_slip0.2.json"
    pd.DataFrame(rows).to_csv(curve, index=False)
    summary.write_text(
        json.dumps(
            {
                "grouser_ratio": 0.8,
                "slip": slip,
                "grouser_spacing_m": SPACING,
                "pitches_in_contact": pitches,
                "width_m": 1e-3,
                "normal_stress_pa": 3567.0,
                "track_speed_m_s": 1.0,
                "grouser_height_m": 0.008,
            }
        )
    )
    return read_track_series(curve, summary)


def sawtooth(unrolled_phase):
    """A traction (N) that rises by 0.02 N through every pitch: the cycle of period SPACING."""
    return 0.05 + 0.02 * np.mod(unrolled_phase, SPACING) / SPACING
