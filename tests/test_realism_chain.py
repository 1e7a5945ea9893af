"""The realism chain: resonances, noise at an SNR, units, confounders, reproducibility."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.signal import sosfreqz, welch
from scipy.signal.windows import flattop

from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.impulse_model import impulse_excitation
from ballpass.simulate.integrator import simulate
from ballpass.simulate.records import (
    RECORD_START_S,
    STANDARD_GRAVITY,
    RecordSpec,
    Resonance,
    Tone,
    synthesize,
)
from ballpass.simulate.resonance import decimate, mode_sos

FS = 9000.0
GEOMETRY = CATALOGUE["6205"]
SHAFT_HZ = 25.0


def outer(**kw) -> RecordSpec:
    return RecordSpec("outer", GEOMETRY, SHAFT_HZ, 500.0, defect_length_m=5e-4, **kw)


def healthy(**kw) -> RecordSpec:
    return RecordSpec("healthy", GEOMETRY, SHAFT_HZ, 500.0, **kw)


def amplitude_spectrum(x: np.ndarray, fs: float = FS) -> tuple[np.ndarray, np.ndarray]:
    """Peak amplitude per line (flat-top window: no scalloping loss between bins)."""
    window = flattop(len(x))
    return np.fft.rfftfreq(len(x), 1 / fs), 2 * np.abs(np.fft.rfft(x * window)) / window.sum()


def line_amplitude(f: np.ndarray, spectrum: np.ndarray, freq: float) -> float:
    i = int(np.argmin(np.abs(f - freq)))
    return float(spectrum[i - 2:i + 3].max())


def test_mode_filter_peaks_at_its_centre():
    mode = Resonance(2500.0, 0.04, gain=2.0)
    f, h = sosfreqz(mode_sos(mode, 36000.0), worN=np.linspace(100, 17000, 4000), fs=36000.0)
    assert f[np.argmax(np.abs(h))] == pytest.approx(2500.0, rel=0.01)
    assert np.abs(h).max() == pytest.approx(2.0 / (2 * 0.04), rel=0.02)


@pytest.mark.parametrize("model", ["impulse", "2dof"])
def test_resonance_raises_the_spectrum_around_its_centre(model):
    def band_gain(centre):
        spec = outer(model=model, resonances=(Resonance(centre, 0.05),))
        plain = outer(model=model)
        f, p = welch(synthesize([spec, plain], FS, 1.0), fs=FS, nperseg=1024)
        ratio = p[0] / p[1]
        return lambda lo, hi: 10 * np.log10(ratio[(f > lo) & (f < hi)].mean())

    low, high = band_gain(1500.0), band_gain(3500.0)
    assert low(1300, 1700) > 10 and high(3200, 3800) > 10
    assert low(1300, 1700) > low(3200, 3800) + 5
    assert high(3200, 3800) > high(1300, 1700) + 5


def test_every_effect_off_reproduces_the_2dof_model():
    spec = RecordSpec("inner", CATALOGUE["6305"], 20.0, 100.0, model="2dof", defect_length_m=1e-3,
                      defect_depth_m=1e-4, depth_model="paper", initial_phase_rad=0.4, seed=3)
    sim = simulate(spec.bearing_case(), FS, 0.5, transient_s=RECORD_START_S)
    np.testing.assert_allclose(synthesize([spec], FS, 0.5)[0], sim.acceleration_m_s2[0], rtol=0,
                               atol=1e-9 * np.abs(sim.acceleration_m_s2).max())


def test_every_effect_off_is_the_bare_impulse_model():
    spec = outer(initial_phase_rad=0.7)
    settle, n, factor = round(0.1 * FS), round(0.5 * FS), 4
    excitation = impulse_excitation([spec.bearing_case()], RECORD_START_S - settle / FS,
                                    (settle + n + 64) * factor, FS * factor)
    expected = decimate(excitation, factor)[0, settle:settle + n]
    np.testing.assert_allclose(synthesize([spec], FS, 0.5)[0], expected, rtol=1e-12, atol=1e-12)


def test_same_seed_same_record_whatever_the_batch():
    full = outer(slip_jitter=0.015, resonances=(Resonance(2800.0, 0.05),), snr_db=3.0, spike_rate_hz=3,
                 shaft_harmonic_levels=(0.3, 0.1), am_noise_level=0.2, seed=11)
    others = [replace(full, seed=s, fault="inner") for s in (1, 2)] + [healthy(seed=5, model="2dof")]
    alone = synthesize([full], FS, 0.5)[0]
    np.testing.assert_array_equal(synthesize([*others[:2], full, *others[2:]], FS, 0.5)[2], alone)
    assert not np.allclose(synthesize([replace(full, seed=12)], FS, 0.5)[0], alone)


def test_units_g_and_gain():
    spec = outer(snr_db=10.0, resonances=(Resonance(3000.0, 0.05),), seed=4)
    base, in_g, scaled = synthesize([spec, replace(spec, units="g"), replace(spec, gain=7.5)], FS, 0.5)
    np.testing.assert_allclose(base / in_g, STANDARD_GRAVITY, rtol=1e-12)
    np.testing.assert_allclose(scaled, 7.5 * base, rtol=1e-12)


@pytest.mark.parametrize(("snr_db", "colour", "band"), [
    (10.0, 0.0, (0.0, math.inf)),
    (0.0, 1.0, (0.0, math.inf)),
    (-5.0, 0.0, (1500.0, 4000.0)),
    (20.0, 2.0, (200.0, 2000.0)),
])
def test_measured_snr_matches_the_requested(snr_db, colour, band):
    clean = outer(resonances=(Resonance(3000.0, 0.05),), seed=2)
    noisy = replace(clean, snr_db=snr_db, noise_colour=colour, snr_band_low_hz=band[0],
                    snr_band_high_hz=band[1])
    signal, total = synthesize([clean, noisy], FS, 1.0)
    f, p = welch(np.stack([signal, total - signal]), fs=FS, nperseg=1024)
    inside = (f > max(band[0], 1.0)) & (f <= min(band[1], FS / 2))
    measured = 10 * np.log10(p[0, inside].sum() / p[1, inside].sum())
    assert measured == pytest.approx(snr_db, abs=1.0)


def test_noise_colour_tilts_the_spectrum():
    clean = outer(seed=2)
    signal, white, pink = synthesize([clean, replace(clean, snr_db=0.0),
                                      replace(clean, snr_db=0.0, noise_colour=1.0)], FS, 2.0)
    f, p = welch(np.stack([white - signal, pink - signal]), fs=FS, nperseg=1024)
    tilt = [10 * np.log10(q[(f > 100) & (f < 200)].mean() / q[(f > 2000) & (f < 4000)].mean()) for q in p]
    assert abs(tilt[0]) < 1.5
    # Pink: 10 dB per decade, log10(3000 / 150) = 1.3 decades.
    assert tilt[1] == pytest.approx(13.0, abs=2.0)


def test_shaft_harmonics_in_a_healthy_record():
    levels = (1.0, 0.5, 0.3, 0.3, 0.2, 0.2, 0.1, 0.1, 0.1, 0.1)
    base = healthy(seed=6, snr_db=20.0)
    x, plain = synthesize([replace(base, shaft_harmonic_levels=levels), base], FS, 2.0)
    f, s = amplitude_spectrum(x - plain)
    reference = plain.std()
    for k, level in enumerate(levels, 1):
        assert line_amplitude(f, s, k * SHAFT_HZ) == pytest.approx(level * reference, rel=0.1)
    f, s = amplitude_spectrum(x)
    for k in range(1, len(levels) + 1):
        assert line_amplitude(f, s, k * SHAFT_HZ) > 3 * np.median(s[(f > 5) & (f < 300)])


def test_electrical_lines_appear():
    base = healthy(seed=7, snr_db=10.0)
    x = synthesize([replace(base, line_frequency_hz=60.0, line_level=0.5, line_harmonic_levels=(0.25,))],
                   FS, 2.0)[0]
    f, s = amplitude_spectrum(x)
    floor = np.median(s[(f > 20) & (f < 400)])
    assert line_amplitude(f, s, 60.0) > 10 * floor
    assert line_amplitude(f, s, 120.0) > 5 * floor
    assert line_amplitude(f, s, 240.0) < 3 * floor  # no 4th harmonic was asked for


def test_tone_at_a_non_integer_order_with_sidebands():
    tone = Tone(order=23.37, level=0.5, sideband_order=1.0, sideband_ratio=0.5, n_sidebands=2)
    base = healthy(seed=8)
    x, plain = synthesize([replace(base, tones=(tone,)), base], FS, 2.0)
    f, s = amplitude_spectrum(x - plain)
    carrier = line_amplitude(f, s, 23.37 * SHAFT_HZ)
    assert carrier == pytest.approx(0.5 * plain.std(), rel=0.1)
    for m in (-2, -1, 1, 2):
        sideband = line_amplitude(f, s, (23.37 + m) * SHAFT_HZ)
        assert sideband == pytest.approx(carrier * 0.5 ** abs(m), rel=0.15)
    assert line_amplitude(f, s, 23.0 * SHAFT_HZ) < 0.05 * carrier


def test_spikes_are_isolated():
    base = healthy(seed=9)
    rate = 5.0
    x, plain = synthesize([replace(base, spike_rate_hz=rate, spike_level=20.0), base], FS, 4.0)
    active = np.abs(x - plain) > 1e-3 * plain.std()
    edges = np.flatnonzero(np.diff(active.astype(int)))
    starts, ends = edges[::2], edges[1::2]
    assert 0 < len(starts) < 4 * rate * 3
    assert ((ends - starts) / FS).max() < 3e-3           # each lasts a few ms
    assert (np.diff(starts) / FS).min() > 0.015           # and stands alone
    assert np.abs(x - plain).max() > 5 * plain.std()


def test_modulated_noise_shows_its_modulation_in_the_envelope():
    from scipy.signal import hilbert

    base = healthy(seed=10, resonances=(Resonance(3000.0, 0.05),))
    x, plain = synthesize([replace(base, am_noise_level=3.0, am_noise_depth=0.8, am_noise_order=1.0), base],
                          FS, 2.0)
    env = np.abs(hilbert(x - plain)) ** 2
    f, s = amplitude_spectrum(env - env.mean())
    assert line_amplitude(f, s, SHAFT_HZ) > 10 * np.median(s[(f > 5) & (f < 200)])
    assert (x - plain).std() == pytest.approx(3.0 * plain.std(), rel=0.01)


@pytest.mark.parametrize("order", [0.5, 1.0])
def test_rub_impacts_fill_the_envelope_with_multiples_of_their_rate(order):
    """Impacts every 1 / order turns ring the resonance: the envelope shows k x order shaft
    orders, half orders included at 0.5 / turn, and none at 1 / turn."""
    from scipy.signal import hilbert

    base = healthy(seed=10, resonances=(Resonance(3000.0, 0.05),))
    x, plain = synthesize([replace(base, rub_level=2.0, rub_order=order, rub_jitter=0.0), base], FS, 4.0)
    assert (x - plain).std() == pytest.approx(2.0 * plain.std(), rel=0.01)
    env = np.abs(hilbert(x - plain)) ** 2
    f, s = amplitude_spectrum(env - env.mean())
    floor = np.median(s[(f > 5) & (f < 200)])
    for k in (1, 2, 3):
        assert line_amplitude(f, s, k * order * SHAFT_HZ) > 10 * floor
    half_orders = [line_amplitude(f, s, (k + 0.5) * SHAFT_HZ) for k in (0, 1, 2)]
    assert (min(half_orders) > 10 * floor) == (order == 0.5)


def test_rub_impacts_fall_once_per_period_of_the_shaft_angle():
    from ballpass.simulate.confounders import rub_impacts

    angle = 2 * np.pi * 25.0 * np.arange(90_000) / FS        # 10 s at 25 Hz: 250 turns
    exact = rub_impacts(angle, 0.5, 0.0, np.random.default_rng(0))
    spacing = np.diff(np.flatnonzero(exact))
    assert exact.sum() in (124, 125) and np.all(np.abs(spacing - 2 * FS / 25.0) <= 1)
    jittered = rub_impacts(angle, 0.5, 0.02, np.random.default_rng(0))
    assert abs(jittered.sum() - exact.sum()) <= 1 and np.std(np.diff(np.flatnonzero(jittered))) > 5


def test_cage_rate_modulation_puts_a_cage_line_in_the_envelope():
    from scipy.signal import hilbert

    from ballpass.simulate.kinematics import fault_frequencies

    base = healthy(seed=10, resonances=(Resonance(3000.0, 0.05),), am_noise_level=3.0,
                   am_noise_depth=0.5, am_noise_order=1.0, cage_slip=0.01)
    cage_hz = fault_frequencies(GEOMETRY, SHAFT_HZ)["ftf"] * 0.99
    x, shaft_only, plain = synthesize(
        [replace(base, cage_noise_depth=0.3), base, replace(base, am_noise_level=0.0)], FS, 4.0)
    spectra = []
    for record in (x, shaft_only):
        env = np.abs(hilbert(record - plain)) ** 2
        f, s = amplitude_spectrum(env - env.mean())
        spectra.append(line_amplitude(f, s, cage_hz) / np.median(s[(f > 5) & (f < 200)]))
    assert spectra[0] > 5 and spectra[0] > 4 * spectra[1], spectra


def test_speed_fluctuation_spreads_high_shaft_harmonics():
    base = healthy(seed=12, shaft_harmonic_levels=(0.0,) * 9 + (1.0,))
    steady, varying = synthesize([base, replace(base, speed_fluctuation=0.03, speed_fluctuation_hz=1.0)],
                                 FS, 2.0)
    f, s_steady = amplitude_spectrum(steady)
    _, s_varying = amplitude_spectrum(varying)
    assert line_amplitude(f, s_varying, 10 * SHAFT_HZ) < 0.5 * line_amplitude(f, s_steady, 10 * SHAFT_HZ)


def test_fault_order_next_to_a_shaft_harmonic_stays_distinct():
    # d/D chosen so BPFO = 3.05 orders, 1.7 % from the 3rd shaft harmonic.
    from ballpass.simulate.geometry import BearingGeometry
    from ballpass.simulate.kinematics import fault_orders

    ratio = 1 - 2 * 3.05 / 7
    geometry = BearingGeometry(n_balls=7, ball_diameter_m=ratio * 0.05, pitch_diameter_m=0.05)
    assert fault_orders(geometry).bpfo == pytest.approx(3.05)
    spec = RecordSpec("outer", geometry, SHAFT_HZ, 500.0, defect_length_m=5e-4,
                      shaft_harmonic_levels=(0.0, 0.0, 0.5), seed=13)
    f, s = amplitude_spectrum(synthesize([spec], FS, 4.0)[0])
    near = (f > 2.9 * SHAFT_HZ) & (f < 3.2 * SHAFT_HZ)
    floor = np.median(s[near])
    assert line_amplitude(f, s, 3.0 * SHAFT_HZ) > 10 * floor
    assert line_amplitude(f, s, 3.05 * SHAFT_HZ) > 10 * floor


def test_band_power_of_the_whole_band_is_the_variance():
    """Parseval: over all frequencies (DC left out) the band power is the variance, the
    Nyquist bin of an even-length record counted once, as an alternating sequence shows."""
    from ballpass.simulate.noise import band_power

    rng = np.random.default_rng(0)
    for x in (rng.normal(size=1000) + 3.0, rng.normal(size=1001), (-1.0) ** np.arange(1000)):
        assert float(band_power(x, 1000.0)) == pytest.approx(x.var(), rel=1e-12)
