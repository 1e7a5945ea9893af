"""Isolated spikes: found against the recording's robust spread and its own impacts' peaks, gated."""

from __future__ import annotations

import numpy as np

from ballpass.diagnose.spikes import (
    GATE_S,
    MAX_RING_S,
    PEAK_QUANTILE,
    SPIKE_SIGMA,
    isolated_spikes,
    loud_events,
    recurs,
    spikes_left_out,
)
from ballpass.simulate.catalogue import CATALOGUE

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
    assert np.abs(cleaned).max() < SPIKE_SIGMA and np.array_equal(cleaned[~spikes.gate], x[~spikes.gate])
    before, after = 1000 - half - 1, 1000 + half + 1        # bridged straight between its edges
    assert np.allclose(cleaned[before:after + 1], np.linspace(x[before], x[after], after - before + 1))


def test_a_gate_under_a_strong_shaft_line_leaves_no_step():
    """A spike on a 1x line 30 times the noise: zeroed, its gate left two steps of the line's
    size; bridged, the record without the spike is back within the noise."""
    rng = np.random.default_rng(5)
    t = np.arange(120_000) / FS
    clean = 30.0 * np.sin(2 * np.pi * 29.95 * t + 0.4) + rng.standard_normal(t.size)
    spiky = clean.copy()
    spiky[61_234] += 500.0
    spikes = isolated_spikes(spiky, FS)
    assert spikes is not None and spikes.count == 1
    assert np.abs(spikes.removed_from(spiky) - clean).max() < 5.0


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


def test_samples_a_few_times_the_recurring_impacts_are_not_isolated_spikes():
    """A spike must stand PEAK_MARGIN times over the impacts that set the PEAK_QUANTILE quantile
    of the millisecond peaks: two samples at 2.5 times impacts that fill 3 % of the milliseconds
    are the strongest of the machine's own impacts (twice the impacts took a load-modulated
    fault's for spikes), not isolated spikes, though far beyond SPIKE_SIGMA."""
    x = np.random.default_rng(2).standard_normal(120_000)
    period = round(GATE_S * FS / (3 * (1 - PEAK_QUANTILE)))     # one impact in 33 milliseconds
    impact = 40.0
    x[::period] = impact
    strongest = 2.5 * impact
    robust_sd = 1.4826 * np.median(np.abs(x - np.median(x)))
    assert strongest > SPIKE_SIGMA * robust_sd        # a spike by the robust spread alone
    x[[5000, 70_001]] = [strongest, -strongest]
    assert isolated_spikes(x, FS) is None


def test_events_that_keep_phase_with_a_machine_frequency_recur_and_random_ones_do_not():
    rng = np.random.default_rng(3)
    assert not recurs(np.sort(rng.uniform(0, 10, 50)), [5.0, 17.9, 27.1, 23.5], 10.0)
    period = 1 / 17.9 / 1.02                       # 2 % slip, 1 % jitter: a fault's impacts
    times = np.arange(0.05, 10, period)
    times += 0.01 * period * rng.standard_normal(times.size)
    assert recurs(times[::7], [5.0, 17.9], 10.0)    # only every seventh stands out: still its comb
    assert not recurs(times[:2], [17.9], 10.0)


def test_a_knock_once_a_turn_is_the_machines_not_a_spike_to_leave_out():
    """Strong knocks once a turn of a 300 rpm shaft (5 a second, in 0.5 % of the milliseconds)
    stand out as spikes do, but keep phase with the shaft: they are left in (the looseness and
    impulsiveness checks speak for them); the same knocks at random times are left out."""
    rng = np.random.default_rng(4)
    x = rng.standard_normal(120_000)
    periodic, random = x.copy(), x.copy()
    periodic[np.arange(600, x.size, round(FS / 5.0))] += 80.0
    random[np.sort(rng.choice(x.size, 50, replace=False))] += 80.0
    geometry, shaft_hz = CATALOGUE["6205"], 5.0
    assert isolated_spikes(periodic, FS) is not None
    assert spikes_left_out(periodic, FS, geometry, shaft_hz)[1] is None
    cleaned, spikes = spikes_left_out(random, FS, geometry, shaft_hz)
    assert spikes.count == 50 and np.abs(cleaned).max() < SPIKE_SIGMA


