"""Half orders of the shaft in the envelope (looseness, rubs) are named, and fault combs are not."""

from __future__ import annotations

import numpy as np
import pytest

from ballpass.diagnose.features import envelope_evidence
from ballpass.diagnose.looseness import HALF_ORDERS, fault_explained, looseness_warning
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.kinematics import fault_orders
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

FS, SHAFT_HZ, DURATION_S = 12_000.0, 25.0, 8.0
GEOMETRY = CATALOGUE["6205"]


def evidence(fault: str = "healthy", **kw):
    spec = RecordSpec(fault, GEOMETRY, SHAFT_HZ, 500.0, defect_length_m=0.0 if fault == "healthy" else 5e-4,
                      resonances=(Resonance(3000.0, 0.05),), snr_db=20.0, slip_jitter=0.005, seed=3, **kw)
    return envelope_evidence(synthesize([spec], FS, DURATION_S)[0], FS, SHAFT_HZ, GEOMETRY)


def test_knocks_every_second_turn_are_named_with_their_half_orders():
    warning = looseness_warning(evidence(rub_level=1.0, rub_order=0.5))
    assert warning is not None and "half orders" in warning
    assert all(f"{order:g} x" in warning for order in HALF_ORDERS)


def test_half_orders_on_a_strong_inner_faults_sidebands_say_they_may_be_those(tmp_path):
    """A realistic 2 s inner-race record (6205, 1797 rpm) whose slip puts BPFI near 5.5 orders:
    its BPFI - k x shaft sidebands sit on the half orders, read within +-1 Hz, and stand over
    the BPFI line that slip and speed wander smear. The warning names the comb and says that
    it may be those sidebands, which a longer recording separates."""
    from ballpass.cli import main
    from ballpass.diagnose.diagnosis import diagnose_signal
    from ballpass.diagnose.model_store import load_default_model

    path = tmp_path / "inner.npy"
    assert main(["simulate", "--bearing", "6205", "--rpm", "1797", "--fault", "inner", "--size", "0.5",
                 "--realistic", "--model", "impulse", "--fs", "12000", "--duration", "2", "--seed", "13",
                 "--out", str(path)]) == 0
    d = diagnose_signal(np.load(path), 12_000.0, GEOMETRY, load_default_model(), rpm=1797.0)
    assert d.verdict == "inner", d.to_text()
    knock = [w for w in d.warnings if "half orders" in w]
    assert len(knock) == 1 and "of the inner lines or their sidebands" in knock[0], d.warnings


@pytest.mark.parametrize("kw", [{}, {"rub_level": 1.0, "rub_order": 1.0}], ids=["sound", "knock once a turn"])
def test_no_half_orders_no_warning(kw):
    assert looseness_warning(evidence(**kw)) is None


def test_a_fault_whose_lines_sit_on_half_orders_is_not_taken_for_looseness():
    """With the cage slip that puts a 6205's BPFO on 3.5 orders, the outer lines and their shaft
    sidebands (an unbalance) make the half-order comb themselves: it is the fault's."""
    slip = 1.0 - 3.5 / fault_orders(GEOMETRY).bpfo
    ev = evidence("outer", cage_slip=slip, unbalance_ratio=0.4)
    assert ev.found_hz["bpfo"] / SHAFT_HZ == pytest.approx(3.5, abs=0.01)
    assert fault_explained(ev)[HALF_ORDERS.index(3.5)]
    assert looseness_warning(ev) is None


def test_a_knocking_sound_machine_is_not_called_healthy_and_the_report_says_why():
    from ballpass.diagnose.diagnosis import diagnose_signal
    from ballpass.diagnose.model_store import load_default_model

    spec = RecordSpec("healthy", GEOMETRY, SHAFT_HZ, 500.0, resonances=(Resonance(3000.0, 0.05),),
                      snr_db=20.0, seed=3, rub_level=1.0, rub_order=0.5)
    d = diagnose_signal(synthesize([spec], FS, DURATION_S)[0], FS, GEOMETRY, load_default_model(),
                        rpm=SHAFT_HZ * 60)
    assert d.verdict == "uncertain"
    assert any("half orders" in w for w in d.warnings), d.warnings


def _knock_every_second_turn(geometry, rpm: float, fault_level: float, fs_hz: float = 25_600.0,
                             duration_s: float = 4.0, seed: int = 0) -> np.ndarray:
    """Independent of the simulator: impacts every second shaft turn, and an inner-race fault's
    (at BPFI, 1 % jitter, load-zone modulated once a turn) at ``fault_level`` times their rms, both
    ringing 2.5 kHz, over white noise and a 1x and 2x shaft line."""
    rng = np.random.default_rng(seed)
    n = int(fs_hz * duration_s)
    t = np.arange(n) / fs_hz
    shaft_hz = rpm / 60.0
    ring_t = np.arange(int(0.01 * fs_hz)) / fs_hz
    ring = np.exp(-0.04 * 2 * np.pi * 2500.0 * ring_t) * np.sin(2 * np.pi * 2500.0 * ring_t)

    def rung(times_s, amplitudes):
        x = np.zeros(n)
        np.add.at(x, np.minimum((times_s * fs_hz).astype(int), n - 1), amplitudes)
        y = np.convolve(x, ring)[:n]
        return y / y.std()

    knocks = np.arange(0.0, duration_s, 2.0 / shaft_hz)
    x = (rng.standard_normal(n) + np.sin(2 * np.pi * shaft_hz * t) + 0.5 * np.sin(4 * np.pi * shaft_hz * t)
         + 0.5 * rung(knocks, np.ones(knocks.size)))
    if fault_level:
        bpfi_hz = fault_orders(geometry).bpfi * shaft_hz
        count = int(duration_s * bpfi_hz) + 2
        impacts = np.cumsum(np.full(count, 1.0 / bpfi_hz) * (1 + 0.01 * rng.standard_normal(count)))
        impacts = impacts[impacts < duration_s]
        x += fault_level * rung(impacts, 1.0 + 0.8 * np.cos(2 * np.pi * shaft_hz * impacts))
    return x


@pytest.mark.parametrize("bearing", ["6205", "UER204"])
def test_a_knock_every_second_turn_is_not_called_a_fault_while_a_fault_beside_it_is(bearing):
    """A knock every second turn fills every multiple of half the shaft rate, so any family found
    on one reads it (a 6205's BPFI, 5.41 x, is 1.6 % from 5.5 x; a UER204's, 4.94 x, 1.2 % from
    5 x): uncertain, saying why. An inner-race fault whose lines stand above the comb is still
    called."""
    from ballpass.diagnose.diagnosis import diagnose_signal
    from ballpass.diagnose.model_store import load_default_model

    geometry = CATALOGUE[bearing]
    knock = diagnose_signal(_knock_every_second_turn(geometry, 1500.0, 0.0), 25_600.0, geometry,
                            load_default_model(), rpm=1500.0)
    assert knock.verdict == "uncertain"
    assert any("comb of half shaft orders" in r for r in knock.reasons), knock.reasons
    fault = diagnose_signal(_knock_every_second_turn(geometry, 1500.0, 1.0), 25_600.0, geometry,
                            load_default_model(), rpm=1500.0)
    assert fault.verdict == "inner"
