"""The shaft speed a diagnosis uses, and what the recording's shaft lines say about it.

A speed given (``--rpm``, a stored speed) is checked against the shaft-harmonic comb of the
first :data:`SHAFT_LINES_MAX_S` of the recording (:func:`resolve_speed`). It is used as given
when a clear comb sits on it, or when none stands out nearby; a clear comb elsewhere within
the +-5 % a nameplate speed may be off (slip) is used instead, and one further off, up to
:data:`SPEED_SEARCH_WIDE`, doubts the diagnosis, as its fault lines were searched in the wrong
place. The comb is also read to order-track the recording on one of its shaft lines when they
show the speed wandering (:func:`follow_speed_changes`), and to warn when it moves during a
recording that could not be tracked (:func:`speed_drift_warning`). ``--rpm auto`` estimates
the speed from that comb and doubts it when too few harmonics stand out, or when the comb lies
on the electrical line frequency (:mod:`~ballpass.diagnose.shaft_speed`). A comb on the line
frequency is never taken for the shaft's: hum fills every harmonic of 50 or 60 Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..simulate.geometry import BearingGeometry
from ..simulate.kinematics import MAX_RPM, fault_orders
from .electrical_lines import line_frequency_of
from .shaft_speed import (
    BEARING_LINE_SLIP,
    MIN_SHAFT_LINES,
    RIVAL_SHAFT_LINES,
    SHAFT_HARMONICS,
    SHAFT_LINE_DB,
    SPEED_TOLERANCE,
    ShaftSpectrum,
    estimate_shaft_speed,
    read_shaft_speed,
    search_fits,
)
from .shaft_tracking import track_shaft_harmonic

SHAFT_LINES_MAX_S = 30.0
"""Length of recording (s) whose shaft lines are read."""
SPEED_CONFIRM_OFFSET = 0.005
"""Relative range (0.5 %) about a given speed within which a clear shaft comb confirms it."""
SPEED_SEARCH_WIDE = 0.25
"""Relative range searched about a given speed (+-25 %) for a clear shaft comb beyond the
+-5 % of :data:`~ballpass.diagnose.shaft_speed.SPEED_TOLERANCE`, when none stands out within
it: a synchronous or nameplate speed on a drive or a small motor can be that far off, and a
60 Hz motor's nameplate speed is 20 % above what it runs at on 50 Hz."""
SPEED_DRIFT = 0.01
"""Relative change of the shaft speed within a recording worth a warning (1 %: the fifth
harmonic of a fault line then moves by several times its width)."""
DRIFT_PARTS = 3
"""Parts of a recording whose shaft speeds are compared for :data:`SPEED_DRIFT`."""


class SpeedUnreadable(InputError):
    """``--rpm auto`` found no trustworthy shaft speed, and the one it read cannot be analysed."""


@dataclass(frozen=True)
class Speed:
    """The shaft frequency used (Hz), where it came from, why it is doubtful (if it is), the
    lowest and highest speed (Hz) over the record of one order-tracked to it, and the speed
    given (Hz) when the shaft lines replaced it (a wandering speed is followed from the given
    one, which the smeared comb's peak may miss)."""

    shaft_hz: float
    source: str
    doubt: str | None = None
    range_hz: tuple[float, float] | None = None
    given_hz: float | None = None


def resolve_speed(signal: np.ndarray, fs_hz: float, rpm: float | str | None,
                  given_as: str = "given", range_hz: tuple[float, float] | None = None,
                  geometry: BearingGeometry | None = None) -> Speed:
    """The shaft speed from ``rpm`` (a number, "auto" to estimate it, or None: refused); the
    shaft lines are read from the first :data:`SHAFT_LINES_MAX_S` of ``signal``. ``given_as``
    says where a number came from (it is checked against the shaft lines, :func:`_given_speed`),
    ``range_hz`` the speed range (Hz) of a recording already order-tracked to it (its speed is
    measured: used as it is); an estimate is checked against the combs of the bearing
    ``geometry`` (:func:`~ballpass.diagnose.shaft_speed.estimate_shaft_speed`)."""
    if rpm is None:
        raise InputError("give the shaft speed with --rpm RPM, or --rpm auto to estimate it")
    head = signal[:round(SHAFT_LINES_MAX_S * fs_hz)]
    if rpm == "auto":
        return _estimated_speed(head, fs_hz, geometry)
    rpm = float(rpm)
    if not (math.isfinite(rpm) and 0 < rpm <= MAX_RPM):
        raise InputError(f"shaft speed {rpm:g} rpm is not plausible; give --rpm in rpm "
                         f"(0 < rpm <= {MAX_RPM})")
    if range_hz is not None:
        return Speed(rpm / 60.0, given_as, range_hz=range_hz)
    return _given_speed(head, fs_hz, rpm / 60.0, given_as)


