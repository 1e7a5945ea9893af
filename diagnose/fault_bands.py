"""Where the fault lines are: families, harmonics and sidebands in orders of the shaft speed.

Geometry and speed in, line positions out (the role of MATLAB's ``bearingFaultBands``); how
strong the lines are is :mod:`ballpass.diagnose.band_metrics`' job.

Every position is in *orders* (multiples of the shaft frequency), so it does not depend on the
speed. Families, in the column order used throughout ``diagnose``:

``bpfo``, ``bpfi``, ``two_bsf`` (the three fault families compared with each other) and
``ftf`` (the cage line, read but not a fault class).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..simulate.geometry import BearingGeometry
from ..simulate.kinematics import fault_orders

FAULT_FAMILIES = ("bpfo", "bpfi", "two_bsf")
"""Fault families compared with each other (outer race, inner race, ball)."""

LINE_FAMILIES = (*FAULT_FAMILIES, "ftf")
"""Every family read in the envelope spectrum, in column order."""


def family_orders(
    geometry: BearingGeometry | Sequence[BearingGeometry], n_records: int
) -> NDArray[np.float64]:
    """Characteristic orders of each record's bearing.

    Parameters
    ----------
    geometry : BearingGeometry or sequence of BearingGeometry
        One bearing for every record, or one per record.
    n_records : int
        Number of records ``N``.

    Returns
    -------
    ndarray, shape (N, 4)
        Orders of :data:`LINE_FAMILIES` (``bpfo``, ``bpfi``, ``two_bsf``, ``ftf``).
    """
    geometries = [geometry] if isinstance(geometry, BearingGeometry) else list(geometry)
    if len(geometries) not in (1, n_records):
        raise InputError(
            f"give one bearing geometry or one per record ({n_records}), got {len(geometries)}"
        )
    table = {}
    rows = []
    for g in geometries:
        if not isinstance(g, BearingGeometry):
            raise InputError(f"geometry must be a BearingGeometry, got {type(g).__name__}")
        if g not in table:
            o = fault_orders(g)
            table[g] = (o.bpfo, o.bpfi, o.two_bsf, o.ftf)
        rows.append(table[g])
    return np.broadcast_to(np.asarray(rows, dtype=float), (n_records, len(LINE_FAMILIES))).copy()


def check_races_apart(geometry: BearingGeometry, slip_tolerance: float) -> None:
    """Refuse a geometry whose outer- and inner-race lines lie so close (a contact angle near
    90 degrees, as in a thrust bearing) that their search windows, ``slip_tolerance`` (relative)
    either side, overlap: the envelope cannot tell the races apart."""
    orders = fault_orders(geometry)
    apart = _overlapping_gap(orders.bpfi, orders.bpfo, slip_tolerance)
    if apart is not None:
        ratio = geometry.ball_diameter_m / geometry.pitch_diameter_m
        balls_too_small = ratio < slip_tolerance / (1 + slip_tolerance)     # so even at 0 degrees
        cause = (f"at a ball diameter of {ratio:.2g} x the pitch diameter" if balls_too_small else
                 f"at a contact angle of {np.degrees(geometry.contact_angle_rad):.3g} degrees")
        raise InputError(
            f"{cause} the inner-race lines lie only {apart:.1%} above the outer-race ones, "
            f"{windows_apart_text(slip_tolerance)}: the races cannot be told apart "
            f"(check the {'diameters' if balls_too_small else 'angle'} in --geometry)")


def outer_ball_overlap(bpfo: float, two_bsf: float, ftf: float, slip_tolerance: float) -> str | None:
    """Why the outer-race and ball lines of a bearing (BPFO, 2xBSF and FTF in any one unit)
    share their search windows, or None: BPFO's window, ``slip_tolerance`` (relative) either
    side, overlaps that of 2xBSF (then at every harmonic) or of its first cage sideband, where a
    ball defect's lines stand as high as on the line itself. Deep-groove bearings keep them apart
    (the 6205's BPFO lies 17 % under 2xBSF - FTF); a full complement of large balls may not."""
    for name, ball in (("2xBSF", two_bsf), ("2xBSF - FTF", two_bsf - ftf),
                       ("2xBSF + FTF", two_bsf + ftf)):
        apart = _overlapping_gap(bpfo, ball, slip_tolerance)
        if apart is not None:
            return f"BPFO lies only {apart:.1%} from {name}"
    return None


def windows_apart_text(slip_tolerance: float) -> str:
    """What keeps two lines' search windows apart, for a message saying a gap falls short of it."""
    return (f"under the {2 * slip_tolerance:.0%} that keeps apart the {slip_tolerance:.0%} either side "
            "each is searched in")


def _overlapping_gap(line: float, other: float, slip_tolerance: float) -> float | None:
    """The relative gap ``|line / other - 1|`` of two lines whose search windows,
    ``slip_tolerance`` (relative) either side, overlap (the gap under twice the tolerance), else
    None."""
    gap = abs(line / other - 1.0)
    return gap if gap < 2 * slip_tolerance else None


def sideband_orders(orders: NDArray[np.float64]) -> NDArray[np.float64]:
    """Modulation frequency of each fault family, in orders, shape (N, 3).

    An inner-race defect turns with the shaft in and out of the load zone (sidebands at
    +- 1 order around k x BPFI); a ball defect is carried round by the cage (sidebands at
    +- FTF around k x 2BSF); an outer-race defect is stationary, but its +- 1 order sidebands
    are read too, as the contrast that tells outer from inner.
    """
    ones = np.ones(orders.shape[0])
    return np.stack([ones, ones, orders[:, 3]], axis=1)


def highest_line_order(
    orders: NDArray[np.float64], harmonics: int, slip_tolerance: float
) -> NDArray[np.float64]:
    """Highest envelope-spectrum order read per record, shape (N,): harmonic, sideband, slip."""
    top = harmonics * orders[:, : len(FAULT_FAMILIES)] + sideband_orders(orders)
    return top.max(axis=1) * (1.0 + slip_tolerance)


def harmonic_orders(line_orders: NDArray[np.float64], harmonics: int) -> NDArray[np.float64]:
    """``k x order`` for ``k = 1..harmonics``: shape (N, F, K) from (N, F)."""
    return line_orders[..., np.newaxis] * np.arange(1, harmonics + 1)


MODULATION_SIDEBANDS = 3
"""Sideband orders ``m = 1..3`` on each side that a family's lines are taken to include: a
defect crossing the load zone once per modulation period makes about three."""


def harmonic_separation(
    fault_line_orders: NDArray[np.float64],
    modulation_orders: NDArray[np.float64],
    strength: NDArray[np.float64],
    harmonics: int,
) -> NDArray[np.float64]:
    """How far each fault harmonic lies from the shaft orders and the stronger families' lines.

    Parameters
    ----------
    fault_line_orders : ndarray, shape (N, 3)
        Orders where the fault families (:data:`FAULT_FAMILIES`) were found (slip-corrected).
    modulation_orders : ndarray, shape (N, 3)
        Their sideband spacing in orders (:func:`sideband_orders`).
    strength : ndarray, shape (N, 3)
        How strongly each family stands out (e.g. its mean prominence, dB).
    harmonics : int
        Harmonics ``k = 1..K`` considered.

    Returns
    -------
    ndarray, shape (N, 3, K)
        Relative distance (fraction of the harmonic's own order) from harmonic ``k`` of the
        family to the nearest integer shaft order or line of a *stronger* family (any harmonic
        ``j f`` and its sidebands ``j f +- m s``, ``m <= MODULATION_SIDEBANDS``). A harmonic is
        *clean* when this exceeds a few percent.

    Notes
    -----
    For d/D near 0.2, 3 x BPFO falls on 2 x BPFI and 2 x BPFO near 7 x shaft; the sidebands of
    a strongly modulated fault (BPFI - 1 near 2 x BSF, 2 x BSF - 3 FTF near BPFO) offer
    another family's search a comb of lines. Such lines say nothing about which defect made
    them. The strongest family explains the lines it can; only a weaker family loses them
    (explaining away), so a borrowed line cannot make the true family unclean.
    """
    h = harmonic_orders(fault_line_orders, harmonics)                         # (N, 3, K)
    distance = _shaft_distance(h, fault_line_orders)
    n_fam = fault_line_orders.shape[1]
    for other in range(n_fam):
        d_other = _family_distance(h, fault_line_orders, modulation_orders, other)
        index = np.arange(n_fam)
        stronger = (strength[:, other : other + 1] > strength) | (
            (strength[:, other : other + 1] == strength) & (other < index)
        )
        distance = np.where(stronger[..., np.newaxis], np.minimum(distance, d_other), distance)
    return distance


def unexplained_harmonics(
    fault_line_orders: NDArray[np.float64],
    modulation_orders: NDArray[np.float64],
    explaining: int,
    harmonics: int,
    tolerance: float,
) -> NDArray[np.bool_]:
    """Which fault harmonics the ``explaining`` family's lines and the shaft orders leave unexplained.

    The question behind a call "the defect is family ``e``": which lines can be told from the
    shaft harmonics, and do other families show lines that ``e`` (harmonics ``j f_e`` and
    sidebands ``j f_e +- m s_e``, ``m <= MODULATION_SIDEBANDS``) cannot account for? Unlike
    :func:`harmonic_separation`, which family explains does not depend on strength.

    Parameters
    ----------
    fault_line_orders, modulation_orders : ndarray, shape (N, 3)
        As in :func:`harmonic_separation`.
    explaining : int
        Index of the explaining family in :data:`FAULT_FAMILIES`.
    harmonics : int
        Harmonics ``k = 1..K``.
    tolerance : float
        Relative distance (fraction of the harmonic's order) below which a harmonic is
        explained by a shaft order or a line of family ``explaining``.

    Returns
    -------
    ndarray of bool, shape (N, 3, K)
        True where a harmonic is farther than ``tolerance`` from every shaft order and, for
        the other families, from every line of family ``explaining``.
    """
    h = harmonic_orders(fault_line_orders, harmonics)                         # (N, 3, K)
    clear = _shaft_distance(h, fault_line_orders) > tolerance
    by_family = _family_distance(h, fault_line_orders, modulation_orders, explaining) > tolerance
    others = np.arange(fault_line_orders.shape[1]) != explaining
    clear[:, others] &= by_family[:, others]
    return clear


def _shaft_distance(h: NDArray[np.float64], fault_line_orders: NDArray[np.float64]) -> NDArray[np.float64]:
    """Relative distance from harmonics ``h`` (N, F, K) to the nearest integer shaft order."""
    return _relative_distance(h, np.ones_like(fault_line_orders), 0.0)


def _family_distance(h: NDArray[np.float64], fault_line_orders: NDArray[np.float64],
                     modulation_orders: NDArray[np.float64], family: int) -> NDArray[np.float64]:
    """Relative distance from harmonics ``h`` (N, F, K) to the nearest line of ``family``: any of
    its harmonics ``j f`` or their sidebands ``j f +- m s`` (``m <= MODULATION_SIDEBANDS``)."""
    step = np.broadcast_to(fault_line_orders[:, family : family + 1], fault_line_orders.shape)
    spacing = modulation_orders[:, family : family + 1, np.newaxis]
    sidebands = np.arange(-MODULATION_SIDEBANDS, MODULATION_SIDEBANDS + 1)
    return np.minimum.reduce([_relative_distance(h, step, m * spacing) for m in sidebands])


def _relative_distance(h: NDArray[np.float64], step: NDArray[np.float64], offset) -> NDArray[np.float64]:
    """Distance from ``h`` (N, F, K) to the nearest line ``j step + offset``, ``j >= 1``."""
    s = step[..., np.newaxis]
    nearest = np.maximum(np.rint((h - offset) / s), 1.0) * s + offset
    return np.abs(h - nearest) / h
