"""Shafts outside what the model's records show, analysed time-scaled (speed_scaling)."""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from _synthetic import impulse_records
from scipy.signal import butter, hilbert, resample_poly, sosfiltfilt

from ballpass.datasets.sampling import realistic_spec
from ballpass.diagnose.band_selection import BALL_PASS_HARMONICS_BELOW_BAND
from ballpass.diagnose.diagnosis import diagnose_signal, windows_of
from ballpass.diagnose.fault_bands import family_orders, highest_line_order
from ballpass.diagnose.features import max_shaft_hz
from ballpass.diagnose.model_store import load_default_model
from ballpass.diagnose.preprocess import ANALYSIS_FS_HZ, MAX_RESAMPLE_DENOMINATOR, MIN_LINE_SPACING_BINS
from ballpass.diagnose.speed_scaling import (
    RESONANCE_TOP_SHARE,
    BandShift,
    _exact,
    _impulsive_cells,
    _most_impulsive,
    resonance_scale,
    slowest_shaft_hz,
    time_scale,
)
from ballpass.errors import InputError
from ballpass.simulate.catalogue import bearing_by_name
from ballpass.simulate.kinematics import fault_frequencies, fault_orders
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

pytestmark = pytest.mark.xdist_group("model")

GEOMETRY = bearing_by_name("6205")
BPFO_ORDER = fault_orders(GEOMETRY).bpfo
TOP_ORDER = float(highest_line_order(family_orders(GEOMETRY, 1), 5, 0.05)[0])
FASTEST_HZ = max_shaft_hz(GEOMETRY)
SLOWEST_HZ = MIN_LINE_SPACING_BINS / fault_orders(GEOMETRY).ftf     # 1 s windows


@pytest.mark.parametrize("fs_hz", [9_000.0, 12_000.0, 25_600.0, 48_000.0])
@pytest.mark.parametrize("shaft_hz", [1.0, 3.0, 7.0, 15.0, 30.0, 60.0, 66.0, 100.0, 250.0])
def test_scaled_shaft_lands_inside_the_range_at_an_exact_resampling_ratio(shaft_hz, fs_hz):
    s = time_scale(GEOMETRY, shaft_hz, fs_hz, window_s=1.0)
    # the band clears 10.5 x BPFO under 0.95 x 4.5 kHz up to here (band_floor_hz)
    roomy_hz = 0.97 * 0.95 * ANALYSIS_FS_HZ / 2 / ((BALL_PASS_HARMONICS_BELOW_BAND + 0.5) * BPFO_ORDER
                                                   + TOP_ORDER)
    rate_cannot_fill = fs_hz <= ANALYSIS_FS_HZ
    if SLOWEST_HZ <= shaft_hz <= roomy_hz or (roomy_hz < shaft_hz <= 0.97 * FASTEST_HZ and rate_cannot_fill):
        assert s == 1.0
        return
    assert SLOWEST_HZ <= s * shaft_hz <= FASTEST_HZ
    assert (s > 1.0) == (shaft_hz < SLOWEST_HZ)
    if s < 1.0:     # no slower than the band floor needs, nor than the recording's rate fills
        assert s * shaft_hz <= roomy_hz * (1 + 1e-3) or s * fs_hz <= ANALYSIS_FS_HZ * (1 + 1e-3)
        assert s * fs_hz >= ANALYSIS_FS_HZ * (1 - 1e-3) or s * shaft_hz >= roomy_hz * (1 - 1e-3)
    ratio = Fraction(ANALYSIS_FS_HZ / (fs_hz * s)).limit_denominator(MAX_RESAMPLE_DENOMINATOR)
    assert float(ratio) * fs_hz * s == pytest.approx(ANALYSIS_FS_HZ, rel=1e-12)


def _record(fault: str, rpm: float, fs_hz: float, duration_s: float, resonance_hz: float) -> np.ndarray:
    spec = RecordSpec(fault=fault, geometry=GEOMETRY, shaft_hz=rpm / 60.0, load_n=500.0,
                      defect_length_m=0.5e-3, resonances=(Resonance(resonance_hz, 0.05),),
                      snr_db=15.0, slip_jitter=0.01, model="impulse", seed=3)
    return synthesize([spec], fs_hz, duration_s)[0]


