"""Diagnose one recording: windows -> features -> model -> verdict, with the evidence.

The recording is cut into windows as long as the model's training records (half-overlapping);
each window gets the features and the model's calibrated probabilities; the verdict is the
type with the highest mean probability. The evidence is read from the envelope spectrum of at
most the first :data:`EVIDENCE_MAX_S` of the recording (or of the part where the windows call
the verdict, when their calls change part-way): for each fault family its frequency and how far
its clean harmonics stand over the background. The call is reported as "uncertain" when

- the speed is in doubt (:mod:`~ballpass.diagnose.speed_source`): read from the signal
  (``--rpm auto``) with too few shaft harmonics standing out, an ambiguous comb or one on the
  mains line, or given but 5-25 % from a clear shaft comb; or
- the probability is below :data:`~ballpass.diagnose.model.MIN_CONFIDENCE` or the model's
  ``uncertain_below_`` (set on held-out simulated conditions), or fewer than two thirds of the
  windows agree (:func:`_model_call`); or
- the envelope spectrum does not back it, in any of the ways
  :mod:`~ballpass.diagnose.verdict_checks` weighs (its own lines, the band's steady tones, line
  frequencies, a knock every second turn, impulsiveness, loud events, a speed read from the
  signal; :func:`_checked_verdict`); or
- the recording itself puts it in doubt (:func:`_doubted_by_the_recording`): a healthy run of
  windows beside a run called a fault, clipping, loud parts left out of a healthy call, a
  spectrum flat like white noise.

With a baseline recording of the same machine in good condition, the verdict also weighs the
change, in its fault lines and in the model's features (:mod:`~ballpass.diagnose.novelty`,
:func:`~ballpass.diagnose.verdict_checks.weigh_baseline`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import NamedTuple

import numpy as np
from scipy.signal import welch

from ..errors import InputError
from ..fault_types import FAMILY_OF_FAULT, FAULT_TYPES
from ..simulate.geometry import BearingGeometry
from ..simulate.kinematics import MAX_RPM, fault_orders
from .band_tones import dominant_tones, without_tones
from .clean_stretch import Spoiled, left_out, overlaps, spoiled_stretches
from .electrical_lines import LineTones, line_frequency_of, line_frequency_tones
from .fault_bands import check_races_apart
from .features import FeatureOptions, envelope_evidence, extract_features, top_line_order
from .looseness import looseness_warning
from .model import IMPULSIVENESS_COLUMN, MIN_CONFIDENCE, BearingDiagnosisModel
from .novelty import novelty
from .preprocess import ANALYSIS_FS_HZ, check_rate, required_rate_hz
from .shaft_speed import SEARCH_MIN_HZ, SPEED_TOLERANCE, shaft_lines_show
from .signal_checks import CLIPPED, WHITE_FLATNESS, check_signal, spectral_flatness
from .speed_scaling import (
    BandShift,
    band_to_move_down,
    check_recording_holds,
    in_real_time,
    resonance_scale,
    scaling_note,
    time_scale,
)
from .speed_source import (
    Speed,
    SpeedUnreadable,
    baseline_speed_warning,
    follow_baseline_speed,
    follow_speed_changes,
    resolve_speed,
    speed_drift_warning,
)
from .spikes import Spikes, loud_events, spikes_left_out
from .verdict import UNCERTAIN, Diagnosis, LineEvidence
from .verdict_checks import (
    line_comb_warning,
    lines_read_from,
    outer_ball_warning,
    shaft_comb_warning,
    weigh_baseline,
    weigh_electrical,
    weigh_estimated_shaft,
    weigh_evidence,
    weigh_half_order_knock,
    weigh_impulsiveness,
    weigh_loud_events,
    weigh_tones,
)
from .window_changes import CallChange, call_change

MIN_WINDOW_AGREEMENT = 2 / 3
"""Below this share of windows agreeing with the verdict (a two-thirds majority), the call is
"uncertain"."""
MAX_WINDOWS = 64
"""Windows analysed at most (spread evenly over a long recording)."""
SHORTEST_RECORD_S = 0.5
"""Shortest recording diagnosed (s) when the model's windows are longer: a recording shorter
than a window is read as one window, and the features then ask for 3 spectral bins between
its closest fault lines."""
FULL_EVIDENCE_S = 10.0
"""Recording length (s) below which a "healthy" call says what the length costs: a periodic
line stands about 10 dB higher over the background per decade of length, so a fault whose
lines clear the evidence level in 10 s may not in 1 s (cut into 1 s pieces, the shared
weak-fault recordings are called healthy, or wrongly, with confidence half the time)."""
EVIDENCE_MAX_S = 30.0
"""Length of recording whose envelope spectrum is reported as evidence (s as analysed: a
recording time-scaled by ``s`` gives it ``EVIDENCE_MAX_S / s`` real seconds)."""


def evidence_part(signal: np.ndarray, fs_hz: float) -> np.ndarray:
    """The first :data:`EVIDENCE_MAX_S` of ``signal`` (at ``fs_hz`` Hz, as analysed): the part
    the evidence is read on."""
    return signal[:round(EVIDENCE_MAX_S * fs_hz)]


def windows_of(signal: np.ndarray, fs_hz: float, window_s: float) -> np.ndarray:
    """Half-overlapping windows of ``window_s`` seconds, shape ``(N, T)``; the whole signal if
    it is shorter than one window."""
    length = round(window_s * fs_hz)
    if len(signal) <= length:
        return signal[None, :]
    return np.stack([signal[s:s + length] for s in window_starts(len(signal), length)])


def window_starts(n_samples: int, length: int) -> np.ndarray:
    """First samples of the windows of ``length`` samples :func:`windows_of` cuts from
    ``n_samples``: half-overlapping, at most :data:`MAX_WINDOWS` spread evenly."""
    if n_samples <= length:
        return np.zeros(1, dtype=int)
    starts = np.arange(0, n_samples - length + 1, max(1, length // 2))
    if len(starts) > MAX_WINDOWS:
        starts = starts[np.linspace(0, len(starts) - 1, MAX_WINDOWS).round().astype(int)]
    return starts


def _evidence(signal: np.ndarray, fs_hz: float, shaft_hz: float, geometry: BearingGeometry,
              scale: float = 1.0, content_top_hz: float | None = None):
    """The envelope evidence of ``signal`` read at ``fs_hz`` and ``shaft_hz`` (Hz, time-scaled
    by ``scale``; holding nothing above ``content_top_hz``, as read), its frequencies in real Hz,
    and the lines per fault family."""
    ev = in_real_time(envelope_evidence(evidence_part(signal, fs_hz), fs_hz, shaft_hz, geometry,
                                        content_top_hz=content_top_hz), scale)
    lines = [
        LineEvidence(fault, ev.fault_hz[family], tuple(float(h) for h in ev.harmonics_db[family]),
                     ev.clean_prominence_db[family], tuple(bool(c) for c in ev.clean_mask[family]),
                     ev.mean_sideband_db(family))
        for fault, family in FAMILY_OF_FAULT.items()
    ]
    return ev, lines


def diagnose_signal(signal: np.ndarray, fs_hz: float, geometry: BearingGeometry,
                    model: BearingDiagnosisModel, *, rpm: float | str | None,
                    source: str = "signal", baseline: np.ndarray | None = None,
                    baseline_fs_hz: float | None = None,
                    notes: list[str] | None = None, warnings: list[str] | None = None,
                    speed_source: str = "given", speed_range_hz: tuple[float, float] | None = None,
                    follow_speed: bool = True) -> Diagnosis:
    """Diagnose one recording (1-D signal at ``fs_hz`` Hz, any unit) of ``geometry``
    (``notes``, ``warnings``: the caller's, reported first, e.g. what the file read says;
    ``speed_source``: where a numeric ``rpm`` came from, for the report; ``speed_range_hz``:
    the lowest and highest speed, Hz, of a recording already order-tracked to ``rpm``, which is
    then not tracked again; ``follow_speed``: otherwise order-track it on a shaft line when its
    speed wanders, see :func:`~ballpass.diagnose.speed_source.follow_speed_changes`)."""
    signal, baseline = np.asarray(signal), None if baseline is None else np.asarray(baseline)
    rpm = _speed_given(rpm)
    if baseline_fs_hz is not None and not 0 < baseline_fs_hz < math.inf:    # None, not 0, says "the same"
        raise InputError(f"the baseline's rate {baseline_fs_hz!r} Hz is not a positive number; give None "
                         "for the recording's rate")
    window_s = float(model.metadata_["record_duration_s"])
    shortest_s = min(window_s, SHORTEST_RECORD_S)
    check_races_apart(geometry, FeatureOptions().slip_tolerance)
    warnings = [*(warnings or []), *check_signal(signal, fs_hz, min_duration_s=shortest_s),
                *_types_unknown_warning(model)]
    _check_rate_for_any_speed(fs_hz, rpm, geometry)
    signal, spoiled = _spoiled_left_out(signal, fs_hz, rpm, shortest_s)
    speed = resolve_speed(signal, fs_hz, rpm, speed_source, speed_range_hz, geometry)
    if rpm == "auto" and not spoiled.stretches:    # looked for in turns of the slowest shaft searched
        signal, spoiled = _spoiled_left_out(signal, fs_hz, speed.shaft_hz * 60.0, shortest_s)
        if spoiled.stretches:                      # the estimate was made through them: again
            speed = resolve_speed(signal, fs_hz, rpm, speed_source, speed_range_hz, geometry)
    warnings += [spoiled.warning] if spoiled.warning else []
    signal, spikes = spikes_left_out(signal, fs_hz, geometry, speed.shaft_hz)
    warnings += [spikes.warning] if spikes else []
    tracking_note = None
    if follow_speed and speed_range_hz is None:
        signal, speed, tracking_note = follow_speed_changes(signal, fs_hz, speed)
    drift = None if tracking_note else speed_drift_warning(signal, fs_hz, speed.shaft_hz)
    warnings += [drift] if drift else []
    highest_hz = min(fs_hz, baseline_fs_hz or fs_hz) / 2 if baseline is not None else None
    try:
        scale, scale_note, windows, signal, band_shift, as_read = _analysis_scale(
            signal, fs_hz, speed, geometry, window_s, model.healthy_peak_sk_, highest_hz)
        if tracking_note:
            spoiled = _found_again(spoiled, signal, fs_hz, speed.shaft_hz)
        windows, starts = _clear_windows(windows, len(signal), spoiled)
        top = None if band_shift is None else band_shift.placed_hz[1] * scale     # nothing above
        reading = _Reading(geometry, scale, speed.shaft_hz, top, band_shift, window_s)
        features = reading.features(windows, fs_hz)
    except InputError:
        if speed.doubt:     # a misread speed, not the recording, is what cannot be analysed
            raise SpeedUnreadable(speed.doubt) from None
        raise
    call = _model_call(model, features, speed.doubt)
    starts_s = starts / fs_hz
    shift = call_change(call.window_calls, starts_s, len(signal) / fs_hz)   # the calls change part-way
    from_s = shift.at_s if shift and shift.after == call.fault_type else 0.0     # where it is called
    part = signal[round(from_s * fs_hz):]
    ev, lines = (as_read if as_read is not None and from_s == 0.0        # read once already
                 else reading.evidence(part, fs_hz))
    knocking = looseness_warning(ev, call.fault_type)
    warnings += [knocking] if knocking else []
    fs_read = fs_hz * scale
    head = evidence_part(part, fs_read)
    span_note = _evidence_span_note(from_s, len(head) / fs_hz,
                                    len(signal) / fs_hz, call.fault_type if from_s else None)
    line_tones = line_frequency_tones(head, fs_hz, tuple(ev.band.band_hz[0]))
    loud = loud_events(head, fs_hz) if call.verdict == "healthy" else None    # only checks on a sound call
    verdict, reasons = _checked_verdict(call.verdict, ev, lines, head, fs_hz, features,
                                        model.healthy_peak_sk_, partial(reading.evidence, fs_hz=fs_hz),
                                        knocking, line_tones, loud, speed_read=rpm == "auto")
    on_shaft_comb = shaft_comb_warning(verdict, ev)
    warnings += [on_shaft_comb] if on_shaft_comb else []
    sharing = outer_ball_warning(call.fault_type, ev)
    warnings += [sharing] if sharing else []
    mains_locked = line_comb_warning(verdict, ev, line_tones)
    warnings += [mains_locked] if mains_locked else []
    reasons = [*call.reasons, *reasons]
    verdict = _doubted_by_the_recording(verdict, reasons, warnings, shift, spoiled, head, fs_hz,
                                        lambda: shaft_lines_show(head, fs_read, reading.shaft_read_hz))
    baseline_info = None
    if baseline is not None:
        try:
            weighed = _weighed_against_baseline(
                verdict, baseline, baseline_fs_hz or fs_hz, reading, part=part, fs_hz=fs_hz, lines=lines,
                features=features, feature_columns=model.feature_columns, shortest_s=shortest_s,
                track_speed=follow_speed and speed_range_hz is None)
        except InputError as exc:
            raise InputError(f"its baseline: {exc}") from None
        verdict, baseline_info = weighed.verdict, weighed.info
        warnings += weighed.warnings
        notes = [*(notes or []), *weighed.notes]
        reasons += [baseline_info["note"]] if "note" in baseline_info else []
    size, interval, skill = _size_estimate(model, features, call.fault_type)
    read_from = verdict if verdict in FAMILY_OF_FAULT else None
    if read_from:
        lines = lines_read_from(read_from, ev)
    return Diagnosis(
        source=source, verdict=verdict, fault_type=call.fault_type, probability=call.probability,
        probabilities=call.probabilities,
        size_mm=size, size_interval_mm=interval, shaft_hz=speed.shaft_hz,
        shaft_source=speed.source, fs_hz=float(fs_hz), analysis_fs_hz=float(ev.analysis_fs_hz),
        duration_s=len(signal) / fs_hz, n_windows=len(windows), window_agreement=call.agreement,
        windows=[{"start_s": float(t), "type": c} for t, c in zip(starts_s, call.window_calls, strict=True)],
        bearing=geometry.name, evidence=lines, reasons=reasons, warnings=warnings,
        notes=[*(notes or []), *([tracking_note] if tracking_note else []), *scale_note, *span_note,
               *_bandwidth_note(fs_hz, scale, call.fault_type),
               *_below_band_note(head, fs_hz, ev, 2 * fault_orders(geometry).bpfi * speed.shaft_hz,
                                 call.fault_type if band_shift is None else ""),
               *_length_note(len(signal) / fs_hz, call.fault_type),
               *_loud_events_note(verdict, loud)],
        baseline=baseline_info, envelope=ev, evidence_read_from=read_from, size_skill=skill, time_scale=scale,
        band_moved_hz=None if band_shift is None else (*band_shift.band_hz, *band_shift.placed_hz),
        speed_range_rpm=None if speed.range_hz is None else (speed.range_hz[0] * 60.0,
                                                             speed.range_hz[1] * 60.0),
    )


class _Reading(NamedTuple):
    """How a recording of ``geometry`` whose shaft turns at ``shaft_hz`` (Hz) is read
    (:func:`_analysis_scale`): time-scaled by ``scale``, nothing read above ``top_hz`` (Hz as
    analysed; None: the whole band), with the band moved by ``band_shift`` (None: not moved), in
    windows of ``window_s`` (s as analysed)."""

    geometry: BearingGeometry
    scale: float
    shaft_hz: float
    top_hz: float | None
    band_shift: BandShift | None
    window_s: float

    @property
    def shaft_read_hz(self) -> float:
        """The shaft speed as analysed (Hz, time-scaled)."""
        return self.shaft_hz * self.scale

    def evidence(self, signal: np.ndarray, fs_hz: float):
        """The envelope evidence and lines (:func:`_evidence`) of ``signal``, recorded at ``fs_hz``
        (Hz), read so."""
        return _evidence(signal, fs_hz * self.scale, self.shaft_read_hz, self.geometry, self.scale,
                         self.top_hz)

    def features(self, windows: np.ndarray, fs_hz: float):
        """The model's features of ``windows`` of a recording at ``fs_hz`` (Hz), read so."""
        return extract_features(windows, fs_hz * self.scale, self.shaft_read_hz, self.geometry,
                                content_top_hz=self.top_hz)


