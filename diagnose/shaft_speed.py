"""Shaft speed from the signal: refine a nominal speed, or estimate it (``--rpm auto``).

Both search the amplitude spectrum (Hann window) of the record for a series of shaft
harmonics ``n f`` (``n = 1..harmonics``) standing over the local background
(:func:`ballpass.diagnose.band_metrics.background`), scored by the mean log prominence of the
series, with the spectrum interpolated linearly between bins.
The mean, not the sum, is what keeps the search off the sub-harmonics: ``f / 2`` finds only
half of its harmonics. Series scoring within :data:`CANDIDATE_TIE_DB` of the best are ties and
the lowest whose first harmonic stands out wins: a structural or electrical series at some
multiple of the shaft speed can match the shaft's own by chance, while a sub-harmonic of the
shaft has no line at its own first harmonic.
:func:`shaft_line_prominence_db` says how far each harmonic of a speed stands out, so that an
estimate can be trusted (:data:`MIN_SHAFT_LINES` of them at :data:`SHAFT_LINE_DB`) or not.

Limits of :func:`estimate_shaft_hz`
-----------------------------------
- It finds the lowest of the strongest *harmonic series* in the range, which is the shaft only
  if the shaft's harmonics stand out. Electrical lines (50/60 Hz and harmonics) below the shaft
  speed, a gear mesh or a fan's blade-pass series can win instead, as can 2x the shaft speed
  when the odd harmonics are missing. Check :func:`shaft_line_prominence_db`.
- The bearing's own combs (a sound bearing's ball-pass vibration at BPFO, a fault's lines) are
  harmonic series too. Knowing the bearing, :func:`estimate_shaft_speed` looks behind them for
  the shaft; with no shaft lines to find there, the comb is still taken for the shaft.
- Its resolution is about one spectral bin divided by ``harmonics`` (0.2 Hz for a 1 s record
  with 5 harmonics): rough for short records, but the fault-line reading searches
  ``slip_tolerance`` around the kinematic orders anyway.
- It needs the shaft lines in the raw spectrum; heavily prewhitened or high-passed data
  carry none.
Report the estimate to the user; prefer a measured or nameplate speed refined with
:func:`refine_shaft_hz`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import scipy.fft as sfft
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .band_metrics import background, sample_bins
from .electrical_lines import line_frequency_of
from .preprocess import as_records

SHAFT_HARMONICS = 5
"""Shaft harmonics in the comb."""
SHAFT_LINE_DB = 10.0
"""A shaft harmonic stands out at this many dB over the local background: a noise amplitude
(Rayleigh) exceeds its median by 10 dB with probability 1e-3."""
MIN_SHAFT_LINES = SHAFT_HARMONICS - 1
"""Harmonics that must stand out (of :data:`SHAFT_HARMONICS`) for a speed read from the signal
to be trusted."""
SEARCH_MIN_HZ, SEARCH_MAX_HZ = 5.0, 100.0
"""Shaft frequencies (Hz) an estimate without a nominal speed searches: 300-6000 rpm."""
SPEED_TOLERANCE = 0.05
"""Relative range searched around a nominal speed (+- 5 %: nameplate error and slip)."""
BEARING_LINE_SLIP = 0.06
"""How far (relative) under its kinematic order a bearing comb taken for the shaft may sit:
cage slip (real bearings show up to 5 %) and the estimate's own error."""
HALF_TOLERANCE = 0.005
"""Relative range searched around half the comb found, for the shaft whose 2x it could be."""
RIVAL_SHAFT_LINES = 3
"""Harmonics of a slower shaft, its fundamental among them, that make a comb kept as the shaft
ambiguous: it could be that shaft's bearing comb (:func:`estimate_shaft_speed`)."""
HALF_ORDER_LINES = 2
"""Odd harmonics (1x, 3x, 5x) of half the comb found that make it ambiguous: the comb could be
the 2x of a shaft whose 2x outshines its 1x, or the shaft with half orders."""
CANDIDATE_TIE_DB = 3.0
"""Harmonic series whose mean prominence is within this many dB of the best one tie; the
lowest frequency among them is the estimate."""
_DB_PER_NEPER = 20.0 / np.log(10.0)


