"""Shafts (or resonances) the model's records cannot show: analyse the recording time-scaled.

The model reads records of ``window_s`` seconds (1 s) at the 9 kHz analysis rate. A shaft so
fast that its fault lines (five harmonics, sidebands, slip margin) need more than 9 kHz, or so
slow that a window cannot separate a fault harmonic from its cage sideband, cannot be analysed
as recorded. But every feature is read in orders of the shaft speed: read as if sampled at
``s fs`` instead of ``fs``, a recording of a shaft at ``f`` is one of a shaft at ``s f`` whose
every frequency is ``s`` times as high and whose envelope lines sit at the same orders. Such a
recording is therefore analysed time-scaled by the ``s`` that brings its shaft just inside
what the model covers (the resonances move with it: a 3 kHz ring analysed at ``s = 0.6``
rings at 1.8 kHz, inside the 0.8-4 kHz the training draws), and the report gives every
frequency back in real Hz.

What the recording holds still limits what can be read: a fast shaft's lines must be under
the recording's own rate (the rate rule at the real speed), and a slow shaft needs a record as
long as one scaled window. A slow shaft's recording, sped up by ``s > 1``, is read only below
``4.5 kHz / s`` (576 Hz at 60 rpm on a 6205), where the impacts seldom ring: a band above that
which stands out as impulsive (:func:`band_to_move_down`) is moved down in frequency to where it
is read, its envelope untouched (:class:`BandShift`), when it shows the fault lines more clearly
there than the recording does where it is read. So is a shaft read as recorded whose ring lies
so high above 4.5 kHz that slowing the recording down to bring it in would take the shaft
below what the windows resolve.

The same scaling serves a recording whose impacts ring only above what the analysis rate
holds (a 25.6 kHz recording with its bearing resonance at 6 kHz): its most impulsive band up
there is proposed (:func:`resonance_scale`), and the recording is slowed down until that band
fits when it stands well above every band inside the range and above a sound machine, or when
its fault lines stand clearly higher there. Impacts as frequent as their ring is long overlap
and barely raise the kurtosis, so for a band that does not stand out, as for a band to move
down, the fault lines decide (:mod:`~ballpass.diagnose.diagnosis`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np
import scipy.fft as sfft
from numpy.typing import NDArray

from ..errors import InputError
from ..simulate.geometry import BearingGeometry
from ..simulate.kinematics import fault_orders
from .band_selection import band_floor_hz, floor_fits_shaft_hz, trim_events
from .fault_bands import family_orders
from .features import EnvelopeEvidence, max_shaft_hz, top_line_order
from .kurtogram import WINDOW_LENGTHS, kurtogram
from .preprocess import ANALYSIS_FS_HZ, MAX_RESAMPLE_DENOMINATOR, MIN_LINE_SPACING_BINS, check_rate

SPEED_MARGIN = 0.97
"""A scaled shaft is brought this far inside the range (below the fastest, above the slowest
divided by it), so that rounding never puts it back on the edge."""


def time_scale(geometry: BearingGeometry, shaft_hz: float, fs_hz: float, window_s: float,
               analysis_fs_hz: float = ANALYSIS_FS_HZ) -> float:
    """The factor ``s`` by which a recording at ``fs_hz`` of ``shaft_hz`` (Hz) is analysed
    time-scaled.

    1 when the model's ``window_s``-second windows at ``analysis_fs_hz`` can show the shaft's
    fault lines; below 1 for a faster shaft, above 1 for one too slow to separate a fault
    harmonic from its cage (FTF) sideband. The scaled rate ``s fs_hz`` is the analysis rate
    times a fraction of denominator :data:`~ballpass.diagnose.preprocess.MAX_RESAMPLE_DENOMINATOR`,
    so that the resampling to it is exact.
    """
    fastest = SPEED_MARGIN * max_shaft_hz(geometry, analysis_fs_hz, analysis_fs_hz=analysis_fs_hz)
    slowest = slowest_shaft_hz(geometry, window_s)
    if shaft_hz < slowest:
        return _exact(slowest / shaft_hz, fs_hz, analysis_fs_hz)
    wanted = min(1.0, fastest / shaft_hz)
    # slower still, down to where the band clears the ball-pass harmonics, if the recording's
    # own rate fills the analysis range at that scale
    roomy = SPEED_MARGIN * floor_fits_shaft_hz(fault_orders(geometry).bpfo, top_line_order(geometry),
                                               analysis_fs_hz / 2)
    if shaft_hz * wanted > roomy and fs_hz * wanted > analysis_fs_hz:
        wanted = max(roomy / shaft_hz, analysis_fs_hz / fs_hz)
    return 1.0 if wanted == 1.0 else _exact(wanted, fs_hz, analysis_fs_hz)


def slowest_shaft_hz(geometry: BearingGeometry, window_s: float) -> float:
    """The slowest shaft (Hz) whose fault lines and cage sidebands ``window_s`` windows separate."""
    return MIN_LINE_SPACING_BINS / (fault_orders(geometry).ftf * window_s) / SPEED_MARGIN


def _exact(wanted: float, fs_hz: float, analysis_fs_hz: float) -> float:
    """``wanted`` rounded away from 1 (so that a scaled shaft stays inside the range) to where
    ``analysis_fs_hz / (s fs_hz)`` is a fraction of denominator
    :data:`~ballpass.diagnose.preprocess.MAX_RESAMPLE_DENOMINATOR`."""
    ratio = analysis_fs_hz / (fs_hz * wanted) * MAX_RESAMPLE_DENOMINATOR
    ratio = math.ceil(ratio) if wanted < 1 else max(math.floor(ratio), 1)
    return analysis_fs_hz * MAX_RESAMPLE_DENOMINATOR / (fs_hz * ratio)


RESONANCE_SK_FACTOR = 2.0
"""How many times more impulsive (spike-trimmed spectral kurtosis) a band above the analysis
range must be than every band inside it, and than a sound machine, to be brought into it."""
RESONANCE_TOP_SHARE = 0.9
"""Share of the analysis range's top (95 % of its Nyquist frequency) where such a band's upper
edge is put."""
RESONANCE_WINDOWS = 8
"""Windows (spread over the recording) whose kurtogram looks for impulsive high bands."""


class _Cells(NamedTuple):
    """Kurtogram cells of a recording's windows that may hold impacts: above its fault lines,
    at least as wide as they reach, under 95 % of its Nyquist frequency."""

    low_hz: NDArray[np.float64]
    high_hz: NDArray[np.float64]
    sk: NDArray[np.float64]          # median spectral kurtosis over the windows


def _impulsive_cells(windows: NDArray[np.float64], fs_hz: float, shaft_hz: float,
                     geometry: BearingGeometry, analysis_fs_hz: float) -> _Cells:
    """The :class:`_Cells` of up to :data:`RESONANCE_WINDOWS` of ``windows`` (at ``fs_hz``, of a
    shaft at ``shaft_hz``), with STFT lengths as long in seconds as the analysis rate's."""
    count = min(len(windows), RESONANCE_WINDOWS)
    pick = np.unique(np.linspace(0, len(windows) - 1, count).round().astype(int))
    x = windows[pick] - windows[pick].mean(axis=1, keepdims=True)
    line_top = top_line_order(geometry) * shaft_hz
    lengths = tuple(sorted({max(4, round(n * fs_hz / analysis_fs_hz)) for n in WINDOW_LENGTHS}))
    orders = family_orders(geometry, len(x))
    kg = kurtogram(x, fs_hz, lengths, trim_events(orders, np.full(len(x), shaft_hz), x.shape[1], fs_hz))
    lo, hi = kg.band_hz[:, 0], kg.band_hz[:, 1]
    usable = (lo >= line_top) & (kg.width_hz >= line_top) & (hi <= 0.95 * fs_hz / 2)
    return _Cells(lo[usable], hi[usable], np.median(kg.sk, axis=0)[usable])