class _BaselineWeighing(NamedTuple):
    """A verdict weighed against a baseline recording (:func:`_weighed_against_baseline`)."""

    verdict: str
    info: dict                       # what the report says of the baseline
    warnings: list[str]
    notes: list[str]


def _weighed_against_baseline(verdict: str, baseline: np.ndarray, base_fs_hz: float, reading: _Reading, *,
                              part: np.ndarray, fs_hz: float, lines: list[LineEvidence], features,
                              feature_columns: list[str], shortest_s: float,
                              track_speed: bool) -> _BaselineWeighing:
    """``verdict`` weighed against ``baseline`` (at ``base_fs_hz``, Hz), a recording of the same
    machine in good condition, read as the recording is (``reading``), over the same length as
    the ``part`` of it (at ``fs_hz``, Hz) whose envelope ``lines`` were read (lines grow with
    length), its features against the recording's windows' ``features``: checked as a recording
    (``shortest_s``: the shortest diagnosed, s), its dropouts, bursts and spikes left out, order-tracked
    to the recording's speed when ``track_speed``, its band moved as the recording's was."""
    shaft_hz = reading.shaft_hz
    warnings = [f"the baseline: {w}" for w in check_signal(baseline, base_fs_hz, min_duration_s=shortest_s)]
    baseline, base_spoiled = _spoiled_left_out(baseline, base_fs_hz, shaft_hz * 60.0, shortest_s)
    notes = [f"the baseline: {base_spoiled.warning}"] if base_spoiled.warning else []
    baseline, base_spikes = spikes_left_out(baseline, base_fs_hz, reading.geometry, shaft_hz)
    notes += [f"the baseline: {base_spikes.warning}"] if base_spikes else []
    if track_speed:
        baseline, base_note = follow_baseline_speed(baseline, base_fs_hz, shaft_hz)
        if base_note:
            notes.append(base_note)
            base_spoiled = _found_again(base_spoiled, baseline, base_fs_hz, shaft_hz)
    elsewhere = baseline_speed_warning(baseline, base_fs_hz, shaft_hz, reading.geometry)
    warnings += [elsewhere] if elsewhere else []
    if reading.band_shift:
        baseline = reading.band_shift.apply(baseline, base_fs_hz)
    common_s = min(len(part) / fs_hz, len(baseline) / base_fs_hz)
    _, base_lines = reading.evidence(baseline[:round(common_s * base_fs_hz)], base_fs_hz)
    base_windows = _clear_windows(windows_of(baseline, base_fs_hz * reading.scale, reading.window_s),
                                  len(baseline), base_spoiled)[0]
    base_features = reading.features(base_windows, base_fs_hz)
    now_lines = (lines if round(common_s * fs_hz) >= len(part) else
                 reading.evidence(part[:round(common_s * fs_hz)], fs_hz)[1])
    change = novelty(features, base_features, feature_columns)
    verdict, info = weigh_baseline(verdict, now_lines, base_lines, change)
    warnings += [info["warning"]] if "warning" in info else []
    return _BaselineWeighing(verdict, info, warnings, notes)