def test_a_loud_events_gate_runs_through_its_ring_down_and_a_spikes_does_not():
    """A knock 100 times the noise ringing 3 kHz (5 % damping, 1.1 ms decay) falls under
    SPIKE_SIGMA after 2.3 ms and under 3 deviations after 3.7 ms: the loud event's gate runs on
    over that ring-down (1 ms past its last loud sample it would end at 3.3 ms); a lone
    one-sample spike's gate stays a millisecond either side."""
    rng = np.random.default_rng(7)
    x = rng.standard_normal(120_000)
    t = np.arange(round(0.02 * FS)) / FS
    ring = 100.0 * np.exp(-0.05 * 2 * np.pi * 3000.0 * t) * np.cos(2 * np.pi * 3000.0 * t)
    knock_at, spike_at = 30_000, 90_000
    x[knock_at:knock_at + ring.size] += ring
    x[spike_at] += 60.0
    events = loud_events(x, FS)
    half = round(GATE_S * FS)
    over_noise = np.flatnonzero(np.abs(ring) > 3.0)     # the ring's samples over 3 noise deviations
    assert events.gate[knock_at:knock_at + over_noise[-1]].all()
    assert events.gate[knock_at + over_noise[-1] + 3 * half:].sum() == 2 * half + 1    # the spike's gate
    assert events.gate[spike_at - half:spike_at + half + 1].all()


def test_a_loud_events_gate_runs_on_over_stretches_ringing_over_the_factor_of_the_median():
    """After a knock's loud sample, GATE_S stretches whose rms stands over RING_RMS_FACTOR times
    the recording's median stretch are its ring-down: a ring at 2.5 times the median rms for
    4 stretches is gated to its end, and the gate stops where the noise takes over again."""
    rng = np.random.default_rng(9)
    x = rng.standard_normal(120_000)
    half = round(GATE_S * FS)
    median_rms = np.median(np.sqrt(np.mean(x[:x.size // half * half].reshape(-1, half) ** 2, axis=1)))
    level = 2.5                                  # over RING_RMS_FACTOR (2), under 3
    knock_at = 500 * half                        # the first sample of a stretch
    ring_stop = knock_at + 5 * half              # the ring fills the 4 stretches after the knock's
    t = np.arange(ring_stop - knock_at) / FS     # a quarter-rate tone: rms exact over each stretch
    x[knock_at:ring_stop] = level * median_rms * np.sqrt(2) * np.cos(2 * np.pi * FS / 4 * t + 0.3)
    x[knock_at] = 100.0
    events = loud_events(x, FS)
    assert events.count == 1
    assert events.gate[knock_at - half:ring_stop].all()
    assert events.gate.sum() == ring_stop - (knock_at - half)


def test_a_loud_events_gate_does_not_run_over_silence_or_a_change_of_level():
    """Where most milliseconds are silent (a dropout) every other one stands over the median,
    and after a step in level (a tone that stays) every later one does; neither is a ring-down.
    A loud sample's gate stays a millisecond either side in the first and runs on for at most
    MAX_RING_S in the second (uncapped, it covered the rest of the record, over MAX_GATED, and
    the healthy call would not be read again at all)."""
    rng = np.random.default_rng(8)
    half = round(GATE_S * FS)
    silent = np.concatenate([np.zeros(72_000), rng.standard_normal(48_000)])
    silent[100_000] += 30.0
    events = loud_events(silent, FS)
    assert events.gate.sum() <= events.count * (2 * half + 1)      # each sample's own gate, no more
    stepped = rng.standard_normal(120_000)
    t = np.arange(stepped.size) / FS
    stepped[66_005:] += 6.0 * np.sin(2 * np.pi * 1000.0 * t[66_005:])   # a tone that stays, 4 x the rms
    stepped[66_000] += 100.0                 # a loud sample just before it
    events = loud_events(stepped, FS)
    assert events is not None and events.count == 1
    assert events.gate.sum() <= 2 * half + 1 + round(MAX_RING_S * FS) + half
