"""The checks that can turn the model's call into "uncertain", each with the reason it gives.

- :func:`weigh_evidence`: the envelope spectrum must back the call. A fault needs its own
  lines, off the shaft harmonics, at :data:`EVIDENCE_DB` or more (lines that all sit on shaft
  orders count only if they stand above the shaft orders beside them), and no other family may
  stand higher with lines that the called family's harmonics and sidebands do not explain;
  "healthy" needs no family at that level.
- :func:`weigh_electrical`: a fault's lines must not sit on the multiples of a line frequency
  whose harmonics stand as tones in the demodulation band: their beats alone make such lines
  (:mod:`~ballpass.diagnose.electrical_lines`).
- :func:`weigh_tones`: a fault's lines must still stand when the dominant steady tones of the
  demodulation band are removed: a tone beats with every other line of the band
  (:mod:`~ballpass.diagnose.band_tones`).
- :func:`weigh_half_order_knock`: a fault's lines must not sit on the half orders of the shaft
  that a knock every second turn fills (:mod:`~ballpass.diagnose.looseness`), unless they stand
  above that comb's own lines.
- :func:`weigh_estimated_shaft`: "healthy" at a speed read from the signal must not have an
  envelope that repeats at that shaft rate (the comb read may be a fault's lines).
- :func:`weigh_impulsiveness`: "healthy" must not be more impulsive than the model's simulated
  healthy machines.
- :func:`weigh_loud_events`: "healthy" must still hold when the recording's loud events (and
  their ring-down) are left out: read again without them, no fault family may stand out.
- :func:`weigh_baseline`: against a recording of the same machine when good, a fault must have
  grown and changed the features, and "healthy" must not have.

Three warnings change no verdict: :func:`shaft_comb_warning` (a fault call's lines would come
from a once-a-turn knock as well), :func:`outer_ball_warning` (an outer-race or ball call on a
bearing whose outer-race and ball lines share their search windows) and
:func:`line_comb_warning` (a fault call :func:`weigh_electrical` kept, whose lines lie on a
multiple of a line frequency standing as tones in the band).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..fault_types import FAMILY_OF_FAULT
from .band_tones import Tone
from .electrical_lines import MIN_TONES, LineTones
from .fault_bands import (
    FAULT_FAMILIES,
    LINE_FAMILIES,
    outer_ball_overlap,
    sideband_orders,
    unexplained_harmonics,
    windows_apart_text,
)
from .features import EnvelopeEvidence, FeatureOptions
from .looseness import half_order_lines_db, on_half_order_comb
from .model import HEALTHY_IMPULSIVENESS_QUANTILE
from .novelty import MIN_WINDOWS, NOVEL_SHARE, Novelty
from .rules import DETECT_DB
from .shaft_speed import MIN_SHAFT_LINES, SHAFT_HARMONICS
from .spikes import Spikes
from .verdict import UNCERTAIN, LineEvidence

_FAMILY_ROWS = {fault: FAULT_FAMILIES.index(family) for fault, family in FAMILY_OF_FAULT.items()}
"""Each fault type's row in per-family arrays ordered as :data:`FAULT_FAMILIES`."""
EVIDENCE_DB = DETECT_DB
"""Clean prominence (dB over the envelope background) a fault family must reach to count as
evidence: the rule baseline's detection level, above the 99th percentile of noise."""
OWN_COMB_SLIP = 0.02
"""How far (relative) below or above the frequency the speed gives a fault's lines may lie, by
slip, for tones on their comb to count as the fault's own (:func:`weigh_electrical`)."""
SHAFT_COMB_MARGIN_DB = 3.0
"""A fault call whose every line sits on a shaft order and stands less than this over the shaft
orders beside them (a factor 1.4 in amplitude, within the scatter of neighbouring lines) reads
lines that a comb of shaft orders would give as well: :func:`shaft_comb_warning`."""
BASELINE_SAME_DB = 3.0
"""A fault family within this many dB of the baseline has not changed."""
BASELINE_GROWTH_DB = 10.0
"""A fault family this many dB above the baseline has changed markedly."""