def _doubted_by_the_recording(verdict: str, reasons: list[str], warnings: list[str],
                              shift: CallChange | None, spoiled: Spoiled, head: np.ndarray,
                              fs_hz: float, shaft_lines: Callable[[], bool]) -> str:
    """The verdict after what the recording itself puts in doubt, with the reasons and warnings
    appended in place: the calls changing part-way (``shift``), clipping, loud parts left out
    (``spoiled``), and a spectrum flat like white noise in ``head`` (at ``fs_hz`` Hz; a machine
    turning under a noisy sensor when ``shaft_lines()`` says its shaft lines stand out)."""
    if shift and verdict == "healthy" and {shift.before, shift.after} - {"healthy"}:
        verdict = UNCERTAIN                      # a fault in one run of windows is no sound machine
        reasons.append(shift.describe())
    elif shift:
        warnings.append(shift.describe())
    if verdict in ("healthy", "outer") and any(w.startswith(CLIPPED) for w in warnings):
        verdict = UNCERTAIN
        reasons.append("the recording is clipped: clipping cuts a fault's impacts, which are its peaks, "
                       "and turns the ball-pass vibration of a sound bearing into bursts at the outer-race "
                       "rate, so it can call neither a sound machine nor an outer-race fault; record again "
                       "with a larger input range")
    if spoiled.bursts and verdict == "healthy":      # the loud part may be the fault itself
        verdict = UNCERTAIN
        reasons.append("parts far louder than the rest were left out, and they may be the fault "
                       "itself (loud at part of the load): the rest alone cannot call the machine sound")
    flatness = spectral_flatness(head, fs_hz)
    if flatness > WHITE_FLATNESS and shaft_lines():
        warnings.append(f"the spectrum is flat like white noise (flatness {flatness:.2f}) but for its "
                        "shaft lines: no structural resonance shows for impacts to ring in; check "
                        "that the sensor is mounted firmly")
    elif flatness > WHITE_FLATNESS:
        warnings.append(f"the spectrum is flat like white noise (flatness {flatness:.2f}): no "
                        "resonance or shaft line shows; check that the sensor is mounted, powered "
                        "and not drowned in electrical noise")
        if verdict != UNCERTAIN:
            verdict = UNCERTAIN
            reasons.append("a white-noise spectrum shows neither a fault nor a sound machine")
    return verdict


