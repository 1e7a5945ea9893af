"""RecordSpec: flat label rows and their round trip, validation of bad parameters."""

from __future__ import annotations

import io
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from scipy.signal import resample_poly

from ballpass.errors import InputError
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.geometry import BearingGeometry
from ballpass.simulate.records import (
    MAX_GAIN,
    MAX_LEVEL,
    MAX_SNR_DB,
    MAX_SPIKE_RATE_HZ,
    MIN_GAIN,
    RecordSpec,
    Resonance,
    Tone,
    synthesize,
)

RICH = RecordSpec(
    "inner", CATALOGUE["6305"], 21.5, 250.0, model="2dof", defect_length_m=7e-4, defect_depth_m=2e-5,
    defect_angle_rad=0.3, depth_model="paper", initial_phase_rad=1.1,
    resonances=(Resonance(2900.0, 0.04, 1.5), Resonance(4700.0, 0.07)),
    slip_jitter=0.012, cage_slip=0.02, speed_fluctuation=0.015, speed_fluctuation_hz=0.8,
    shaft_harmonic_levels=(0.4, 0.0, 0.1), line_frequency_hz=50.0, line_level=0.1,
    line_harmonic_levels=(0.05, 0.02), tones=(Tone(17.3, 0.2, 1.0, 0.4, 2), Tone(0.5, 0.1)),
    spike_rate_hz=1.5, spike_level=8.0, am_noise_level=0.3, am_noise_depth=0.6, am_noise_order=2.0,
    snr_db=4.0, noise_colour=0.7, snr_band_low_hz=500.0, units="g", gain=3.0, compliance_gain=2.0,
    seed=2**62 + 5, rub_level=0.4, rub_order=0.5, rub_jitter=0.02,
)
SIMPLE = RecordSpec("healthy", BearingGeometry(n_balls=11, ball_diameter_m=9e-3, pitch_diameter_m=52e-3,
                                               name="random"), 30.0)


@pytest.mark.parametrize("spec", [RICH, SIMPLE], ids=["rich", "simple"])
def test_row_is_flat_and_round_trips(spec):
    row = spec.to_row()
    assert all(isinstance(v, int | float | str) for v in row.values())
    assert RecordSpec.from_row(row) == spec


def test_rows_round_trip_through_a_csv_table():
    table = pd.DataFrame([RICH.to_row(), SIMPLE.to_row()])
    buffer = io.StringIO()
    table.to_csv(buffer, index=False)
    buffer.seek(0)
    back = [RecordSpec.from_row(row) for row in pd.read_csv(buffer).to_dict("records")]
    assert back == [RICH, SIMPLE]


def test_row_names_geometry_and_flattened_lists():
    row = RICH.to_row()
    assert row["bearing"] == "6305" and row["n_balls"] == 7
    assert row["ball_diameter_m"] == pytest.approx(11.274e-3)
    assert row["resonance_2_hz"] == 4700.0 and row["resonance_1_gain"] == 1.5
    assert row["shaft_harmonic_3_level"] == 0.1 and "shaft_harmonic_4_level" not in row
    assert row["line_harmonic_2_level"] == 0.05 and "line_harmonic_1_level" not in row
    assert row["tone_1_n_sidebands"] == 2 and row["tone_2_order"] == 0.5
    assert math.isnan(SIMPLE.to_row()["load_deflection_constant"])


def test_regenerated_record_is_identical():
    spec = replace(RICH, model="impulse")
    again = RecordSpec.from_row(spec.to_row())
    np.testing.assert_array_equal(synthesize([again], 9000.0, 0.3), synthesize([spec], 9000.0, 0.3))


def test_geometric_depth_zero_means_as_deep_as_the_ball_sinks():
    spec = RecordSpec("outer", CATALOGUE["6205"], 25.0, defect_length_m=1e-3)
    assert spec.defect().effective_depth_m(7.94e-3) == pytest.approx(1e-6 / (4 * 7.94e-3))


@pytest.mark.parametrize("bad", [
    {"fault": "cage"},
    {"fault": "healthy", "defect_length_m": 1e-3},
    {"defect_length_m": 0.0},
    {"model": "fem"},
    {"units": "V"},
    {"line_level": 0.2},
    {"snr_db": math.nan},
    {"am_noise_depth": 1.5},
    {"cage_noise_depth": -0.1},
    {"gain": 0.0},
    {"shaft_harmonic_levels": (0.1, -0.2)},
    {"cage_slip": 1.2},
    {"slip_jitter": 0.5},
    {"snr_band_low_hz": 3000.0, "snr_band_high_hz": 1000.0},
    {"resonances": (3000.0,)},
    {"rub_level": -1.0},
    {"rub_order": 0.0},
    {"rub_level": 1e308},
    {"gain": 1e308},
    {"snr_db": 1e6},
    {"spike_rate_hz": 1e9},
    {"tones": (Tone(3.0, 1e308),)},
    {"resonances": (Resonance(3000.0, 0.05, 1e308),)},
])
def test_bad_parameters_raise_input_error(bad):
    base = {"fault": "outer", "geometry": CATALOGUE["6205"], "shaft_hz": 25.0, "defect_length_m": 1e-3}
    with pytest.raises(InputError):
        RecordSpec(**{**base, **bad})