def weigh_evidence(verdict: str, lines: list[LineEvidence], ev: EnvelopeEvidence) -> tuple[str, str | None]:
    """The model's call checked against the envelope spectrum: a fault needs its own lines, off
    the shaft harmonics, to stand out (at least :data:`EVIDENCE_DB`) and no other family's
    lines that it cannot explain to stand higher; "healthy" needs no line to stand out."""
    if verdict == "healthy":
        strongest = max(lines, key=lambda e: e.prominence_db)
        if strongest.prominence_db >= EVIDENCE_DB:
            return UNCERTAIN, (f"the model sees no fault, but the {strongest.family} lines stand "
                               f"{strongest.prominence_db:.1f} dB over the background")
        return verdict, None
    given = own_line_levels(verdict, ev)
    own_db = given.pop(verdict)
    if own_db is None:      # every harmonic on a shaft order: do they stand above the shaft comb?
        own_db, comb_db = _against_shaft_comb(verdict, ev)
        if own_db <= comb_db:
            return UNCERTAIN, (f"every {verdict} harmonic falls on a shaft harmonic, and they stand no "
                               f"higher than the shaft harmonics beside them ({own_db:.1f} vs "
                               f"{comb_db:.1f} dB)")
    if own_db < EVIDENCE_DB:
        return UNCERTAIN, (f"the {verdict} lines stand only {own_db:.1f} dB over the background off "
                           f"the shaft harmonics (evidence needs {EVIDENCE_DB:.0f} dB)")
    rivals = {family: db for family, db in given.items() if db is not None and db > own_db}
    if rivals:
        rival = max(rivals, key=rivals.get)
        return UNCERTAIN, (f"the model says {verdict}, but {rival} lines that the {verdict} lines and "
                           f"their sidebands do not explain stand higher ({rivals[rival]:.1f} vs "
                           f"{own_db:.1f} dB)")
    return verdict, None


def weigh_half_order_knock(verdict: str, ev: EnvelopeEvidence,
                           knocking: str | None) -> tuple[str, str | None]:
    """A fault call checked against a comb of half shaft orders that the fault lines and their
    sidebands do not explain (``knocking``: the
    :func:`~ballpass.diagnose.looseness.looseness_warning` naming it, None when there is none): a
    family found on a multiple of half the shaft rate (a half order, or a shaft order) then reads
    lines a knock every second turn gives as well, and is kept only if its first line stands
    :data:`SHAFT_COMB_MARGIN_DB` over the comb's standing half orders (a knock's lines fall off
    with order, a fault's stand above the rest)."""
    if (verdict not in FAMILY_OF_FAULT or knocking is None
            or not on_half_order_comb(ev, FAMILY_OF_FAULT[verdict])):
        return verdict, None
    family = FAMILY_OF_FAULT[verdict]
    comb_db = half_order_lines_db(ev)
    comb_mean_db = float(np.mean(comb_db[comb_db >= DETECT_DB]))
    own_db = float(ev.harmonics_db[family][0])
    if own_db - comb_mean_db >= SHAFT_COMB_MARGIN_DB:
        return verdict, None
    found_hz = float(ev.found_hz[family])
    return UNCERTAIN, (f"the {verdict} line ({found_hz:.1f} Hz, {found_hz / ev.shaft_hz:.2f} x) sits on the "
                       f"comb of half shaft orders that stands out ({own_db:+.1f} dB, its half orders "
                       f"{comb_mean_db:+.1f} dB): a knock every second turn (looseness, a rub) gives the "
                       "same lines; look for an impact every second turn in the time signal")