def _spoiled_left_out(signal: np.ndarray, fs_hz: float, rpm: float | str | None,
                      min_duration_s: float) -> tuple[np.ndarray, Spoiled]:
    """``signal`` with its dropouts and bursts left out, found in blocks of the given speed's
    turns (of the slowest shaft ``--rpm auto`` searches when none is given), and what they are
    (:mod:`~ballpass.diagnose.clean_stretch`)."""
    given = isinstance(rpm, int | float) and math.isfinite(rpm) and rpm > 0
    spoiled = spoiled_stretches(signal, fs_hz, rpm / 60.0 if given else SEARCH_MIN_HZ)
    return left_out(signal, spoiled, min_duration_s, fs_hz), spoiled


def _clear_windows(windows: np.ndarray, n_samples: int, spoiled: Spoiled) -> tuple[np.ndarray, np.ndarray]:
    """The windows (as :func:`windows_of` cut them from ``n_samples``) that overlap no spoiled
    stretch, and their first samples; refused when none is left."""
    starts = window_starts(n_samples, windows.shape[1])
    keep = ~overlaps(spoiled, starts, windows.shape[1])
    if not keep.any():
        raise InputError(f"the recording is spoiled at {spoiled.where}, and no window of "
                         f"{windows.shape[1]} samples between is clear of it; check the sensor and its "
                         "cable, and record again")
    return windows[keep], starts[keep]