def _log_prominence(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Log of the Hann amplitude spectrum over its local background, shape (N, T // 2 + 1)."""
    d = x - x.mean(axis=-1, keepdims=True)
    spectrum = np.abs(sfft.rfft(d * np.hanning(x.shape[-1]), axis=-1))
    return np.log(np.maximum(spectrum, np.finfo(float).tiny) / background(spectrum))


def _series_log_prominence(log_ratio, grid_hz, df_hz, harmonics):
    """Log prominence (interpolated between bins) of harmonics 1..``harmonics`` of every grid
    frequency, shape ``grid_hz.shape + (harmonics,)``."""
    series = grid_hz[..., np.newaxis] * np.arange(1, harmonics + 1) / df_hz
    low = np.floor(series)
    weight = series - low
    return (1 - weight) * sample_bins(log_ratio, low) + weight * sample_bins(log_ratio, low + 1)


def _best_on_grid(log_ratio, grid_hz, df_hz, harmonics):
    """Grid frequency (N,) with the highest mean log prominence of its harmonic series."""
    score = _series_log_prominence(log_ratio, grid_hz, df_hz, harmonics).mean(axis=-1)
    best = np.argmax(score, axis=-1)
    return np.take_along_axis(grid_hz, best[:, np.newaxis], axis=-1)[:, 0]


def _lowest_strong_on_grid(log_ratio, grid_hz, df_hz, harmonics):
    """Lowest grid frequency (N,) whose series is a local maximum of the score, within
    :data:`CANDIDATE_TIE_DB` of the best, and whose first harmonic stands out (a sub-harmonic
    of the shaft has no line of its own there); the best-scoring one if none is."""
    lines = _series_log_prominence(log_ratio, grid_hz, df_hz, harmonics) * _DB_PER_NEPER
    score = lines.mean(axis=-1)
    peak = np.ones(score.shape, dtype=bool)
    peak[:, 1:] &= score[:, 1:] >= score[:, :-1]
    peak[:, :-1] &= score[:, :-1] >= score[:, 1:]
    strong = (peak & (score >= score.max(axis=1, keepdims=True) - CANDIDATE_TIE_DB)
              & (lines[..., 0] >= SHAFT_LINE_DB))
    pick = np.where(strong.any(axis=1), np.argmax(strong, axis=1), np.argmax(score, axis=1))
    return np.take_along_axis(grid_hz, pick[:, np.newaxis], axis=-1)[:, 0]


def _grid(low_hz: NDArray[np.float64], high_hz: NDArray[np.float64], step_hz: float) -> NDArray[np.float64]:
    n_points = int(np.ceil(np.max(high_hz - low_hz) / step_hz)) + 1
    return low_hz[:, np.newaxis] + (high_hz - low_hz)[:, np.newaxis] * np.linspace(0, 1, n_points)


def refine_shaft_hz(
    signals: ArrayLike,
    fs_hz: float,
    nominal_hz: ArrayLike,
    tolerance: float = SPEED_TOLERANCE,
    harmonics: int = SHAFT_HARMONICS,
) -> NDArray[np.float64] | float:
    """The shaft frequency near a nominal one, from the shaft-harmonic series in the spectrum.

    Parameters
    ----------
    signals : array_like, shape (N, T) or (T,)
        Records.
    fs_hz : float
        Sampling rate (Hz).
    nominal_hz : float or array_like, shape (N,)
        Nominal shaft frequency (Hz), e.g. the nameplate rpm / 60.
    tolerance : float
        Relative search range (0.05: +- 5 %).
    harmonics : int
        Shaft harmonics in the comb.

    Returns
    -------
    float or ndarray, shape (N,)
        Refined shaft frequency (Hz), to about ``fs / T / harmonics``.
    """
    x = as_records(signals)
    best = _refine(x, fs_hz, nominal_hz, tolerance, harmonics, _log_prominence(x))
    return float(best[0]) if np.ndim(signals) == 1 else best


def _refine(x, fs_hz, nominal_hz, tolerance, harmonics, log_ratio) -> NDArray[np.float64]:
    """:func:`refine_shaft_hz` on records ``x`` (N, T) whose :func:`_log_prominence` is given."""
    nominal = np.broadcast_to(np.asarray(nominal_hz, dtype=float), (x.shape[0],))
    if not np.all(np.isfinite(nominal) & (nominal > 0)):
        raise InputError(f"nominal shaft frequency must be positive, got {nominal_hz!r}")
    df = fs_hz / x.shape[-1]
    if harmonics * nominal.max() * (1 + tolerance) >= fs_hz / 2:
        raise InputError(f"the {harmonics} shaft harmonics searched reach "
                         f"{harmonics * nominal.max() * (1 + tolerance):.0f} Hz, above the Nyquist "
                         f"frequency {fs_hz / 2:g} Hz: record at a higher rate")
    grid = _grid(nominal * (1 - tolerance), nominal * (1 + tolerance), df / (4 * harmonics))
    return _best_on_grid(log_ratio, grid, df, harmonics)


def estimate_shaft_hz(
    signals: ArrayLike,
    fs_hz: float,
    min_hz: float = SEARCH_MIN_HZ,
    max_hz: float = SEARCH_MAX_HZ,
    harmonics: int = SHAFT_HARMONICS,
) -> NDArray[np.float64] | float:
    """A rough shaft frequency with no nominal value (``--rpm auto``); see the module's limits.

    Parameters
    ----------
    signals : array_like, shape (N, T) or (T,)
        Records.
    fs_hz : float
        Sampling rate (Hz).
    min_hz, max_hz : float
        Range searched (Hz); default 300-6000 rpm.
    harmonics : int
        Shaft harmonics in the comb.

    Returns
    -------
    float or ndarray, shape (N,)
        Estimated shaft frequency (Hz).
    """
    x = as_records(signals)
    best = _estimate(x, fs_hz, min_hz, max_hz, harmonics, _log_prominence(x))
    return float(best[0]) if np.ndim(signals) == 1 else best


def search_fits(fs_hz: float, harmonics: int = SHAFT_HARMONICS, max_hz: float = SEARCH_MAX_HZ) -> bool:
    """Whether ``harmonics`` harmonics of a shaft searched up to ``max_hz`` (Hz) lie under the
    Nyquist frequency of ``fs_hz`` (Hz), as :func:`estimate_shaft_hz` needs."""
    return harmonics * max_hz < fs_hz / 2


def _estimate(x, fs_hz, min_hz, max_hz, harmonics, log_ratio) -> NDArray[np.float64]:
    """:func:`estimate_shaft_hz` on records ``x`` (N, T) whose :func:`_log_prominence` is given."""
    if not (0 < min_hz < max_hz):
        raise InputError(f"shaft search range must satisfy 0 < min < max, got {min_hz}, {max_hz}")
    df = fs_hz / x.shape[-1]
    if min_hz < 2 * df:
        raise InputError(
            f"a {x.shape[-1] / fs_hz:.3g} s record cannot resolve shaft speeds down to {min_hz:g} Hz; "
            "give a longer record or a higher minimum"
        )
    if not search_fits(fs_hz, harmonics, max_hz):
        raise InputError(f"reading the shaft speed from the signal needs a sampling rate above "
                         f"{2 * harmonics * max_hz:g} Hz ({harmonics} harmonics of up to "
                         f"{max_hz * 60:.0f} rpm); give the speed with --rpm")
    n = x.shape[0]
    coarse = _grid(np.full(n, min_hz), np.full(n, max_hz), df / harmonics)
    rough = _lowest_strong_on_grid(log_ratio, coarse, df, harmonics)
    fine = _grid(rough - df / harmonics, rough + df / harmonics, df / (4 * harmonics))
    return _best_on_grid(log_ratio, fine, df, harmonics)


def shaft_line_prominence_db(
    signals: ArrayLike,
    fs_hz: float,
    shaft_hz: ArrayLike,
    harmonics: int = SHAFT_HARMONICS,
) -> NDArray[np.float64]:
    """How far each shaft harmonic stands over the spectrum's local background (dB).

    Parameters
    ----------
    signals : array_like, shape (N, T) or (T,)
        Records.
    fs_hz : float
        Sampling rate (Hz).
    shaft_hz : float or array_like, shape (N,)
        Shaft frequency per record (Hz).
    harmonics : int
        Harmonics read.

    Returns
    -------
    ndarray, shape (N, harmonics) or (harmonics,)
        Prominence in dB of harmonics 1..``harmonics``, the higher of the two nearest bins.
    """
    x = as_records(signals)
    out = _line_db(x, fs_hz, shaft_hz, harmonics, _log_prominence(x))
    return out[0] if np.ndim(signals) == 1 else out


def _line_db(x, fs_hz, shaft_hz, harmonics, log_ratio) -> NDArray[np.float64]:
    """:func:`shaft_line_prominence_db` on records ``x`` whose :func:`_log_prominence` is given."""
    shaft = np.broadcast_to(np.asarray(shaft_hz, dtype=float), (x.shape[0],))
    bins = shaft[:, np.newaxis] * np.arange(1, harmonics + 1) / (fs_hz / x.shape[-1])
    nearest = np.maximum(sample_bins(log_ratio, np.floor(bins)), sample_bins(log_ratio, np.ceil(bins)))
    return nearest * _DB_PER_NEPER


def read_shaft_speed(signal: NDArray[np.float64], fs_hz: float, nominal_hz: float,
                     tolerance: float = SPEED_TOLERANCE) -> tuple[float, NDArray[np.float64]]:
    """One record's (shape (T,)) shaft frequency (Hz) refined within ``tolerance`` (relative)
    of ``nominal_hz``, and the prominence (dB) of its :data:`SHAFT_HARMONICS` harmonics, from
    one spectrum."""
    return ShaftSpectrum(signal, fs_hz).comb_near(nominal_hz, tolerance)


def shaft_lines_show(signal: NDArray[np.float64], fs_hz: float, shaft_hz: float) -> bool:
    """True when a shaft comb within :data:`SPEED_TOLERANCE` of ``shaft_hz`` (Hz) stands out in
    ``signal`` (shape (T,)): its 1x and :data:`RIVAL_SHAFT_LINES` harmonics in all at
    :data:`SHAFT_LINE_DB`, off the line frequency (hum alone fills every harmonic of 50 or 60 Hz,
    which a 2-pole motor turns at). The sensor then sees the machine turn, however flat the rest."""
    comb_hz, lines_db = ShaftSpectrum(signal, fs_hz).comb_near(shaft_hz)
    seen = lines_db >= SHAFT_LINE_DB
    return bool(seen[0] and seen.sum() >= RIVAL_SHAFT_LINES and line_frequency_of(comb_hz) is None)


class ShaftSpectrum:
    """One record's (shape (T,)) spectrum at ``fs_hz`` (Hz), prepared once for reading its shaft
    comb near several nominal speeds (:meth:`comb_near`, as :func:`read_shaft_speed` reads one)."""

    def __init__(self, signal: NDArray[np.float64], fs_hz: float) -> None:
        self._x = as_records(signal)
        self._log_ratio = _log_prominence(self._x)
        self.fs_hz = fs_hz
        self.n_samples = self._x.shape[-1]

    def comb_near(self, nominal_hz: float,
                  tolerance: float = SPEED_TOLERANCE) -> tuple[float, NDArray[np.float64]]:
        """The shaft frequency (Hz) refined within ``tolerance`` (relative) of ``nominal_hz``,
        and the prominence (dB) of its :data:`SHAFT_HARMONICS` harmonics."""
        shaft, lines_db = _comb_near(self._x, self.fs_hz, nominal_hz, tolerance, self._log_ratio)
        return float(shaft[0]), lines_db[0]


@dataclass(frozen=True)
class ShaftEstimate:
    """A shaft speed read from a record with no nominal value (:func:`estimate_shaft_speed`).

    Attributes
    ----------
    shaft_hz : float
        The estimate (Hz).
    lines_db : ndarray, shape (SHAFT_HARMONICS,)
        How far its harmonics stand over the background (dB).
    behind_comb_order : float or None
        The bearing order (e.g. BPFO) of the comb first taken for the shaft, when the shaft was
        found behind it; None when the comb found is the shaft's.
    rival_hz : float or None
        A slower shaft (Hz) the comb kept as the shaft could belong to, as ``rival_comb`` says;
        None: no such shaft.
    rival_comb : str or None
        What the comb would be of that shaft: its 2x (half the comb shows its odd harmonics,
        :data:`HALF_ORDER_LINES` of them), or the bearing's comb at some order (that shaft shows
        its fundamental and more, :data:`RIVAL_SHAFT_LINES` in all, too few to take it).
    """

    shaft_hz: float
    lines_db: NDArray[np.float64]
    behind_comb_order: float | None = None
    rival_hz: float | None = None
    rival_comb: str | None = None


def estimate_shaft_speed(signal: NDArray[np.float64], fs_hz: float,
                         bearing_orders: Sequence[float] = ()) -> ShaftEstimate:
    """One record's (shape (T,)) shaft speed with no nominal value, knowing the bearing.

    The comb :func:`estimate_shaft_hz` finds may be one of the bearing's own instead of the
    shaft's: the ball-pass vibration of a sound bearing's varying compliance, or a fault's
    lines, at one of ``bearing_orders`` (shaft orders above 1: BPFO, BPFI, 2xBSF). The shaft
    that comb would give, ``f / order``, is searched (up to :data:`BEARING_LINE_SLIP` above it,
    as bearing lines sit below their kinematic orders) and taken instead when its harmonics
    stand out (:data:`MIN_SHAFT_LINES` of them at :data:`SHAFT_LINE_DB`; they lie between the
    bearing comb's lines, where that comb puts none), the one standing highest if several do.
    When none does but one shows its fundamental and more, :data:`RIVAL_SHAFT_LINES` in all,
    the comb is kept and that shaft named as its rival: either could be the shaft. So is half
    the comb when its odd harmonics stand out (:func:`_half_comb_lines`): a shaft whose 2x
    outshines its 1x (misalignment) and one that knocks every second turn (looseness) both
    fill every multiple of half the comb, and the spectrum cannot tell which is the shaft.
    """
    x = as_records(signal)
    log_ratio = _log_prominence(x)
    df = fs_hz / x.shape[-1]
    found = _estimate(x, fs_hz, SEARCH_MIN_HZ, SEARCH_MAX_HZ, SHAFT_HARMONICS, log_ratio)
    best = ShaftEstimate(float(found[0]), _line_db(x, fs_hz, found, SHAFT_HARMONICS, log_ratio)[0])
    rival: tuple[float, float, str] | None = None          # (mean dB, shaft Hz, what the comb is of it)
    half = _half_comb_lines(x, fs_hz, found, log_ratio)
    if half is not None and np.sum(half[1][0::2] >= SHAFT_LINE_DB) >= HALF_ORDER_LINES:
        rival = (float(half[1].mean()), half[0], "the 2x (stronger than the 1x, or with the half "
                                                "orders of a knock every second turn)")
    for order in (o for o in bearing_orders if o > 1.0):
        nominal = found / order * (1 + BEARING_LINE_SLIP / 2)
        if nominal[0] * (1 - BEARING_LINE_SLIP / 2) < max(SEARCH_MIN_HZ, 2 * df):
            continue
        behind, behind_db = _comb_near(x, fs_hz, nominal, BEARING_LINE_SLIP / 2, log_ratio)
        behind_db = behind_db[0]
        seen = behind_db >= SHAFT_LINE_DB
        if seen.sum() >= MIN_SHAFT_LINES and (
                best.behind_comb_order is None or behind_db.mean() > best.lines_db.mean()):
            best = ShaftEstimate(float(behind[0]), behind_db, order)
        elif seen[0] and seen.sum() >= RIVAL_SHAFT_LINES and (rival is None or behind_db.mean() > rival[0]):
            rival = (float(behind_db.mean()), float(behind[0]),
                     f"the bearing's own comb ({order:.2f} orders)")
    if best.behind_comb_order is None and rival is not None:
        best = replace(best, rival_hz=rival[1], rival_comb=rival[2])
    return best


def _half_comb_lines(x, fs_hz, found_hz, log_ratio) -> tuple[float, NDArray[np.float64]] | None:
    """Half of one record's comb ``found_hz`` (shape (1,)), refined (Hz), and the prominence
    (dB) of its :data:`SHAFT_HARMONICS` harmonics; None when it lies below the search range.
    Its even harmonics are the comb's own lines; the odd ones (1x, 3x, 5x) are what that comb
    lacks and a slower shaft would show."""
    half = found_hz / 2
    if half[0] < max(SEARCH_MIN_HZ, 2 * fs_hz / x.shape[-1]):
        return None
    half, lines_db = _comb_near(x, fs_hz, half, HALF_TOLERANCE, log_ratio)
    return float(half[0]), lines_db[0]


def _comb_near(x, fs_hz, nominal_hz, tolerance, log_ratio) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The shaft comb refined within ``tolerance`` of ``nominal_hz`` (Hz, (N,)) in records ``x``
    whose :func:`_log_prominence` is given, and the prominence (dB, (N, SHAFT_HARMONICS)) of its
    harmonics."""
    shaft = _refine(x, fs_hz, nominal_hz, tolerance, SHAFT_HARMONICS, log_ratio)
    return shaft, _line_db(x, fs_hz, shaft, SHAFT_HARMONICS, log_ratio)