def weigh_estimated_shaft(verdict: str, ev: EnvelopeEvidence) -> tuple[str, str | None]:
    """A "healthy" call at a speed read from the signal (``--rpm auto``) checked against the
    envelope: where :data:`~ballpass.diagnose.shaft_speed.MIN_SHAFT_LINES` of the first
    :data:`~ballpass.diagnose.shaft_speed.SHAFT_HARMONICS` shaft orders stand :data:`EVIDENCE_DB`
    over its background, something strikes at the rate read as the shaft's, and the comb read
    may be a bearing's own lines: an outer-race fault's, at the ball-pass rate of a slower shaft,
    fills the raw spectrum and the envelope alike."""
    if verdict != "healthy":
        return verdict, None
    lines_db = ev.prominence_db_at(np.arange(1, SHAFT_HARMONICS + 1) * ev.shaft_hz)
    standing = int(np.sum(lines_db >= EVIDENCE_DB))
    if standing < MIN_SHAFT_LINES:
        return verdict, None
    return UNCERTAIN, (f"the envelope repeats at the shaft rate read from the signal ({ev.shaft_hz * 60:.0f} "
                       f"rpm: {standing} of its first {SHAFT_HARMONICS} orders stand {EVIDENCE_DB:.0f} dB "
                       "out): the comb read as the shaft may be a bearing fault's lines (at the "
                       "ball-pass rate of a slower shaft), or something knocks once a turn; give --rpm")


def shaft_comb_warning(verdict: str, ev: EnvelopeEvidence) -> str | None:
    """A warning for a fault call whose every harmonic falls on a shaft order and stands less than
    :data:`SHAFT_COMB_MARGIN_DB` over the shaft orders beside them: a part knocking once a turn
    (looseness, a rub) fills every shaft order with such lines, and so does a fault whose lines
    the load zone modulates deeply; the envelope cannot tell them apart. It changes no verdict
    (:func:`weigh_evidence` has made calls standing no higher uncertain)."""
    if verdict not in FAMILY_OF_FAULT or own_line_levels(verdict, ev)[verdict] is not None:
        return None
    own_db, comb_db = _against_shaft_comb(verdict, ev)
    if own_db - comb_db >= SHAFT_COMB_MARGIN_DB:
        return None
    return (f"every {verdict} harmonic falls on a shaft harmonic, and they stand only "
            f"{own_db - comb_db:.1f} dB over the shaft harmonics beside them: a part knocking once "
            "a turn (looseness, a rub) would give the same lines; look for a once-a-turn impact in "
            "the time signal")


def outer_ball_warning(fault_type: str, ev: EnvelopeEvidence) -> str | None:
    """A warning for an outer-race or ball call (confident or most likely) on a bearing whose
    outer-race and ball lines share their search windows
    (:func:`~ballpass.diagnose.fault_bands.outer_ball_overlap`): the envelope reads the same lines
    for both, and the call rests on the model's other features. It changes no verdict: the model
    tells such faults apart from those features (10 of 11 calls right on an independent
    simulator's records, where making them uncertain cost 10 right calls to mend one)."""
    if fault_type not in ("outer", "ball"):
        return None
    tolerance = FeatureOptions().slip_tolerance
    why = outer_ball_overlap(ev.fault_hz["bpfo"], ev.fault_hz["two_bsf"], ev.fault_hz["ftf"],
                             tolerance)
    if why is None:
        return None
    return (f"on this bearing {why}, {windows_apart_text(tolerance)}: the envelope shows the same lines "
            "for an outer-race and a ball defect, and the call between them rests on the model's other "
            "features")


def _against_shaft_comb(verdict: str, ev: EnvelopeEvidence) -> tuple[float, float]:
    """Mean prominence (dB) of the ``verdict`` family's harmonics, and of the shaft orders next
    to them that none of them lands on: one order either side, or for an inner-race call two
    (its own +-1 order sidebands are the load zone's, not other shaft lines)."""
    family = FAMILY_OF_FAULT[verdict]
    own = np.asarray(ev.harmonics_db[family])
    taken = np.rint(np.arange(1, own.size + 1) * ev.found_hz[family] / ev.shaft_hz)
    gap = 2 if verdict == "inner" else 1
    beside = np.concatenate([taken - gap, taken + gap])
    others = np.setdiff1d(beside[beside >= 1], taken)
    return float(own.mean()), float(ev.prominence_db_at(others * ev.shaft_hz).mean())