class _ModelCall(NamedTuple):
    """What the model says of a recording's windows, before the evidence is weighed."""

    fault_type: str                  # the type of highest mean probability
    probability: float               # its mean probability
    probabilities: dict[str, float]  # every type's
    agreement: float                 # share of windows whose own top type it is
    window_calls: tuple[str, ...]    # every window's own top type, in time order
    verdict: str                     # the type, or UNCERTAIN
    reasons: list[str]               # why UNCERTAIN, if it is


def _model_call(model: BearingDiagnosisModel, features, speed_doubt: str | None) -> _ModelCall:
    """The model's call on the windows' ``features``: uncertain for a doubted speed, too low a
    probability or too few windows agreeing."""
    proba = model.predict_proba(features)
    classes = [str(c) for c in model.classes_]
    mean = proba.mean(axis=0)
    best = int(np.argmax(mean))
    fault_type, probability = classes[best], float(mean[best])
    agreement = float(np.mean(proba.argmax(axis=1) == best))
    window_calls = tuple(classes[i] for i in proba.argmax(axis=1))
    needed = max(model.uncertain_below_, MIN_CONFIDENCE)
    if speed_doubt:
        reasons = [speed_doubt]
    elif probability < needed:
        reasons = [f"top probability {probability:.2f} is below {needed:.2f} (2:1 odds, or "
                   "where held-out simulated calls stop being reliable)"]
    elif agreement < MIN_WINDOW_AGREEMENT:
        reasons = [f"only {agreement:.0%} of the windows agree"]
    else:
        reasons = []
    return _ModelCall(fault_type, probability, {c: float(p) for c, p in zip(classes, mean, strict=True)},
                      agreement, window_calls, UNCERTAIN if reasons else fault_type, reasons)


def _found_again(spoiled: Spoiled, signal: np.ndarray, fs_hz: float, shaft_hz: float) -> Spoiled:
    """``spoiled`` with its stretches found again in ``signal`` (at ``fs_hz``, of a shaft at
    ``shaft_hz``, Hz) once order-tracking has moved them."""
    if not spoiled.stretches:
        return spoiled
    return spoiled._replace(stretches=spoiled_stretches(signal, fs_hz, shaft_hz).stretches)


def _checked_verdict(verdict: str, ev, lines: list[LineEvidence], head: np.ndarray, fs_hz: float,
                     features, healthy_peak_sk: float, evidence_of, knocking: str | None,
                     line_tones: LineTones | None, loud: Spikes | None, *,
                     speed_read: bool) -> tuple[str, list[str]]:
    """A confident call weighed in turn against the envelope lines, those left without the
    dominant tones of the band (``evidence_of`` reads a signal's; ``head``: the recording read,
    at ``fs_hz``), the band's line-frequency tones (``line_tones``), a knock every second turn
    (``knocking``: the looseness warning, or None), the windows' impulsiveness, the ``loud``
    events of ``head`` (a "healthy" call read again without them) and, for a speed read from the signal
    (``speed_read``), an envelope repeating at it; the first check that finds it unsupported
    makes it uncertain and gives the reason."""
    band = tuple(ev.band.band_hz[0])
    checks = (
        lambda v: weigh_evidence(v, lines, ev),
        lambda v: weigh_tones(v, ev, lambda comb_hz: dominant_tones(head, fs_hz, band, comb_hz),
                              lambda tones: evidence_of(without_tones(head, fs_hz, tones))),
        lambda v: weigh_electrical(v, ev, line_tones),
        lambda v: weigh_half_order_knock(v, ev, knocking),
        lambda v: weigh_impulsiveness(v, float(np.median(features[IMPULSIVENESS_COLUMN])),
                                      healthy_peak_sk),
        lambda v: weigh_loud_events(v, loud, lambda events: evidence_of(events.removed_from(head))),
        lambda v: weigh_estimated_shaft(v, ev) if speed_read else (v, None),
    )
    reasons = []
    for check in checks:
        if verdict == UNCERTAIN:
            break
        verdict, reason = check(verdict)
        reasons += [reason] if reason else []
    return verdict, reasons


