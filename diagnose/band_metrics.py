"""How strong the fault lines are: prominence of harmonic families over the local background.

A spectrum and line positions in, prominences out (the role of MATLAB's
``faultBandMetrics``). Everything is a ratio to the envelope spectrum's own local background,
in dB, so no reading depends on sensor gain or units.

Reading a family
----------------
1. **Slip.** Measured fault lines sit 0.5-5 % off their kinematic orders and the nameplate
   speed may be off by a few percent too; both move every harmonic of a family by the same
   factor. The family's factor ``1 + s`` is found by a harmonic comb: ``s`` in
   ``[-slip_tolerance, slip_tolerance]`` maximising ``sum_k log(A(k f (1 + s)) / B)``
   (amplitude over background, ``k = 1..K``). The log-sum needs every harmonic to rise, so one
   strong shaft line inside the search band cannot capture the comb the way it captures an
   independent per-harmonic maximum.
2. **Peak** of each harmonic: the largest amplitude within ``+- max(2 bins, line_width x f)``
   of ``k f (1 + s)``; **energy**: the mean squared amplitude in that window.
3. **Background**: the median of the spectrum over the neighbouring
   :data:`BACKGROUND_BLOCKS` blocks of :data:`BACKGROUND_BLOCK_BINS` bins on each side,
   excluding the block that holds the line. The blocks are a number of bins, so the same
   record read at another speed (same samples, rate and speed scaled together) gives exactly
   the same readings; in Hz they narrow as records get longer (16 Hz at 1 s, 1.6 Hz at 10 s),
   so analyse long recordings in windows of one or a few seconds.
4. **Sidebands** of a fault family at ``k f (1 + s) +- m`` (``m`` its modulation order), read
   like peaks; their prominence is the mean of the lower and upper one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .fault_bands import harmonic_orders

BACKGROUND_BLOCK_BINS = 16
"""Width (bins) of the blocks whose medians make the local background."""

BACKGROUND_BLOCKS = 2
"""Blocks on each side of a line's own block that form its background neighbourhood."""

MIN_HALF_WIDTH_BINS = 2.0
"""Half-width (bins) of a line's window at least: the Hann main lobe."""


@dataclass(frozen=True)
class LineReadings:
    """Line strengths of ``F`` families, ``K`` harmonics each, for ``N`` records.

    Attributes
    ----------
    slip : ndarray, shape (N, F)
        Relative offset ``s`` of each family's comb from its kinematic orders.
    line_orders : ndarray, shape (N, F, K)
        Orders where the harmonics were read, ``k f (1 + s)``.
    peak_db, energy_db : ndarray, shape (N, F, K)
        Peak amplitude and mean energy over the background (dB).
    sideband_db : ndarray, shape (N, F, K)
        Mean prominence (dB) of the two sidebands (0 where the family has none).
    background : ndarray, shape (N, F, K)
        Background amplitude at each harmonic (spectrum units).
    """

    slip: NDArray[np.float64]
    line_orders: NDArray[np.float64]
    peak_db: NDArray[np.float64]
    energy_db: NDArray[np.float64]
    sideband_db: NDArray[np.float64]
    background: NDArray[np.float64]


def line_half_width_bins(centre_bins: NDArray[np.float64] | float, line_width: float) -> NDArray[np.float64]:
    """Half-width (bins) of the window a line at ``centre_bins`` is read in: ``line_width`` of
    its frequency, at least :data:`MIN_HALF_WIDTH_BINS`."""
    return np.maximum(MIN_HALF_WIDTH_BINS, line_width * np.asarray(centre_bins, dtype=float))


def spectrum_span_hz(highest_line_hz: float, df_hz: float, line_width: float) -> float:
    """Envelope frequencies (Hz) a spectrum must cover so lines up to ``highest_line_hz`` read."""
    margin_bins = (2 * BACKGROUND_BLOCKS + 1) * BACKGROUND_BLOCK_BINS + MIN_HALF_WIDTH_BINS
    return highest_line_hz * (1.0 + line_width) + margin_bins * df_hz