def own_line_levels(verdict: str, ev: EnvelopeEvidence) -> dict[str, float | None]:
    """Per fault class, the mean prominence (dB) of its harmonics off the shaft orders that,
    other than the ``verdict`` family's, are not its lines or sidebands either (None: no such
    harmonic); "off" and "not" as in the model's clean harmonics (``clean_tolerance``). For a
    ball call, each of its harmonics counts at the higher of the line and its FTF sidebands."""
    peaks, clear = _read_from(verdict, ev)
    return {fault: _mean_over(peaks[f], clear[f]) for fault, f in _FAMILY_ROWS.items()}


def lines_read_from(verdict: str, ev: EnvelopeEvidence) -> list[LineEvidence]:
    """Each fault family's lines as the ``verdict`` fault call reads them, for the report: the
    levels of :func:`own_line_levels`, the harmonics they average marked clean. Another family's
    lines that the called one explains are no evidence against it. If every harmonic of the
    called family sits on a shaft order, its level is the mean of them all, as
    :func:`weigh_evidence` weighs it against the shaft orders beside them."""
    peaks, clear = _read_from(verdict, ev)
    lines = []
    for fault, f in _FAMILY_ROWS.items():
        level = _mean_over(peaks[f], clear[f])
        if level is None and fault == verdict:
            level = _against_shaft_comb(verdict, ev)[0]
        family = FAMILY_OF_FAULT[fault]
        lines.append(LineEvidence(fault, ev.fault_hz[family], tuple(float(h) for h in peaks[f]), level,
                                  tuple(bool(c) for c in clear[f]), ev.mean_sideband_db(family)))
    return lines


def _mean_over(values: np.ndarray, counted: np.ndarray) -> float | None:
    """Mean of ``values`` where ``counted`` (None if nowhere)."""
    return float(values[counted].mean()) if counted.any() else None


def _read_from(verdict: str, ev: EnvelopeEvidence) -> tuple[np.ndarray, np.ndarray]:
    """Each fault family's harmonic peaks (dB, shape (3, K); for a ball call its own at the
    higher of line and FTF sidebands) and which of them are clear of the shaft orders and, for
    the other families, of the ``verdict`` family's lines and sidebands."""
    found = np.array([[ev.found_hz[family] / ev.shaft_hz for family in FAULT_FAMILIES]])
    orders = np.array([[ev.fault_hz[family] / ev.shaft_hz for family in LINE_FAMILIES]])
    peaks = np.array([ev.harmonics_db[family] for family in FAULT_FAMILIES])
    explaining = FAULT_FAMILIES.index(FAMILY_OF_FAULT[verdict])
    if verdict == "ball":   # carried round by the cage: as much in the FTF sidebands as on the line
        peaks[explaining] = np.maximum(peaks[explaining], ev.sidebands_db["two_bsf"])
    clear = unexplained_harmonics(found, sideband_orders(orders), explaining, peaks.shape[1],
                                  FeatureOptions().clean_tolerance)[0]
    return peaks, clear


def weigh_tones(verdict: str, ev: EnvelopeEvidence, find_tones: Callable[[float], list[Tone]],
                evidence_without: Callable[[list[Tone]], tuple[EnvelopeEvidence, list[LineEvidence]]]
                ) -> tuple[str, str | None]:
    """A fault call checked against the dominant tones of its demodulation band that are not its
    own comb (``find_tones(spacing_hz)``, given the called family's line frequency): the envelope
    evidence of the recording without them (``evidence_without(tones)``) must still back it as
    :func:`weigh_evidence` asks."""
    if verdict not in FAMILY_OF_FAULT:
        return verdict, None
    tones = find_tones(ev.found_hz[FAMILY_OF_FAULT[verdict]])
    if not tones:
        return verdict, None
    ev_without, lines_without = evidence_without(tones)
    checked, reason = weigh_evidence(verdict, lines_without, ev_without)
    if checked != UNCERTAIN:
        return verdict, None
    named = ", ".join(f"{t.freq_hz:.0f} Hz with {t.share:.0%} of its power" for t in tones)
    return UNCERTAIN, (f"a steady tone in the demodulation band ({named}) beats with the machine's "
                       f"other lines; without it, {reason}")