def _most_impulsive(cells: _Cells, above: NDArray[np.bool_], inside: NDArray[np.bool_],
                    healthy_sk: float) -> tuple[int | None, float, bool]:
    """The most impulsive of the ``above`` cells (None if there is none); the highest spectral
    kurtosis of the ``inside`` cells and ``healthy_sk`` (a sound machine's); and whether the
    cell stands out, :data:`RESONANCE_SK_FACTOR` times as impulsive as that."""
    rival = max(float(cells.sk[inside].max()) if inside.any() else 0.0, healthy_sk)
    if not above.any():
        return None, rival, False
    best = int(np.flatnonzero(above)[np.argmax(cells.sk[above])])
    return best, rival, bool(cells.sk[best] >= RESONANCE_SK_FACTOR * rival)


def _held_hz(highest_hz: float | None, fs_hz: float) -> float:
    """The top (Hz) of what every recording compared holds: 95 % of ``highest_hz`` (the lowest
    Nyquist frequency among them), or of the recording's own (``fs_hz``) with none to compare."""
    return 0.95 * (highest_hz or fs_hz / 2)


def _impulsiveness_note(cells: _Cells, best: int, rival: float, where: str) -> str:
    """How impulsive cell ``best`` is, against the ``rival`` spectral kurtosis ``where``."""
    return (f"{cells.low_hz[best]:.0f}-{cells.high_hz[best]:.0f} Hz (spectral kurtosis "
            f"{cells.sk[best]:.2f}, against up to {rival:.2f} {where} or on a sound machine)")


