"""Line-frequency tones in the demodulation band, and the fault calls their beats would fake."""

from __future__ import annotations

import numpy as np
import pytest

from ballpass.datasets.sampling import realistic_spec
from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.electrical_lines import line_frequency_tones
from ballpass.diagnose.features import envelope_evidence
from ballpass.diagnose.model_store import load_default_model
from ballpass.diagnose.verdict_checks import weigh_electrical
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.confounders import rectifier_harmonics, rectifier_orders
from ballpass.simulate.kinematics import fault_orders
from ballpass.simulate.records import synthesize

FS = 12_000.0
RECTIFIER_HARMONICS = rectifier_orders(50.0, 1400.0, 2500.0)
"""Harmonics 6k +- 1 of the line frequency (a six-pulse rectifier's), 1.45-2.45 kHz at 50 Hz."""


def tones(line_hz: float, duration_s: float, harmonics=RECTIFIER_HARMONICS) -> np.ndarray:
    """The rectifier's tones at rms 1 / sqrt(2)."""
    t = np.arange(round(duration_s * FS)) / FS
    return rectifier_harmonics(t, line_hz, harmonics, np.random.default_rng(7)) / np.sqrt(2)


def test_rectifier_tones_are_the_6k_pm_1_harmonics_in_the_range_at_unit_rms():
    orders = rectifier_orders(60.0, 1000.0, 3000.0)
    assert orders == (17, 19, 23, 25, 29, 31, 35, 37, 41, 43, 47, 49)
    t = np.arange(round(4 * FS)) / FS
    x = rectifier_harmonics(t, 60.0, orders, np.random.default_rng(0))
    assert np.std(x) == pytest.approx(1.0, rel=1e-6)
    spectrum = np.abs(np.fft.rfft(x))
    peaks = np.sort(np.argsort(spectrum)[-len(orders):]) / 4.0      # 0.25 Hz bins
    assert tuple(peaks) == tuple(60.0 * h for h in orders)


@pytest.mark.parametrize("line_hz", [50.03, 59.95])
def test_the_harmonics_of_a_line_frequency_are_found_and_it_is_read_off_them(line_hz):
    noise = np.random.default_rng(0).standard_normal(round(4 * FS))
    found = line_frequency_tones(noise + tones(line_hz, 4.0), FS, (1000.0, 3000.0))
    assert found is not None and found.harmonics == RECTIFIER_HARMONICS
    assert found.line_hz == pytest.approx(line_hz, abs=0.01)


def test_noise_two_tones_or_tones_off_any_line_frequency_make_no_grid():
    rng = np.random.default_rng(1)
    noise = rng.standard_normal(round(4 * FS))
    t = np.arange(noise.size) / FS
    assert line_frequency_tones(noise, FS, (1000.0, 3000.0)) is None
    assert line_frequency_tones(noise + 0.3 * tones(50.0, 4.0, (31, 37)), FS, (1000.0, 3000.0)) is None
    scattered = sum(np.sin(2 * np.pi * f * t) for f in rng.uniform(1000.0, 3000.0, 8))
    assert line_frequency_tones(noise + 0.3 * scattered, FS, (1000.0, 3000.0)) is None
    # the tones of a band elsewhere do not count
    assert line_frequency_tones(noise + 0.3 * tones(50.0, 4.0), FS, (3000.0, 5000.0)) is None


def machine(fault: str, rpm: float, seed: int, duration_s: float = 4.0) -> np.ndarray:
    spec = realistic_spec({"fault": fault, "geometry": CATALOGUE["6205"], "shaft_hz": rpm / 60.0,
                           "defect_length_m": 0.0 if fault == "healthy" else 0.5e-3, "snr_db": 10.0},
                          seed)
    return synthesize([spec], FS, duration_s)[0]


def test_a_healthy_machine_whose_bpfo_sits_on_twice_the_line_frequency_is_not_called_faulty():
    """At 1674 rpm a 6205's BPFO is 100.0 Hz: the rectifier harmonics' beats put lines on all its
    harmonics, and the model (which never saw tones in the band) calls it outer-race."""
    rpm = 60.0 * 100.0 / fault_orders(CATALOGUE["6205"]).bpfo
    x = machine("healthy", rpm, seed=3)
    d = diagnose_signal(x + 0.5 * x.std() * tones(50.0, 4.0), FS, CATALOGUE["6205"], load_default_model(),
                        rpm=rpm)
    assert d.fault_type == "outer" and d.verdict == "uncertain"
    assert any("line frequency" in r for r in d.reasons), d.reasons


