"""Is a signal fit for bearing diagnosis? Refuse the unusable, warn about the doubtful.

:func:`check_signal` raises :class:`~ballpass.errors.InputError` for a signal no analysis can use
(no or absurd sampling rate, constant or monotonic, shorter than the frequency resolution needs) and returns
warnings for one that can be analysed but less reliably (clipped, coarsely quantised, large DC
offset).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.signal import spectrogram

from ..errors import InputError
from .runs import true_runs

CLIP_MIN_SAMPLES = 10
"""Samples piled up on an extreme value before clipping is suspected."""
CLIP_PILE_RATIO = 2.0
"""...and how many times more than on the next value inward (a tail thins out, a clipped top piles up)."""
MIN_LEVELS = 64
"""Fewer distinct values (about 6 bits) is coarse quantisation."""
HELD_MIN_S = 5e-3
"""A run of identical samples this long (s; and :data:`HELD_MIN_SAMPLES`) is a dropout or a
held sample, in a signal whose noise spans :data:`HELD_MIN_CODES` quantisation steps or more."""
HELD_MIN_SAMPLES = 16
"""Fewest identical samples in a row that count as a held stretch, whatever the rate."""
HELD_MIN_CODES = 20.0
"""Quantisation steps the signal's robust spread (1.4826 x its median absolute deviation) must
span before identical samples in a row are taken for a dropout: with fewer, a quiet stretch may
sit on one code."""
DC_RATIO = 10.0
"""A mean this many standard deviations away from zero is a large DC offset."""
DISTINCT_SAMPLE = 1 << 20
"""Samples examined when counting distinct values."""
VALUE_RANGE = (1e-60, 1e60)
"""Smallest and largest peak |sample| accepted, any unit: fourth-power statistics (kurtosis, spectral
kurtosis) of values outside it underflow or overflow float64 (1e+-308); no sensor unit comes near."""
WHITE_FLATNESS = 0.95
"""Spectral flatness above which a signal is indistinguishable from white noise: its power spectrum
stays within about +-1.4 dB of flat (log-normal spread: flatness = exp(-var(ln P) / 2)), which no
vibration with a structural resonance or a shaft line does. White noise estimated from a few hundred
Welch averages reaches about 0.99."""
FLATNESS_SEGMENT = 256
"""Welch segment length (samples) of the flatness estimate."""


def check_signal(signal: ArrayLike, fs_hz: float | None, *, min_duration_s: float | None = None) -> list[str]:
    """Refuse a signal no analysis can use; list what makes it doubtful.

    Parameters
    ----------
    signal : array_like, shape (n_samples,)
        One record, finite values.
    fs_hz : float or None
        Sampling rate, Hz.
    min_duration_s : float, optional
        Shortest record the analysis can resolve, s (e.g. the inverse of the frequency resolution
        the fault bands need, times the number of averages).

    Returns
    -------
    list of str
        Warnings, one sentence each; empty for a clean signal.

    Raises
    ------
    InputError
        No sampling rate, a non-positive or non-finite one; a signal that
        is not 1-D, not finite, constant, monotonic (a time column), too short, or of a magnitude
        outside :data:`VALUE_RANGE`.
    """
    x = np.asarray(signal, dtype=np.float64)
    if fs_hz is None:
        raise InputError("the sampling rate is unknown (no time column or header gives it); give it with "
                         "--fs HZ")
    if not (isinstance(fs_hz, int | float | np.number) and math.isfinite(fs_hz) and fs_hz > 0):
        raise InputError(f"sampling rate {fs_hz!r} Hz is not a positive number; give the rate with --fs HZ")
    if x.ndim != 1:
        raise InputError(f"the signal has shape {x.shape}; give one channel (a 1-D signal)")
    if x.size and not np.all(np.isfinite(x)):
        raise InputError(f"the signal has {np.count_nonzero(~np.isfinite(x))} non-finite values; remove or "
                         "fill them")
    _check_length(x.size, float(fs_hz), min_duration_s)
    low, high = float(x.min()), float(x.max())
    peak = max(-low, high)
    if peak > VALUE_RANGE[1] or 0 < peak < VALUE_RANGE[0]:
        raise InputError(f"the signal's largest magnitude {peak:.3g} is outside {VALUE_RANGE[0]:g}.."
                         f"{VALUE_RANGE[1]:g}, where its statistics can be computed; rescale it (check the "
                         "unit)")
    if low == high:
        raise InputError(f"the signal is constant (every sample is {low:g}); check the sensor and that "
                         "--column names the accelerometer")
    steps = np.diff(x)
    if np.all(steps >= 0) or np.all(steps <= 0):
        rising = high == x[-1]
        how = (f"{'rises' if rising else 'falls'} at every sample, like a time or index column"
               if np.all(steps != 0) else f"never {'falls' if rising else 'rises'}, like a step or a ramp")
        raise InputError(f"the signal {how}, not a vibration; check that --column names the accelerometer")
    warnings = []
    clipped = _clipped_sides(x, low, high)
    if clipped:
        warnings.append(f"{CLIPPED}: {clipped}; lower the gain or use a larger input range, "
                        "clipping cuts the fault impacts")
    levels = np.unique(x[:: max(1, x.size // DISTINCT_SAMPLE)]).size
    if levels < MIN_LEVELS:
        warnings.append(f"the signal takes only {levels} distinct values (about {math.log2(levels):.0f} "
                        "bits): coarse quantisation hides weak impacts; raise the gain or use a finer range")
    held = _held_stretches(x, float(fs_hz))
    if held:
        warnings.append(f"the signal holds {held}: dropouts, or samples held by the acquisition; check "
                        "the sensor's cable and the recorder (the envelope is read across them)")
    mean, std = float(x.mean()), float(x.std())
    if abs(mean) > DC_RATIO * std:
        warnings.append(f"the signal has a DC offset ({mean:.3g}) {abs(mean) / std:.0f} times its "
                        f"fluctuation (std {std:.3g}); it is removed before analysis, but check the sensor "
                        "coupling and units")
    return warnings


def _check_length(n_samples: int, fs_hz: float, min_duration_s: float | None) -> None:
    """Refuse a record shorter than the analysis needs."""
    needed = max(2, math.ceil((min_duration_s or 0.0) * fs_hz))
    if n_samples < needed:
        count = needed if needed < 1e9 else f"{needed:.3g}"      # not 300 digits for a rate of 1e300 Hz
        raise InputError(f"the record is too short: {n_samples} sample{'' if n_samples == 1 else 's'} "
                         f"({n_samples / fs_hz:.3g} s at {fs_hz:g} Hz), the analysis needs at least {count} "
                         f"({needed / fs_hz:.3g} s); record longer")


CLIPPED = "the signal looks clipped"
"""How a clipping warning begins."""


def _clipped_sides(x: np.ndarray, low: float, high: float) -> str:
    """Description of the extremes (``low``, ``high``: ``x``'s) where samples pile up (empty: none)."""
    sides = []
    for label, extreme, inward in (("top", high, x < high), ("bottom", low, x > low)):
        at_extreme = int(np.count_nonzero(x == extreme))
        rest = x[inward]
        nearest = rest.max() if label == "top" else rest.min()
        next_level = int(np.count_nonzero(rest == nearest))
        if at_extreme >= CLIP_MIN_SAMPLES and at_extreme >= CLIP_PILE_RATIO * next_level:
            sides.append(f"{at_extreme} samples ({100 * at_extreme / x.size:.2g} %) at the {label} value "
                         f"{extreme:g}")
    return " and ".join(sides)


def _held_stretches(x: np.ndarray, fs_hz: float) -> str:
    """Description of the stretches of ``x`` (at ``fs_hz``, Hz) that hold one value for at least
    :data:`HELD_MIN_S` (empty: none, or a signal too coarsely quantised to tell)."""
    min_run = max(HELD_MIN_SAMPLES, math.ceil(HELD_MIN_S * fs_hz))
    if x.size < min_run:
        return ""
    sample = x[:: max(1, x.size // DISTINCT_SAMPLE)]
    codes = np.unique(sample)
    step = float(np.diff(codes).min()) if codes.size > 1 else 0.0
    spread = 1.4826 * float(np.median(np.abs(sample - np.median(sample))))
    if not spread >= HELD_MIN_CODES * step:
        return ""
    starts, stops = true_runs(x[1:] == x[:-1])     # runs of samples equal to the one before
    stops = stops + 1                               # the run's first sample and one past its last
    long = (stops - starts) >= min_run
    if not long.any():
        return ""
    lengths, first = stops[long] - starts[long], starts[long]
    longest = int(np.argmax(lengths))
    return (f"{long.sum()} stretch(es) of one constant value, {lengths.sum() / x.size:.2%} of it (the "
            f"longest {1e3 * lengths[longest] / fs_hz:.0f} ms, at {first[longest] / fs_hz:.2f} s)")


def spectral_flatness(signal: ArrayLike, fs_hz: float) -> float:
    """Wiener entropy of a signal: geometric over arithmetic mean of its power spectrum.

    Parameters
    ----------
    signal : array_like, shape (n_samples,)
        One record, finite, at least :data:`FLATNESS_SEGMENT` samples for a meaningful estimate.
    fs_hz : float
        Sampling rate, Hz.

    Returns
    -------
    float
        In (0, 1]: 1 for white noise, near 0 for a spectrum dominated by a few lines or a
        resonance. Compare with :data:`WHITE_FLATNESS`.

    References
    ----------
    Johnston, J. D. (1988). Transform coding of audio signals using perceptual noise criteria.
    IEEE Journal on Selected Areas in Communications, 6(2), 314-323.
    """
    x = np.asarray(signal, dtype=np.float64)
    segment = min(FLATNESS_SEGMENT, x.size)
    # Welch's estimate (Hann, half overlap, mean removed per segment) as the mean of the
    # spectrogram: the same numbers, 8x faster than scipy 1.17's welch on a 2 M-sample record
    _, _, segments = spectrogram(x, fs_hz, window="hann", nperseg=segment, noverlap=segment // 2)
    psd = segments.mean(axis=-1)
    psd = psd[1:]                                         # the DC bin holds the removed mean
    if psd.size == 0 or not np.all(psd > 0):
        return 0.0
    return float(np.exp(np.mean(np.log(psd))) / np.mean(psd))