class ScaleProposal(NamedTuple):
    """A time scale that brings impacts ringing above the analysis range into it."""

    scale: float
    why: str                 # where the band lies and how impulsive it is, for a note
    stands_out: bool         # impulsive enough to be taken without asking the fault lines


def resonance_scale(windows: NDArray[np.float64], fs_hz: float, shaft_hz: float,
                    geometry: BearingGeometry, window_s: float, healthy_sk: float,
                    highest_hz: float | None = None,
                    analysis_fs_hz: float = ANALYSIS_FS_HZ) -> ScaleProposal | None:
    """The time scale that would bring impacts ringing above the analysis range into it.

    A recording sampled faster than the analysis rate may hold the impacts' resonance only
    above the analysis Nyquist frequency. Its most impulsive kurtogram cell there (median over
    up to :data:`RESONANCE_WINDOWS` windows of ``window_s`` seconds, ``windows`` at ``fs_hz``)
    is proposed: the scale that puts the cell's top at :data:`RESONANCE_TOP_SHARE` of the range,
    as long as the shaft stays above :func:`slowest_shaft_hz`, and only below ``highest_hz`` (Hz
    at ``fs_hz``: what every recording compared holds, as for :func:`band_to_move_down`). It
    *stands out* when it is :data:`RESONANCE_SK_FACTOR` times as impulsive as every cell inside
    the range and as ``healthy_sk`` (a sound machine's); otherwise the fault lines must decide
    (:mod:`~ballpass.diagnose.diagnosis`): impacts as frequent as the ring is long (a fast
    shaft, many balls, a damped ring) overlap, and their band is barely more impulsive than
    noise though its envelope shows their lines clearly. None if there is nothing to propose.
    """
    top_hz = 0.95 * analysis_fs_hz / 2
    if fs_hz / 2 <= top_hz / RESONANCE_TOP_SHARE:
        return None
    cells = _impulsive_cells(windows, fs_hz, shaft_hz, geometry, analysis_fs_hz)
    held_hz = _held_hz(highest_hz, fs_hz)
    best, rival, stands_out = _most_impulsive(cells, (cells.high_hz > top_hz) & (cells.high_hz <= held_hz),
                                              cells.high_hz <= top_hz, healthy_sk)
    if best is None:
        return None
    scale = _exact(RESONANCE_TOP_SHARE * top_hz / cells.high_hz[best], fs_hz, analysis_fs_hz)
    if shaft_hz * scale < slowest_shaft_hz(geometry, window_s):
        return None
    return ScaleProposal(scale, f"the most impulsive band above the {top_hz:.0f} Hz the "
                         f"{analysis_fs_hz:g} Hz analysis reads, "
                         + _impulsiveness_note(cells, best, rival, "below it"), stands_out)


