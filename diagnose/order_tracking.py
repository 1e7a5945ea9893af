"""Computed order tracking: a recording at varying speed resampled to uniform shaft angle.

A tachometer (or encoder, key-phasor) channel gives pulses at fixed shaft angles. Their times
(:func:`pulse_times`, rising edges through the middle level, with hysteresis and sub-sample
interpolation) fix the shaft angle at every pulse; a monotone cubic (PCHIP) through them gives
the time of any angle, and :func:`angular_resample` reads the vibration at equal angle steps.
An analog speed channel (rpm) serves too: its integral gives the angle, marked
:data:`SPEED_MARKS_PER_REV` times a turn (:func:`speed_marks`). The result is the recording as
it would have been at a constant speed (the mean speed, or one given): every fault line, an
order of the shaft, becomes a sharp line again however the speed ran. This is the step a
varying-speed record needs before envelope analysis (Randall & Antoni, MSSP 2011, section 4.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline, PchipInterpolator

from ..errors import InputError

HYSTERESIS = 0.2
"""Half-width of the trigger band around the middle level, as a fraction of the pulse height."""
MIN_PULSES = 3
"""Fewest pulses from which a speed profile is drawn."""
MAX_INTERVAL_JUMP = 1.6
"""Largest ratio of one pulse interval to the median of its neighbours: a shaft cannot change
speed by 60 % within a revolution, so a larger jump is a missed or doubled pulse."""


@dataclass(frozen=True)
class TrackedSignal:
    """A recording resampled to uniform shaft angle.

    Attributes
    ----------
    signal : ndarray, shape (T,)
        The vibration at equal shaft-angle steps, as if sampled at the recording's rate at
        ``shaft_hz``.
    shaft_hz : float
        The constant speed it represents, Hz.
    speed_range_hz : tuple of float
        Lowest and highest speed over one turn (or the record, if shorter) in the recording, Hz.
    """

    signal: NDArray[np.float64]
    shaft_hz: float
    speed_range_hz: tuple[float, float]

    @property
    def speed_range_rpm(self) -> tuple[float, float]:
        """:attr:`speed_range_hz` in rpm."""
        low, high = self.speed_range_hz
        return low * 60.0, high * 60.0


def pulse_times(tacho: NDArray[np.float64], fs_hz: float) -> NDArray[np.float64]:
    """Times (s, from the first sample) of the rising edges of a pulse train.

    An edge is where the signal rises through the middle of its 1st-99th percentile range,
    counted once it has been below the lower trigger level since the previous edge; its time
    is interpolated linearly between the two samples around the middle.
    """
    tacho = np.asarray(tacho, dtype=np.float64)
    low, high = np.percentile(tacho, [1.0, 99.0])
    if not high > low:
        raise InputError("the tacho channel is flat: it holds no pulses; check --tacho names the "
                         "tachometer channel")
    middle, half_band = (low + high) / 2, HYSTERESIS * (high - low) / 2
    level = np.where(tacho >= middle + half_band, 1, np.where(tacho <= middle - half_band, 0, -1))
    known = np.flatnonzero(level >= 0)                    # Schmitt trigger: only decided samples
    states = level[known]
    rises = np.flatnonzero((states[1:] == 1) & (states[:-1] == 0))
    crossings = np.array([_last_below(tacho, known[k], known[k + 1], middle) for k in rises], dtype=np.intp)
    if crossings.size == 0:
        return np.zeros(0)
    before, after = tacho[crossings], tacho[crossings + 1]
    return (crossings + (middle - before) / (after - before)) / fs_hz


def _last_below(tacho: NDArray[np.float64], start: int, stop: int, middle: float) -> int:
    """The last ``j`` in ``[start, stop)`` with ``tacho[j] < middle``: ``j, j + 1`` bracket the rise."""
    return start + int(np.flatnonzero(tacho[start:stop] < middle)[-1])


SPEED_MARKS_PER_REV = 16
"""Angle marks per revolution placed on a speed channel's integral (:func:`speed_marks`)."""