def _size_estimate(model: BearingDiagnosisModel, features, fault_type: str):
    """The size model's median estimate (mm), its 80 % interval and its held-out skill for a
    fault type; all None for healthy or a model without a size model."""
    quantiles = model.predict_size_mm(features, fault_type)
    if quantiles is None or fault_type == "healthy":
        return None, None, None
    lo, mid, hi = np.median(quantiles, axis=0)
    return float(mid), (float(lo), float(hi)), float(model.size_skill_[fault_type])


class _Analysis(NamedTuple):
    """How a recording is analysed (:func:`_analysis_scale`)."""

    scale: float
    notes: list[str]                 # why
    windows: np.ndarray              # the recording's windows at that scale
    signal: np.ndarray               # the recording as analysed
    band_shift: BandShift | None     # the band moved, if one was
    as_read: tuple | None            # its envelope evidence and lines at that scale, if read already


def _analysis_scale(signal: np.ndarray, fs_hz: float, speed: Speed, geometry: BearingGeometry,
                    window_s: float, healthy_sk: float, highest_hz: float | None) -> _Analysis:
    """How the recording is analysed (:mod:`~ballpass.diagnose.speed_scaling`): time-scaled for a
    shaft too fast or slow for the model; then, for one not too slow, time-scaled further to
    bring impacts ringing above the analysis range into it, when their band stands out as
    impulsive or shows the fault lines :data:`LINES_DECIDE_DB` more clearly (:func:`_clearer`);
    for one read as recorded that cannot be slowed down far enough, or a slow one, with the most
    impulsive band above what it reads moved down into it when that shows the fault lines more
    clearly (:func:`_moved_if_clearer`; ``highest_hz``: the highest frequency, Hz, every
    recording compared holds). Refuses a recording that cannot show the fault lines at that scale
    (:func:`~ballpass.diagnose.speed_scaling.check_recording_holds`). The evidence read of the
    recording as it is, to weigh a band against, comes back with it when the band was not taken."""
    scale = time_scale(geometry, speed.shaft_hz, fs_hz, window_s)
    holds = partial(check_recording_holds, geometry, speed.shaft_hz, fs_hz, len(signal) / fs_hz, window_s)
    notes = _scaling_note(scale, speed, window_s)
    windows = windows_of(signal, fs_hz * scale, window_s)
    proposal = as_read = None
    if scale <= 1.0:
        proposal = resonance_scale(windows, fs_hz * scale, speed.shaft_hz * scale, geometry,
                                   window_s, healthy_sk, highest_hz and highest_hz * scale)
        if proposal is not None:
            to = scale * proposal.scale
            clearer = ""
            if not proposal.stands_out:
                as_read = _evidence(signal, fs_hz * scale, speed.shaft_hz * scale, geometry, scale)
                scaled_in = _evidence(signal, fs_hz * to, speed.shaft_hz * to, geometry, to)
                band_hz = tuple(scaled_in[0].band.band_hz[0])
                clearer = _clearer(as_read[1], *scaled_in, stands_out=False,
                                   tones_in_band=partial(_line_tones_in, signal, fs_hz, band_hz))
            if proposal.stands_out or clearer:
                holds(to)
                taken = proposal if proposal.stands_out else proposal._replace(
                    why=f"{proposal.why}, shows the fault lines more clearly {clearer}")
                return _Analysis(to, [*notes, scaling_note(taken, proposal.scale, speed.shaft_hz * scale)],
                                 windows_of(signal, fs_hz * to, window_s), signal, None, None)
    holds(scale)
    if scale < 1.0 or proposal is not None:     # the band proposed did not show the lines better
        return _Analysis(scale, notes, windows, signal, None, as_read)
    band_shift, why, stands_out = band_to_move_down(windows, fs_hz, speed.shaft_hz, geometry, scale,
                                                    healthy_sk, highest_hz)
    if band_shift is None:
        return _Analysis(scale, notes, windows, signal, None, None)
    as_read = _evidence(signal, fs_hz * scale, speed.shaft_hz * scale, geometry, scale)
    moved, note = _moved_if_clearer(signal, fs_hz, speed.shaft_hz, geometry, scale, band_shift, why,
                                    stands_out, as_read[1])
    if moved is None:
        return _Analysis(scale, notes, windows, signal, None, as_read)
    return _Analysis(scale, [*notes, note], windows_of(moved, fs_hz * scale, window_s), moved, band_shift,
                     None)


MOVED_CLEARER_DB = 3.0
"""How much higher (dB) the clearest fault family's lines must stand in a band brought into the
analysis (moved, or time-scaled in) than where its recording is read for it to be taken, when
the band stands out as impulsive."""
LINES_DECIDE_DB = 8.0
"""The same for a band that does not stand out as impulsive, where the lines alone decide. A
sound bearing's high ball-pass harmonics beat in such a band too: of 84 simulated sound
machines at 3600-5400 rpm, 5 read more than 3 dB clearer in the band above the analysis range,
4 of them under 6 dB and one 8.6 dB; faults ringing only up there (impacts overlapping, 6 dB
under the noise) 8-20 dB."""


