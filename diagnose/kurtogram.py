"""Spectral kurtosis over several window lengths: an STFT-based kurtogram.

The spectral kurtosis of a signal at frequency ``f`` is estimated from its short-time Fourier
transform ``X(t, f)`` (Hann window of ``nperseg`` samples, 75 % overlap) as

    SK(f) = <|X|^4> / <|X|^2>^2 - 2,

which is 0 for stationary Gaussian noise and large where the signal is impulsive. Each window
length probes bands ``2 fs / nperseg`` wide (the Hann window's -6 dB width) centred on the
STFT bins; window lengths ``8, 12, 16, 24, ...`` give the 1/2-octave ladder of band widths of
the fast kurtogram's 1/3-binary tree (levels 1, 1.6, 2, 2.6, ...). The STFT estimator is used
rather than the filter-bank one because it vectorises over a batch of records with one real
FFT per window length.

Trimming
--------
A band holding a few huge isolated spikes has enormous kurtosis and no fault content. With
``trim_events`` the largest ``trim_events`` events (each ``nperseg / hop + 1`` frames) are left
out of the moments before the ratio is formed, and the estimator's Gaussian value after that
trimming (from the exponential distribution of ``|X|^2``) is subtracted, so stationary noise
still reads about 0. A fault repeats its impacts at least once per defect passage, many more
times than the events trimmed; a few isolated spikes do not survive.

References
----------
J. Antoni, R.B. Randall, "The spectral kurtosis: application to the vibratory surveillance and
diagnostics of rotating machines", MSSP 20 (2006) 308-331.
J. Antoni, "Fast computation of the kurtogram for the detection of transient faults", MSSP 21
(2007) 108-124.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .envelope import checked_records

WINDOW_LENGTHS = (8, 12, 16, 24, 32, 48, 64, 96, 128)
"""STFT window lengths (samples) of the kurtogram's levels."""


@dataclass(frozen=True)
class Kurtogram:
    """Spectral kurtosis of ``N`` records in ``C`` cells (bands) of several widths.

    Attributes
    ----------
    centre_hz, width_hz : ndarray, shape (C,)
        Centre and width of each cell's band (Hz).
    nperseg : ndarray of int, shape (C,)
        Window length (samples) that made the cell.
    level : ndarray, shape (C,)
        Fast-kurtogram level ``log2(fs / width) - 1`` of the cell.
    sk : ndarray, shape (N, C)
        Spectral kurtosis of each record in each cell.
    """

    centre_hz: NDArray[np.float64]
    width_hz: NDArray[np.float64]
    nperseg: NDArray[np.int_]
    level: NDArray[np.float64]
    sk: NDArray[np.float64]

    @property
    def band_hz(self) -> NDArray[np.float64]:
        """Band edges (Hz) of every cell, shape (C, 2)."""
        half = self.width_hz / 2
        return np.stack([self.centre_hz - half, self.centre_hz + half], axis=1)