def background(spectrum: NDArray[np.float64]) -> NDArray[np.float64]:
    """Local background at every bin of amplitude spectra (N, M): median of neighbouring blocks.

    Parameters
    ----------
    spectrum : ndarray, shape (N, M)
        Amplitude spectra.

    Returns
    -------
    ndarray, shape (N, M)
        The median of blocks ``j-2, j-1, j+1, j+2`` (edge blocks repeated) for a bin in block
        ``j``, floored at ``1e-12`` of the record's largest background so that it is never 0.
    """
    n_rec, m = spectrum.shape
    b = BACKGROUND_BLOCK_BINS
    n_blocks = -(-m // b)
    padded = np.pad(spectrum, ((0, 0), (0, n_blocks * b - m)), mode="edge")
    blocks = np.median(padded.reshape(n_rec, n_blocks, b), axis=2)
    r = BACKGROUND_BLOCKS
    edge = np.pad(blocks, ((0, 0), (r, r)), mode="edge")
    shifts = [edge[:, r + d : r + d + n_blocks] for d in range(-r, r + 1) if d != 0]
    neighbourhood = np.median(np.stack(shifts, axis=2), axis=2)
    floor = 1e-12 * neighbourhood.max(axis=1, keepdims=True) + np.finfo(float).tiny
    return np.repeat(np.maximum(neighbourhood, floor), b, axis=1)[:, :m]


def read_lines(
    ses: NDArray[np.float64],
    df_hz: float,
    shaft_hz: NDArray[np.float64],
    line_orders: NDArray[np.float64],
    sideband_orders: NDArray[np.float64],
    harmonics: int,
    slip_tolerance: float,
    line_width: float,
) -> LineReadings:
    """Read ``harmonics`` harmonics of every family in squared envelope spectra.

    Parameters
    ----------
    ses : ndarray, shape (N, M)
        Envelope amplitude spectra, bin ``m`` at ``m * df_hz``.
    df_hz : float
        Bin spacing (Hz).
    shaft_hz : ndarray, shape (N,)
        Shaft frequency of each record (Hz).
    line_orders : ndarray, shape (N, F)
        Kinematic order of each family.
    sideband_orders : ndarray, shape (N, S)
        Modulation order of the first ``S <= F`` families (their sidebands are read).
    harmonics : int
        Harmonics ``K`` per family.
    slip_tolerance : float
        Largest relative slip searched (fraction).
    line_width : float
        Relative half-width of a line's window (fraction of its frequency).

    Returns
    -------
    LineReadings
    """
    bg = background(ses)
    bins_per_order = (shaft_hz / df_hz)[:, np.newaxis, np.newaxis]
    nominal = harmonic_orders(line_orders, harmonics) * bins_per_order             # (N, F, K)
    slip = _comb_slip(ses, bg, nominal, slip_tolerance)
    centre = nominal * (1.0 + slip[..., np.newaxis])
    half = line_half_width_bins(centre, line_width)
    peak, energy, bg_line = _window_stats(ses, bg, centre, half)
    n_sb = sideband_orders.shape[1]
    offset = (sideband_orders * (1.0 + slip[:, :n_sb]))[..., np.newaxis] * bins_per_order
    sidebands = np.zeros_like(peak)
    for sign in (-1.0, 1.0):
        sb_peak, _, sb_bg = _window_stats(ses, bg, centre[:, :n_sb] + sign * offset, half[:, :n_sb])
        sidebands[:, :n_sb] += 0.5 * _db(sb_peak / sb_bg)
    return LineReadings(
        slip=slip,
        line_orders=centre / bins_per_order,
        peak_db=_db(peak / bg_line),
        energy_db=0.5 * _db(energy / bg_line**2),
        sideband_db=sidebands,
        background=bg_line,
    )


def prominence_at(ses: NDArray[np.float64], bg: NDArray[np.float64], centre_bins: NDArray[np.float64],
                  line_width: float) -> NDArray[np.float64]:
    """Peak over background (dB) of lines read at ``centre_bins`` (N, ...) of spectra (N, M), in
    windows as wide as :func:`read_lines`' (``max(2 bins, line_width x centre)`` each side)."""
    half = line_half_width_bins(centre_bins, line_width)
    peak, _, bg_line = _window_stats(ses, bg, centre_bins, half)
    return _db(peak / bg_line)


def _db(ratio: NDArray[np.float64]) -> NDArray[np.float64]:
    """Amplitude ratio in dB (``20 log10``), with ratios floored at 1e-12."""
    return 20.0 * np.log10(np.maximum(ratio, 1e-12))


def sample_bins(values: NDArray[np.float64], bins: NDArray[np.float64]) -> NDArray[np.float64]:
    """``values[n, round(bins[n, ...])]`` for spectra ``values`` (N, M), bins clipped to them."""
    n_rec, m = values.shape
    idx = np.clip(np.rint(bins), 0, m - 1).astype(np.intp).reshape(n_rec, -1)
    return np.take_along_axis(values, idx, axis=1).reshape(bins.shape)


def _comb_slip(
    ses: NDArray[np.float64], bg: NDArray[np.float64], nominal: NDArray[np.float64], tolerance: float
) -> NDArray[np.float64]:
    """Common relative slip of each family's harmonics (N, F), by a log-sum harmonic comb."""
    if tolerance <= 0:
        return np.zeros(nominal.shape[:2])
    padded = np.pad(ses, ((0, 0), (1, 1)), mode="edge")
    local_max = np.maximum(np.maximum(padded[:, :-2], padded[:, 1:-1]), padded[:, 2:])
    log_ratio = np.log(np.maximum(local_max, np.finfo(float).tiny) / bg)      # 3-bin maximum
    step = 1.0 / ses.shape[1]                  # a harmonic anywhere in the spectrum moves <= 1 bin
    n_half = int(np.ceil(tolerance / step))
    grid = np.linspace(-tolerance, tolerance, 2 * n_half + 1)
    score = sample_bins(log_ratio, nominal[..., np.newaxis] * (1.0 + grid)).sum(axis=2)   # (N, F, S)
    # the 3-bin maximum makes a plateau of equal scores around a comb: take its middle
    first = np.argmax(score, axis=2)
    last = grid.size - 1 - np.argmax(score[..., ::-1], axis=2)
    middle = (first + last) // 2
    on_top = np.take_along_axis(score, middle[..., np.newaxis], axis=2)[..., 0] == score.max(axis=2)
    return grid[np.where(on_top, middle, first)]


def _window_stats(
    ses: NDArray[np.float64], bg: NDArray[np.float64], centre: NDArray[np.float64],
    half: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Peak, mean energy and background of windows ``centre +- half`` (bins), shape of centre."""
    n_points = 2 * int(np.ceil(half.max())) + 1
    offsets = np.linspace(-1.0, 1.0, n_points)
    peak = sample_bins(ses, centre[..., np.newaxis] + half[..., np.newaxis] * offsets).max(axis=-1)
    m = ses.shape[1]
    cumulative = np.concatenate([np.zeros((ses.shape[0], 1)), np.cumsum(ses**2, axis=1)], axis=1)
    lo = np.clip(np.rint(centre - half), 0, m - 1)
    hi = np.clip(np.rint(centre + half), 0, m - 1)
    energy = (sample_bins(cumulative, hi + 1) - sample_bins(cumulative, lo)) / (hi - lo + 1)
    return peak, energy, sample_bins(bg, centre)