def _clearer(before: list[LineEvidence], ev, lines: list[LineEvidence], stands_out: bool,
             tones_in_band: Callable[[], bool]) -> str:
    """How much clearer the fault lines (``ev``, ``lines``) read another way stand than
    ``before``, as a note's words, if their clearest family stands :data:`MOVED_CLEARER_DB`
    higher (:data:`LINES_DECIDE_DB` if the band read does not ``stand_out`` as impulsive), and
    not on the line frequency (or twice it) where the band holds that frequency's harmonics as
    tones (``tones_in_band``): an impulsive band of random spikes shows no lines, and pulses
    locked to the mains ring a band as readily as impacts do, but strictly periodically, so
    their harmonics stand in it as tones; a fault's impacts, slipping, leave none. "" otherwise."""
    fault, clearer = _clearest_lines(lines)
    was = _clearest_lines(before)[1]
    margin = MOVED_CLEARER_DB if stands_out else LINES_DECIDE_DB
    if (not math.isfinite(clearer) or clearer < was + margin
            or (line_frequency_of(ev.found_hz[FAMILY_OF_FAULT[fault]]) is not None and tones_in_band())):
        return ""
    return f"({fault} {clearer:+.1f} dB, against {was:+.1f} dB where the recording is read)"


def _line_tones_in(signal: np.ndarray, fs_hz: float, band_hz: tuple[float, float]) -> bool:
    """Whether ``band_hz`` (Hz) of ``signal`` (at ``fs_hz``, the part the evidence is read on) holds
    the harmonics of a line frequency as tones
    (:func:`~ballpass.diagnose.electrical_lines.line_frequency_tones`)."""
    return line_frequency_tones(evidence_part(signal, fs_hz), fs_hz, band_hz) is not None


def _moved_if_clearer(signal: np.ndarray, fs_hz: float, shaft_hz: float, geometry: BearingGeometry,
                      scale: float, band_shift: BandShift, why: str, stands_out: bool,
                      before: list[LineEvidence]) -> tuple[np.ndarray | None, str]:
    """``signal`` with ``band_shift`` applied, and a note, if that shows the fault lines
    :func:`_clearer` than ``before`` (the lines where it is read, time-scaled by ``scale``;
    ``stands_out``: whether the band stood out as impulsive). ``(None, "")`` otherwise."""
    moved = band_shift.apply(signal, fs_hz)
    clearer = _clearer(before, *_evidence(moved, fs_hz * scale, shaft_hz * scale, geometry, scale,
                                          band_shift.placed_hz[1] * scale),
                       stands_out, partial(_line_tones_in, signal, fs_hz, band_shift.band_hz))
    if not clearer:
        return None, ""
    return moved, (f"{why}, shows the fault lines more clearly {clearer}: {band_shift.describe()} (its "
                   f"envelope, and so every fault line, as it is), in place of what the recording holds "
                   f"from {band_shift.placed_hz[0]:.0f} Hz up")


def _clearest_lines(lines: list[LineEvidence]) -> tuple[str, float]:
    """The fault family whose clean lines stand highest, and how high (dB; -inf for none)."""
    levels = [(line.family, line.prominence_db) for line in lines
              if line.prominence_db is not None and math.isfinite(line.prominence_db)]
    return max(levels, key=lambda item: item[1], default=("none", -math.inf))


def _types_unknown_warning(model: BearingDiagnosisModel) -> list[str]:
    """A warning when ``model`` was trained without some fault types: it cannot call them."""
    known = {str(c) for c in model.classes_}
    unknown = [t for t in FAULT_TYPES if t not in known]
    if not unknown:
        return []
    knows = ", ".join(t for t in FAULT_TYPES if t in known)
    return [f"the model was trained without {' or '.join(unknown)} records, so it cannot call "
            f"{'them' if len(unknown) > 1 else 'it'} (it knows {knows}); read the evidence lines, or use a "
            "model trained on every type"]


def _evidence_span_note(from_s: float, span_s: float, duration_s: float, called: str | None) -> list[str]:
    """Which part (s) of a recording ``duration_s`` long the evidence was read from, when not all
    of it: ``span_s`` from ``from_s``, where the windows ``called`` a type (None: its start)."""
    if from_s == 0.0 and span_s >= duration_s:
        return []
    where = f", where the windows call it {called}" if called else ""
    return [f"the envelope-spectrum evidence is read from {from_s:.0f}-{from_s + span_s:.0f} s of the "
            f"{duration_s:.0f} s recording{where} (the model's windows are spread over all of it)"]


def _bandwidth_note(fs_hz: float, scale: float, fault_type: str) -> list[str]:
    """A "healthy" read from a recording whose rate (``fs_hz``, Hz) leaves less than the analysis
    range to search for impacts: what it could not see (none otherwise, or if time-scaled)."""
    if fault_type != "healthy" or scale != 1.0 or fs_hz >= ANALYSIS_FS_HZ:
        return []
    return [f"recorded at {fs_hz:g} Hz, so impacts were looked for only below {fs_hz / 2:.0f} Hz "
            f"(the analysis reads up to {ANALYSIS_FS_HZ / 2:.0f} Hz): a fault whose impacts ring "
            "a resonance higher up would not show"]


BELOW_BAND_DB = 10.0
"""How far (dB) a recording's vibration must peak below the band its envelope is read in, over
its highest level in that band, for a "healthy" call to say what it cannot see there. The peak
may be a tone: impacts much faster than their ring is wide put a single line of their comb
under it."""
PSD_RESOLUTION_HZ = 25.0
"""Resolution (Hz) of the spectrum :func:`_below_band_note` reads."""