def speed_marks(speed_rpm: NDArray[np.float64], fs_hz: float, highest_rpm: float) -> NDArray[np.float64]:
    """Times (s) at which the shaft has turned ``k / SPEED_MARKS_PER_REV`` revolutions, from an
    analog speed channel in rpm (its trapezoidal integral): the pulses of a virtual tacho. A
    channel above ``highest_rpm`` (not a speed in rpm, or not a speed) is refused before its
    marks are counted out."""
    speed_hz = np.asarray(speed_rpm, dtype=np.float64) / 60.0
    if not np.all(speed_hz > 0):
        raise InputError(f"the speed channel falls to {speed_hz.min() * 60:.4g} rpm; order tracking "
                         "needs a speed in rpm that stays above 0 (check --speed-column and its unit)")
    if speed_hz.max() * 60 > highest_rpm:
        raise InputError(f"the speed channel reaches {speed_hz.max() * 60:.4g} rpm, above a plausible "
                         f"{highest_rpm:g} rpm; check --speed-column and its unit (rpm)")
    revolutions = np.concatenate([[0.0], np.cumsum(speed_hz[1:] + speed_hz[:-1]) / (2 * fs_hz)])
    if revolutions[-1] * SPEED_MARKS_PER_REV > speed_hz.size:
        raise InputError(f"the speed channel reaches {speed_hz.max() * 60:.4g} rpm, faster than {fs_hz:g} Hz "
                         f"sampling follows (a turn in under {SPEED_MARKS_PER_REV} samples); check "
                         "--speed-column and its unit (rpm)")
    marks = np.arange(1, int(revolutions[-1] * SPEED_MARKS_PER_REV) + 1) / SPEED_MARKS_PER_REV
    if marks.size < MIN_PULSES:
        raise InputError(f"the speed channel turns the shaft {revolutions[-1]:.3g} times over the record "
                         f"({marks.size} angle marks); order tracking needs at least {MIN_PULSES} marks: "
                         "record longer, or check --speed-column and its unit (rpm)")
    return np.interp(marks, revolutions, np.arange(speed_hz.size) / fs_hz)


def angular_resample(signal: NDArray[np.float64], fs_hz: float, pulses_s: NDArray[np.float64],
                     pulses_per_rev: int, shaft_hz: float | None = None) -> TrackedSignal:
    """Resample ``signal`` (at ``fs_hz``) to equal shaft-angle steps between its first and last pulse.

    Parameters
    ----------
    signal : ndarray, shape (T,)
        The vibration.
    fs_hz : float
        Its sampling rate, Hz.
    pulses_s : ndarray, shape (P,)
        Tacho pulse times, s (:func:`pulse_times`).
    pulses_per_rev : int
        Pulses per shaft revolution.
    shaft_hz : float, optional
        The constant speed to represent (default: the mean speed between the pulses), Hz.

    Returns
    -------
    TrackedSignal
    """
    if pulses_per_rev < 1:
        raise InputError(f"pulses per revolution must be a positive integer, got {pulses_per_rev}")
    pulses_s = np.asarray(pulses_s, dtype=np.float64)
    if pulses_s.size < MIN_PULSES:
        raise InputError(f"the tacho channel holds {pulses_s.size} pulse(s); order tracking needs at "
                         f"least {MIN_PULSES}: record longer or check --tacho")
    interval = np.diff(pulses_s)
    neighbours = np.median(np.stack([np.roll(interval, 1), interval, np.roll(interval, -1)]), axis=0)
    jump = interval / neighbours
    bad = np.flatnonzero((jump > MAX_INTERVAL_JUMP) | (jump < 1 / MAX_INTERVAL_JUMP))
    if bad.size:
        raise InputError(f"tacho pulse {bad[0] + 1} at {pulses_s[bad[0]]:.4f} s is followed by an interval "
                         f"{jump[bad[0]]:.2f} times its neighbours' (a missed or doubled pulse); "
                         "check the channel and --ppr")
    revolutions = np.arange(pulses_s.size) / pulses_per_rev
    turn = min(pulses_per_rev, pulses_s.size - 1)          # speed over whole turns: an encoder's
    speed = turn / pulses_per_rev / (pulses_s[turn:] - pulses_s[:-turn])   # edges jitter by a sample
    mean_hz = revolutions[-1] / (pulses_s[-1] - pulses_s[0])
    target_hz = mean_hz if shaft_hz is None else float(shaft_hz)
    steps = np.arange(0.0, revolutions[-1], target_hz / fs_hz)            # revolutions, uniform
    times = PchipInterpolator(revolutions, pulses_s)(steps)
    samples = CubicSpline(np.arange(signal.size) / fs_hz, signal)(times)
    return TrackedSignal(samples, target_hz, (float(speed.min()), float(speed.max())))
