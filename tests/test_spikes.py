"""Isolated spikes: found against the recording's robust spread and its own impacts' peaks, gated."""

from __future__ import annotations

import numpy as np

from ballpass.diagnose.spikes import GATE_S, PEAK_QUANTILE, SPIKE_SIGMA, isolated_spikes

FS = 12000.0


def test_gaussian_noise_and_a_sinusoid_hold_no_spike():
    rng = np.random.default_rng(0)
    assert isolated_spikes(rng.standard_normal(2_000_000), FS) is None
    t = np.arange(120_000) / FS
    assert isolated_spikes(5.0 + np.sin(2 * np.pi * 50.0 * t), FS) is None    # an offset is no spike
    assert isolated_spikes(np.zeros(1000), FS) is None


def test_spikes_are_counted_sized_and_gated_either_side():
    rng = np.random.default_rng(1)
    x = rng.standard_normal(120_000)
    at = np.array([1000, 50_000, 50_003, 119_999])
    x[at] = [40.0, -25.0, 30.0, 60.0]
    spikes = isolated_spikes(x, FS)
    assert spikes.count == 4 and 55 < spikes.peak_sigma < 65
    half = round(GATE_S * FS)
    assert spikes.gate[1000 - half:1000 + half + 1].all() and not spikes.gate[1000 - half - 1]
    assert spikes.gate.sum() == 2 * (2 * half + 1) + 3 + (half + 1)    # the overlapping gates merge
    cleaned = spikes.removed_from(x)
    assert np.abs(cleaned).max() < SPIKE_SIGMA and (cleaned[spikes.gate] == 0).all()
    assert np.array_equal(cleaned[~spikes.gate], (x - np.median(x))[~spikes.gate])


def test_impacts_recurring_in_many_milliseconds_are_the_recordings_own_not_spikes():
    """Impacts 40 times the noise in 3 % of the milliseconds set the quantile of the peaks: they
    are a fault's, not spikes; a few much stronger samples among them are spikes."""
    x = np.random.default_rng(2).standard_normal(120_000)
    period = round(GATE_S * FS / (3 * (1 - PEAK_QUANTILE)))     # one impact in 33 milliseconds
    x[::period] = 40.0
    assert isolated_spikes(x, FS) is None
    x[[5000, 70_001]] = [200.0, -180.0]     # over PEAK_MARGIN (4) x the impacts' 40
    spikes = isolated_spikes(x, FS)
    assert spikes.count == 2 and 190 < spikes.peak_sigma < 210
