"""A recording file diagnosed: read at its rate (given, the file's, or the JSON beside it), its
column and stored speed, resampled if asked, order-tracked on a tacho or speed channel of the
same file, its baseline read the same way, then :func:`~ballpass.diagnose.diagnosis.diagnose_signal`.

A refusal names the file, and for a rate too low where the rate came from.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import resample_poly

from ..errors import ColumnNotFound, InputError
from ..sidecar import sidecar_metadata, sidecar_number
from ..simulate.geometry import BearingGeometry
from ..simulate.kinematics import MAX_RPM
from .diagnosis import diagnose_signal
from .model import BearingDiagnosisModel
from .order_tracking import (
    SPEED_MARKS_PER_REV,
    TrackedSignal,
    angular_resample,
    pulse_times,
    speed_marks,
)
from .preprocess import RateTooLow, rational_ratio
from .readers import MAX_SAMPLES, rate_from_time, read_recording
from .text_tables import is_time_name, listing
from .verdict import Diagnosis

MS_TIME_MAX_HZ = 1000.0
"""A rate read from a time column at or under this (Hz) may be a time in milliseconds read as
seconds: a refusal for a rate too low then says what rate that would be."""

RECORDING_RATE = "the rate given for the recording"
"""``fs_origin`` of a baseline that holds no rate of its own and is read at the recording's."""


def resample_to(signal: np.ndarray, fs_hz: float, target_hz: float) -> np.ndarray:
    """``signal`` brought from ``fs_hz`` to ``target_hz`` with an anti-alias filter; InputError
    if that makes more samples than a recording may hold (:data:`MAX_SAMPLES`)."""
    n_out = len(signal) * target_hz / fs_hz
    if n_out > MAX_SAMPLES:
        raise InputError(f"resampling {len(signal):,} samples from {fs_hz:g} Hz to {target_hz:g} Hz makes "
                         f"{n_out:.3g}, more than a recording may hold ({MAX_SAMPLES:,}); resample to a "
                         "lower rate")
    up, down = rational_ratio(fs_hz, target_hz)
    return resample_poly(signal, up, down) if up != down else signal


def diagnose_file(path: str | Path, model: BearingDiagnosisModel, *, geometry: BearingGeometry,
                  rpm: float | str | None, fs_hz: float | None = None,
                  column: str | int | None = None, resample_hz: float | None = None,
                  baseline_path: str | Path | None = None, baseline_fs_hz: float | None = None,
                  baseline_column: str | int | None = None, tacho: str | int | None = None,
                  pulses_per_rev: int = 1, speed_column: str | int | None = None,
                  rate_option: str = "--fs HZ", column_option: str = "--column",
                  notes: Sequence[str] = ()) -> Diagnosis:
    """Read ``path`` and :func:`diagnose_signal` it (optionally against a baseline file, whose
    rate is ``baseline_fs_hz``, else the file's own, else ``fs_hz``, and whose signal is its
    ``baseline_column``, else ``column``). ``rate_option``, ``column_option``: how the user
    gives a rate the file does not hold, and a column (for the messages refusing them).
    ``notes``: the caller's own, reported first (e.g. where it found the bearing).

    ``rpm`` None takes the speed ``ballpass simulate`` wrote in the JSON beside the file, else
    one the file stores, and says so.

    With ``tacho`` (the column of a pulse train, ``pulses_per_rev`` pulses per revolution) or
    ``speed_column`` (an analog speed channel, rpm) the speed comes from that channel, ``rpm``
    is not used, and the recording (and the baseline, from its own channel, to the recording's
    speed) is order-tracked first (:mod:`~ballpass.diagnose.order_tracking`), and not again on
    a shaft line. Without either, a recording whose shaft lines show its speed wandering is
    order-tracked on one of them (:func:`diagnose_signal`'s ``follow_speed``).
    """
    path, baseline_path = Path(path), None if baseline_path is None else Path(baseline_path)
    rec = _read_rated(path, fs_hz, column, rate_option, column_option)
    signal, fs, source = rec.signal, rec.fs_hz, "given"
    written_hz = sidecar_number(sidecar_metadata(path), "shaft_hz") if rpm is None else None
    if written_hz is not None:
        rpm, source = written_hz * 60.0, f"from {path.with_suffix('.json').name}"
    elif rpm is None and rec.stored_rpm is not None and rec.stored_rpm[1] > 0:
        rpm, source = rec.stored_rpm[1], f"from the file's {rec.stored_rpm[0]}"
    channel = _SpeedChannel(tacho, pulses_per_rev, speed_column)
    notes, speed_range = [*notes, *rec.notes], None
    if channel.column is not None:
        tracked, channel_notes = _order_tracked(rec, path, fs_hz, channel)
        notes += channel_notes
        signal, rpm, speed_range = tracked.signal, tracked.shaft_hz * 60.0, tracked.speed_range_hz
        low, high = tracked.speed_range_rpm
        source = (f"mean of the {channel.describe()}, {low:.0f}-{high:.0f} rpm over the record, "
                  "order-tracked to it")
    if resample_hz is not None and resample_hz != fs:
        signal, fs = resample_to(signal, fs, resample_hz), float(resample_hz)
    baseline = baseline_fs = None
    file_warnings = list(rec.warnings)          # what the files themselves put in doubt
    if baseline_path is not None:
        base_column = column if baseline_column is None else baseline_column
        try:
            base = _read_rated(baseline_path, baseline_fs_hz, base_column, "--baseline-fs HZ",
                               "--baseline-column", fallback_fs_hz=fs_hz)
        except ColumnNotFound:
            listed = read_recording(baseline_path, fs_hz=baseline_fs_hz or fs_hz).channels
            told = ("" if baseline_column is not None else
                    "; --column reads the same column of both: give the baseline's with --baseline-column")
            raise InputError(f"{path}: its baseline {baseline_path} has no column {base_column!r} (it "
                             f"holds {listing(list(listed)) or 'one signal'}){told}") from None
        baseline, baseline_fs = base.signal, base.fs_hz
        file_warnings += [f"the baseline: {warning}" for warning in base.warnings]
        if base.fs_origin == RECORDING_RATE:
            notes.append(f"the baseline {baseline_path.name} is read at {base.fs_hz:g} Hz, the rate given "
                         "for the recording; if it was recorded at another, give --baseline-fs HZ")
        if channel.column is not None:
            try:
                tracked_base = _order_tracked(base, baseline_path, base.fs_hz, channel, shaft_hz=rpm / 60.0)
            except ColumnNotFound:
                raise InputError(f"{path}: its baseline {baseline_path} holds no {channel.describe()}; the "
                                 "baseline is order-tracked as the recording is: give one recorded with "
                                 "that channel too") from None
            baseline = tracked_base[0].signal
    try:
        return diagnose_signal(signal, fs, geometry, model, rpm=rpm, source=str(path),
                               baseline=baseline, baseline_fs_hz=baseline_fs, notes=notes,
                               warnings=file_warnings, speed_source=source, speed_range_hz=speed_range)
    except InputError as exc:   # name the file (the signal checks do not know it), and where a
        too_low = isinstance(exc, RateTooLow)   # refused rate came from
        in_ms = (f"; a time in milliseconds would give {rec.fs_hz * 1000:.6g} Hz"
                 if rate_from_time(rec.fs_origin) and rec.fs_hz <= MS_TIME_MAX_HZ else "")
        said = (f" (after resampling to {resample_hz:g} Hz: resample to a higher rate)"
                if too_low and resample_hz is not None else
                f" (fs {rec.fs_hz:.6g} Hz from {rec.fs_origin}: if that is not the recording's rate, "
                f"give {rate_option}{in_ms})" if too_low and rec.fs_origin else "")
        if channel.column is not None and (too_low or "rpm" in str(exc)):    # a refusal the speed made
            said += (f" (the speed, {rpm:.4g} rpm, was read from the {channel.describe()}: check that it "
                     "is the shaft's)")
        raise type(exc)(f"{path}: {exc}{said}") from None