def scaling_note(proposal: ScaleProposal, scale: float, shaft_hz: float) -> str:
    """The note of a recording (of a shaft at ``shaft_hz``, Hz) analysed time-scaled by ``scale``
    as ``proposal`` asks."""
    return (f"{proposal.why}: analysed time-scaled by {scale:.3g}, as at {shaft_hz * scale * 60:.0f} rpm, "
            "to bring it in (every line keeps its order; frequencies are given in real Hz)")


class BandShift(NamedTuple):
    """A band of a recording read moved down in frequency: its analytic signal times
    ``exp(-2 pi i shift_hz t)``, which keeps its envelope (and so every envelope line) as it is."""

    band_hz: tuple[float, float]     # where it lies in the recording, Hz
    shift_hz: float                  # how far down it is moved, Hz

    @property
    def placed_hz(self) -> tuple[float, float]:
        """Where the band lies once moved, Hz."""
        return self.band_hz[0] - self.shift_hz, self.band_hz[1] - self.shift_hz

    def apply(self, signal: NDArray[np.float64], fs_hz: float) -> NDArray[np.float64]:
        """``signal`` (at ``fs_hz``) with what lies below the band's new place kept, the band
        moved there (by the nearest whole FFT bin; what of it the rate holds), and nothing above."""
        n = len(signal)
        spectrum = sfft.rfft(signal)
        freqs = sfft.rfftfreq(n, 1.0 / fs_hz)
        edge = SHIFT_EDGE_SHARE * (self.band_hz[1] - self.band_hz[0])
        out = spectrum * _raised_cosine(self.placed_hz[0] - freqs, edge)
        bins = round(self.shift_hz * n / fs_hz)
        if bins < len(freqs):
            band = (spectrum[bins:] * _raised_cosine(freqs[bins:] - self.band_hz[0], edge)
                    * _raised_cosine(self.band_hz[1] - freqs[bins:], edge))
            out[:len(freqs) - bins] += band
        return sfft.irfft(out, n)

    def describe(self) -> str:
        """Where the band was moved from and to, for a report."""
        (low, high), (to_low, to_high) = self.band_hz, self.placed_hz
        return f"{low:.0f}-{high:.0f} Hz moved down to {to_low:.0f}-{to_high:.0f} Hz"


SHIFT_EDGE_SHARE = 0.1
"""Width of the raised-cosine edges of a moved band, as a share of the band's width."""


def _raised_cosine(distance_hz: NDArray[np.float64], edge_hz: float) -> NDArray[np.float64]:
    """0 for ``distance_hz <= 0``, 1 beyond ``edge_hz``, a half cosine between."""
    return 0.5 - 0.5 * np.cos(np.pi * np.clip(distance_hz / edge_hz, 0.0, 1.0))


