"""The ``diagnose --plot`` picture: the recording's envelope spectrum, fault harmonics marked.

Two panels. Above, the squared envelope spectrum (dB over its background's median) up to just
past the highest fault harmonic read, each family's search bands shaded and the harmonics
where they were read marked, with the family's level as the report gives it. Below, a zoom on
the first harmonics of the family the verdict names (for an *uncertain* record, the fault it is
most likely; for a healthy record, or one most likely healthy, the family standing highest),
with their modulation sidebands (1 shaft order either side for the races, FTF for the ball)
marked: the lines and sidebands a person checks by eye.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fault_types import FAMILY_OF_FAULT
from .features import EnvelopeEvidence, FeatureOptions
from .report_plots import (
    FAMILY_COLOURS,
    FAMILY_NAMES,
    draw_envelope_spectrum,
    envelope_top_hz,
    save_figure,
    shade_search_bands,
)
from .verdict import Diagnosis, LineEvidence

ZOOM_HARMONICS = 3
"""Harmonics of the focus family the lower panel shows."""
FLOOR_DB = -20.0
"""Lowest level shown (dB re the background's median): the dips below are noise."""
FIGURE_IN = (9.0, 6.5)
"""Figure size (inches)."""


def plot_diagnosis(result: Diagnosis, path: Path) -> None:
    """Write a PNG of ``result``'s squared envelope spectrum: overview and the focus family's
    lines with their sidebands."""
    from matplotlib.figure import Figure

    ev = result.envelope
    options = FeatureOptions()
    focus = _focus(result)
    fig = Figure(figsize=FIGURE_IN, layout="constrained")
    top, bottom = fig.subplots(2, 1, height_ratios=(3, 2))
    top_hz = envelope_top_hz(ev, options.harmonics)
    reference = draw_envelope_spectrum(top, ev, 0.0, top_hz, FLOOR_DB)
    families = [FAMILY_OF_FAULT[line.family] for line in result.evidence]
    shade_search_bands(top, ev, families, options.harmonics, options.slip_tolerance, top_hz,
                       alpha=0.12, labelled=False)
    orders = np.arange(1, options.harmonics + 1)
    for line, family in zip(result.evidence, families, strict=True):
        read = orders * ev.found_hz[family]
        top.plot(read, np.asarray(line.harmonics_db) + _db_at(ev, read, reference), "v",
                 color=FAMILY_COLOURS[family], ms=6, label=f"{FAMILY_NAMES[family]} {_level_text(line)}")
    top.set_xlim(0, top_hz)
    top.legend(fontsize=8, loc="upper right", title="harmonics read (level)", title_fontsize=8)
    top.set_title(f"{Path(result.source).name}: {result.headline(with_range=False)}\n"
                  f"shaft {ev.shaft_hz:.2f} Hz, demodulated {ev.band.band_hz[0, 0]:.0f}-"
                  f"{ev.band.band_hz[0, 1]:.0f} Hz{_moved_text(result)}", fontsize=9)
    _draw_zoom(bottom, ev, focus)
    fig.suptitle("Squared envelope spectrum: fault-family search bands shaded, harmonics marked",
                 fontsize=10)
    save_figure(fig, path, dpi=100)


def _moved_text(result: Diagnosis) -> str:
    """How a band was moved down (:attr:`Diagnosis.band_moved_hz`), for the title."""
    if result.band_moved_hz is None:
        return ""
    low, high, to_low, to_high = result.band_moved_hz
    return f" ({to_low:.0f}-{to_high:.0f} Hz of it moved down from {low:.0f}-{high:.0f} Hz)"


def _focus(result: Diagnosis) -> LineEvidence:
    """The family the lower panel shows: the one called (or, uncertain, most likely), else the one
    standing highest."""
    called = [e for e in result.evidence if e.family in (result.verdict, result.fault_type)]
    if called:
        return called[0]
    return max(result.evidence, key=lambda e: -np.inf if e.prominence_db is None else e.prominence_db)


def _db_at(ev: EnvelopeEvidence, freqs_hz: np.ndarray, reference: float) -> np.ndarray:
    """The background (dB re ``reference``) at ``freqs_hz``: where a line's prominence counts from."""
    return 20 * np.log10(np.interp(freqs_hz, ev.freqs_hz, ev.background) / reference)


def _level_text(line: LineEvidence) -> str:
    return "none counted" if line.prominence_db is None else f"{line.prominence_db:+.1f} dB"


def _draw_zoom(ax, ev: EnvelopeEvidence, focus: LineEvidence) -> None:
    """The focus family's first :data:`ZOOM_HARMONICS` harmonics and their sidebands."""
    family = FAMILY_OF_FAULT[focus.family]
    spacing = ev.fault_hz["ftf"] if family == "two_bsf" else ev.shaft_hz
    found = ev.found_hz[family]
    high = ZOOM_HARMONICS * found + 2.5 * spacing
    draw_envelope_spectrum(ax, ev, max(0.0, found - 2.5 * spacing), high, FLOOR_DB)
    colour = FAMILY_COLOURS[family]
    for k in range(1, ZOOM_HARMONICS + 1):
        ax.axvline(k * found, color=colour, lw=1.2, alpha=0.7,
                   label=f"{FAMILY_NAMES[family]} harmonics" if k == 1 else None)
        for side in (-1, 1):
            ax.axvline(k * found + side * spacing, color=colour, lw=0.9, ls="--", alpha=0.6,
                       label=f"sidebands +-{focus.modulation}" if k == 1 and side == 1 else None)
    ax.set_xlim(max(0.0, found - 2.5 * spacing), high)
    sidebands = "" if focus.sidebands_db is None else f", sidebands {focus.sidebands_db:+.1f} dB"
    ax.set_title(f"{FAMILY_NAMES[family]} lines {_level_text(focus)}{sidebands} (over the background)",
                 fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
