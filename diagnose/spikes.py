"""Isolated spikes in a recording: samples far beyond anything its background reaches.

An electrical spike, a cable knock or a stray impact is one short impulse far louder than the
rest. In the squared envelope each is a flat spectrum that raises the background under every
line, so a few of them (five a second at 50 times the signal's rms) bury a weak fault's lines,
while the impulsiveness the model and the checks read trims them on purpose (a sound machine
with a stray knock is still sound; :mod:`~ballpass.diagnose.kurtogram`). Too short and few to
spoil a block of turns (:mod:`~ballpass.diagnose.clean_stretch`), they are found here sample by
sample, against the robust spread of the recording (its median absolute deviation, which the
spikes themselves barely move), so that a "healthy" call can be read again without them
(:func:`~ballpass.diagnose.verdict_checks.weigh_spikes`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

SPIKE_SIGMA = 10.0
"""A sample this many robust standard deviations (1.4826 x the median absolute deviation) from
the median is a spike: Gaussian noise reaches it once in 1e23 samples, and a sound machine's
vibration has its peaks some 3-6 deviations out."""
GATE_S = 1e-3
"""Time gated either side of a spike sample (s): an impulse's ring in a structure damped a few
percent lasts about a millisecond at a few kHz."""
MAX_GATED = 0.2
"""Largest share of the recording the gates may cover: beyond it the "spikes" are the recording
(a strongly impulsive fault, or nothing but noise bursts), not accidents in it."""


class Spikes(NamedTuple):
    """The isolated spikes of a recording: how many samples exceed :data:`SPIKE_SIGMA`, the
    largest in robust standard deviations, and the gate (True near a spike)."""

    count: int
    peak_sigma: float
    gate: np.ndarray

    def removed_from(self, signal: np.ndarray) -> np.ndarray:
        """``signal`` (the one they were found in) about its median, zero in the gates."""
        return np.where(self.gate, 0.0, signal - np.median(signal))


def isolated_spikes(signal: np.ndarray, fs_hz: float) -> Spikes | None:
    """The spikes of ``signal`` (at ``fs_hz``, Hz), each gated :data:`GATE_S` either side; None
    when there is none, or when the gates would cover more than :data:`MAX_GATED` of it."""
    x = np.asarray(signal, dtype=np.float64)
    x = x - np.median(x)
    sigma = 1.4826 * float(np.median(np.abs(x)))
    if not sigma > 0:
        return None
    hits = np.flatnonzero(np.abs(x) > SPIKE_SIGMA * sigma)
    if hits.size == 0:
        return None
    half = max(1, round(GATE_S * fs_hz))
    edges = np.zeros(x.size + 1, dtype=np.int64)
    np.add.at(edges, np.clip(hits - half, 0, x.size), 1)
    np.add.at(edges, np.clip(hits + half + 1, 0, x.size), -1)
    gate = np.cumsum(edges[:-1]) > 0
    if gate.mean() > MAX_GATED:
        return None
    return Spikes(int(hits.size), float(np.abs(x[hits]).max() / sigma), gate)