def weigh_loud_events(verdict: str, events: Spikes | None,
                      evidence_without: Callable[[Spikes], tuple[EnvelopeEvidence, list[LineEvidence]]]
                      ) -> tuple[str, str | None]:
    """A "healthy" call checked against the recording's loud ``events``
    (:func:`~ballpass.diagnose.spikes.loud_events`; None: there are none): knocks or spikes raise
    the envelope's background under every line, so the envelope evidence of the recording
    without them (``evidence_without(events)``) must show no line standing out either, as
    :func:`weigh_evidence` asks."""
    if verdict != "healthy" or events is None:
        return verdict, None
    ev_without, lines_without = evidence_without(events)
    checked, reason = weigh_evidence(verdict, lines_without, ev_without)
    if checked != UNCERTAIN:
        return verdict, None
    return UNCERTAIN, (f"{events.count} loud sample(s), up to {events.peak_sigma:.0f} times the recording's "
                       f"typical level (knocks or spikes), raise the envelope's background; without them, "
                       f"{reason}")


def weigh_electrical(verdict: str, ev: EnvelopeEvidence, tones: LineTones | None) -> tuple[str, str | None]:
    """A fault call checked against the line-frequency ``tones`` of its demodulation band: the
    family's first line, where it was found, must lie off every multiple ``j`` of their line
    frequency by more than the window it is read in
    (:meth:`~ballpass.diagnose.features.EnvelopeEvidence.read_window_hz`), unless fewer than
    :data:`~ballpass.diagnose.electrical_lines.MIN_TONES` of the tones are off the harmonics
    ``j``, ``2 j``, ... that the fault's own comb of lines would give, and the speed puts the
    fault there too (within :data:`OWN_COMB_SLIP`): a train of pulses locked to the line
    frequency (commutation, switching) fills that comb alone, wherever the fault would be."""
    if verdict not in FAMILY_OF_FAULT or tones is None:
        return verdict, None
    family = FAMILY_OF_FAULT[verdict]
    found_hz = ev.found_hz[family]
    multiple = _line_multiple(ev, family, tones)
    if multiple is None:
        return verdict, None
    window_hz = float(ev.read_window_hz(found_hz))
    electrical = tones.off_comb(multiple)
    if electrical >= MIN_TONES:
        return UNCERTAIN, (f"the {verdict} lines ({found_hz:.1f} Hz and its harmonics) sit on multiples "
                           f"of the {tones.line_hz:.2f} Hz line frequency, {electrical} of whose harmonics "
                           "stand as tones in the demodulation band: their beats alone make such lines "
                           "(electrical, or a fault?)")
    expected_hz = ev.fault_hz[family]
    if abs(expected_hz - multiple * tones.line_hz) <= window_hz + OWN_COMB_SLIP * expected_hz:
        return verdict, None
    return UNCERTAIN, (f"the {verdict} lines ({found_hz:.1f} Hz and its harmonics) sit on multiples of the "
                       f"{tones.line_hz:.2f} Hz line frequency, whose harmonics stand as tones in the "
                       f"demodulation band, {abs(found_hz / expected_hz - 1):.1%} from the "
                       f"{expected_hz:.1f} Hz the speed gives: pulses locked to the line frequency "
                       "(commutation, switching) make such lines (electrical, or a fault?)")


def _line_multiple(ev: EnvelopeEvidence, family: str, tones: LineTones) -> int | None:
    """The multiple of the line frequency of ``tones`` that ``family``'s first line, where it was
    found, lies on (within the window it is read in), or None."""
    found_hz = ev.found_hz[family]
    multiple = max(1, round(found_hz / tones.line_hz))
    on_it = abs(found_hz - multiple * tones.line_hz) <= float(ev.read_window_hz(found_hz))
    return multiple if on_it else None