def _estimated_speed(signal: np.ndarray, fs_hz: float, geometry: BearingGeometry | None) -> Speed:
    """``--rpm auto``: the speed read from the shaft-harmonic comb (or from behind a comb of the
    bearing's own), doubted when too few of its harmonics stand out or when a slower shaft
    whose 2x or bearing comb it could be shows lines of its own."""
    found = estimate_shaft_speed(signal, fs_hz, _bearing_orders(geometry))
    shaft, seen, total = found.shaft_hz, int(np.sum(found.lines_db >= SHAFT_LINE_DB)), len(found.lines_db)
    source = (f"estimated from the signal ({shaft * 60:.0f} rpm; {seen} of {total} shaft harmonics "
              f"{SHAFT_LINE_DB:.0f} dB over the background)")
    if found.behind_comb_order is not None:
        source += (f", behind a stronger comb at {found.behind_comb_order:.2f} orders, the "
                   "bearing's own")
    doubt = None
    mains = line_frequency_of(shaft)
    if seen < MIN_SHAFT_LINES:
        doubt = (f"the shaft speed could not be read from the signal (only {seen} of {total} "
                 f"harmonics of {shaft * 60:.0f} rpm stand out); give --rpm")
    elif found.rival_hz is not None:
        doubt = (f"the shaft speed is ambiguous: the comb read at {shaft * 60:.0f} rpm could be "
                 f"{found.rival_comb} of a shaft at {found.rival_hz * 60:.0f} rpm, whose own lines "
                 "stand out too; give --rpm")
    elif mains is not None:
        doubt = (f"the comb read at {shaft * 60:.0f} rpm lies on the {mains:g} Hz line frequency: it may "
                 "be electrical hum (which fills every harmonic of it), not the shaft; give --rpm")
    return Speed(shaft, source, doubt)


def _given_speed(signal: np.ndarray, fs_hz: float, given_hz: float, given_as: str) -> Speed:
    """The given speed (Hz), checked against the shaft combs of ``signal``
    (:func:`_clear_comb`): kept when one sits within :data:`SPEED_CONFIRM_OFFSET` (or the comb's
    resolution) of it or when none stands out within ``SPEED_TOLERANCE``; else the speed of
    the one within it, named as read from the shaft lines. With none there, and the given
    speed's own 1x and two more harmonics not standing out either, one further off (up to
    :data:`SPEED_SEARCH_WIDE`) doubts the given speed, which the fault-line search cannot then
    allow for."""
    spectrum = ShaftSpectrum(signal, fs_hz)
    confirm = _confirm_tolerance(spectrum, given_hz, SPEED_CONFIRM_OFFSET)
    if _clear_comb(spectrum, given_hz, confirm) is not None:
        return Speed(given_hz, given_as)
    near = _clear_comb(spectrum, given_hz, SPEED_TOLERANCE)
    if near is not None and abs(near / given_hz - 1.0) >= confirm:
        return Speed(near, f"read from its shaft harmonics, {near / given_hz - 1.0:+.1%} from the "
                           f"{given_hz * 60:.0f} rpm {given_as}", given_hz=given_hz)
    if near is not None or not _comb_fits(fs_hz, given_hz, SPEED_SEARCH_WIDE):
        return Speed(given_hz, given_as)
    own = spectrum.comb_near(given_hz, confirm)[1] >= SHAFT_LINE_DB
    if own[0] and own.sum() >= RIVAL_SHAFT_LINES:         # its own 1x and two more stand out
        return Speed(given_hz, given_as)
    far = _clear_comb(spectrum, given_hz, SPEED_SEARCH_WIDE)
    if far is None or abs(far / given_hz - 1.0) <= SPEED_TOLERANCE:
        return Speed(given_hz, given_as)
    return Speed(given_hz, given_as, doubt=(
        f"the shaft harmonics sit at {far * 60:.0f} rpm, {far / given_hz - 1.0:+.1%} from the "
        f"{given_hz * 60:.0f} rpm {given_as}, beyond the {SPEED_TOLERANCE:.0%} the fault lines are "
        f"searched within; if the machine ran at that speed, give --rpm {far * 60:.0f}"))