@pytest.mark.parametrize(("fault", "rpm", "fs_hz", "duration_s", "resonance_hz"), [
    ("inner", 6000.0, 48_000.0, 3.0, 6000.0),    # fault lines up to 2.9 kHz: 9 kHz cannot show them
    ("outer", 150.0, 12_000.0, 12.0, 2500.0),    # cage sidebands 1 Hz apart: 1 s windows cannot
])
def test_a_shaft_outside_the_models_range_is_diagnosed_time_scaled(fault, rpm, fs_hz, duration_s,
                                                                    resonance_hz):
    x = _record(fault, rpm, fs_hz, duration_s, resonance_hz)
    result = diagnose_signal(x, fs_hz, GEOMETRY, load_default_model(), rpm=rpm)
    assert result.verdict == fault
    assert result.time_scale != 1.0
    assert any("time-scaled" in note for note in result.notes)
    if result.time_scale > 1:       # slowed: the scaled range reaches less far in real Hz
        limit_hz = ANALYSIS_FS_HZ / 2 / result.time_scale
        assert any(f"below {limit_hz:.0f} Hz is read" in note for note in result.notes)
    # everything reported in real units
    assert result.shaft_hz == pytest.approx(rpm / 60.0)
    assert result.fs_hz == fs_hz and result.duration_s == pytest.approx(duration_s)
    expected = fault_frequencies(GEOMETRY, rpm / 60.0)
    reported = {ev.family: ev.fundamental_hz for ev in result.evidence}
    assert reported["outer"] == pytest.approx(expected["bpfo"])
    assert reported["inner"] == pytest.approx(expected["bpfi"])
    assert result.envelope.freqs_hz[-1] > 5 * expected["bpfi"]


def test_a_slow_shafts_checks_read_the_stretch_its_evidence_is_read_on(monkeypatch):
    """Time-scaled by s > 1, the evidence is read on EVIDENCE_MAX_S * s real seconds: the checks
    made on the recording's head (tones, line-frequency tones, flatness) read that same stretch."""
    from ballpass.diagnose import diagnosis

    fs_hz = 9_000.0
    x = _record("outer", 240.0, fs_hz, 1.5 * diagnosis.EVIDENCE_MAX_S, 2000.0)
    read = []
    monkeypatch.setattr(diagnosis, "spectral_flatness",
                        lambda head, fs: read.append(len(head)) or 0.0)
    result = diagnose_signal(x, fs_hz, GEOMETRY, load_default_model(), rpm=240.0)
    assert result.time_scale > 1.5
    assert read == [len(x)]          # all of it: 1.5 EVIDENCE_MAX_S real s < EVIDENCE_MAX_S * s


def test_a_slow_shaft_needs_a_record_as_long_as_a_scaled_window():
    x = _record("outer", 30.0, 12_000.0, 4.0, 2500.0)
    with pytest.raises(InputError, match=r"at 30 rpm .* windows of .* s are needed; record at least"):
        diagnose_signal(x, 12_000.0, GEOMETRY, load_default_model(), rpm=30.0)


def test_a_shaft_slower_than_the_rate_can_scale_is_refused_with_the_slowest_it_allows():
    """Below about 0.6 rpm at 12 kHz the scale is capped by the rate: the refusal says so (and
    not that a longer record would do), whatever the record's length."""
    x = np.random.default_rng(0).standard_normal(round(20 * 12_000.0))
    with pytest.raises(InputError, match=r"at 0.5 rpm the shaft is too slow to analyse at 12000 Hz: .* "
                                         r"the slowest speed it allows is 0.6\d* rpm"):
        diagnose_signal(x, 12_000.0, GEOMETRY, load_default_model(), rpm=0.5)


def test_a_fast_shaft_still_needs_the_rate_its_lines_need():
    x = _record("inner", 6000.0, 9_000.0, 3.0, 2500.0)
    with pytest.raises(InputError, match=r"sampling rate 9000 Hz is too low .* needs at least"):
        diagnose_signal(x, 9_000.0, GEOMETRY, load_default_model(), rpm=6000.0)


def _ringing_at(fault: str, resonance_hz: float, seed: int) -> np.ndarray:
    spec = RecordSpec(fault=fault, geometry=GEOMETRY, shaft_hz=30.0, load_n=500.0,
                      defect_length_m=0.5e-3 if fault != "healthy" else 0.0,
                      resonances=(Resonance(resonance_hz, 0.03),), snr_db=0.0, slip_jitter=0.01,
                      model="impulse", seed=seed)
    return synthesize([spec], 25_600.0, 4.0)[0]


