"""Isolated spikes in a recording: samples far beyond anything its background reaches.

An electrical spike, a cable knock or a stray impact is one short impulse far louder than the
rest. In the squared envelope each is a flat spectrum that raises the background under every
line, so a few of them (five a second at 50 times the signal's rms) bury a weak fault's lines,
while the impulsiveness the model and the checks read trims them on purpose (a sound machine
with a stray knock is still sound; :mod:`~ballpass.diagnose.kurtogram`). Too short and few to
spoil a block of turns (:mod:`~ballpass.diagnose.clean_stretch`), they are found here sample by
sample: far beyond the robust spread of the recording (its median absolute deviation, which
the spikes themselves barely move) and far above the peaks of its own impacts (a fault's
impacts recur, so they set the high quantile of the recording's millisecond peaks; a few
spikes do not) and keeping no phase with the machine's frequencies (a slow fault's strongest
impacts stand out so too, but recur at its rate). They are left out of the analysis, a
millisecond either side bridged by a straight line (:func:`spikes_left_out`), and a warning
names them. Knocks that recur (a few a second, each ringing a few milliseconds) set that
quantile as a fault's impacts do and are not left out; a "healthy" call is read again without
every loud event and its ring-down (:func:`loud_events`), and is doubted when fault lines then
stand out.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ..simulate.geometry import BearingGeometry
from ..simulate.kinematics import fault_orders
from .runs import true_runs

SPIKE_SIGMA = 10.0
"""A sample this many robust standard deviations (1.4826 x the median absolute deviation) from
the median is a spike: Gaussian noise reaches it once in 1e23 samples, and a sound machine's
vibration has its peaks some 3-6 deviations out."""
PEAK_MARGIN = 4.0
"""...and this many times the :data:`PEAK_QUANTILE` quantile of the recording's peaks over
:data:`GATE_S` stretches: a fault's impacts, which recur at its rate, set that quantile, and a
spike stands clear of them (at twice it, the strongest impacts of load-modulated inner-race
and ball faults were taken for spikes: 5 of 240 independent records right -> uncertain)."""
PEAK_QUANTILE = 0.99
"""Quantile of the millisecond peaks that stands for the recording's own impacts (a fault
impacting 20 times a second fills 2 % of the milliseconds)."""
MAX_GATED = 0.2
"""Largest share of a recording the gates of its loud events (:func:`loud_events`) may cover:
beyond it they are the recording (a strongly impulsive fault, nothing but bursts)."""
RECUR_SLIP = 0.03
"""Relative search either side of a machine frequency for a comb the spikes may recur on (a
fault's slip, and a speed a few percent off)."""
RECUR_MARGIN = 6.0
"""How far ``N R^2`` (``N`` spikes, ``R`` the length of their mean phasor at a frequency) must
stand over the log of the frequencies tried for the spikes to recur there: random times give
``N R^2`` about 1 per frequency, so the best of ``M`` tried about ``ln M``, and e^-6 is the
chance to pass it by luck."""
RING_RMS_FACTOR = 2.0
"""A loud event's gate runs on while the rms over :data:`GATE_S` stays this many times the
recording's median one (Gaussian noise reaches it in about 1e-5 of the stretches at 12 kHz,
12 samples each; 1e-4 at 9 kHz)."""
MAX_RING_S = 0.02
"""Longest ring-down a loud event's gate runs on for (s): the decay time (to 1/e) of a mode
damped 1 % at 800 Hz; a level that stays up longer is a change in the recording, not a ring."""
GATE_S = 1e-3
"""Time gated either side of a spike sample (s): an impulse's ring in a structure damped a few
percent lasts about a millisecond at a few kHz."""


class Spikes(NamedTuple):
    """The isolated spikes of a recording: how many samples are spikes, the largest in robust
    standard deviations, and the gate (True near a spike)."""

    count: int
    peak_sigma: float
    gate: np.ndarray

    def removed_from(self, signal: np.ndarray) -> np.ndarray:
        """``signal`` (the one they were found in) bridged straight across each gate, from the
        last sample before it to the first after: zeroed instead, a gate under a strong shaft
        line would leave two steps as large as the line, new impulses in the envelope."""
        x = np.asarray(signal, dtype=np.float64)
        kept = np.flatnonzero(~self.gate)
        if kept.size == 0:
            return np.zeros_like(x)
        out = x.copy()
        out[self.gate] = np.interp(np.flatnonzero(self.gate), kept, x[kept])
        return out

    def times_s(self, fs_hz: float) -> np.ndarray:
        """The middle of each gated stretch (s): one per spike, or per cluster of spike samples."""
        starts, stops = true_runs(self.gate)
        return (starts + stops - 1) / 2.0 / fs_hz

    @property
    def warning(self) -> str:
        """One sentence naming the spikes left out."""
        return (f"{self.count} isolated spike sample(s), up to {self.peak_sigma:.0f} times the recording's "
                "typical level and far above its own impacts, were left out of the analysis "
                f"({GATE_S * 1e3:g} ms either side bridged): electrical spikes or knocks that would bury "
                "the fault lines; check the sensor's cable and grounding")


def spikes_left_out(signal: np.ndarray, fs_hz: float, geometry: BearingGeometry,
                    shaft_hz: float) -> tuple[np.ndarray, Spikes | None]:
    """``signal`` (at ``fs_hz``, Hz) with its isolated spikes gated out (:meth:`Spikes.removed_from`),
    and the spikes; None, and ``signal`` as it is, when there is none, or when they recur on the
    shaft, cage or a fault frequency of ``geometry`` turning at ``shaft_hz`` (Hz): then they are
    the machine's, a slow fault's strongest impacts or a knock once a turn, not accidents."""
    spikes = isolated_spikes(signal, fs_hz)
    if spikes is None:
        return signal, None
    machine_hz = list(fault_orders(geometry).in_hz(shaft_hz).values())
    if recurs(spikes.times_s(fs_hz), machine_hz, len(signal) / fs_hz):
        return signal, None
    return spikes.removed_from(signal), spikes


def recurs(times_s: np.ndarray, frequencies_hz: Sequence[float], duration_s: float) -> bool:
    """Whether events at ``times_s`` (s, in a recording of ``duration_s``) keep phase with one of
    ``frequencies_hz`` (Hz), searched :data:`RECUR_SLIP` either side in steps that turn the
    phase an eighth of a cycle over the recording (:data:`RECUR_MARGIN`)."""
    if len(times_s) < 3:
        return False
    step_hz = 1.0 / (8.0 * duration_s)
    trial_hz = np.concatenate([np.arange(f * (1 - RECUR_SLIP), f * (1 + RECUR_SLIP), step_hz)
                               for f in frequencies_hz if f > 0])
    if trial_hz.size == 0:
        return False
    phasors = np.exp(2j * np.pi * trial_hz[:, None] * np.asarray(times_s)[None, :]).mean(axis=1)
    return bool(len(times_s) * np.max(np.abs(phasors)) ** 2 > np.log(trial_hz.size) + RECUR_MARGIN)


def isolated_spikes(signal: np.ndarray, fs_hz: float) -> Spikes | None:
    """The spikes of ``signal`` (at ``fs_hz``, Hz), each gated :data:`GATE_S` either side; None
    when there is none. Spikes in more than 1 - :data:`PEAK_QUANTILE` of the milliseconds set
    the quantile themselves: they are the recording's own impacts, not accidents in it."""
    return _gated(_centred(signal), fs_hz, peak_margin=PEAK_MARGIN)


def loud_events(signal: np.ndarray, fs_hz: float) -> Spikes | None:
    """Every sample of ``signal`` (at ``fs_hz``, Hz) :data:`SPIKE_SIGMA` robust deviations out,
    recurring or not (a fault's strongest impacts, knocks ringing a few milliseconds), gated
    :data:`GATE_S` either side and on through their ring-down (:func:`_through_ring_down`; left
    in, a knock's ring kept the kurtogram on its band): what a "healthy" call must survive without
    (:func:`~ballpass.diagnose.verdict_checks.weigh_loud_events`). None when there is none, or
    when the gates cover more than :data:`MAX_GATED` of it (then they are the recording)."""
    x = _centred(signal)
    events = _gated(x, fs_hz, peak_margin=0.0)
    if events is None:
        return None
    events = events._replace(gate=_through_ring_down(events.gate, x, fs_hz))
    return None if events.gate.mean() > MAX_GATED else events


def _centred(signal: np.ndarray) -> np.ndarray:
    """``signal`` as float64 less its median."""
    x = np.asarray(signal, dtype=np.float64)
    return x - np.median(x)


def _gate_samples(fs_hz: float) -> int:
    """Samples in :data:`GATE_S` at ``fs_hz`` (Hz), at least one."""
    return max(1, round(GATE_S * fs_hz))


def _stretches(x: np.ndarray, half: int) -> np.ndarray:
    """``x`` cut into consecutive stretches of ``half`` samples (the :data:`GATE_S` ones), shape
    ``(len(x) // half, half)``; the samples after the last whole one are left out."""
    n_stretches = x.size // half
    return x[:n_stretches * half].reshape(n_stretches, half)


def _through_ring_down(gate: np.ndarray, x: np.ndarray, fs_hz: float) -> np.ndarray:
    """``gate`` carried on after each of its stretches over the :data:`GATE_S` stretches of the
    centred signal ``x`` (at ``fs_hz``, Hz) whose rms stays :data:`RING_RMS_FACTOR` times over
    the median stretch's, for at most :data:`MAX_RING_S`: a knock rings on after its samples fall
    under :data:`SPIKE_SIGMA`. Unchanged where the median stretch is silent (nothing to stand over)."""
    half = _gate_samples(fs_hz)
    n_stretches = x.size // half
    if n_stretches == 0:
        return gate
    rms = np.sqrt(np.mean(_stretches(x, half) ** 2, axis=1))
    if not np.median(rms) > 0:
        return gate
    ringing = rms > RING_RMS_FACTOR * np.median(rms)
    longest = max(1, round(MAX_RING_S / GATE_S))
    widened = gate.copy()
    for stop in true_runs(gate)[1]:
        first = stop // half                     # the stretch the gate ends in
        quiet = np.flatnonzero(~ringing[first:first + longest])
        rung = quiet[0] if quiet.size else min(longest, n_stretches - first)
        if rung:
            widened[stop:(first + rung) * half] = True
    return widened


def _gated(x: np.ndarray, fs_hz: float, *, peak_margin: float) -> Spikes | None:
    """The samples of the centred signal ``x`` (:func:`_centred`) :data:`SPIKE_SIGMA` robust
    deviations and ``peak_margin`` times the :data:`PEAK_QUANTILE` quantile of its millisecond
    peaks out, gated (None: none)."""
    # the mean absolute deviation stands in where most samples sit on the median (a mostly
    # silent record, a coarse code): both are the standard deviation for Gaussian noise
    sigma = 1.4826 * float(np.median(np.abs(x))) or 1.2533 * float(np.mean(np.abs(x)))
    if not sigma > 0:
        return None
    half = _gate_samples(fs_hz)
    threshold = SPIKE_SIGMA * sigma
    if peak_margin and x.size >= half:
        peaks = np.abs(_stretches(x, half)).max(axis=1)
        threshold = max(threshold, peak_margin * float(np.quantile(peaks, PEAK_QUANTILE)))
    hits = np.flatnonzero(np.abs(x) > threshold)
    if hits.size == 0:
        return None
    edges = np.zeros(x.size + 1, dtype=np.int64)
    np.add.at(edges, np.clip(hits - half, 0, x.size), 1)
    np.add.at(edges, np.clip(hits + half + 1, 0, x.size), -1)
    gate = np.cumsum(edges[:-1]) > 0
    return Spikes(int(hits.size), float(np.abs(x[hits]).max() / sigma), gate)