def band_to_move_down(windows: NDArray[np.float64], fs_hz: float, shaft_hz: float,
                      geometry: BearingGeometry, scale: float, healthy_sk: float,
                      highest_hz: float | None = None,
                      analysis_fs_hz: float = ANALYSIS_FS_HZ) -> tuple[BandShift | None, str, bool]:
    """The band a shaft's impacts may ring in above what the analysis reads, to be moved down.

    Analysed time-scaled by ``scale >= 1``, a recording (``windows`` at ``fs_hz``, of a shaft
    at ``shaft_hz``) is read only below ``analysis_fs_hz / 2 / scale``, and a bearing resonance
    above that is lost (at scale 1, when :func:`resonance_scale` cannot slow the recording down
    far enough without the shaft falling below :func:`slowest_shaft_hz`). If a kurtogram cell
    above that limit (and under ``highest_hz``, Hz: what every recording compared holds), the
    most impulsive, is a candidate: the part of it that fits between the fault lines' band floor
    and :data:`RESONANCE_TOP_SHARE` of the limit, about its most impulsive narrower cell, is the
    :class:`BandShift`, with a note saying how impulsive it is, and whether it stands out as
    :func:`resonance_scale` asks (a flag). ``(None, "", False)`` if there is none. Whether it is
    moved is for the fault lines it shows to decide (:mod:`~ballpass.diagnose.diagnosis`), the
    more strictly if it does not stand out.
    """
    limit_hz = analysis_fs_hz / 2 / scale
    top_hz = 0.95 * limit_hz
    floor_hz = float(band_floor_hz(np.array([top_line_order(geometry) * shaft_hz]),
                                   np.array([fault_orders(geometry).bpfo * shaft_hz]), limit_hz)[0])
    room_hz = RESONANCE_TOP_SHARE * top_hz - floor_hz
    held_hz = _held_hz(highest_hz, fs_hz)
    if room_hz <= 0 or held_hz <= top_hz:               # nothing above to move
        return None, "", False
    cells = _impulsive_cells(windows, fs_hz, shaft_hz, geometry, analysis_fs_hz)
    above = (cells.high_hz > top_hz) & (cells.high_hz <= held_hz)
    best, rival, stands_out = _most_impulsive(cells, above, cells.high_hz <= top_hz, healthy_sk)
    if best is None:
        return None, "", False
    why = (f"the most impulsive band reaching above the {top_hz:.0f} Hz read, "
           + _impulsiveness_note(cells, best, rival, "below"))
    low, high = float(cells.low_hz[best]), float(cells.high_hz[best])
    if high - low > room_hz:            # about the most impulsive cell within it that fits
        within = (cells.low_hz >= low) & (cells.high_hz <= high) & (cells.high_hz - cells.low_hz <= room_hz)
        centre = (0.5 * (low + high) if not within.any() else
                  float((cells.low_hz[within] + cells.high_hz[within])[np.argmax(cells.sk[within])]) / 2)
        low = min(max(low, centre - room_hz / 2), high - room_hz)
        high = low + room_hz
    return BandShift((low, high), high - RESONANCE_TOP_SHARE * top_hz), why, stands_out


def check_recording_holds(geometry: BearingGeometry, shaft_hz: float, fs_hz: float,
                          duration_s: float, window_s: float, scale: float) -> None:
    """Refuse a recording (``fs_hz`` Hz, ``duration_s`` s) that cannot show the fault lines of a
    shaft at ``shaft_hz`` (Hz), analysed time-scaled by ``scale`` in ``window_s`` windows."""
    check_rate(fs_hz, top_line_order(geometry) * shaft_hz, "sampling rate", "record at that rate or higher")
    slowest_hz = slowest_shaft_hz(geometry, window_s)
    if shaft_hz * scale < slowest_hz * (1 - 1e-9):     # the scale capped by the recording's rate
        raise InputError(
            f"at {shaft_hz * 60:.3g} rpm the shaft is too slow to analyse at {fs_hz:g} Hz: time-scaled as "
            f"far as that rate allows (x{scale:.3g}), its fault lines still sit too close to their "
            f"sidebands; the slowest speed it allows is {slowest_hz / scale * 60:.3g} rpm (check --rpm)")
    need_s = window_s * scale
    if scale > 1.0 and duration_s < need_s:
        raise InputError(
            f"at {shaft_hz * 60:.3g} rpm the {geometry.name} fault lines are too close to separate "
            f"in {duration_s:.3g} s: windows of {need_s:.3g} s are needed; record at least that long")


def in_real_time(ev: EnvelopeEvidence, scale: float) -> EnvelopeEvidence:
    """``ev``, read from a recording time-scaled by ``scale``, with its frequencies in real Hz."""
    if scale == 1.0:
        return ev
    return dataclasses.replace(
        ev,
        shaft_hz=ev.shaft_hz / scale,
        fault_hz={k: v / scale for k, v in ev.fault_hz.items()},
        found_hz={k: v / scale for k, v in ev.found_hz.items()},
        band=dataclasses.replace(ev.band, band_hz=ev.band.band_hz / scale),
        freqs_hz=ev.freqs_hz / scale,
    )