def frames_per_event(nperseg: int) -> int:
    """STFT frames (hop ``nperseg // 4``) that one short event occupies."""
    return -(-nperseg // _hop(nperseg)) + 1


def _hop(nperseg: int) -> int:
    return max(1, nperseg // 4)


def spectral_kurtosis(
    x: ArrayLike, fs_hz: float, nperseg: int, trim_events: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """STFT estimate of the spectral kurtosis, optionally with the largest events trimmed.

    Parameters
    ----------
    x : array_like, shape (N, T) or (T,)
        Records (one record: (T,)).
    fs_hz : float
        Sampling rate (Hz).
    nperseg : int
        Hann window length (samples); hop ``nperseg // 4``.
    trim_events : array_like of int, shape (N,), optional
        Events left out per record (see the module docstring); none by default.

    Returns
    -------
    freqs_hz : ndarray, shape (B,)
        STFT bin frequencies (Hz), DC and Nyquist excluded (their bins are real-valued).
    sk : ndarray, shape (N, B)
        Spectral kurtosis (0 for Gaussian noise; 0 where a record has no content).
    """
    return _spectral_kurtosis(np.atleast_2d(checked_records(x, fs_hz)), fs_hz, nperseg, trim_events)


def _spectral_kurtosis(x: NDArray[np.float64], fs_hz: float, nperseg: int,
                       trim_events: ArrayLike | None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`spectral_kurtosis` of records ``x`` (N, T) already checked."""
    if not 4 <= nperseg < x.shape[-1]:
        raise InputError(f"window length {nperseg} must be 4 samples or more and shorter than the "
                         f"records ({x.shape[-1]})")
    hop = _hop(nperseg)
    frames = sliding_window_view(x, nperseg, axis=-1)[:, ::hop, :]
    n_frames = frames.shape[1]
    spec = sfft.rfft(frames * np.hanning(nperseg + 2)[1:-1], axis=-1)[:, :, 1 : nperseg // 2]
    power = np.ascontiguousarray((spec.real**2 + spec.imag**2).transpose(0, 2, 1))  # (N, B, frames)
    freqs = np.arange(1, nperseg // 2) * fs_hz / nperseg
    n_trim = np.zeros(x.shape[0], dtype=int)
    if trim_events is not None:
        n_trim = np.minimum(np.asarray(trim_events, dtype=int) * frames_per_event(nperseg), n_frames // 4)
    top = int(n_trim.max())
    if top:
        # the `top` largest values of every cell, sorted; each record drops its own n_trim. The
        # kept values are summed, not the dropped ones subtracted: a few huge events would
        # leave the rest to rounding error.
        power = np.partition(power, n_frames - top, axis=2)
        largest = np.sort(power[:, :, n_frames - top :], axis=2)
        power = power[:, :, : n_frames - top]
        kept = (np.arange(top) < top - n_trim[:, np.newaxis])[:, np.newaxis, :]
        m2 = power.sum(axis=2) + (largest * kept).sum(axis=2)
        m4 = np.einsum("nbf,nbf->nb", power, power) + (largest * largest * kept).sum(axis=2)
    else:
        m2 = power.sum(axis=2)
        m4 = np.einsum("nbf,nbf->nb", power, power)
    n_keep = (n_frames - n_trim)[:, np.newaxis]
    m2 /= n_keep
    m4 /= n_keep
    with np.errstate(invalid="ignore", divide="ignore"):
        sk = m4 / (m2 * m2) - 2.0 - _trimmed_gaussian_sk(n_trim / n_frames)[:, np.newaxis]
    return freqs, np.where(m2 > 0, sk, 0.0)


def _trimmed_gaussian_sk(p: NDArray[np.float64]) -> NDArray[np.float64]:
    """SK of complex Gaussian noise when the top fraction ``p`` of ``|X|^2`` is left out.

    ``|X|^2`` is exponential; cut at ``t = -ln p`` its first two moments are
    ``(1 - p (1 + t)) / (1 - p)`` and ``(2 - p (t^2 + 2 t + 2)) / (1 - p)``.
    """
    p = np.asarray(p, dtype=float)
    out = np.zeros_like(p)
    on = p > 0
    t = -np.log(p[on])
    q = p[on]
    m1 = (1 - q * (1 + t)) / (1 - q)
    m2 = (2 - q * (t * t + 2 * t + 2)) / (1 - q)
    out[on] = m2 / (m1 * m1) - 2.0
    return out


def kurtogram(
    x: ArrayLike,
    fs_hz: float,
    window_lengths: tuple[int, ...] = WINDOW_LENGTHS,
    trim_events: ArrayLike | None = None,
) -> Kurtogram:
    """Spectral kurtosis of records in the bands of every window length.

    Parameters
    ----------
    x : array_like, shape (N, T) or (T,)
        Records (one record: (T,)).
    fs_hz : float
        Sampling rate (Hz).
    window_lengths : tuple of int
        STFT window lengths (samples), each shorter than the records.
    trim_events : array_like of int, shape (N,), optional
        Largest events left out per record (spike guard).

    Returns
    -------
    Kurtogram
    """
    x = np.atleast_2d(checked_records(x, fs_hz))
    parts = [_spectral_kurtosis(x, fs_hz, n, trim_events) for n in window_lengths]   # x checked once
    widths = [np.full(f.size, 2.0 * fs_hz / n) for (f, _), n in zip(parts, window_lengths, strict=True)]
    width = np.concatenate(widths)
    return Kurtogram(
        centre_hz=np.concatenate([f for f, _ in parts]),
        width_hz=width,
        nperseg=np.concatenate([np.full(f.size, n) for (f, _), n in zip(parts, window_lengths, strict=True)]),
        level=np.log2(fs_hz / width) - 1.0,
        sk=np.concatenate([sk for _, sk in parts], axis=1),
    )
