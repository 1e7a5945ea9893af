"""Order tracking without a tacho: the shaft angle read from the phase of a shaft harmonic.

When the speed wanders during a recording, every fault line smears by its order times the
wander, and the fifth harmonic of an outer-race line, some 18 shaft orders, is lost first.
Without a tacho the shaft's own lines carry its angle: the ``k``-th shaft harmonic is a
carrier at ``k f`` phase-modulated by ``k`` times the angle's wander. Following Bonnardot et
al. (2005), :func:`track_shaft_harmonic`

1. brings the recording down to a rate that holds the shaft comb (``resample_poly``);
2. isolates the band ``k f +- BAND_HALF_WIDTH f`` (off the neighbouring harmonics) as an
   analytic signal and unwraps its phase;
3. keeps of that phase its quadratic trend (a steady run-up or -down) and its slow part
   (below :data:`TRACK_BANDWIDTH_HZ`: a rotor's inertia keeps its speed from changing faster;
   what passes is the noise's). The speed over the first and last second is the least sure:
   the band's filter reaches past the record's ends (a run-up's range reads 1-2 % narrow);
4. marks each cycle of the harmonic and resamples the recording to equal shaft angle between
   them (:func:`~ballpass.diagnose.order_tracking.angular_resample`, as for a tacho with ``k``
   pulses a turn).

Only the recording itself says whether that worked: the *other* shaft harmonics, which the
tracking did not use, must stand :data:`TRACKING_GAIN_DB` higher on average than the best
untracked comb near the speed given or near the tracked mean, the tracked comb must show
:data:`MIN_TRACKED_LINES` harmonics at :data:`~ballpass.diagnose.shaft_speed.SHAFT_LINE_DB`
(the one followed and one to vouch for it: many machines show only 1x and 2x), and its mean
must lie within :data:`MEAN_SPEED_RANGE` of the speed given. A steady machine gains nothing
and keeps its recording as it is; so does one whose shaft lines are too weak to give the
angle, or one whose harmonic band is held by a steady line of another series (a mains
harmonic).

Reference: P. Bonnardot, M. El Badaoui, R.B. Randall, J. Daniere, F. Guillet, "Use of the
acceleration signal of a gearbox in order to perform angular resampling (with limited speed
fluctuation)", Mech. Syst. Signal Process. 19 (2005) 766-785.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft
from numpy.typing import NDArray
from scipy.signal import butter, resample_poly, sosfiltfilt

from ..errors import InputError
from .order_tracking import TrackedSignal, angular_resample
from .shaft_speed import (
    SHAFT_HARMONICS,
    SHAFT_LINE_DB,
    SPEED_TOLERANCE,
    read_shaft_speed,
    shaft_line_prominence_db,
)

BAND_HALF_WIDTH = 0.4
"""Half-width of the band isolating a shaft harmonic, in shaft orders: off its neighbours at
+-1 order, and wide enough for the harmonic ``k`` to wander by ``k`` times the speed's change
(a 10 % change at the fourth harmonic)."""
TRACK_BANDWIDTH_HZ = 1.0
"""Fastest speed change followed, Hz: the tracked phase is low-passed here."""
TRACKING_GAIN_DB = 3.0
"""Mean rise (dB) of the shaft harmonics not used for the tracking that shows it worked."""
DECIMATED_NYQUIST_ORDERS = 2.0 * (SHAFT_HARMONICS + 1)
"""Shaft orders below the Nyquist frequency of the rate the tracking works at."""
PAD_RESPONSES = 4
"""Zeros appended before the band is cut, in lengths of its impulse response (``1 / half
band``): the FFT's band filter is circular, and without them the recording's end would bend
the phase at its start."""
MEAN_SPEED_RANGE = 2 * SPEED_TOLERANCE
"""Largest relative distance of the tracked mean speed from the speed given: the +-5 % a given
speed may be off, and as much again for one read off a wandering comb, whose spectrum peaks
near the extremes of the wander."""
MIN_TRACKED_LINES = 2
"""Shaft harmonics that must stand out after the tracking: the one whose phase was followed and
at least one other. The mean gain is taken over all four others, so with only two lines the
second must rise by four times :data:`TRACKING_GAIN_DB`."""
MIN_TURNS = 20
"""Fewest shaft turns a recording must hold to be tracked."""
MAX_COMB_S = 30.0
"""Length of recording (s) whose shaft comb judges the tracking."""


@dataclass(frozen=True)
class HarmonicTracking:
    """A recording order-tracked on one of its shaft harmonics.

    Attributes
    ----------
    tracked : TrackedSignal
        The recording at equal shaft-angle steps, at its mean speed or the one asked for.
    order : int
        The shaft harmonic whose phase gave the angle.
    comb_gain_db : float
        How much higher (dB, mean) the other shaft harmonics stand after the tracking.
    clear_lines : int
        Shaft harmonics (of :data:`~ballpass.diagnose.shaft_speed.SHAFT_HARMONICS`) at
        :data:`~ballpass.diagnose.shaft_speed.SHAFT_LINE_DB` after the tracking.
    """

    tracked: TrackedSignal
    order: int
    comb_gain_db: float
    clear_lines: int


def track_shaft_harmonic(signal: NDArray[np.float64], fs_hz: float, shaft_hz: float,
                         target_hz: float | None = None) -> HarmonicTracking | None:
    """``signal`` (at ``fs_hz``, Hz) order-tracked on the shaft harmonic near the speed
    ``shaft_hz`` (Hz) that sharpens the others most, to a steady ``target_hz`` (Hz; default:
    its mean speed). None if none sharpens them by :data:`TRACKING_GAIN_DB` into a comb of
    :data:`MIN_TRACKED_LINES` clear lines (a steady speed, or too weak a comb), if the comb
    does not fit below Nyquist, or if the recording holds under :data:`MIN_TURNS` turns."""
    if ((SHAFT_HARMONICS + BAND_HALF_WIDTH) * shaft_hz * (1 + SPEED_TOLERANCE) >= fs_hz / 2
            or len(signal) / fs_hz * shaft_hz < MIN_TURNS):
        return None
    step = max(1, int(fs_hz / (DECIMATED_NYQUIST_ORDERS * shaft_hz * (1 + SPEED_TOLERANCE))))
    low = resample_poly(signal, 1, step) if step > 1 else np.asarray(signal, dtype=float)
    low_fs = fs_hz / step
    head = round(MAX_COMB_S * low_fs)
    found, before_db = read_shaft_speed(low[:head], low_fs, shaft_hz)
    half_band = BAND_HALF_WIDTH * found
    padded = sfft.next_fast_len(low.size + round(PAD_RESPONSES * low_fs / half_band))
    spectrum = sfft.fft(low, padded)
    kept = []       # (gain dB, order, marks, clear lines) of the trackings that worked
    for order in range(1, SHAFT_HARMONICS + 1):
        marks = _harmonic_cycles(spectrum, low_fs, low.size, order * found, half_band,
                                 min(TRACK_BANDWIDTH_HZ, half_band / 2))
        judged = None if marks is None else _comb_gain(low[:head], low_fs, marks, order, shaft_hz,
                                                       before_db)
        if judged is not None and judged[0] >= TRACKING_GAIN_DB:
            kept.append((judged[0], order, marks, judged[1]))
    if not kept:
        return None
    gain, order, marks, clear = max(kept, key=lambda k: k[0])      # the first of equal gains
    return HarmonicTracking(angular_resample(signal, fs_hz, marks, order, target_hz), order, gain, clear)


def _comb_gain(head: NDArray[np.float64], fs_hz: float, marks: NDArray[np.float64], order: int,
               shaft_hz: float, before_db: NDArray[np.float64]) -> tuple[float, int] | None:
    """How much higher (dB, mean) the shaft harmonics other than ``order`` stand in ``head`` (at
    ``fs_hz``) order-tracked on the cycles ``marks`` (s) of that harmonic than untracked, the
    untracked comb read both as found near ``shaft_hz`` (``before_db``) and as found near the
    tracked mean speed, and how many tracked harmonics stand out; None if fewer than
    :data:`MIN_TRACKED_LINES` do or the tracked mean is beyond :data:`MEAN_SPEED_RANGE` of
    ``shaft_hz`` (Hz): the band then followed another series' line, such as a mains
    harmonic."""
    try:
        trial = angular_resample(head, fs_hz, marks[marks < head.size / fs_hz], order)
    except InputError:      # too few cycles in a short record
        return None
    after_db = shaft_line_prominence_db(trial.signal, fs_hz, trial.shaft_hz)
    clear = int(np.sum(after_db >= SHAFT_LINE_DB))
    if clear < MIN_TRACKED_LINES or abs(trial.shaft_hz / shaft_hz - 1.0) > MEAN_SPEED_RANGE:
        return None
    others = np.arange(SHAFT_HARMONICS) != order - 1
    near_mean_db = read_shaft_speed(head, fs_hz, trial.shaft_hz)[1]
    untracked = max(np.mean(before_db[others]), np.mean(near_mean_db[others]))
    return float(np.mean(after_db[others]) - untracked), clear


def _harmonic_cycles(spectrum: NDArray[np.complex128], fs_hz: float, n: int, line_hz: float,
                     half_band_hz: float, bandwidth_hz: float) -> NDArray[np.float64] | None:
    """Times (s) at which the line near ``line_hz`` (Hz) completes each cycle, from the slow
    part (below ``bandwidth_hz``) of the phase of its band ``line_hz +- half_band_hz`` in the
    ``spectrum`` (full FFT, zero-padded) of a recording of ``n`` samples at ``fs_hz``; None if
    that phase does not advance steadily (a line too weak for its noise)."""
    freqs = sfft.fftfreq(spectrum.size, 1.0 / fs_hz)
    band = np.where(np.abs(freqs - line_hz) < half_band_hz, 2.0 * spectrum, 0.0)
    phase = np.unwrap(np.angle(sfft.ifft(band)[:n]))
    t = np.arange(n) / fs_hz
    trend = np.polyval(np.polyfit(t, phase, 2), t)
    sos = butter(4, bandwidth_hz, fs=fs_hz, output="sos")
    phase = trend + sosfiltfilt(sos, phase - trend)
    if not np.all(np.diff(phase) > 0):
        return None
    cycles = np.arange(np.ceil(phase[0] / (2 * np.pi)), np.floor(phase[-1] / (2 * np.pi)) + 1)
    return np.interp(cycles * 2 * np.pi, phase, t)
