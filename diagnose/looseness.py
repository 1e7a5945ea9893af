"""Half orders of the shaft in the envelope: something knocks every second turn.

Mechanical looseness and some rubs strike once every two shaft turns; the squared envelope then
holds every multiple of half the shaft rate, the half orders 0.5 x, 1.5 x, 2.5 x, ... included.
No bearing fault frequency makes that comb (a fault's lines sit at its own frequency, its
harmonics and their shaft or cage sidebands, unless these happen to fall on half orders), so it
is named in a warning: a vibration analyst wants to know, and a fault family whose lines fall on
those orders may be reading the knock. A fault call whose lines lie on that comb and stand no higher
than the comb's own is made uncertain
(:func:`~ballpass.diagnose.verdict_checks.weigh_half_order_knock`).
"""

from __future__ import annotations

import numpy as np

from ..fault_types import FAMILY_OF_FAULT
from .fault_bands import LINE_FAMILIES
from .features import EnvelopeEvidence
from .rules import DETECT_DB

HALF_ORDERS = (0.5, 1.5, 2.5, 3.5, 4.5)
"""The half orders read, below the lowest fault line of most bearings."""
MIN_HALF_ORDERS = 4
"""How many of :data:`HALF_ORDERS` must stand :data:`~ballpass.diagnose.rules.DETECT_DB` over the
envelope background to name the comb (FTF multiples may put one or two lines near a half order,
never four)."""
SIDEBAND_REACH = 5
"""Modulation sidebands per side of a fault harmonic that may explain a half-order line: the
load zone's are many (an inner race's BPFI - 5 orders lies near 0.4 x on a 6205)."""


def half_order_lines_db(ev: EnvelopeEvidence) -> np.ndarray:
    """Prominence (dB over the envelope background) of the lines at :data:`HALF_ORDERS` of
    ``ev``'s shaft speed, read as the fault lines are."""
    return ev.prominence_db_at(np.asarray(HALF_ORDERS) * ev.shaft_hz)


def fault_explained(ev: EnvelopeEvidence, lines_db: np.ndarray | None = None) -> np.ndarray:
    """Which of :data:`HALF_ORDERS` lie, within twice the window a line is read in, on one of a
    family's first 10 harmonics (where it was found; for the ball family those of BSF; the cage
    line's too) or on one of their modulation sidebands, up to :data:`SIDEBAND_REACH` shaft
    orders (cage orders for the ball family) either side.

    Only a family whose first line stands above the 0.5 x line explains: modulation sidebands
    stand under the line they modulate, where a knock's comb is highest at its own rate. So a
    fault whose lines sit on half orders (a BPFO of 3.5 x with 2 % slip on a 6205) makes the
    comb with its shaft sidebands and is not taken for looseness, and a knock whose half order a
    family's search window caught (the same 3.5 x) is still named."""
    lowest_db = (half_order_lines_db(ev) if lines_db is None else lines_db)[0]
    explained = np.zeros(len(HALF_ORDERS), dtype=bool)
    for family in LINE_FAMILIES:
        if ev.harmonics_db[family][0] > lowest_db:     # sidebands stand under their line
            explained |= _on_family_lines(ev, family)
    return explained


def _on_family_lines(ev: EnvelopeEvidence, family: str) -> np.ndarray:
    """Which of :data:`HALF_ORDERS` lie on ``family``'s lines or sidebands, as
    :func:`fault_explained` reads them, whatever their level."""
    half_hz = np.asarray(HALF_ORDERS) * ev.shaft_hz
    window_hz = 2 * ev.read_window_hz(half_hz)
    steps = np.arange(-SIDEBAND_REACH, SIDEBAND_REACH + 1)
    if family == "two_bsf":      # a ball strikes both races: every BSF harmonic, cage sidebands
        step_hz, spacing_hz = ev.found_hz[family] / 2, ev.fault_hz["ftf"]
    else:      # the races' lines, and the cage line (a ball defect's load varies with it)
        step_hz, spacing_hz = ev.found_hz[family], ev.shaft_hz
    lines_hz = (step_hz * np.arange(1, 11)[:, None] + steps * spacing_hz).ravel()
    return (np.abs(half_hz[:, None] - lines_hz) <= window_hz[:, None]).any(axis=1)


def looseness_warning(ev: EnvelopeEvidence, called: str | None = None) -> str | None:
    """A warning naming the half-order comb where :data:`MIN_HALF_ORDERS` of its lines stand
    out, :data:`MIN_HALF_ORDERS` - 1 of them where no fault line or sideband explains them; None
    otherwise. Where the fault type ``called`` (``"outer"``, ...; None: none) stands out and
    those lines lie on its lines or sidebands, as :func:`fault_explained` reads them but
    whatever their level (slip and speed wander smear a line in proportion to its order, a low
    sideband much less, which then stands over its line; and a short record reads both
    coarsely), it says that they may be those."""
    lines_db = half_order_lines_db(ev)
    standing = lines_db >= DETECT_DB
    unexplained = standing & ~fault_explained(ev, lines_db)
    if standing.sum() < MIN_HALF_ORDERS or unexplained.sum() < MIN_HALF_ORDERS - 1:
        return None
    listed = ", ".join(f"{order:g} x {db:+.0f} dB" for order, db in zip(HALF_ORDERS, lines_db, strict=True))
    warning = (f"half orders of the shaft stand out in the envelope ({listed}), which the fault lines "
               "found and their sidebands do not explain: most often something knocks or is "
               "modulated every second turn (mechanical looseness, a rub, a coupling), and fault "
               "lines that fall on these orders may be its")
    family = FAMILY_OF_FAULT.get(called)
    if (family and ev.clean_prominence_db[family] >= DETECT_DB
            and _on_family_lines(ev, family)[unexplained].all()):
        reach_hz = 2 * float(ev.read_window_hz(HALF_ORDERS[0] * ev.shaft_hz))
        warning += (f"; yet they lie within +-{reach_hz:.2g} Hz of the {called} lines or their sidebands, "
                    "whose level rules them out only because slip smears a line more than its low "
                    "sidebands: they may be those, which a longer recording may tell apart")
    return warning


def on_half_order_comb(ev: EnvelopeEvidence, family: str) -> bool:
    """Whether ``family``'s line, where it was found, sits on a multiple of half the shaft rate
    (within the window it is read in): each of its harmonics is then a line of the comb a knock
    every second turn makes (on half orders, or on shaft orders where that comb has lines too)."""
    found_hz, half_hz = float(ev.found_hz[family]), ev.shaft_hz / 2
    return abs(found_hz - round(found_hz / half_hz) * half_hz) <= float(ev.read_window_hz(found_hz))