@pytest.mark.parametrize("fault", ["outer", "inner"])
def test_impacts_ringing_above_the_analysis_range_are_brought_into_it(fault):
    result = diagnose_signal(_ringing_at(fault, 6500.0, 5), 25_600.0, GEOMETRY, load_default_model(),
                             rpm=1800.0)
    assert result.verdict == fault
    assert 0.4 < result.time_scale < 0.7          # the 6.5 kHz ring lands under 4.3 kHz
    assert any("most impulsive band" in note for note in result.notes)
    assert result.shaft_hz == pytest.approx(30.0)


@pytest.mark.parametrize("fault", ["outer", "inner"])
def test_impacts_ringing_above_the_analysis_barely_more_impulsive_than_noise_are_brought_in_by_their_lines(
        fault):
    """A 6205 fault at 1800 rpm ringing only at 6 kHz, 6 dB under white noise, recorded at
    20.48 kHz (an independent generator): its band is less impulsive than a sound machine's
    (spectral kurtosis about 1, against 1.3), so kurtosis alone would not bring it in and it was
    called HEALTHY (p 0.98); its envelope shows the fault lines far more clearly time-scaled in
    than where the recording is read, so it is analysed that way and called right."""
    fs_hz = 20_480.0
    x = impulse_records(fault, GEOMETRY, 30.0, fs_hz=fs_hz, duration_s=4.0, resonance_hz=6_000.0,
                        snr_db=-6.0, seed=1)[0]
    model = load_default_model()
    proposal = resonance_scale(windows_of(x, fs_hz, 1.0), fs_hz, 30.0, GEOMETRY, 1.0, model.healthy_peak_sk_)
    assert proposal is not None and not proposal.stands_out
    result = diagnose_signal(x, fs_hz, GEOMETRY, model, rpm=1800.0)
    assert result.time_scale == pytest.approx(proposal.scale) and result.verdict == fault
    assert any("shows the fault lines more clearly" in note for note in result.notes)


def test_a_sound_machine_recorded_fast_with_a_ring_above_is_not_time_scaled():
    """White noise and a 6 kHz mode excited by noise, no impacts: nothing above the analysis
    range stands out as impulsive, so a band up there is proposed on the lines alone, and it
    shows none 8 dB clearer; the recording is read as it is (were every proposal taken, it
    would be time-scaled)."""
    fs_hz = 20_480.0
    noise = np.random.default_rng(4).standard_normal((2, round(4 * fs_hz)))
    mode = butter(2, (5_700.0, 6_300.0), "bandpass", fs=fs_hz, output="sos")
    x = noise[0] + 3 * sosfiltfilt(mode, noise[1])
    proposal = resonance_scale(windows_of(x, fs_hz, 1.0), fs_hz, 30.0, GEOMETRY, 1.0, 1.3)
    assert proposal is not None and not proposal.stands_out and proposal.scale < 1.0
    result = diagnose_signal(x, fs_hz, GEOMETRY, load_default_model(), rpm=1800.0)
    assert result.time_scale == 1.0 and result.verdict in ("healthy", "uncertain")


@pytest.mark.parametrize("snr_db", [-6.0, 6.0])
def test_a_band_a_slower_baseline_does_not_hold_is_not_brought_in(snr_db):
    """The recording compared with itself brought to 9 kHz: its 6 kHz ring is not read in one of
    them only (which gave "outer +17.5 dB since the baseline" where the band stood out)."""
    fs_hz = 20_480.0
    x = impulse_records("outer", GEOMETRY, 30.0, fs_hz=fs_hz, duration_s=4.0, resonance_hz=6_000.0,
                        snr_db=snr_db, seed=1)[0]
    result = diagnose_signal(x, fs_hz, GEOMETRY, load_default_model(), rpm=1800.0,
                             baseline=resample_poly(x, 225, 512), baseline_fs_hz=9_000.0)
    assert result.time_scale == 1.0
    assert max(abs(db) for db in result.baseline["change_db"].values()) < 0.5


