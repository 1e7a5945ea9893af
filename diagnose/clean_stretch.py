"""Dropouts and bursts in a recording, and the recording with them left out.

A sensor that drops out (constant or near-silent samples), or a knock, a cable jolt or an
electrical burst far louder than the rest, spoils an envelope spectrum read across it: a burst
or a step in the signal's level is one huge impulse whose flat spectrum buries every fault
line, and a dropout fills the windows the model reads with nothing. The recording is cut into
blocks of :data:`BLOCK_REVS` shaft turns (enough to hold every modulation of a fault's impacts:
the cage turns once in under three); a block is *spoiled* when the rms about its own mean
stands :data:`DEAD_DB` under the median of the live blocks, or :data:`BURST_DB` over it in a
run of at most :data:`MAX_BURST_S` (:func:`spoiled_stretches`). The spoiled blocks are then
left out (:func:`left_out`): zeroed, each clean run about its own mean (a step between runs is
gone), and no window the model reads overlaps them. Everything else, on either side, is read.
A burst may be the fault itself, loud at part of the load: the rest alone then cannot call the
machine sound (:attr:`Spoiled.bursts`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import InputError
from .runs import true_runs

BLOCK_REVS = 3.0
"""Shaft turns per block."""
MIN_BLOCK_S = 0.05
"""Shortest block, s (a fast shaft's three turns)."""
DEAD_DB = 40.0
"""A block this many dB under the median block's rms is a dropout (a live sensor's noise floor
moves by a few dB, not by a factor of 100)."""
BURST_DB = 20.0
"""A block this many dB over the median block's rms is loud: ten times the rms of the rest."""
MAX_BURST_S = 1.0
"""Longest run of loud blocks that is a burst, s (or :data:`MAX_BURST_BLOCKS`, if longer); a
longer one is the machine running louder (a fault showing at part of the load), which is kept:
:mod:`~ballpass.diagnose.window_changes` speaks for it."""
MAX_BURST_BLOCKS = 3
"""Loud blocks a burst may span however short they are."""
MIN_BLOCKS = 8
"""Blocks a recording needs for its median to stand for the rest (fewer: not checked)."""


class Spoiled(NamedTuple):
    """A recording's spoiled stretches: their (start, stop) samples, whether any is a burst,
    and what they are, in seconds (empty when there are none)."""

    stretches: tuple[tuple[int, int], ...]
    bursts: bool
    where: str

    @property
    def warning(self) -> str | None:
        """One sentence naming the stretches left out (None when there are none)."""
        if not self.stretches:
            return None
        return (f"the recording is spoiled at {self.where}: a dropout, or a knock, jolt or electrical "
                "burst far louder than the rest, would bury the fault lines; left out of the analysis")


NOTHING_SPOILED = Spoiled((), False, "")


def spoiled_stretches(signal: np.ndarray, fs_hz: float, shaft_hz: float) -> Spoiled:
    """The dropouts and bursts of ``signal`` (at ``fs_hz``, Hz), in blocks of :data:`BLOCK_REVS`
    turns of a shaft at ``shaft_hz`` (Hz); none when it holds under :data:`MIN_BLOCKS` blocks."""
    block = max(round(max(BLOCK_REVS / shaft_hz, MIN_BLOCK_S) * fs_hz), 2)
    n_blocks = len(signal) // block
    if n_blocks < MIN_BLOCKS:
        return NOTHING_SPOILED
    rms = np.std(signal[:n_blocks * block].reshape(n_blocks, block), axis=1)
    if not np.any(rms > 0.0):        # constant: the signal checks speak for it
        return NOTHING_SPOILED
    with np.errstate(divide="ignore"):
        level_db = 20.0 * np.log10(rms / np.median(rms[rms > 0.0]))   # of the live blocks
    dead = level_db < -DEAD_DB
    longest_burst = max(MAX_BURST_BLOCKS, round(MAX_BURST_S * fs_hz / block))
    bursts = [(a, b) for a, b in _runs(level_db > BURST_DB) if b - a <= longest_burst]
    runs = sorted(_runs(dead) + bursts)
    if not runs:
        return NOTHING_SPOILED
    cut = "; ".join(f"{a * block / fs_hz:.1f}-{b * block / fs_hz:.1f} s ({_what(level_db[a:b])})"
                    for a, b in runs)
    stretches = tuple((a * block, len(signal) if b == n_blocks else b * block) for a, b in runs)
    return Spoiled(stretches, bool(bursts), cut)


def left_out(signal: np.ndarray, spoiled: Spoiled, min_duration_s: float, fs_hz: float) -> np.ndarray:
    """``signal`` with its spoiled stretches zeroed and each clean run about its own mean;
    refused when no clean run is ``min_duration_s`` (s) long."""
    if not spoiled.stretches:
        return signal
    out = np.zeros(signal.shape)          # float, whatever the signal's dtype
    edges = [0, *(i for stretch in spoiled.stretches for i in stretch), len(signal)]
    clean = [(a, b) for a, b in zip(edges[::2], edges[1::2], strict=True) if b > a]
    if not clean or max(b - a for a, b in clean) < min_duration_s * fs_hz:
        raise InputError(f"the recording is spoiled at {spoiled.where}, and no stretch between is "
                         f"{min_duration_s:g} s long; check the sensor and its cable, and record again")
    for a, b in clean:
        out[a:b] = signal[a:b] - signal[a:b].mean()
    return out


def overlaps(spoiled: Spoiled, starts: np.ndarray, length: int) -> np.ndarray:
    """Which windows (first samples ``starts``, ``length`` samples long) overlap a spoiled
    stretch."""
    hit = np.zeros(len(starts), dtype=bool)
    for a, b in spoiled.stretches:
        hit |= (starts < b) & (starts + length > a)
    return hit


def _what(level_db: np.ndarray) -> str:
    """What a run of spoiled blocks (their levels, dB over the median block's) is."""
    if level_db[0] > 0:
        return f"a burst, {level_db.max():.0f} dB over the rest"
    return "dead, silent" if np.isneginf(level_db.min()) else f"dead, {-level_db.max():.0f} dB under the rest"


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The (start, stop) block indices of every run of True in ``mask``."""
    starts, stops = true_runs(mask)
    return list(zip(starts.tolist(), stops.tolist(), strict=True))