def test_tones_beside_the_fault_lines_leave_the_call_alone():
    """At 1797 rpm BPFO is 107.4 Hz, off every multiple of 50 Hz: a real fault is still called,
    and a sound machine with the same tones is not doubted for them."""
    model = load_default_model()
    for fault in ("outer", "healthy"):
        x = machine(fault, 1797.0, seed=4)
        d = diagnose_signal(x + 0.5 * x.std() * tones(50.0, 4.0), FS, CATALOGUE["6205"], model, rpm=1797.0)
        assert not any("line frequency" in r for r in d.reasons), d.reasons
        if fault == "outer":
            assert d.verdict == "outer", d.reasons


def impact_train(rate_hz: float, duration_s: float) -> np.ndarray:
    """Ring-downs of a 2 kHz resonance at exactly ``rate_hz``, without jitter, in weak noise: a
    comb of lines at multiples of ``rate_hz`` under the resonance."""
    t = np.arange(round(duration_s * FS)) / FS
    phase = (t * rate_hz) % 1.0 / rate_hz
    rings = np.exp(-phase * 2 * np.pi * 2000.0 * 0.05) * np.sin(2 * np.pi * 2000.0 * phase)
    return rings + 0.05 * np.random.default_rng(2).standard_normal(t.size)


def test_a_fault_comb_on_a_multiple_of_the_line_frequency_is_not_taken_for_electrical_tones():
    """Impacts at exactly 150 Hz put lines on the 3rd, 6th, 9th... harmonics of 50 Hz: the
    fault's own comb explains them, so alone they leave its call as it is; tones between them
    (a rectifier's 6k +- 1) do not."""
    geometry = CATALOGUE["6205"]
    shaft_hz = 150.0 / fault_orders(geometry).bpfo
    x = impact_train(150.0, 4.0)
    ev = envelope_evidence(x, FS, shaft_hz, geometry)
    band = tuple(ev.band.band_hz[0])
    own = line_frequency_tones(x, FS, band)
    assert own is not None and own.off_comb(3) == 0
    assert weigh_electrical("outer", ev, own) == ("outer", None)
    with_tones = line_frequency_tones(x + 0.3 * tones(50.0, 4.0), FS, band)
    verdict, reason = weigh_electrical("outer", ev, with_tones)
    assert verdict == "uncertain" and "line frequency" in reason


def glitches(n: int, rate_hz: float, level: float) -> np.ndarray:
    """A two-sample bipolar glitch (+level, -0.6 level) every 1 / ``rate_hz`` s: the commutation
    spikes of a rectifier, locked to the line frequency."""
    x = np.zeros(n)
    at = np.arange(0, n - 1, round(FS / rate_hz))
    x[at], x[at + 1] = level, -0.6 * level
    return x


def test_pulses_locked_to_the_line_frequency_beside_the_fault_frequency_are_not_a_fault():
    """Glitches at 100 Hz on a sound 6205 whose BPFO the speed puts at 97 Hz: the outer lines are
    read 3 % off, on the glitches' comb, which fills every harmonic of 100 Hz alone."""
    geometry = CATALOGUE["6205"]
    rpm = 60.0 * 97.0 / fault_orders(geometry).bpfo
    x = machine("healthy", rpm, seed=5)
    x = x + glitches(x.size, 100.0, 2 * x.std())
    ev = envelope_evidence(x, FS, rpm / 60.0, geometry)
    found = line_frequency_tones(x, FS, tuple(ev.band.band_hz[0]))
    assert found is not None and found.off_comb(2) == 0        # every tone on the 100 Hz comb
    assert ev.found_hz["bpfo"] == pytest.approx(100.0, abs=0.5)
    verdict, reason = weigh_electrical("outer", ev, found)
    assert verdict == "uncertain" and "3.1% from the 97.0 Hz the speed gives" in reason


def test_pulses_locked_to_the_line_frequency_on_the_fault_frequency_are_warned_of():
    """Glitches at 100 Hz on a sound 6205 whose BPFO the speed puts at 100 Hz too: the outer lines
    are where a fault's would be, and nothing in the envelope tells the two apart, so a call kept
    there says so; a real fault off every multiple of 50 Hz gets no such warning, with the
    line-frequency tones in the band as well."""
    geometry, model = CATALOGUE["6205"], load_default_model()
    rpm = 60.0 * 100.0 / fault_orders(geometry).bpfo
    x = machine("healthy", rpm, seed=5)
    d = diagnose_signal(x + glitches(x.size, 100.0, 2 * x.std()), FS, geometry, model, rpm=rpm)
    assert d.verdict == "outer", d.to_text()      # the pulses make a textbook outer-race comb
    assert any("lie on 2 x the 50.00 Hz line frequency" in w for w in d.warnings), d.to_text()
    x = machine("outer", 1797.0, seed=4)
    fault = diagnose_signal(x + 0.5 * x.std() * tones(50.0, 4.0), FS, geometry, model, rpm=1797.0)
    assert fault.verdict == "outer" and not any("line frequency" in w for w in fault.warnings)