def test_a_healthy_call_says_when_the_vibration_peaks_below_the_band_read():
    """A ZA-2115 outer-race fault at 3600 rpm ringing at 2.5 kHz: the band must start above 4.4
    kHz (the first ten ball-pass harmonics; the lines reach 2.9 kHz), so the fault is not seen
    (a known limit), and the healthy call says where the vibration peaks. Noise ringing a mode
    inside the band read gives no such note."""
    geometry = bearing_by_name("ZA-2115")
    fs_hz = 20_480.0
    x = impulse_records("outer", geometry, 60.0, fs_hz=fs_hz, duration_s=4.0, resonance_hz=2_500.0,
                        snr_db=0.0, seed=1)[0]
    result = diagnose_signal(x, fs_hz, geometry, load_default_model(), rpm=3600.0)
    assert result.fault_type == "healthy"
    note = next(n for n in result.notes if n.startswith("the vibration peaks at"))
    assert 2_300 < float(note.split()[4]) < 2_700 and "would not show" in note
    noise = np.random.default_rng(5).standard_normal((2, round(4 * fs_hz)))
    mode = butter(2, (5_700.0, 6_300.0), "bandpass", fs=fs_hz, output="sos")
    quiet = diagnose_signal(noise[0] + 3 * sosfiltfilt(mode, noise[1]), fs_hz, geometry, load_default_model(),
                            rpm=3600.0)
    assert quiet.fault_type == "healthy"
    assert not any(n.startswith("the vibration peaks at") for n in quiet.notes)


def test_a_shaft_just_fast_enough_before_the_scale_is_rounded_is_analysed_unscaled():
    """The scale is rounded to an exact resampling ratio before it is checked against the slowest
    shaft: a shaft the rounding would take under it is analysed at scale 1, not refused."""
    x = _ringing_at("outer", 6500.0, 5)
    windows = x[: 4 * 25_600].reshape(4, 25_600)
    top_hz = 0.95 * ANALYSIS_FS_HZ / 2
    cells = _impulsive_cells(windows, 25_600.0, 15.7, GEOMETRY, ANALYSIS_FS_HZ)
    best, _, _ = _most_impulsive(cells, cells.high_hz > top_hz, cells.high_hz <= top_hz, 1.3)
    wanted = RESONANCE_TOP_SHARE * top_hz / cells.high_hz[best]
    slowest = slowest_shaft_hz(GEOMETRY, 1.0)
    low, high = slowest / wanted, slowest / _exact(wanted, 25_600.0, ANALYSIS_FS_HZ)
    assert low < high                       # the rounding opens a gap: the case exists
    shaft_hz = (low + high) / 2
    result = diagnose_signal(x, 25_600.0, GEOMETRY, load_default_model(), rpm=shaft_hz * 60)
    assert result.time_scale == 1.0


def test_a_sound_machine_recorded_fast_is_not_time_scaled():
    result = diagnose_signal(_ringing_at("healthy", 6500.0, 5), 25_600.0, GEOMETRY,
                             load_default_model(), rpm=1800.0)
    assert result.time_scale == 1.0 and result.verdict == "healthy"


def _slow_record(fault: str, rpm: float, resonance_hz: float, seed: int) -> np.ndarray:
    spec = RecordSpec(fault=fault, geometry=GEOMETRY, shaft_hz=rpm / 60.0, load_n=500.0,
                      defect_length_m=1e-3,
                      resonances=(Resonance(resonance_hz, 0.05),), snr_db=0.0, noise_colour=0.5,
                      slip_jitter=0.01, model="impulse", seed=seed)
    return synthesize([spec], 25_600.0, 30.0)[0]


@pytest.mark.parametrize("fault", ["outer", "inner"])
def test_a_slow_shafts_impacts_ringing_above_what_is_read_are_moved_down_and_read(fault):
    """At 90 rpm the scaled analysis reads below about 800 Hz only, where the noise (pink-ish)
    hides the lines (*uncertain* before): the 2.5 kHz ring is moved down (its envelope as it
    is) and the fault is called; the band is reported where it
    rings (its half-power band, 5 % either side)."""
    result = diagnose_signal(_slow_record(fault, 90.0, 2500.0, 4), 25_600.0, GEOMETRY,
                             load_default_model(), rpm=90.0)
    limit_hz = ANALYSIS_FS_HZ / 2 / result.time_scale
    assert result.time_scale > 1 and limit_hz < 2500.0 / 2
    assert result.verdict == fault
    assert any("shows the fault lines more clearly" in note for note in result.notes)
    low, high, to_low, to_high = result.band_moved_hz
    assert limit_hz < low and low < 2500.0 * 1.05 and high > 2500.0 * 0.95    # over the ring
    assert to_high < limit_hz and to_high - to_low == pytest.approx(high - low)