def _confirm_tolerance(spectrum: ShaftSpectrum, shaft_hz: float, floor: float) -> float:
    """The relative range about ``shaft_hz`` (Hz) within which a comb of ``spectrum`` sits on
    it: ``floor``, or two steps of the comb's resolution if wider."""
    resolution_hz = 2.0 * spectrum.fs_hz / spectrum.n_samples / SHAFT_HARMONICS
    return max(floor, resolution_hz / shaft_hz)


def _clear_comb(spectrum: ShaftSpectrum, nominal_hz: float, tolerance: float) -> float | None:
    """The shaft frequency (Hz) of the comb of ``spectrum`` refined within ``tolerance`` (relative) of
    ``nominal_hz`` when :data:`MIN_SHAFT_LINES` of its harmonics stand
    :data:`SHAFT_LINE_DB` out, its first among them (a comb without a fundamental is more often
    some other series: intermodulation of the bearing's lines with the shaft's), it is not the
    line frequency's, and it is not at the edge of the range (the comb it leans to lies beyond);
    else None."""
    if not _comb_fits(spectrum.fs_hz, nominal_hz, tolerance):
        return None
    found, lines_db = spectrum.comb_near(nominal_hz, tolerance)
    grid_step = spectrum.fs_hz / spectrum.n_samples / (4 * SHAFT_HARMONICS)   # the refinement's, Hz
    at_edge = abs(found - nominal_hz) >= nominal_hz * tolerance - grid_step
    clear = lines_db[0] >= SHAFT_LINE_DB and np.sum(lines_db >= SHAFT_LINE_DB) >= MIN_SHAFT_LINES
    return found if clear and not at_edge and line_frequency_of(found) is None else None


def follow_speed_changes(signal: np.ndarray, fs_hz: float,
                         speed: Speed) -> tuple[np.ndarray, Speed, str | None]:
    """``signal`` (at ``fs_hz``, Hz) order-tracked on its own shaft line when its shaft comb
    shows the speed wandering (:mod:`~ballpass.diagnose.shaft_tracking`), with the steady
    speed it then represents and a note saying so; else all as they are. A speed read from the
    signal and doubted for too few clear shaft lines is no longer doubted once the tracked comb
    shows :data:`~ballpass.diagnose.shaft_speed.MIN_SHAFT_LINES` of them."""
    tracking = track_shaft_harmonic(signal, fs_hz, speed.given_hz or speed.shaft_hz)
    if tracking is None:
        return signal, speed, None
    tracked, order = tracking.tracked, tracking.order
    low, high = tracked.speed_range_rpm
    source = (f"mean of its {order}x shaft line, {low:.0f}-{high:.0f} rpm over the record, "
              f"order-tracked to it; {speed.source}: {speed.shaft_hz * 60:.0f} rpm")
    note = (f"no tacho given: the shaft angle was read from the phase of the {order}x shaft line; "
            f"order-tracked on it, the other shaft harmonics stand {tracking.comb_gain_db:.0f} dB higher")
    doubt = None if tracking.clear_lines >= MIN_SHAFT_LINES else speed.doubt
    return tracked.signal, Speed(tracked.shaft_hz, source, doubt, range_hz=tracked.speed_range_hz), note


def follow_baseline_speed(baseline: np.ndarray, fs_hz: float,
                          shaft_hz: float) -> tuple[np.ndarray, str | None]:
    """The baseline (at ``fs_hz``, Hz) order-tracked on its own shaft line to the recording's
    speed ``shaft_hz`` (Hz) when its shaft lines show its speed wandering, with a note; else as
    it is, and None."""
    tracking = track_shaft_harmonic(baseline, fs_hz, shaft_hz, target_hz=shaft_hz)
    if tracking is None:
        return baseline, None
    low, high = tracking.tracked.speed_range_rpm
    return tracking.tracked.signal, (f"the baseline's speed ran {low:.0f}-{high:.0f} rpm: it was "
                                     f"order-tracked on its {tracking.order}x shaft line to the "
                                     f"recording's {shaft_hz * 60:.0f} rpm")


