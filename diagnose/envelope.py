"""Cepstral pre-whitening, band-pass filtering and the squared envelope spectrum.

Every record of a batch may have its own demodulation band, so the band-pass is applied in
the frequency domain: the gain is exactly the magnitude response of
``sosfiltfilt(butter(order, band, 'bandpass', output='sos'), x)`` (a zero-phase Butterworth
band-pass, evaluated through the bilinear-transform frequency warping), applied to the
record's spectrum. Away from the record ends the result equals ``sosfiltfilt``'s; at the ends
the FFT wraps around instead of padding.

The squared envelope of a band ``[lo, hi]`` only needs the band's spectral bins: they are
moved to base band, inverse transformed at a reduced rate (enough for the band plus the
highest envelope frequency wanted), squared in magnitude and transformed again. That is the
same squared envelope ``|hilbert(bandpassed)|**2`` at a fraction of the cost.

References
----------
R.B. Randall, J. Antoni, "Rolling element bearing diagnostics - a tutorial", MSSP 25 (2011)
485-520.
P. Borghesani, P. Pennacchi, R.B. Randall, N. Sawalhi, R. Ricci, "Application of cepstrum
pre-whitening for the diagnosis of bearing faults under variable speed conditions", MSSP 36
(2013) 370-384.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError

FILTER_ORDER = 4
"""Butterworth prototype order of the demodulation band-pass (the digital filter is 2x)."""

GAIN_FLOOR = 1e-4
"""Band-pass gain below which spectral bins are left out of the envelope (-80 dB)."""
TOP_EVALUATED = 0.9999
"""Highest frequency the gain is evaluated at, as a share of Nyquist (the prewarped frequency
``tan(pi f / fs)`` is infinite at Nyquist)."""
TOP_EDGE, BOTTOM_EDGE = 0.999, 1e-9
"""Highest and lowest band edge, as shares of Nyquist: the top one under the highest frequency
evaluated, so the gain still falls above it; the bottom one above 0, the band's centre
``sqrt(w_lo w_hi)``."""


def bandpass_gain(
    freqs_hz: ArrayLike, band_hz: ArrayLike, fs_hz: float, order: int = FILTER_ORDER
) -> NDArray[np.float64]:
    """Zero-phase Butterworth band-pass amplitude response (what ``sosfiltfilt`` applies).

    Parameters
    ----------
    freqs_hz : array_like
        Frequencies (Hz), broadcast against the band edges.
    band_hz : array_like, shape (..., 2)
        ``[low, high]`` band edges (Hz), ``0 < low < high < fs/2``.
    fs_hz : float
        Sampling rate (Hz).
    order : int
        Order of the Butterworth prototype (``scipy.signal.butter``'s ``N``).

    Returns
    -------
    ndarray
        ``|H(f)|^2 = 1 / (1 + Omega^(2 order))`` with
        ``Omega = (w^2 - w_lo w_hi) / (w (w_hi - w_lo))`` and ``w = tan(pi f / fs)``.
    """
    band = np.asarray(band_hz, dtype=float)
    w = np.tan(np.pi * np.clip(np.asarray(freqs_hz, dtype=float), 0.0, TOP_EVALUATED * fs_hz / 2) / fs_hz)
    return _warped_gain(w, band, fs_hz, order)


def _warped_gain(w, band_hz, fs_hz, order):
    """:func:`bandpass_gain` at warped frequencies ``w = tan(pi f / fs)``."""
    nyq = fs_hz / 2
    lo = np.tan(np.pi * np.clip(band_hz[..., 0], BOTTOM_EDGE * nyq, TOP_EDGE * nyq) / fs_hz)
    hi = np.tan(np.pi * np.clip(band_hz[..., 1], BOTTOM_EDGE * nyq, TOP_EDGE * nyq) / fs_hz)
    with np.errstate(divide="ignore"):
        omega = np.abs(w * w - lo * hi) / (w * (hi - lo))
    return 1.0 / (1.0 + omega ** (2 * order))


def gain_support_hz(band_hz: NDArray[np.float64], fs_hz: float,
                    order: int = FILTER_ORDER) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Frequencies (Hz) between which the band-pass gain exceeds :data:`GAIN_FLOOR`.

    Returns two arrays shaped like ``band_hz[..., 0]``: the lowest and highest such frequency.
    """
    lo = np.tan(np.pi * np.minimum(band_hz[..., 0], TOP_EDGE * fs_hz / 2) / fs_hz)
    hi = np.tan(np.pi * np.minimum(band_hz[..., 1], TOP_EDGE * fs_hz / 2) / fs_hz)
    # |H|^2 = floor  <=>  Omega = c;   w^2 -+ c (hi - lo) w - lo hi = 0
    c = (1.0 / GAIN_FLOOR - 1.0) ** (1.0 / (2 * order))
    b = c * (hi - lo)
    root = np.sqrt(b * b + 4 * lo * hi)
    w_low, w_high = (root - b) / 2, (root + b) / 2
    return fs_hz / np.pi * np.arctan(w_low), fs_hz / np.pi * np.arctan(w_high)


def cepstral_prewhiten(x: ArrayLike, axis: int = -1) -> NDArray[np.float64]:
    """Cepstrum pre-whitening: keep the phase of the spectrum, set its magnitude to one.

    Setting the real cepstrum to zero except at zero quefrency divides the spectrum by its
    magnitude. Discrete lines (shaft, gear, electrical) and the resonances' colouring are
    removed; impulses, which align the phases of many bins, survive.

    Parameters
    ----------
    x : array_like, shape (..., T)
        Records.
    axis : int
        Time axis.

    Returns
    -------
    ndarray
        The whitened records, same shape, unit-free (rms about ``1 / sqrt(T)`` per bin).
    """
    x = np.asarray(x, dtype=float)
    spectrum = sfft.rfft(x, axis=axis)
    magnitude = np.abs(spectrum)
    floor = np.finfo(float).tiny + 1e-12 * magnitude.max(axis=axis, keepdims=True)
    return sfft.irfft(spectrum / np.maximum(magnitude, floor), n=x.shape[axis], axis=axis)


def checked_records(x: ArrayLike, fs_hz: float, band_hz: ArrayLike | None = None) -> NDArray[np.float64]:
    """``x`` as float records, InputError unless they are finite, ``fs_hz`` (Hz) a positive rate
    and ``band_hz`` (Hz, shape (2,) or (N, 2)) bands within (0, fs_hz / 2) with low < high."""
    x = np.asarray(x, dtype=float)
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise InputError(f"sampling rate {fs_hz!r} Hz is not a positive number")
    if x.ndim not in (1, 2) or x.shape[-1] < 2:
        raise InputError(f"records must be an array (T,) or (N, T) of at least 2 samples, got shape "
                         f"{x.shape}")
    if not np.isfinite(x).all():
        raise InputError("the records hold NaN or infinite values")
    if band_hz is not None:
        band = np.asarray(band_hz, dtype=float).reshape(-1, 2)
        low, high = band[:, 0], band[:, 1]
        if not (np.all(low > 0) and np.all(low < high) and np.all(high <= fs_hz / 2)):
            raise InputError(f"bands must lie within (0, {fs_hz / 2:g}] Hz with low < high, got "
                             f"{band.tolist()}")
    return x


def bandpass(x: ArrayLike, fs_hz: float, band_hz: ArrayLike,
             order: int = FILTER_ORDER) -> NDArray[np.float64]:
    """Band-pass records, each with its own band (zero-phase Butterworth, frequency domain).

    Parameters
    ----------
    x : array_like, shape (N, T) or (T,)
        Records.
    fs_hz : float
        Sampling rate (Hz).
    band_hz : array_like, shape (2,) or (N, 2)
        Band edges (Hz).
    order : int
        Butterworth prototype order.

    Returns
    -------
    ndarray
        Band-passed records, shape of ``x``.
    """
    x = checked_records(x, fs_hz, band_hz)
    n = x.shape[-1]
    band = np.asarray(band_hz, dtype=float)
    if x.ndim == 2 and band.ndim == 2:
        band = band[:, np.newaxis, :]
    gain = bandpass_gain(sfft.rfftfreq(n, 1 / fs_hz), band, fs_hz, order)
    return sfft.irfft(sfft.rfft(x, axis=-1) * gain, n=n, axis=-1)


def band_envelope_spectra(
    spectrum: NDArray[np.complex128],
    n_samples: int,
    fs_hz: float,
    band_hz: NDArray[np.float64],
    max_freq_hz: float,
    order: int = FILTER_ORDER,
    width_bins: int | None = None,
) -> NDArray[np.float64]:
    """Squared envelope spectra of a batch of records, each demodulated in its own band.

    Parameters
    ----------
    spectrum : ndarray, shape (N, T // 2 + 1)
        ``rfft`` of the records.
    n_samples : int
        Record length ``T`` (samples).
    fs_hz : float
        Sampling rate (Hz).
    band_hz : ndarray, shape (N, 2)
        Demodulation band of each record (Hz).
    max_freq_hz : float
        Highest envelope frequency wanted (Hz).
    order : int
        Butterworth prototype order.
    width_bins : int, optional
        Spectral bins taken from each band's lower gain support edge up; default just enough
        for the widest band of the batch. Giving it (with ``max_freq_hz``) independently of
        the batch makes every record's result independent of the records it is batched with.

    Returns
    -------
    ndarray, shape (N, M)
        One-sided amplitude spectrum of the Hann-windowed squared envelope (mean removed), in
        squared signal units, at bins ``m / duration`` for ``m = 0..M-1`` up to ``max_freq_hz``.
    """
    n_rec, n_bins = spectrum.shape
    df = fs_hz / n_samples
    low_hz, high_hz = gain_support_hz(band_hz, fs_hz, order)
    start = np.floor(low_hz / df).astype(int)
    if width_bins is None:
        width_bins = int(np.max(np.ceil(high_hz / df).astype(int) - start)) + 1
    width = width_bins
    idx = start[:, np.newaxis] + np.arange(width)
    inside = idx < n_bins
    idx = np.minimum(idx, n_bins - 1)
    warped = np.tan(np.pi * np.minimum(np.arange(n_bins) * df, TOP_EVALUATED * fs_hz / 2) / fs_hz)
    gain = _warped_gain(warped[idx], band_hz[:, np.newaxis, :], fs_hz, order) * inside
    n_env = int(np.ceil(max_freq_hz / df)) + 1
    # |z|^2 holds bins -width..width: sampled with n_fast points they must not alias below n_env
    n_fast = sfft.next_fast_len(max(width + n_env, 2 * n_env), real=False)
    # analytic signal = 2 x positive-frequency part; the base-band shift leaves |z| unchanged
    base = np.zeros((n_rec, n_fast), dtype=complex)
    base[:, :width] = np.take_along_axis(spectrum, idx, axis=1) * gain
    z = sfft.ifft(base, axis=1) * (2.0 * n_fast / n_samples)
    envelope = z.real**2 + z.imag**2
    envelope -= envelope.mean(axis=1, keepdims=True)
    window = np.hanning(n_fast)
    return 2.0 * np.abs(sfft.rfft(envelope * window, axis=1)[:, :n_env]) / window.sum()


def squared_envelope_spectrum(
    x: ArrayLike,
    fs_hz: float,
    band_hz: ArrayLike,
    max_freq_hz: float | None = None,
    order: int = FILTER_ORDER,
    prewhiten: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Squared envelope spectrum of band-passed records.

    Parameters
    ----------
    x : array_like, shape (N, T) or (T,)
        Records.
    fs_hz : float
        Sampling rate (Hz).
    band_hz : array_like, shape (2,) or (N, 2)
        Demodulation band (Hz).
    max_freq_hz : float, optional
        Highest envelope frequency returned (Hz); default the band width.
    order : int
        Butterworth prototype order.
    prewhiten : bool
        Apply :func:`cepstral_prewhiten` first.

    Returns
    -------
    freqs_hz : ndarray, shape (M,)
        Envelope frequencies (Hz).
    ses : ndarray, shape (N, M) or (M,)
        Amplitude of the squared envelope's spectrum (squared signal units).
    """
    x = checked_records(x, fs_hz, band_hz)
    records = np.atleast_2d(x)
    n = records.shape[-1]
    band = np.broadcast_to(np.asarray(band_hz, dtype=float), (records.shape[0], 2))
    if max_freq_hz is None:
        max_freq_hz = float(np.max(band[:, 1] - band[:, 0]))
    if not 0 < max_freq_hz <= fs_hz / 2:
        raise InputError(f"max_freq_hz {max_freq_hz!r} must lie within (0, {fs_hz / 2:g}] Hz")
    if prewhiten:
        records = cepstral_prewhiten(records)
    ses = band_envelope_spectra(sfft.rfft(records, axis=-1), n, fs_hz, band, max_freq_hz, order)
    freqs = np.arange(ses.shape[1]) * fs_hz / n
    return freqs, (ses[0] if x.ndim == 1 else ses)