@pytest.mark.parametrize("seed", [1, 3])
def test_a_slow_sound_machine_has_no_band_moved(seed):
    """A sound machine (every effect drawn as in training) at 90 rpm: nothing stands out above
    what is read, so nothing is moved, and it is called healthy."""
    spec = realistic_spec({"fault": "healthy", "geometry": GEOMETRY, "shaft_hz": 1.5,
                           "defect_length_m": 0.0}, seed)
    result = diagnose_signal(synthesize([spec], 25_600.0, 30.0)[0], 25_600.0, GEOMETRY,
                             load_default_model(), rpm=90.0)
    assert result.time_scale > 1
    assert not any("moved down" in note for note in result.notes)
    assert result.verdict == "healthy"


@pytest.mark.parametrize("seed", [0, 1])
def test_nothing_above_a_moved_band_is_read(seed):
    """A sound UER204 at 425 rpm recorded at 12 kHz: white noise and strong shaft harmonics
    (10/k of the noise rms). A band moved down leaves nothing of the recording above it, so no
    demodulation band is read there: it had been, on the residue of the shaft tones, whose
    envelope is a shaft comb (BALL p 0.84 and INNER p 0.67 after a move, found with an
    independent simulator)."""
    fs, rpm, geometry = 12_000.0, 425.3, bearing_by_name("UER204")
    rng = np.random.default_rng(seed)
    t = np.arange(round(5 * fs)) / fs
    shaft = sum(10.0 / k * np.sin(2 * np.pi * k * rpm / 60 * t + rng.uniform(0, 6.3)) for k in range(1, 6))
    result = diagnose_signal(rng.standard_normal(t.size) + shaft, fs, geometry, load_default_model(), rpm=rpm)
    assert result.verdict == "healthy"


