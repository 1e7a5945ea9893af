"""Electrical tones in the demodulation band, on the harmonics of the 50 or 60 Hz line frequency.

Rectifiers, drives and the motor's own magnetic field put harmonics of the line frequency into
a vibration signal, and some reach the band the envelope is read in. Any two of them beat at
their difference, a multiple of the line frequency, so the squared envelope then holds a comb
of lines at multiples of it, however steady the machine: a fault family whose lines sit on
that comb (a 6205's BPFO at 1674 rpm is 100 Hz) would be read there with no fault at all.
:func:`line_frequency_tones` finds such tones, and
:func:`~ballpass.diagnose.verdict_checks.weigh_electrical` keeps a fault call on that comb
from being confident. A fault's own spectrum is a comb too: impacts at ``j`` times the line
frequency put lines on its harmonics ``j``, ``2 j``, ...; only the tones between those
(:meth:`LineTones.off_comb`) speak for an electrical origin, unless the speed puts the fault
elsewhere: pulses locked to the line frequency (commutation spikes) fill every harmonic of
their rate alone, a few percent from where the fault would be. A drive's own output frequency
(not 50 or 60 Hz) is not searched.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft
from numpy.typing import NDArray

LINE_FREQUENCIES_HZ = (50.0, 60.0)
"""Nominal line frequencies searched (Hz)."""
LINE_FREQUENCY_RANGE = 0.01
"""Relative range searched about each nominal line frequency: grids hold theirs within
0.5 %, and a recorder's clock may be off by as much again."""
TONE_DB = 15.0
"""A tone stands this many dB over the median power of its search window. Pulses locked to the
line frequency (a rectifier's commutation) stand 14-19 dB in a one-second record. Noise alone
almost never does (a bin of it exceeds 15 dB over the median with odds e^-22), and the tones
must also agree on one line frequency to the bin."""
MIN_TONES = 3
"""Tones on one line frequency's harmonics that make its grid: two beat at one frequency only."""


@dataclass(frozen=True)
class LineTones:
    """Harmonics of a line frequency found as tones in a band.

    Attributes
    ----------
    line_hz : float
        The line frequency they are harmonics of (Hz), read from them.
    harmonics : tuple of int
        The harmonics of it that stand out as tones.
    """

    line_hz: float
    harmonics: tuple[int, ...]

    def off_comb(self, multiple: int) -> int:
        """How many of the tones are not harmonics of ``multiple`` times the line frequency,
        so that a comb of lines there (a fault's own spectrum) cannot have made them."""
        return sum(1 for h in self.harmonics if h % multiple)


def line_frequency_of(frequency_hz: float) -> float | None:
    """The line frequency (50 or 60 Hz) that ``frequency_hz`` (Hz) is, or twice, within
    :data:`LINE_FREQUENCY_RANGE`; None when it is neither."""
    return next((line for line in LINE_FREQUENCIES_HZ for multiple in (1, 2)
                 if abs(frequency_hz / (multiple * line) - 1.0) <= LINE_FREQUENCY_RANGE), None)


def line_frequency_tones(signal: NDArray[np.float64], fs_hz: float,
                         band_hz: tuple[float, float]) -> LineTones | None:
    """The tones of ``signal`` (at ``fs_hz``, Hz) within ``band_hz`` (Hz) that sit on the
    harmonics of one line frequency near 50 or 60 Hz, if :data:`MIN_TONES` or more do; else
    None.

    Each harmonic ``h`` of a nominal frequency is looked for within
    :data:`LINE_FREQUENCY_RANGE` of ``h`` times it: its strongest bin is a tone when it stands
    :data:`TONE_DB` over the window's median power, and implies the line frequency
    ``f_peak / h``. Tones whose implied frequencies agree with their median to the bin
    (``2 df / h``) are one grid.
    """
    n = len(signal)
    df = fs_hz / n
    power = np.abs(sfft.rfft(signal * np.hanning(n))) ** 2
    best = None
    for nominal in LINE_FREQUENCIES_HZ:
        low, high = nominal * (1 - LINE_FREQUENCY_RANGE), nominal * (1 + LINE_FREQUENCY_RANGE)
        orders = np.arange(max(1, math.ceil(band_hz[0] / low)), math.floor(band_hz[1] / high) + 1)
        implied, harmonic = [], []
        for h in orders:
            first = math.ceil(h * low / df)
            window = power[first: math.floor(h * high / df) + 1]
            if window.size < 5:        # too few bins for a median to stand over
                continue
            peak = int(np.argmax(window))
            if window[peak] >= 10 ** (TONE_DB / 10) * np.median(window):
                implied.append((first + peak) * df / h)
                harmonic.append(h)
        if len(implied) < MIN_TONES:
            continue
        implied_hz, h_arr = np.asarray(implied), np.asarray(harmonic)
        line_hz = float(np.median(implied_hz))
        agree = tuple(int(h) for h in h_arr[np.abs(implied_hz - line_hz) <= 2 * df / h_arr])
        if len(agree) >= MIN_TONES and (best is None or len(agree) > len(best.harmonics)):
            best = LineTones(line_hz, agree)
    return best
