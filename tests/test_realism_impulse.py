"""Physics of the phenomenological impulse model and of the static load sharing it uses."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.dynamics import BearingCase, Defect
from ballpass.simulate.hertz import BALL_EXPONENT, load_deflection_constant
from ballpass.simulate.impulse_model import EXIT_IMPACT_S, passage_kernel, record_excitation
from ballpass.simulate.kinematics import fault_orders
from ballpass.simulate.load_zone import load_sharing
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

FS = 9000.0
GEOMETRY = CATALOGUE["6205"]


def band_rms(x: np.ndarray, band=(2000.0, 4000.0)) -> np.ndarray:
    return sosfiltfilt(butter(4, band, btype="bandpass", fs=FS, output="sos"), x, axis=-1).std(axis=-1)


def test_load_sharing_of_the_paper_bearing():
    # Patil et al. (2010): about 16.5 um and a load zone of about +-47 degrees at 100 N.
    sharing = load_sharing(CATALOGUE["6305"], 100.0)
    assert sharing.displacement_m == pytest.approx(16.5e-6, rel=0.03)
    assert math.degrees(sharing.zone_half_angle_rad) == pytest.approx(47.0, abs=3.0)
    loads = sharing.relative_ball_load(np.array([0.0, math.radians(60), math.pi]))
    assert loads == pytest.approx([1, 0, 0], abs=0.01)


def test_load_zone_widens_without_clearance_and_under_load():
    tight = replace(GEOMETRY, radial_clearance_m=0.0)
    assert math.degrees(load_sharing(tight, 500.0).zone_half_angle_rad) == pytest.approx(90.0)
    heavy, light = load_sharing(GEOMETRY, 5000.0), load_sharing(GEOMETRY, 100.0)
    assert heavy.zone_half_angle_rad > light.zone_half_angle_rad


def test_passage_kernel_has_zero_net_impulse_and_exit_after_the_passage():
    fs = 36000.0
    for passage_s, kappa in ((2e-3, 5.0), (3e-4, 0.2), (2e-5, 1.0)):
        kernel = passage_kernel(passage_s, kappa, fs)
        assert kernel.sum() == pytest.approx(0.0, abs=1e-9 * np.abs(kernel).sum())
        exit_time = np.argmin(kernel) / fs
        assert exit_time == pytest.approx(passage_s + EXIT_IMPACT_S / 2, abs=1.5 / fs)
    # A shallow pit unloads the ball only partly.
    assert passage_kernel(2e-3, 0.2, fs).max() == pytest.approx(0.2, rel=0.05)
    assert passage_kernel(2e-3, 5.0, fs).max() == pytest.approx(1.0)


def test_one_passage_per_ball_pass():
    case = BearingCase(GEOMETRY, 25.0, 500.0, Defect("outer", 5e-4, 1e-3), cage_slip=0.03)
    x = record_excitation(case, 0.0, 36000, 36000.0, compliance_gain=0.0)
    exits = np.flatnonzero((x[1:-1] < x[:-2]) & (x[1:-1] <= x[2:]) & (x[1:-1] < 0.5 * x.min()))
    expected = fault_orders(GEOMETRY).bpfo * 25.0 * (1 - 0.03)
    assert len(exits) == pytest.approx(expected, abs=1.5)
    assert np.diff(exits).mean() / 36000.0 == pytest.approx(1 / expected, rel=0.01)


def test_outer_defect_out_of_the_load_zone_is_silent():
    base = RecordSpec("outer", GEOMETRY, 25.0, 500.0, defect_length_m=1e-3,
                      resonances=(Resonance(3000.0, 0.05),))
    under, opposite, sound = synthesize([base, replace(base, defect_angle_rad=math.pi),
                                         RecordSpec("healthy", GEOMETRY, 25.0, 500.0,
                                                    resonances=base.resonances)], FS, 0.5)
    assert band_rms(opposite) == pytest.approx(band_rms(sound), rel=1e-6)
    assert band_rms(under) > 100 * band_rms(opposite)


def test_resonance_band_level_grows_with_defect_length():
    lengths = (1e-4, 3e-4, 1e-3, 2e-3)
    specs = [RecordSpec("outer", GEOMETRY, 10.0, 500.0, defect_length_m=length,
                        resonances=(Resonance(3000.0, 0.05),)) for length in lengths]
    assert np.all(np.diff(band_rms(synthesize(specs, FS, 1.0))) > 0)


@pytest.mark.parametrize("length", [5e-4, 1e-3, 2e-3])
def test_entry_and_exit_are_a_passage_time_apart(length):
    # Direct path only, at a high rate: each passage is a dip (the ball unloads from its
    # entry) closed by the sharp exit re-stress, L / v later.
    fs = 96000.0
    spec = RecordSpec("outer", GEOMETRY, 10.0, 500.0, defect_length_m=length, compliance_gain=0.0)
    x = synthesize([spec], fs, 0.3)[0]
    exits = np.flatnonzero((x[1:-1] < x[:-2]) & (x[1:-1] <= x[2:]) & (x[1:-1] < 0.5 * x.min())) + 1
    unloaded = x > 0.01 * x.max()
    spacings = []
    for end in exits:
        start = end
        while start > 0 and not unloaded[start - 1]:  # back through the exit pulse
            start -= 1
        while start > 0 and unloaded[start - 1]:  # and through the dip to the entry
            start -= 1
        spacings.append((end - start) / fs)
    speed = fault_orders(GEOMETRY).ftf * 2 * math.pi * 10.0 * GEOMETRY.outer_race_diameter_m / 2
    assert np.median(spacings) == pytest.approx(length / speed + EXIT_IMPACT_S / 2, rel=0.05, abs=3 / fs)


def test_healthy_bearing_vibrates_weakly_at_bpfo():
    healthy, faulty = synthesize([RecordSpec("healthy", GEOMETRY, 25.0, 500.0),
                                  RecordSpec("outer", GEOMETRY, 25.0, 500.0, defect_length_m=5e-4)], FS, 2.0)
    window = np.hanning(len(healthy))
    spectrum = np.abs(np.fft.rfft(healthy * window))
    f = np.fft.rfftfreq(len(healthy), 1 / FS)
    bpfo = fault_orders(GEOMETRY).bpfo * 25.0
    line = spectrum[np.abs(f - bpfo) < 1.0].max()
    assert line > 100 * np.median(spectrum[(f > 10) & (f < 1000)])
    assert healthy.std() < 0.01 * faulty.std()
    no_compliance = synthesize([RecordSpec("healthy", GEOMETRY, 25.0, 500.0, compliance_gain=0.0)], FS, 0.2)
    assert not no_compliance.any()


def test_shallow_pit_unloads_the_ball_by_one_and_a_half_depths_over_its_hertz_deflection():
    """A pit shallower than the Hertz deflection unloads the ball only partly: the deficit of the
    entry peaks at ``kappa Q`` with ``kappa = 1.5 h / delta_0``, ``delta_0 = (Q / K)^(1/n)`` the
    deflection the ball carries (an outer defect at the centre of the load zone: ``Q = Q_max``)."""
    defect = Defect("outer", 2e-3, 3e-6)
    case = BearingCase(GEOMETRY, 25.0, 500.0, defect)
    q_max = load_sharing(GEOMETRY, 500.0).max_ball_load_n
    delta0 = (q_max / load_deflection_constant(GEOMETRY)) ** (1 / BALL_EXPONENT)
    kappa = 1.5 * defect.effective_depth_m(GEOMETRY.ball_diameter_m) / delta0
    assert kappa < 1  # a shallow pit: the deficit never reaches the whole ball load
    x = record_excitation(case, 0.0, 18000, 36000.0, compliance_gain=0.0)
    assert x.max() == pytest.approx(kappa * q_max / case.mass_kg, rel=0.05)


def test_slip_jitter_displaces_each_passage_by_its_share_of_the_ball_pass_period():
    """Every passage is moved off its uniform grid by an independent Gaussian offset of rms
    ``slip_jitter`` impact periods: for an outer defect, ``slip_jitter / BPFO`` seconds."""
    fs, jitter = 36000.0, 0.1
    case = BearingCase(GEOMETRY, 25.0, 500.0, Defect("outer", 5e-4, 1e-3), slip_jitter=jitter, seed=2)
    x = record_excitation(case, 0.0, int(2 * fs), fs, compliance_gain=0.0)
    exits = np.flatnonzero((x[1:-1] < x[:-2]) & (x[1:-1] <= x[2:]) & (x[1:-1] < 0.5 * x.min())) + 1
    bpfo = fault_orders(GEOMETRY).bpfo * 25.0
    number = np.arange(len(exits))  # offsets of a tenth of a period keep the passages in order
    assert len(exits) == pytest.approx(2 * bpfo, abs=1.5)
    grid = np.polyval(np.polyfit(number, exits / fs, 1), number)
    assert np.std(exits / fs - grid) == pytest.approx(jitter / bpfo, rel=0.25)