def test_a_moved_band_keeps_its_envelope_and_what_lies_below_it():
    fs_hz, n = 10_000.0, 20_000
    t = np.arange(n) / fs_hz
    envelope = 1.0 + 0.8 * np.cos(2 * np.pi * 7.0 * t)
    x = envelope * np.cos(2 * np.pi * 2_000.0 * t) + 0.5 * np.cos(2 * np.pi * 100.0 * t) \
        + np.cos(2 * np.pi * 4_000.0 * t)
    shift = BandShift((1_500.0, 2_500.0), 1_200.0)
    assert shift.placed_hz == (300.0, 1_300.0)
    y = shift.apply(x, fs_hz)
    spectrum = np.abs(np.fft.rfft(y)) / (n / 2)
    freqs = np.fft.rfftfreq(n, 1 / fs_hz)
    at = {f: spectrum[np.argmin(np.abs(freqs - f))] for f in (100.0, 800.0, 2_000.0, 4_000.0)}
    assert at[100.0] == pytest.approx(0.5, rel=1e-3)         # below the new place: kept
    assert at[800.0] == pytest.approx(1.0, rel=1e-3)         # the carrier, 1.2 kHz lower
    assert at[2_000.0] < 1e-6 and at[4_000.0] < 1e-6        # nothing left above
    band = np.abs(hilbert(np.fft.irfft(np.where(freqs > 200, np.fft.rfft(y), 0), n)))
    inner = slice(n // 10, -n // 10)
    assert np.max(np.abs(band[inner] - envelope[inner])) < 1e-3
    assert shift.describe() == "1500-2500 Hz moved down to 300-1300 Hz"
    # a rate that does not hold the band (a baseline recorded slower): only what lies below is kept
    slow_t = np.arange(5_000) / 2_500.0
    below = 0.5 * np.cos(2 * np.pi * 100.0 * slow_t)
    slow = shift.apply(below + np.cos(2 * np.pi * 1_000.0 * slow_t), 2_500.0)
    assert np.max(np.abs(slow - below)) < 1e-6


def test_pulses_locked_to_the_line_frequency_ringing_above_are_not_moved_in():
    """A sound ZA-2115 at 410 rpm (BPFO 49.5 Hz) with 50 Hz pulses ringing at 9 kHz: that band is
    the most impulsive and shows lines, but on the line frequency's multiples, so it is not moved
    and no outer fault is called (it was, OUTER p 0.99, when such bands were moved)."""
    geometry = bearing_by_name("ZA-2115")
    spec = realistic_spec({"fault": "healthy", "geometry": geometry, "shaft_hz": 410.0 / 60.0,
                           "defect_length_m": 0.0}, 2)
    fs_hz = 25_600.0
    x = synthesize([spec], fs_hz, 20.0)[0]
    t = np.arange(256) / fs_hz
    ring = np.exp(-2 * np.pi * 0.03 * 9_000.0 * t) * np.sin(2 * np.pi * 9_000.0 * t)
    pulses = np.zeros(len(x))
    pulses[np.round(np.arange(0.0, 19.98, 1 / 50.0) * fs_hz).astype(int)] = x.std()
    result = diagnose_signal(x + np.convolve(pulses, ring)[:len(x)], fs_hz, geometry, load_default_model(),
                             rpm=410.0)
    assert result.time_scale > 1 and result.band_moved_hz is None
    assert result.verdict == "healthy"


@pytest.mark.parametrize(("bpfi_hz", "moved"), [(120.3, False), (60.2, True)])
def test_a_fault_on_the_line_frequency_ringing_above_is_brought_in_when_its_band_holds_no_line_tones(
        bpfi_hz, moved):
    """A 6203 inner-race fault whose BPFI sits on (twice) the 60 Hz line frequency, ringing only at
    8 kHz 6 dB under the noise, recorded at 25.6 kHz (an independent generator): its band above
    the analysis range shows the lines clearly, but was refused as pulses locked to the mains and
    the fault called HEALTHY (p 0.98). The impacts slip, so no harmonic of the line frequency
    stands as a tone in that band, and it is brought in: time-scaled (1459 rpm) or, for a shaft
    too slow to be slowed further (730 rpm), moved down."""
    geometry = bearing_by_name("6203")
    shaft_hz = bpfi_hz / fault_orders(geometry).bpfi
    x = impulse_records("inner", geometry, shaft_hz, fs_hz=25_600.0, duration_s=8.0, resonance_hz=8_000.0,
                        snr_db=-6.0, seed=1)[0]
    result = diagnose_signal(x, 25_600.0, geometry, load_default_model(), rpm=shaft_hz * 60)
    assert result.verdict == "inner", result.to_text()
    assert (result.band_moved_hz is not None) == moved and (result.time_scale < 1.0) != moved
    assert any("shows the fault lines more clearly" in note for note in result.notes)


def test_random_spikes_ringing_above_do_not_displace_a_fault_read_below():
    """A 6205 outer-race fault at 120 rpm ringing at 656 Hz (inside the 1.1 kHz read) with about
    3 random electrical spikes a second ringing at 2.2 kHz: the spikes' band is the more
    impulsive but shows no fault lines, so it is not moved and the fault is still called."""
    fs_hz = 25_600.0
    spec = realistic_spec({"fault": "outer", "geometry": GEOMETRY, "shaft_hz": 2.0,
                           "defect_length_m": 1e-3}, 2)
    x = synthesize([dataclasses.replace(spec, resonances=(Resonance(656.0, 0.05, 1.0),))], fs_hz, 30.0)[0]
    rng = np.random.default_rng(2)
    t = np.arange(int(0.02 * fs_hz)) / fs_hz
    ring = np.exp(-2 * np.pi * 0.03 * 2_200.0 * t) * np.sin(2 * np.pi * 2_200.0 * t)
    spikes = np.zeros(len(x))
    count = rng.poisson(90)
    spikes[rng.integers(0, len(x), count)] = (15 * x.std() * rng.uniform(0.5, 1.0, count)
                                              * rng.choice([-1.0, 1.0], count))
    result = diagnose_signal(x + np.convolve(spikes, ring)[:len(x)], fs_hz, GEOMETRY, load_default_model(),
                             rpm=120.0)
    assert result.time_scale > 1 and result.band_moved_hz is None
    assert result.verdict == "outer"


@pytest.mark.parametrize("fault", ["outer", "inner"])
def test_a_ring_too_high_to_slow_down_to_is_moved_down_at_the_recordings_own_time_scale(fault):
    """A 6205 at 900 rpm ringing only at 7 kHz, recorded at 25.6 kHz: slowing it down until the
    ring fits would drop the shaft below what the windows resolve (*uncertain* before), so the
    ring is moved down in frequency instead, at scale 1, and the fault is called."""
    spec = RecordSpec(fault=fault, geometry=GEOMETRY, shaft_hz=15.0, load_n=500.0, defect_length_m=0.5e-3,
                      resonances=(Resonance(7_000.0, 0.03),), snr_db=0.0, noise_colour=0.5,
                      slip_jitter=0.01, model="impulse", seed=5)
    result = diagnose_signal(synthesize([spec], 25_600.0, 8.0)[0], 25_600.0, GEOMETRY, load_default_model(),
                             rpm=900.0)
    assert result.time_scale == 1.0 and result.verdict == fault
    low, high, _, to_high = result.band_moved_hz
    assert low < 7_000.0 < high and to_high < ANALYSIS_FS_HZ / 2
