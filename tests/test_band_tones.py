"""Dominant steady tones in the demodulation band, and the fault calls their beats would fake."""

from __future__ import annotations

import numpy as np
import pytest
from test_electrical_lines import FS, impact_train, machine

from ballpass.diagnose.band_tones import DOMINANT_SHARE, dominant_tones, without_tones
from ballpass.diagnose.diagnosis import _evidence
from ballpass.diagnose.verdict_checks import weigh_evidence, weigh_tones
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.kinematics import fault_orders

BAND = (1000.0, 4000.0)
RNG = np.random.default_rng(11)


def sine(freq_hz: float, rms: float, n: int, phase: float = 0.0) -> np.ndarray:
    return rms * np.sqrt(2) * np.sin(2 * np.pi * freq_hz * np.arange(n) / FS + phase)


def test_a_dominant_tone_between_bins_is_found_and_subtracted():
    noise = RNG.standard_normal(round(4 * FS))
    x = noise + sine(2345.61, 1.0, noise.size)
    (tone,) = dominant_tones(x, FS, BAND)
    assert tone.freq_hz == pytest.approx(2345.61, abs=0.25)          # 0.25 Hz bins
    assert tone.share > 0.5
    cleaned = without_tones(x, FS, [tone])
    near = slice(2340 * 4, 2351 * 4)                                   # +-5 Hz
    power_near = [np.sum(np.abs(np.fft.rfft(y)[near]) ** 2) for y in (x, cleaned, noise)]
    assert power_near[1] - power_near[2] < 1e-3 * power_near[0]        # 30 dB of the tone gone
    np.testing.assert_allclose(cleaned, noise, atol=0.05)             # and nothing else


def test_noise_weak_tones_and_tones_outside_the_band_are_not_dominant():
    noise = RNG.standard_normal(round(4 * FS))
    assert dominant_tones(noise, FS, BAND) == []
    weak = 0.5 * np.sqrt(DOMINANT_SHARE) * np.sqrt(np.mean(noise ** 2) * 3000 / 6000)
    assert dominant_tones(noise + sine(2000.0, weak, noise.size), FS, BAND) == []
    assert dominant_tones(noise + sine(4500.0, 1.0, noise.size), FS, BAND) == []


def test_evenly_spaced_impacts_under_a_sharp_resonance_are_a_comb_not_tones():
    """Without jitter, impacts at 150 Hz ring a 2 kHz resonance as a few strong lines 150 Hz apart:
    each is dominant alone, none is with the impact rate given."""
    x = impact_train(150.0, 4.0)
    assert dominant_tones(x, FS, BAND)
    assert dominant_tones(x, FS, BAND, comb_hz=150.0) == []


def _with_heterodyne(x: np.ndarray, bpfi_hz: float) -> np.ndarray:
    """A steady tone 3 times the machine's rms, and two weak lines (of the many a real machine has)
    about 1 BPFI above it and 2 below: their beats with the tone put lines near BPFI and 2 BPFI in
    the envelope (and their own beat, 35 dB weaker, one near 3 BPFI)."""
    tone_hz, rms = 2750.3, x.std()
    others = sum(sine(tone_hz + k * bpfi_hz * 1.003, 0.05 * rms, x.size, k) for k in (1, -2))
    return x + sine(tone_hz, 3 * rms, x.size) + others


@pytest.mark.parametrize("seed", range(2))
def test_inner_lines_made_by_a_tone_are_not_evidence_and_a_real_fault_keeps_its_call(seed):
    geometry, shaft_hz = CATALOGUE["6205"], 1797.0 / 60
    bpfi_hz = fault_orders(geometry).bpfi * shaft_hz
    for fault, kept in (("healthy", "uncertain"), ("inner", "inner")):
        x = _with_heterodyne(machine(fault, 1797.0, seed), bpfi_hz)
        ev, lines = _evidence(x, FS, shaft_hz, geometry)
        assert weigh_evidence("inner", lines, ev) == ("inner", None)        # the lines stand out
        band = tuple(ev.band.band_hz[0])

        def find(comb_hz, x=x, band=band):
            return dominant_tones(x, FS, band, comb_hz)

        def evidence_without(tones, x=x):
            return _evidence(without_tones(x, FS, tones), FS, shaft_hz, geometry)

        verdict, reason = weigh_tones("inner", ev, find, evidence_without)
        assert verdict == kept, reason
        if kept == "uncertain":
            assert "steady tone in the demodulation band (2750 Hz" in reason