def line_comb_warning(verdict: str, ev: EnvelopeEvidence, tones: LineTones | None) -> str | None:
    """A warning for a fault call whose lines lie on a multiple of the line frequency whose
    harmonics stand as ``tones`` in the band, where :func:`weigh_electrical` kept it (the speed
    puts the fault there too): pulses locked to the mains would fill the same comb, and only
    another speed, or the drive switched off, tells them apart. None otherwise."""
    if verdict not in FAMILY_OF_FAULT or tones is None:
        return None
    family = FAMILY_OF_FAULT[verdict]
    multiple = _line_multiple(ev, family, tones)
    if multiple is None:
        return None
    return (f"the {verdict} lines ({ev.found_hz[family]:.1f} Hz) lie on {multiple} x the "
            f"{tones.line_hz:.2f} Hz line frequency, whose harmonics stand as tones in the demodulation "
            "band: pulses locked to the mains (a rectifier, commutation, switching) would give the same "
            "lines; confirm with a recording at another speed, or with the drive switched off")


def weigh_impulsiveness(verdict: str, peak_sk: float, healthy_peak_sk: float) -> tuple[str, str | None]:
    """A "healthy" call checked against the record's impulsiveness (spike-trimmed spectral
    kurtosis of its most impulsive band, median over the windows)."""
    if verdict != "healthy" or peak_sk <= healthy_peak_sk:
        return verdict, None
    return UNCERTAIN, (f"no fault lines stand out, but the signal holds impacts: spectral kurtosis "
                       f"{peak_sk:.2f} in its most impulsive band, above {healthy_peak_sk:.2f} "
                       f"({HEALTHY_IMPULSIVENESS_QUANTILE:.0%} of simulated healthy machines); they "
                       "fit no fault frequency (a smeared fault, looseness or rubbing?)")


def weigh_baseline(verdict: str, evidence: list[LineEvidence], baseline: list[LineEvidence],
                    change: Novelty) -> tuple[str, dict]:
    """The verdict weighed against a baseline recording: what its lines (dB) and the model's
    features did since."""
    grown = {b.family: e.prominence_db - b.prominence_db for e, b in zip(evidence, baseline,
                                                                       strict=True)}
    lines = ", ".join(f"{k} {v:+.1f} dB" for k, v in grown.items())
    most = ", ".join(f"{k} {v:+.1f}" for k, v in list(change.most_changed.items())[:3])
    now, before = change.windows
    features = (f"{change.share:.0%} of the model's features changed (most, in robust z: {most})"
                if change.measurable else
                f"the features' change is not measured: the recording holds {now} and the baseline "
                f"{before} of the model's windows, and telling a change from their scatter needs "
                f"{MIN_WINDOWS} a side")
    info = {"change_db": grown, "novelty": change.share if change.measurable else None,
            "most_changed": change.most_changed if change.measurable else {},
            "summary": f"change of the fault lines since the baseline: {lines}; {features}"}
    fallen = min(grown, key=grown.get)
    if grown[fallen] < -BASELINE_GROWTH_DB:
        info["warning"] = (f"the baseline's {fallen} lines stood {-grown[fallen]:.0f} dB higher than the "
                           "recording's: it may not be of the machine in good condition")
    if verdict in FAMILY_OF_FAULT and grown[verdict] < BASELINE_SAME_DB:
        info["note"] = (f"the {verdict} lines were already as strong in the baseline; "
                        "not called a fault")
        return UNCERTAIN, info
    if verdict in FAMILY_OF_FAULT and change.measurable and not change.novel:
        info["note"] = (f"only {change.share:.0%} of the features changed since the baseline "
                        f"(a change needs {NOVEL_SHARE:.0%}); not called a fault")
        return UNCERTAIN, info
    if verdict == "healthy" and max(grown.values()) > BASELINE_GROWTH_DB:
        family = max(grown, key=grown.get)
        info["note"] = f"the {family} lines grew {grown[family]:.1f} dB since the baseline"
        return UNCERTAIN, info
    if verdict == "healthy" and change.novel:
        info["note"] = (f"{change.share:.0%} of the features changed since the baseline: the "
                        "machine is not as it was, though no fault shows")
        return UNCERTAIN, info
    return verdict, info