def _read_rated(path: Path, fs_hz: float | None, column: str | int | None, option: str,
                column_option: str = "--column", fallback_fs_hz: float | None = None):
    """The recording of ``path`` at the rate ``fs_hz`` (Hz), else its own (else the rate
    ``ballpass simulate`` wrote in the JSON beside it), else ``fallback_fs_hz``; refused when
    none gives one (give ``option``), or when the ``column`` chosen is the time column (choose
    another with ``column_option``)."""
    rec = read_recording(path, fs_hz=fs_hz, column=column)
    if rec.fs_hz is None:
        written = sidecar_number(sidecar_metadata(path), "fs_hz")
        if written is not None:
            origin = path.with_suffix(".json").name
            rec = dataclasses.replace(rec, fs_hz=float(written), fs_origin=origin,
                                      notes=(*rec.notes, f"fs {written:g} Hz from {origin}"))
        elif fallback_fs_hz is not None:
            rec = dataclasses.replace(rec, fs_hz=float(fallback_fs_hz), fs_origin=RECORDING_RATE)
        elif column is not None and is_time_name(str(rec.column)) and len(rec.channels) > 1:
            others = ", ".join(repr(c) for c in rec.channels if c != rec.column)
            raise InputError(f"{path}: the column chosen, {rec.column!r}, is its time column (the rate is "
                             f"read from it); choose the accelerometer's with {column_option}: {others}")
        else:
            raise InputError(f"{path}: the sampling rate is unknown; give it with {option}")
    return rec


@dataclass(frozen=True)
class _SpeedChannel:
    """Where a varying speed is read: a tacho pulse column, or an analog speed column (rpm)."""

    tacho: str | int | None
    pulses_per_rev: int
    speed: str | int | None

    @property
    def column(self) -> str | int | None:
        return self.tacho if self.tacho is not None else self.speed

    def describe(self) -> str:
        if self.tacho is not None:
            return f"tacho channel {self.tacho!r} at {self.pulses_per_rev} pulse(s)/rev"
        return f"speed channel {self.speed!r}"


def _order_tracked(rec, path: Path, fs_hz: float | None, channel: _SpeedChannel,
                   shaft_hz: float | None = None) -> tuple[TrackedSignal, list[str]]:
    """``rec`` resampled to uniform shaft angle with the file's tacho or speed ``channel``, and
    a note if that channel was sampled at another rate (taken to span the same time)."""
    speed_rec = read_recording(path, fs_hz=fs_hz, column=channel.column)
    if speed_rec.column == rec.column:
        raise InputError(f"{path}: the speed channel and --column name the same signal ({rec.column!r}); "
                         "give --column the accelerometer's channel")
    values = speed_rec.signal
    rate, notes = rec.fs_hz, []
    if values.size != rec.signal.size:     # e.g. Paderborn: speed at 4 kHz beside 64 kHz vibration
        rate = rec.fs_hz * values.size / rec.signal.size
        notes.append(f"the {channel.describe()} holds {values.size} samples, the signal "
                     f"{rec.signal.size}: taken as recorded over the same time, at {rate:g} Hz")
    try:
        if channel.tacho is not None:
            marks, per_rev = pulse_times(values, rate), channel.pulses_per_rev
        else:
            marks, per_rev = speed_marks(values, rate, MAX_RPM), SPEED_MARKS_PER_REV
        return angular_resample(rec.signal, rec.fs_hz, marks, per_rev, shaft_hz=shaft_hz), notes
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
