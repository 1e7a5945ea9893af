"""The longest stretch of a recording free of dropouts and bursts."""

from __future__ import annotations

import numpy as np
import pytest

from ballpass.diagnose.clean_stretch import BURST_DB, DEAD_DB, longest_clean_stretch
from ballpass.errors import InputError
from ballpass.simulate.catalogue import bearing_by_name
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

FS = 12000.0
SHAFT_HZ = 29.95
BLOCK = round(3 / SHAFT_HZ * FS)


def _fault(fault: str, shaft_hz: float = SHAFT_HZ, duration_s: float = 6.0, seed: int = 1) -> np.ndarray:
    spec = RecordSpec(fault=fault, geometry=bearing_by_name("6205"), shaft_hz=shaft_hz, load_n=500.0,
                      defect_length_m=0.0 if fault == "healthy" else 1e-3,
                      resonances=(Resonance(3000.0, 0.05),), snr_db=20.0, seed=seed)
    return synthesize([spec], FS, duration_s)[0]


@pytest.mark.parametrize("fault, shaft_hz", [("healthy", SHAFT_HZ), ("outer", SHAFT_HZ), ("inner", SHAFT_HZ),
                                             ("ball", SHAFT_HZ), ("outer", 5.0), ("inner", 5.0)])
def test_a_recording_of_a_fault_is_not_spoiled_by_its_own_impacts(fault, shaft_hz):
    """Clear impacts, even a slow shaft's few per second, fill every block of three turns."""
    x = _fault(fault, shaft_hz, duration_s=3 * 8 / shaft_hz + 1)
    assert longest_clean_stretch(x, FS, shaft_hz, 0.5) == (0, x.size, None)


def test_a_dropout_is_cut_and_named_in_seconds():
    x = _fault("outer")
    x[2 * BLOCK * 5:2 * BLOCK * 8] = 0.0             # 1.0-1.6 s silent (blocks of 0.1 s)
    start, stop, warning = longest_clean_stretch(x, FS, SHAFT_HZ, 0.5)
    assert (start, stop) == (2 * BLOCK * 8, x.size)
    assert "spoiled at 1.0-1.6 s (dead, silent)" in warning and "stretch, 1.6-6.0 s" in warning
    x[2 * BLOCK * 5:2 * BLOCK * 8] = 10 ** (-(DEAD_DB + 5) / 20) * np.std(x) * np.sin(np.arange(6 * BLOCK))
    assert "(dead, " in longest_clean_stretch(x, FS, SHAFT_HZ, 0.5).warning     # a dead sensor's hiss
    y = _fault("outer")
    y[BLOCK * 10:BLOCK * 45] = 0.0                        # dead for most of the recording
    start, stop, warning = longest_clean_stretch(y, FS, SHAFT_HZ, 0.5)
    assert (start, stop) == (BLOCK * 45, y.size) and "1.0-4.5 s (dead, silent)" in warning


def test_a_step_spoils_only_its_own_block():
    x = _fault("healthy")
    x[round(4.05 * FS):] += 1000 * np.std(x)
    start, stop, warning = longest_clean_stretch(x, FS, SHAFT_HZ, 0.5)
    step_block = round(4.05 * FS) // BLOCK
    assert (start, stop) == (0, step_block * BLOCK)
    assert "dB over the rest" in warning and warning.count(" s (") == 1


def test_a_burst_just_under_the_limit_is_kept():
    x = _fault("healthy")
    block = slice(20 * BLOCK, 21 * BLOCK)
    x[block] *= 10 ** ((BURST_DB - 3) / 20) * np.std(x) / np.std(x[block])
    assert longest_clean_stretch(x, FS, SHAFT_HZ, 0.5).warning is None
    x[block] *= 10 ** (6 / 20)
    assert "a burst, 23 dB over the rest" in longest_clean_stretch(x, FS, SHAFT_HZ, 0.5).warning


def test_no_clean_stretch_long_enough_is_refused():
    x = _fault("outer")
    for k in range(0, x.size // BLOCK, 3):              # a dropout every third block
        x[k * BLOCK:(k + 1) * BLOCK] = 0.0
    with pytest.raises(InputError, match=r"no stretch between is 0.5 s long; check the sensor"):
        longest_clean_stretch(x, FS, SHAFT_HZ, 0.5)
    short = _fault("outer", duration_s=0.5)               # under 8 blocks: not checked
    short[:BLOCK] = 0.0
    assert longest_clean_stretch(short, FS, SHAFT_HZ, 0.5) == (0, short.size, None)


def test_a_long_loud_stretch_is_the_machine_not_a_burst():
    """Two seconds at 30 dB over the rest (a fault showing at part of the load) are not cut."""
    x = _fault("healthy")
    x[round(2.0 * FS):round(4.0 * FS)] *= 10 ** (30 / 20)
    assert longest_clean_stretch(x, FS, SHAFT_HZ, 0.5).warning is None
    x[round(5.0 * FS):round(5.5 * FS)] *= 10 ** (30 / 20)          # half a second of it is a burst
    assert "5.0-5.5 s (a burst" in longest_clean_stretch(x, FS, SHAFT_HZ, 0.5).warning
