"""The longest stretch of a recording free of dropouts and bursts.

A sensor that drops out (constant or near-silent samples), or a knock, a cable jolt or an
electrical burst far louder than the rest, spoils an envelope spectrum read across it: a burst
or a step in the signal's level is one huge impulse whose flat spectrum buries every fault
line, and a dropout fills the windows the model reads with nothing. The recording is cut into
blocks of :data:`BLOCK_REVS` shaft turns (enough to hold every modulation of a fault's impacts:
the cage turns once in under three); a block is *spoiled* when the rms about its own mean
stands :data:`DEAD_DB` under the median block's, or :data:`BURST_DB` over it in a run of at
most :data:`MAX_BURST_S`, and the recording is then diagnosed on its longest run of unspoiled
blocks (:func:`longest_clean_stretch`). A step
spoils only the block it falls in, as each block's rms is taken about its own mean.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import InputError

BLOCK_REVS = 3.0
"""Shaft turns per block."""
MIN_BLOCK_S = 0.05
"""Shortest block, s (a fast shaft's three turns)."""
DEAD_DB = 40.0
"""A block this many dB under the median block's rms is a dropout (a live sensor's noise floor
moves by a few dB, not by a factor of 100)."""
BURST_DB = 20.0
"""A block this many dB over the median block's rms is loud: ten times the rms of the rest,
which a fault's own impacts, spread over every block, do not reach."""
MAX_BURST_S = 1.0
"""Longest run of loud blocks that is a burst, s (or :data:`MAX_BURST_BLOCKS`, if longer); a
longer one is the machine running louder (a fault showing at part of the load), which is not
cut: :mod:`~ballpass.diagnose.window_changes` speaks for it."""
MAX_BURST_BLOCKS = 3
"""Loud blocks a burst may span however short they are."""
MIN_BLOCKS = 8
"""Blocks a recording needs for its median to stand for the rest (fewer: not checked)."""


class CleanStretch(NamedTuple):
    """A recording's longest clean stretch, in samples, and what was cut from it (one warning,
    or None when nothing was)."""

    start: int
    stop: int
    warning: str | None


def longest_clean_stretch(signal: np.ndarray, fs_hz: float, shaft_hz: float,
                          min_duration_s: float) -> CleanStretch:
    """The longest run of unspoiled blocks of ``signal`` (at ``fs_hz``, Hz; blocks of
    :data:`BLOCK_REVS` turns of a shaft at ``shaft_hz``, Hz), with a warning naming every spoiled
    stretch in seconds; the whole signal when none is spoiled or it holds under
    :data:`MIN_BLOCKS` blocks. Refused when no clean run is ``min_duration_s`` long."""
    block = max(round(max(BLOCK_REVS / shaft_hz, MIN_BLOCK_S) * fs_hz), 2)
    n_blocks = len(signal) // block
    if n_blocks < MIN_BLOCKS:
        return CleanStretch(0, len(signal), None)
    blocks = signal[:n_blocks * block].reshape(n_blocks, block)
    rms = np.std(blocks, axis=1)
    if not np.any(rms > 0.0):        # constant: the signal checks speak for it
        return CleanStretch(0, len(signal), None)
    typical = np.median(rms[rms > 0.0])       # of the live blocks, however long a dropout
    with np.errstate(divide="ignore"):
        level_db = 20.0 * np.log10(rms / typical)
    dead, burst = level_db < -DEAD_DB, np.zeros(n_blocks, dtype=bool)
    longest_burst = max(MAX_BURST_BLOCKS, round(MAX_BURST_S * fs_hz / block))
    for a, b in _runs(level_db > BURST_DB):
        burst[a:b] = b - a <= longest_burst
    spoiled = dead | burst
    if not spoiled.any():
        return CleanStretch(0, len(signal), None)
    first, last = max(_runs(~spoiled), key=lambda run: run[1] - run[0])
    start, stop = first * block, (len(signal) if last == n_blocks else last * block)
    cut = "; ".join(f"{a * block / fs_hz:.1f}-{b * block / fs_hz:.1f} s ({_what(level_db[a:b])})"
                    for a, b in sorted(_runs(dead) + _runs(burst)))
    if (stop - start) / fs_hz < min_duration_s:
        raise InputError(f"the recording is spoiled at {cut}, and no stretch between is "
                         f"{min_duration_s:g} s long; check the sensor and its cable, and record again")
    return CleanStretch(start, stop, (
        f"the recording is spoiled at {cut}: a dropout, or a knock, jolt or electrical burst far "
        f"louder than the rest, buries the fault lines; diagnosed on its longest clean stretch, "
        f"{start / fs_hz:.1f}-{stop / fs_hz:.1f} s"))


def _what(level_db: np.ndarray) -> str:
    """What a run of spoiled blocks (their levels, dB over the median block's) is."""
    if level_db[0] > 0:
        return f"a burst, {level_db.max():.0f} dB over the rest"
    return "dead, silent" if np.isneginf(level_db.min()) else f"dead, {-level_db.max():.0f} dB under the rest"


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The (start, stop) block indices of every run of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))