@pytest.mark.parametrize("bad", [
    lambda: Resonance(0.0, 0.05),
    lambda: Resonance(3000.0, 1.5),
    lambda: Tone(-1.0, 0.1),
    lambda: Tone(2.0, 0.1, sideband_order=1.0, n_sidebands=3),
])
def test_bad_components_raise_input_error(bad):
    with pytest.raises(InputError):
        bad()


def test_synthesize_rejects_bad_arguments():
    spec = RecordSpec("healthy", CATALOGUE["6205"], 25.0)
    for args in (([], 9000.0, 1.0), ([spec], 0.0, 1.0), ([spec], 9000.0, -1.0)):
        with pytest.raises(InputError):
            synthesize(*args)


def test_snr_band_above_nyquist_is_refused():
    spec = RecordSpec("healthy", CATALOGUE["6205"], 25.0, snr_db=10.0, snr_band_low_hz=6000.0)
    with pytest.raises(InputError, match="Nyquist"):
        synthesize([spec], 9000.0, 0.2)
    assert synthesize([spec], 20000.0, 0.2).shape == (1, 4000)


def test_lines_above_the_recorders_band_are_left_out():
    base = RecordSpec("healthy", CATALOGUE["6205"], 25.0)
    # A tone at 4750 Hz and mains harmonics 82-86 (4100-4300 Hz), all above 0.45 fs = 4050 Hz.
    high = replace(base, tones=(Tone(190.0, 1.0),), line_frequency_hz=50.0,
                   line_harmonic_levels=(0.0,) * 80 + (1.0,) * 5)
    below = replace(base, tones=(Tone(150.0, 1.0),))
    plain, with_high, with_below = synthesize([base, high, below], 9000.0, 0.5)
    np.testing.assert_array_equal(with_high, plain)
    assert (with_below - plain).std() == pytest.approx(plain.std() / math.sqrt(2), rel=0.05)


def test_the_largest_levels_allowed_still_give_finite_records():
    """Every bound at once, in the units that scale most (g at the largest gain): no overflow."""
    most = replace(RICH, gain=MAX_GAIN, snr_db=-60.0, line_level=MAX_LEVEL, spike_level=MAX_LEVEL,
                   spike_rate_hz=MAX_SPIKE_RATE_HZ, am_noise_level=MAX_LEVEL, rub_level=MAX_LEVEL,
                   compliance_gain=MAX_LEVEL, shaft_harmonic_levels=(MAX_LEVEL,) * 3,
                   tones=(Tone(17.3, MAX_LEVEL, 1.0, 0.4, 2),),
                   resonances=(Resonance(2900.0, 0.04, MAX_LEVEL),))
    least = replace(RICH, gain=MIN_GAIN, snr_db=MAX_SNR_DB)
    for spec in (most, least):
        out = synthesize([spec], 9000.0, 0.3)
        assert np.isfinite(out).all() and out.std() > 0


def test_a_resonance_far_above_the_recorded_band_is_refused():
    """Its oversampling would grow without bound (1e8 Hz at 9 kHz: 33000 times)."""
    spec = RecordSpec("outer", CATALOGUE["6205"], 25.0, defect_length_m=5e-4,
                      resonances=(Resonance(1e8, 0.05),))
    with pytest.raises(InputError, match="over 10 times the sampling rate"):
        synthesize([spec], 9000.0, 0.2)
    assert synthesize([replace(spec, resonances=(Resonance(80e3, 0.05),))], 9000.0, 0.2).shape == (1, 1800)


def test_high_resonance_at_a_low_rate_is_oversampled():
    """A 5 kHz mode recorded at 2 kHz rings above Nyquist: rendered oversampled and decimated
    through an anti-alias filter, the record is the 20 kHz render brought down to 2 kHz (not
    the mode aliased into the band, which would keep the 20 kHz render's level)."""
    spec = RecordSpec("outer", CATALOGUE["6205"], 25.0, defect_length_m=5e-4,
                      resonances=(Resonance(5000.0, 0.05),))
    low = synthesize([spec], 2000.0, 0.5)[0]
    high = synthesize([spec], 20000.0, 0.5)[0]
    reference = resample_poly(high, 1, 10)
    assert low.shape == (1000,)
    assert np.corrcoef(low, reference)[0, 1] > 0.98
    assert low.std() == pytest.approx(reference.std(), rel=0.05) and low.std() < 0.2 * high.std()
