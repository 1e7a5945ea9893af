"""Pre-processing: validate records, remove the mean, resample to the analysis rate.

The rate rule
-------------
Envelope analysis reads fault lines up to a highest envelope frequency ``f_env`` (the highest
harmonic read, plus its sideband, plus the slip search margin; see
:func:`ballpass.diagnose.fault_bands.highest_line_order`). Two physical requirements follow
for the demodulation band ``[f_lo, f_hi]``:

1. it must lie above every line it is meant to reveal, ``f_lo >= f_env`` (otherwise the
   shaft and fault lines themselves leak into the envelope), and
2. it must be at least ``f_env`` wide: the squared envelope of a band of width ``W`` holds
   only the difference frequencies ``0..W`` of the band's components.

Hence a record can be analysed only if its Nyquist frequency is at least ``2 f_env``, i.e.
``fs >= 4 f_env``. Where the rate leaves room, the band also starts above a sound bearing's
ball-pass harmonics (:func:`ballpass.diagnose.band_selection.band_floor_hz`); that is a
preference, not a requirement. For the CWRU 6205 at 1797 rpm with five harmonics and a 5 % slip search
this is about 3.5 kHz (the usual "below about 4 kHz the resonance bands are gone"). The same
rule holds for the analysis rate: a faster shaft or a bearing with more balls needs a faster
analysis rate (``diagnose`` analyses such a recording time-scaled instead,
:mod:`ballpass.diagnose.speed_scaling`).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import resample_poly

from ..errors import InputError

ANALYSIS_FS_HZ = 9000.0
"""Default analysis rate (Hz): the rate of the simulated training records."""

MAX_RESAMPLE_DENOMINATOR = 1000
"""Largest up/down factor of the rational approximation of the rate ratio."""

MIN_LINE_SPACING_BINS = 3.0
"""The envelope spectrum must resolve the closest lines read (a 2 x BSF harmonic and its FTF
sideband) with at least this many frequency bins between them."""


def as_records(signals: ArrayLike) -> NDArray[np.float64]:
    """``signals`` as a float (N, T) array of records; a single record (T,) becomes (1, T).

    Raises
    ------
    InputError
        If the array is not 1-D or 2-D, is empty, holds non-finite values, or a record is
        constant (no vibration to analyse).
    """
    x = np.asarray(signals, dtype=float)
    if x.ndim == 1:
        x = x[np.newaxis]
    if x.ndim != 2 or x.shape[0] == 0 or x.shape[1] < 2:
        raise InputError(
            f"signals must be one record (T,) or a batch (N, T) of at least 2 samples, "
            f"got shape {np.shape(signals)}"
        )
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():
        raise InputError(
            f"record(s) {_first_indices(bad)} hold NaN or infinite samples; "
            "remove or interpolate them first"
        )
    scale = np.max(np.abs(x), axis=1)
    constant = np.ptp(x, axis=1) <= 8 * np.finfo(float).eps * scale
    if constant.any():
        raise InputError(
            f"record(s) {_first_indices(constant)} are constant: there is no vibration to "
            "analyse; check the sensor channel"
        )
    return x


def _first_indices(mask: NDArray[np.bool_], limit: int = 5) -> str:
    idx = np.flatnonzero(mask)
    text = ", ".join(str(i) for i in idx[:limit])
    return text + (f" (and {idx.size - limit} more)" if idx.size > limit else "")


class RateTooLow(InputError):
    """A sampling rate (the recording's, or one resampled to) that cannot show the fault lines."""


def required_rate_hz(highest_line_hz: ArrayLike) -> NDArray[np.float64]:
    """The lowest sampling rate (Hz) that can show envelope lines up to ``highest_line_hz``.

    Parameters
    ----------
    highest_line_hz : array_like
        Highest envelope-spectrum frequency read, per record (Hz).

    Returns
    -------
    ndarray
        ``4 * highest_line_hz`` (Hz): a demodulation band above the lines and as wide as the
        highest of them must fit below Nyquist (module docstring).
    """
    return 4.0 * np.asarray(highest_line_hz, dtype=float)


def check_rate(
    fs_hz: float, highest_line_hz: ArrayLike, what: str = "sampling rate",
    fix: str = "record at a higher rate, or read fewer harmonics",
) -> None:
    """Raise :class:`RateTooLow` if ``fs_hz`` cannot show envelope lines up to ``highest_line_hz``.

    The message names ``what`` rate failed, the rate needed (Hz) and ``fix``.
    """
    need = float(np.max(required_rate_hz(highest_line_hz)))
    if fs_hz < need:
        raise RateTooLow(
            f"{what} {fs_hz:g} Hz is too low for these fault lines: envelope analysis up to "
            f"{float(np.max(highest_line_hz)):.0f} Hz needs at least {need:.0f} Hz ({fix})"
        )


def shortest_record_s(closest_spacing_hz: ArrayLike) -> float:
    """The shortest record (s) whose envelope spectrum resolves lines ``closest_spacing_hz`` apart
    (Hz; the longest need of several)."""
    return float(np.max(MIN_LINE_SPACING_BINS / np.asarray(closest_spacing_hz, dtype=float)))


def check_duration(n_samples: int, fs_hz: float, closest_spacing_hz: ArrayLike) -> None:
    """Raise InputError if records are too short to resolve lines ``closest_spacing_hz`` apart."""
    duration_s = n_samples / fs_hz
    need_s = shortest_record_s(closest_spacing_hz)
    if duration_s < need_s:
        raise InputError(
            f"records of {duration_s:.3g} s are too short to separate the fault lines from their "
            f"sidebands; give at least {need_s:.3g} s"
        )


def rational_ratio(fs_hz: float, target_fs_hz: float) -> tuple[int, int]:
    """``(up, down)`` with ``fs_hz * up / down`` closest to ``target_fs_hz`` (small integers)."""
    ratio = Fraction(float(target_fs_hz) / float(fs_hz)).limit_denominator(MAX_RESAMPLE_DENOMINATOR)
    if ratio.numerator == 0:
        raise InputError(f"cannot resample {fs_hz:g} Hz to {target_fs_hz:g} Hz")
    return ratio.numerator, ratio.denominator


def prepare(
    signals: ArrayLike, fs_hz: float, analysis_fs_hz: float = ANALYSIS_FS_HZ
) -> tuple[NDArray[np.float64], float]:
    """Validated, mean-free records resampled to (about) ``analysis_fs_hz``.

    Parameters
    ----------
    signals : array_like, shape (N, T) or (T,)
        Acceleration records, any unit.
    fs_hz : float
        Their sampling rate (Hz).
    analysis_fs_hz : float
        Target rate (Hz). The ratio is approximated by ``up / down`` with
        ``down <= MAX_RESAMPLE_DENOMINATOR``; :func:`scipy.signal.resample_poly` applies its
        anti-alias filter.

    Returns
    -------
    x : ndarray, shape (N, T')
        Records at the analysis rate, mean removed.
    fs_out : float
        Their exact rate ``fs_hz * up / down`` (Hz).
    """
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise InputError(f"sampling rate must be a positive number of Hz, got {fs_hz!r}")
    x = as_records(signals)
    x = x - x.mean(axis=1, keepdims=True)
    up, down = rational_ratio(fs_hz, analysis_fs_hz)
    if up != down:
        x = resample_poly(x, up, down, axis=-1)
        x -= x.mean(axis=1, keepdims=True)
    return x, fs_hz * up / down