def baseline_speed_warning(baseline: np.ndarray, fs_hz: float, shaft_hz: float,
                           geometry: BearingGeometry | None = None) -> str | None:
    """A warning when no clear shaft comb of the baseline (at ``fs_hz``, Hz) sits within
    ``SPEED_TOLERANCE`` of the recording's speed ``shaft_hz`` (Hz) but one clearly sits elsewhere
    (read as ``--rpm auto`` reads it, and neither it nor its rival the recording's speed, one of
    its bearing combs (``geometry``) or the line frequency): its lines were read at a speed it did
    not run at, so its change is not like for like; None otherwise."""
    head = baseline[:round(SHAFT_LINES_MAX_S * fs_hz)]
    spectrum = ShaftSpectrum(head, fs_hz)
    if _clear_comb(spectrum, shaft_hz, _confirm_tolerance(spectrum, shaft_hz, SPEED_TOLERANCE)) is not None:
        return None
    if not search_fits(fs_hz):                           # too slow a rate to search it: no warning
        return None
    orders = _bearing_orders(geometry)
    found = estimate_shaft_speed(head, fs_hz, orders)
    if np.sum(found.lines_db >= SHAFT_LINE_DB) < MIN_SHAFT_LINES:
        return None
    combs = [found.shaft_hz] + ([found.rival_hz] if found.rival_hz is not None else [])
    explained = [abs(comb / (order * shaft_hz) - 1.0) <= BEARING_LINE_SLIP or line_frequency_of(comb)
                 for comb in combs for order in (1.0, *orders)]
    if any(explained):
        return None
    return (f"the baseline's shaft harmonics sit at {found.shaft_hz * 60:.0f} rpm"
            + (f" (or {found.rival_hz * 60:.0f} rpm)" if found.rival_hz is not None else "")
            + f", not at the recording's {shaft_hz * 60:.0f} rpm: a baseline at another speed (or of "
            "another machine) is not compared like for like; record it at the same speed")


def _bearing_orders(geometry: BearingGeometry | None) -> tuple[float, ...]:
    """The orders of the bearing combs a shaft comb may be taken for: BPFO, BPFI, 2 x BSF."""
    if geometry is None:
        return ()
    bearing = fault_orders(geometry)
    return (bearing.bpfo, bearing.bpfi, bearing.two_bsf)


def speed_drift_warning(signal: np.ndarray, fs_hz: float, shaft_hz: float) -> str | None:
    """A warning if the shaft harmonics of the first, middle and last part of ``signal`` (its
    first :data:`SHAFT_LINES_MAX_S`) sit more than :data:`SPEED_DRIFT` apart near ``shaft_hz``
    (Hz); None if they do not, or where no part is long enough to resolve such a change or
    shows its shaft harmonics clearly."""
    head = signal[:round(SHAFT_LINES_MAX_S * fs_hz)]
    resolving_s = 2.0 / (SPEED_DRIFT * SHAFT_HARMONICS * shaft_hz)     # half the drift per bin
    if len(head) / DRIFT_PARTS / fs_hz < resolving_s or not _comb_fits(fs_hz, shaft_hz):
        return None
    speeds = []
    for part in np.array_split(head, DRIFT_PARTS):
        if np.ptp(part) == 0.0:          # a stretch left out (zeroed) has no shaft lines to read
            continue
        found, lines_db = read_shaft_speed(part, fs_hz, shaft_hz)
        if np.sum(lines_db >= SHAFT_LINE_DB) >= MIN_SHAFT_LINES:
            speeds.append(found)
    if len(speeds) < 2 or max(speeds) / min(speeds) - 1.0 <= SPEED_DRIFT:
        return None
    return (f"the shaft speed changes during the recording: its harmonics sit between "
            f"{min(speeds) * 60:.0f} and {max(speeds) * 60:.0f} rpm in its parts, and the fault "
            "lines smear as much; give --tacho or --speed-column, or diagnose a part at steady "
            "speed")


def _comb_fits(fs_hz: float, shaft_hz: float, tolerance: float = SPEED_TOLERANCE) -> bool:
    """Whether the shaft comb searched within ``tolerance`` (relative) of ``shaft_hz`` (Hz) lies
    below Nyquist at ``fs_hz``."""
    return SHAFT_HARMONICS * shaft_hz * (1 + tolerance) < fs_hz / 2
