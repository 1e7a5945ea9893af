"""Strong steady tones in the demodulation band, and the recording without them.

A gear mesh, a blade pass or a drive's switching puts a steady tone into many machines'
vibration, at any frequency and often far stronger than a bearing's. When one lies in the band
the envelope is read in, it beats with every other line of the band (the shaft harmonics and
structural lines a real machine is full of): the squared envelope holds a line at each of their
distances from the tone, and some of those land on a fault frequency with no fault at all.
Bearing impacts spread their power over many harmonics of the fault frequency and over the
resonance, so no single line of theirs holds a large share of the band.

:func:`dominant_tones` finds the lines that stand :data:`TONE_DB` over the spectrum around them
and hold at least :data:`DOMINANT_SHARE` of the band's power, leaving out those with a line at
the fault frequency's distance beside them (under a sharp resonance, evenly spaced impacts make
a comb of a few strong lines); :func:`without_tones` subtracts them (each a sinusoid fitted to
the signal), so that :func:`~ballpass.diagnose.verdict_checks.weigh_tones` can ask whether a
fault call's lines still stand without them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from .runs import true_runs

TONE_DB = 20.0
"""A dominant tone stands this many dB over the median power of the block about it."""
DOMINANT_SHARE = 0.1
"""Share of the band's power a single line must hold to be a dominant tone: bearing impacts
spread theirs over the many harmonics of a fault frequency the band holds."""
COMB_DB = 20.0
"""A comb neighbour is within this many dB of the line: a resonance passes the harmonics of an
impact rate beside its strongest within a few dB to a few tens of them, while the lines a tone
beats with are far weaker than a tone that dominates the band."""
COMB_TOLERANCE = 0.01
"""Relative distance within which a line counts as a comb neighbour of a tone (slip and the
resolution of the fault frequency read)."""
MEDIAN_BLOCK_HZ = 50.0
"""Width (Hz) of the blocks whose median power is the spectrum a tone stands over."""


@dataclass(frozen=True)
class Tone:
    """A dominant tone: its frequency (Hz, to the FFT bin) and its share of the band's power."""

    freq_hz: float
    share: float


def dominant_tones(signal: NDArray[np.float64], fs_hz: float, band_hz: tuple[float, float],
                   comb_hz: float | None = None) -> list[Tone]:
    """The lines of ``signal`` (at ``fs_hz``, Hz) in ``band_hz`` (Hz) that stand :data:`TONE_DB`
    over the median power of the :data:`MEDIAN_BLOCK_HZ` block about them and hold at least
    :data:`DOMINANT_SHARE` of the band's power, strongest first.

    With ``comb_hz`` (Hz), a line with another within :data:`COMB_DB` of it at either side
    ``comb_hz`` away (within :data:`COMB_TOLERANCE`) is left out: impacts at that rate, evenly
    spaced, make such a comb under a sharp resonance, and it is their own spectrum, not a tone's."""
    power = np.abs(sfft.rfft(signal - signal.mean())) ** 2
    df = fs_hz / len(signal)
    first, stop = int(np.ceil(band_hz[0] / df)), min(int(band_hz[1] / df) + 1, power.size)
    block = max(5, round(MEDIAN_BLOCK_HZ / df))
    if stop - first < 2 * block:
        return []
    band = power[first:stop]
    total = float(band.sum())
    if total <= 0:
        return []
    edges = np.arange(0, band.size, block)
    floor = np.repeat([np.median(band[e:e + block]) for e in edges], block)[: band.size]
    above = band >= 10 ** (TONE_DB / 10) * floor
    tones = []
    starts, ends = true_runs(above)
    for start, end in zip(starts.tolist(), ends.tolist(), strict=True):
        share = float(band[start:end].sum()) / total
        peak = start + int(np.argmax(band[start:end]))
        if share >= DOMINANT_SHARE and not (comb_hz and _on_comb(band, peak, comb_hz / df)):
            tones.append(Tone((first + peak) * df, share))
    return sorted(tones, key=lambda t: -t.share)


def without_tones(signal: NDArray[np.float64], fs_hz: float, tones: list[Tone]) -> NDArray[np.float64]:
    """``signal`` (at ``fs_hz``, Hz) less each of ``tones``: the sinusoid of the frequency within
    a bin of the tone's whose correlation with the signal is largest, fitted by least squares
    (zeroing its bins would leave the leakage of a tone between bins)."""
    x = np.array(signal, dtype=np.float64)
    t = np.arange(x.size) / fs_hz
    df = fs_hz / x.size
    for tone in tones:
        def strength(freq_hz: float, x: NDArray[np.float64] = x) -> float:
            return -abs(np.dot(x, np.exp(-2j * np.pi * freq_hz * t)))

        found = minimize_scalar(strength, bounds=(tone.freq_hz - df, tone.freq_hz + df), method="bounded",
                                options={"xatol": 1e-4 * df}).x
        basis = np.stack([np.cos(2 * np.pi * found * t), np.sin(2 * np.pi * found * t)], axis=1)
        x -= basis @ np.linalg.lstsq(basis, x, rcond=None)[0]
    return x


def _on_comb(power: NDArray[np.float64], peak: int, spacing_bins: float) -> bool:
    """Whether a line within :data:`COMB_DB` of the one at bin ``peak`` stands ``spacing_bins``
    (within :data:`COMB_TOLERANCE`) to either side of it."""
    reach = max(2, round(COMB_TOLERANCE * spacing_bins))
    level = power[peak] * 10 ** (-COMB_DB / 10)
    for side in (-1, 1):
        centre = round(peak + side * spacing_bins)
        near = power[max(0, centre - reach): max(0, centre + reach + 1)]
        if near.size and near.max() >= level:
            return True
    return False