def _below_band_note(head: np.ndarray, fs_hz: float, ev, lowest_hz: float, fault_type: str) -> list[str]:
    """A "healthy" read from a recording (``head`` at ``fs_hz``, Hz) whose vibration spectrum
    peaks :data:`BELOW_BAND_DB` over the band its envelope was read in (``ev``), somewhere
    between ``lowest_hz`` (Hz: twice the highest fault frequency, where a ring can still hold
    separate impacts) and that band: the band must clear the fault lines read and, where the rate
    allows, a sound bearing's first ball-pass harmonics, so on a fast shaft with many balls it
    starts above the resonance the impacts may ring (none otherwise)."""
    if fault_type != "healthy":
        return []
    low_hz, high_hz = (float(f) for f in ev.band.band_hz[0])
    nperseg = min(len(head), round(fs_hz / PSD_RESOLUTION_HZ))
    freqs, psd = welch(head - head.mean(), fs_hz, nperseg=nperseg)
    below, inside = (freqs >= lowest_hz) & (freqs < low_hz), (freqs >= low_hz) & (freqs <= high_hz)
    if not below.any() or not inside.any():
        return []
    peak = int(np.flatnonzero(below)[np.argmax(psd[below])])
    rise_db = 10 * math.log10(psd[peak] / max(float(psd[inside].max()), np.finfo(float).tiny))
    if rise_db < BELOW_BAND_DB:
        return []
    return [f"the vibration peaks at {freqs[peak]:.0f} Hz, {rise_db:.0f} dB over anything in the "
            f"{low_hz:.0f}-{high_hz:.0f} Hz band read (it must clear the fault lines and, where the rate "
            "allows, a sound bearing's first ball-pass harmonics): a fault whose impacts ring only down "
            "there would not show"]


def _length_note(duration_s: float, fault_type: str) -> list[str]:
    """A "healthy" read from a recording shorter than :data:`FULL_EVIDENCE_S`: how much a weak
    fault's lines lose with it (none otherwise)."""
    loss_db = 10 * math.log10(FULL_EVIDENCE_S / duration_s)
    if fault_type != "healthy" or round(loss_db) < 1:      # 9.99 s lose nothing worth a note
        return []
    return [f"a {duration_s:.3g} s recording: a fault's envelope lines stand about {loss_db:.0f} dB lower "
            f"than in {FULL_EVIDENCE_S:g} s, so a weak fault can pass for healthy; record "
            f"{FULL_EVIDENCE_S:g} s or more to be sure"]


def _loud_events_note(verdict: str, events: Spikes | None) -> list[str]:
    """A "healthy" verdict on a recording that holds loud ``events``, which
    :func:`~ballpass.diagnose.verdict_checks.weigh_loud_events` read it again without: what they
    are and that the verdict stood (none otherwise)."""
    if verdict != "healthy" or events is None:
        return []
    return [f"{events.count} loud sample(s), up to {events.peak_sigma:.0f} times the recording's typical "
            "level (impacts, knocks or spikes, not left out as stray spikes are): read again without "
            "them, the envelope shows no fault line either"]


def _scaling_note(scale: float, speed: Speed, window_s: float) -> list[str]:
    """Why and how a recording was analysed time-scaled (none if it was not)."""
    if scale == 1.0:
        return []
    limit = ("fast for the analysis rate (for its fault lines, or for a band above its ball-pass "
             "harmonics)" if scale < 1 else f"slow for the model's {window_s:g} s windows")
    covered = (f"; only what the recording holds below {ANALYSIS_FS_HZ / 2 / scale:.0f} Hz is read"
               if scale > 1 else "")
    return [f"the shaft is too {limit}: analysed time-scaled by {scale:.3g}, as at "
            f"{speed.shaft_hz * scale * 60:.0f} rpm (every line keeps its order; frequencies are "
            f"given in real Hz){covered}"]


def _speed_given(rpm: float | str | None) -> float | str | None:
    """``rpm`` as :func:`diagnose_signal` reads it: a number, ``"auto"`` (any case), or None."""
    if not isinstance(rpm, str):
        return rpm
    if rpm.strip().lower() == "auto":
        return "auto"
    try:
        return float(rpm)
    except ValueError:
        raise InputError(f"rpm {rpm!r} is neither a speed in rpm nor 'auto'") from None


def _check_rate_for_any_speed(fs_hz: float, rpm: float | str | None, geometry: BearingGeometry) -> None:
    """RateTooLow before the speed is read if ``fs_hz`` cannot show the fault lines even at the
    slowest speed it may be read as (the given rpm less the search tolerance, or the slowest
    shaft ``--rpm auto`` searches); the check after the speed step is the exact one."""
    if rpm is None or (rpm != "auto" and not 0 < float(rpm) <= MAX_RPM):
        return          # refused by the speed step, with the options to give it
    top, fix = top_line_order(geometry), "record at that rate or higher"
    if rpm == "auto":
        check_rate(fs_hz, top * SEARCH_MIN_HZ, "sampling rate", fix)
    elif fs_hz < required_rate_hz(top * float(rpm) / 60.0 * (1 - SPEED_TOLERANCE)):
        check_rate(fs_hz, top * float(rpm) / 60.0, "sampling rate", fix)   # told for the rpm given
