"""Shafts faster or slower than the model's records can show: analyse the recording time-scaled.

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
long as one scaled window.
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import InputError
from ..simulate.geometry import BearingGeometry
from ..simulate.kinematics import fault_orders
from .fault_bands import family_orders, highest_line_order
from .features import EnvelopeEvidence, FeatureOptions, max_shaft_hz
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
    slowest = MIN_LINE_SPACING_BINS / (fault_orders(geometry).ftf * window_s) / SPEED_MARGIN
    if slowest <= shaft_hz <= fastest:
        return 1.0
    wanted = (fastest if shaft_hz > fastest else slowest) / shaft_hz
    # analysis rate / scaled rate, rounded so that the scaled shaft stays inside the range
    ratio = analysis_fs_hz / (fs_hz * wanted) * MAX_RESAMPLE_DENOMINATOR
    ratio = math.ceil(ratio) if wanted < 1 else max(math.floor(ratio), 1)
    return analysis_fs_hz * MAX_RESAMPLE_DENOMINATOR / (fs_hz * ratio)


def check_recording_holds(geometry: BearingGeometry, shaft_hz: float, fs_hz: float,
                          duration_s: float, window_s: float, scale: float) -> None:
    """Refuse a recording (``fs_hz`` Hz, ``duration_s`` s) that cannot show the fault lines of a
    shaft at ``shaft_hz`` (Hz), analysed time-scaled by ``scale`` in ``window_s`` windows."""
    opts = FeatureOptions()
    top_hz = highest_line_order(family_orders(geometry, 1), opts.harmonics, opts.slip_tolerance) * shaft_hz
    check_rate(fs_hz, top_hz, "sampling rate")
    need_s = window_s * scale
    if scale > 1.0 and duration_s < need_s:
        raise InputError(
            f"at {shaft_hz * 60:.0f} rpm the {geometry.name} fault lines are too close to separate "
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
