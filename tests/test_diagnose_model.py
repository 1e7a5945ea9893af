"""The diagnosis model: held-out quality, calibration, determinism, safe storage, verdicts."""

from __future__ import annotations

import collections
import copy
import dataclasses
import json
import math
import pickle
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import skops.io as sio

from ballpass.cli import main
from ballpass.datasets import load_dataset
from ballpass.diagnose.diagnosis import diagnose_signal, windows_of
from ballpass.diagnose.features import EnvelopeEvidence
from ballpass.diagnose.model import HEALTHY_IMPULSIVENESS_QUANTILE
from ballpass.diagnose.model_store import load_default_model, load_model, save_model
from ballpass.diagnose.novelty import NOVEL_SHARE
from ballpass.diagnose.shaft_speed import MIN_SHAFT_LINES, SHAFT_HARMONICS
from ballpass.diagnose.speed_source import speed_drift_warning
from ballpass.diagnose.training import dataset_features, model_feature_columns, train_model
from ballpass.diagnose.verdict import MIN_SIZE_SKILL, UNCERTAIN, LineEvidence
from ballpass.diagnose.verdict_checks import (
    EVIDENCE_DB,
    lines_read_from,
    outer_ball_warning,
    own_line_levels,
    shaft_comb_warning,
    weigh_estimated_shaft,
    weigh_evidence,
    weigh_impulsiveness,
)
from ballpass.errors import InputError
from ballpass.simulate.catalogue import CATALOGUE, bearing_by_name, parse_geometry
from ballpass.simulate.kinematics import fault_frequencies
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

pytestmark = pytest.mark.xdist_group("model")


def _record(fault: str, seed: int, size_mm: float = 1.0, snr_db: float = 20.0, fs=12000.0,
            duration=3.0, rpm=1797.0):
    spec = RecordSpec(
        fault=fault, geometry=bearing_by_name("6205"), shaft_hz=rpm / 60, load_n=500.0,
        defect_length_m=size_mm * 1e-3 if fault != "healthy" else 0.0,
        resonances=(Resonance(3000.0, 0.05),), slip_jitter=0.01, cage_slip=0.01,
        shaft_harmonic_levels=(0.3, 0.1), snr_db=snr_db, seed=seed,
    )
    return synthesize([spec], fs, duration)[0], fs


def test_model_reads_only_gain_free_line_features():
    columns = model_feature_columns()
    assert columns and not any(c.startswith(("time_", "band_")) for c in columns)
    assert all(c.endswith("_db") for c in columns)


def test_held_out_report_is_informative(small_model):
    _, report = small_model
    assert report.accuracy > 0.8
    assert set(report.per_class_accuracy) == {"healthy", "outer", "inner", "ball"}
    assert report.calibration_error < 0.15
    assert report.n_records == 300
    assert report.confusion.to_numpy().sum() == 300
    assert report.size_prior_error_mm > 0
    assert set(report.size_skill) <= {"outer", "inner", "ball"} and report.size_skill
    assert all(-5.0 < v <= 1.0 for v in report.size_skill.values())


def test_a_size_is_stated_only_where_the_size_model_has_skill(small_model):
    model, _ = small_model
    signal, fs = _record("outer", seed=101)
    result = diagnose_signal(signal, fs, bearing_by_name("6205"), model, rpm=1797.0)
    assert result.verdict == "outer"
    assert result.size_skill == pytest.approx(model.size_skill_["outer"])
    assert result.size_informative == (model.size_skill_["outer"] >= MIN_SIZE_SKILL)
    assert result.to_dict()["size_informative"] == result.size_informative
    for skill, phrase in [(MIN_SIZE_SKILL, "size about"), (MIN_SIZE_SKILL - 0.01, "size not determinable")]:
        result.size_skill = skill
        head = result.to_text().splitlines()[0]
        assert phrase in head, head
        lo, hi = result.size_interval_mm
        assert f"{lo:.2f}-{hi:.2f} mm" in head


def test_probability_columns_are_the_types_they_name(small_model, small_training_set):
    """Each column of predict_proba is the probability of the class at its place in classes_:
    the most probable one is, on the records the model learnt from, mostly their own type."""
    model, _ = small_model
    features, labels = dataset_features(small_training_set)
    proba = model.predict_proba(features)
    assert proba.shape == (len(features), 4)
    predicted = np.asarray(model.classes_)[proba.argmax(axis=1)]
    assert np.mean(predicted == labels["fault"].to_numpy()) > 0.8


def test_a_set_too_small_to_hold_conditions_out_is_refused(small_training_set):
    features, labels = dataset_features(small_training_set)
    few = labels.groupby("fault").head(19).index.union(labels.index[labels["fault"] == "healthy"])
    with pytest.raises(InputError, match=r"holds only 19 .* at least 20 .*--n"):
        train_model(features.loc[few], labels.loc[few], fs_hz=9000.0, duration_s=1.0)


def test_training_is_deterministic(small_training_set):
    features, labels = dataset_features(small_training_set)
    subset = labels.index[:160]
    first, _ = train_model(features.loc[subset], labels.loc[subset], fs_hz=9000.0, duration_s=1.0)
    again, _ = train_model(features.loc[subset], labels.loc[subset], fs_hz=9000.0, duration_s=1.0)
    assert np.array_equal(first.predict_proba(features), again.predict_proba(features))


def test_save_load_round_trip(small_model, small_training_set, tmp_path):
    model, _ = small_model
    path = tmp_path / "m.skops"
    save_model(model, path)
    loaded = load_model(path)
    features, _ = dataset_features(small_training_set)
    assert np.array_equal(model.predict_proba(features), loaded.predict_proba(features))
    assert loaded.metadata_["record_duration_s"] == 1.0


def test_pickle_and_foreign_types_are_refused(small_model, tmp_path):
    pkl = tmp_path / "m.pkl"
    pkl.write_bytes(pickle.dumps(small_model[0]))
    with pytest.raises(InputError, match="pickle"):
        load_model(pkl)
    foreign = tmp_path / "foreign.skops"
    sio.dump(collections.Counter(a=1), foreign)
    with pytest.raises(InputError, match="allow-list"):
        load_model(foreign)
    damaged = tmp_path / "damaged.skops"
    damaged.write_bytes(b"not a zip")
    with pytest.raises(InputError):
        load_model(damaged)
    with pytest.raises(InputError, match="not found"):
        load_model(tmp_path / "missing.skops")


def test_clear_faults_are_diagnosed(small_model):
    model, _ = small_model
    geometry = bearing_by_name("6205")
    for fault in ("outer", "inner"):
        signal, fs = _record(fault, seed=101)
        result = diagnose_signal(signal, fs, geometry, model, rpm=1797.0)
        assert result.verdict == fault, result.to_text()
        assert result.size_mm is not None and result.size_interval_mm[0] <= result.size_mm
        # the evidence is read as the call reads it: no other family's lines that the called
        # one does not explain stand higher (else the call would be uncertain)
        assert result.evidence_read_from == fault
        levels = {e.family: e.prominence_db for e in result.evidence}
        own = levels.pop(fault)
        assert all(db is None or db <= own for db in levels.values()), result.to_text()


def test_the_evidence_says_which_harmonics_its_level_counts(small_model):
    """Each family's dB is the mean of its clean harmonics; the text puts the others in
    parentheses."""
    signal, fs = _record("outer", seed=3)
    result = diagnose_signal(signal, fs, bearing_by_name("6205"), small_model[0], rpm=1797.0)
    text = result.to_text()
    for line in result.evidence:
        counted = np.array(line.clean)
        assert len(counted) == len(line.harmonics_db)
        if line.prominence_db is None:      # another family whose every line the call explains
            assert not counted.any() and line.family != result.verdict
            continue
        averaged = counted if counted.any() else np.ones_like(counted)
        assert line.prominence_db == pytest.approx(np.mean(np.array(line.harmonics_db)[averaged]))
        shown = " ".join(f"{h:+.1f}" if c else f"({h:+.1f})"
                         for h, c in zip(line.harmonics_db, counted, strict=True))
        assert f"[{shown}]" in text
    assert ("in parentheses: on a shaft order" in text) == (not all(np.all(e.clean) for e in result.evidence))


def test_healthy_record_is_not_a_confident_fault(small_model):
    model, _ = small_model
    signal, fs = _record("healthy", seed=5)
    result = diagnose_signal(signal, fs, bearing_by_name("6205"), model, rpm=1797.0)
    assert result.verdict in ("healthy", UNCERTAIN), result.to_text()


def _notes_with(model, fault: str, marker: str, **record_options) -> list[str]:
    """The notes holding ``marker`` of a 6205 record of ``fault`` (the model calling that type)."""
    signal, fs = _record(fault, seed=5, **record_options)
    result = diagnose_signal(signal, fs, bearing_by_name("6205"), model, rpm=1797.0)
    assert result.fault_type == fault, result.to_text()
    return [n for n in result.notes if marker in n]


def test_a_healthy_call_from_a_slow_recording_says_what_it_could_not_see(small_model):
    """A sound record at 6 kHz: the 3 kHz resonance sits at Nyquist, and the call says that
    impacts were looked for only below 3000 Hz. A fault call, or the same at 12 kHz, has no note."""
    model, _ = small_model
    marker = "impacts were looked for only"
    (note,) = _notes_with(model, "healthy", marker, fs=6000.0)
    assert "below 3000 Hz" in note and "up to 4500 Hz" in note
    assert _notes_with(model, "healthy", marker, fs=12000.0) == []
    assert _notes_with(model, "outer", marker, fs=6000.0) == []


def test_a_healthy_call_from_a_short_recording_says_what_its_length_costs(small_model):
    """3 s: a weak fault's lines would stand about 5 dB lower than in 10 s; 10 s, 9.95 s (a loss
    that rounds to 0 dB), or a fault call, has no such note."""
    model, _ = small_model
    marker = "can pass for healthy"
    (note,) = _notes_with(model, "healthy", marker, duration=3.0)
    assert note.startswith("a 3 s recording") and "about 5 dB lower than in 10 s" in note
    assert _notes_with(model, "healthy", marker, duration=10.0) == []
    assert _notes_with(model, "healthy", marker, duration=9.95) == []
    assert _notes_with(model, "outer", marker, duration=3.0) == []


def _aperiodic_impacts(n: int, fs: float, rate_hz: float, seed: int, f0_hz: float = 3000.0,
                       damping_ratio: float = 0.05) -> np.ndarray:
    """Impacts at Poisson times (no fault period) ringing a resonance at ``f0_hz``."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(0.01 * fs)) / fs
    ring = np.exp(-damping_ratio * 2 * np.pi * f0_hz * t) * np.sin(2 * np.pi * f0_hz * t)
    times = rng.uniform(0, n / fs, rng.poisson(rate_hz * n / fs))
    x = np.zeros(n)
    np.add.at(x, (times * fs).astype(int), rng.exponential(1.0, len(times)))
    return np.convolve(x, ring)[:n]


def test_impacts_without_fault_lines_are_not_called_healthy(small_model):
    model, _ = small_model
    geometry, fs = bearing_by_name("6205"), 12000.0
    spec = RecordSpec(fault="healthy", geometry=geometry, shaft_hz=1797.0 / 60, load_n=500.0,
                      model="impulse", resonances=(Resonance(3000.0, 0.05),),
                      shaft_harmonic_levels=(0.3, 0.1), snr_db=5.0, seed=5)
    signal = synthesize([spec], fs, 3.0)[0]
    assert diagnose_signal(signal, fs, geometry, model, rpm=1797.0).verdict == "healthy"
    impacts = _aperiodic_impacts(len(signal), fs, rate_hz=60.0, seed=1)
    knocking = signal + 3.0 * impacts * signal.std() / impacts.std()
    result = diagnose_signal(knocking, fs, geometry, model, rpm=1797.0)
    assert result.verdict == UNCERTAIN, result.to_text()
    assert max(e.prominence_db for e in result.evidence) < 13.0
    if result.fault_type == "healthy":    # the model saw no fault: the impulsiveness gate spoke
        assert any("impacts" in r for r in result.reasons), result.reasons


def test_isolated_spikes_do_not_make_a_healthy_record_uncertain(small_model):
    # at 5 dB SNR the healthy bearing's varying-compliance line at BPFO stays in the noise
    model, _ = small_model
    geometry, fs = bearing_by_name("6205"), 12000.0
    specs = [RecordSpec(fault="healthy", geometry=geometry, shaft_hz=1797.0 / 60, load_n=500.0,
                        model="impulse", resonances=(Resonance(3000.0, 0.05),),
                        shaft_harmonic_levels=(0.3, 0.1), snr_db=5.0, seed=5,
                        spike_rate_hz=rate, spike_level=30.0) for rate in (0.0, 2.0)]
    clean, spiky = synthesize(specs, fs, 3.0)
    assert np.abs(spiky).max() > 5 * np.abs(clean).max()
    for signal in (clean, spiky):
        result = diagnose_signal(signal, fs, geometry, model, rpm=1797.0)
        assert result.verdict == "healthy", result.to_text()


def test_healthy_impulsiveness_threshold_is_below_typical_faults(small_model, small_training_set):
    model, _ = small_model
    features, labels = dataset_features(small_training_set)
    faulty = features["demod_peak_sk"][labels["fault"] != "healthy"]
    healthy = features["demod_peak_sk"][labels["fault"] == "healthy"]
    assert healthy.max() >= model.healthy_peak_sk_ > healthy.median()
    assert model.healthy_peak_sk_ < faulty.median()


def test_knocking_sound_machines_do_not_set_the_healthy_impulsiveness(small_training_set):
    # A training set may hold sound machines with a knocking part (rub_level > 0): they are
    # healthy bearings, but their impacts must not raise what a sound machine may show.
    features, labels = dataset_features(small_training_set)
    healthy = (labels["fault"] == "healthy").to_numpy()
    peak_sk = features["demod_peak_sk"].to_numpy()
    impulsive = healthy & (peak_sk > np.median(peak_sk[healthy]))
    labels = labels.assign(rub_level=np.where(impulsive, 1.0, 0.0))
    model, _ = train_model(features, labels, fs_hz=9000.0, duration_s=1.0)
    quiet = peak_sk[healthy & ~impulsive]
    assert model.healthy_peak_sk_ == pytest.approx(np.quantile(quiet, HEALTHY_IMPULSIVENESS_QUANTILE))
    assert model.healthy_peak_sk_ < np.quantile(peak_sk[healthy], HEALTHY_IMPULSIVENESS_QUANTILE)


def test_gain_does_not_change_the_diagnosis(small_model):
    model, _ = small_model
    signal, fs = _record("inner", seed=7)
    a = diagnose_signal(signal, fs, bearing_by_name("6205"), model, rpm=1797.0)
    b = diagnose_signal(signal * 1e3, fs, bearing_by_name("6205"), model, rpm=1797.0)
    assert a.verdict == b.verdict
    assert a.probability == pytest.approx(b.probability, abs=1e-6)


@pytest.mark.parametrize("fault", ["healthy", "inner"])
def test_a_clipped_recording_calls_no_sound_machine_and_no_outer_race_fault(fault):
    """Clipped at half its peak, a sound bearing's ball-pass vibration becomes bursts at BPFO and
    reads as an outer-race fault; an inner-race fault's lines are no clipping's and stay called."""
    signal, fs = _record(fault, seed=1, duration=4.0)
    limit = 0.5 * np.abs(signal).max()
    result = diagnose_signal(np.clip(signal, -limit, limit), fs, bearing_by_name("6205"),
                             load_default_model(), rpm=1797.0)
    assert result.verdict == {"healthy": "uncertain", "inner": "inner"}[fault]
    if fault == "healthy":
        assert result.fault_type == "outer" and any("recording is clipped" in r for r in result.reasons)


def test_a_clipped_baseline_is_warned_of(small_model):
    model, _ = small_model
    signal, fs = _record("healthy", seed=23, duration=4.0)
    limit = 0.5 * np.abs(signal).max()
    result = diagnose_signal(signal, fs, bearing_by_name("6205"), model, rpm=1797.0,
                             baseline=np.clip(signal, -limit, limit))
    assert any(w.startswith("the baseline: the signal looks clipped") for w in result.warnings)
    assert not any("clipped" in w for w in diagnose_signal(signal, fs, bearing_by_name("6205"), model,
                                                           rpm=1797.0, baseline=signal).warnings)


def test_baseline_demotes_unchanged_lines(small_model):
    model, _ = small_model
    geometry = bearing_by_name("6205")
    signal, fs = _record("outer", seed=21, duration=4.0)
    same_machine, _ = _record("outer", seed=22, duration=4.0)
    result = diagnose_signal(signal, fs, geometry, model, rpm=1797.0, baseline=same_machine)
    assert result.verdict == UNCERTAIN
    assert result.baseline["change_db"]["outer"] < 3.0
    healthy_before, _ = _record("healthy", seed=23, duration=4.0)
    grown = diagnose_signal(signal, fs, geometry, model, rpm=1797.0, baseline=healthy_before)
    assert grown.verdict == "outer"
    assert grown.baseline["change_db"]["outer"] > 10.0
    assert grown.baseline["novelty"] >= NOVEL_SHARE
    assert grown.baseline["novelty"] > result.baseline["novelty"]
    assert not any("may not be of the machine" in w for w in grown.warnings)
    reversed_ = diagnose_signal(healthy_before, fs, geometry, model, rpm=1797.0, baseline=signal)
    assert any(w.startswith("the baseline's outer lines stood") and "may not be of the machine in good "
               "condition" in w for w in reversed_.warnings), reversed_.warnings


def test_a_baseline_too_short_to_measure_the_features_change_keeps_the_call_on_its_lines(small_model):
    """A one-second baseline gives one window: the features' change cannot be told from their
    scatter, so it is not measured and does not demote a fault whose lines grew; lines already
    as strong in it still do."""
    model, _ = small_model
    geometry = bearing_by_name("6205")
    signal, fs = _record("outer", seed=21, duration=4.0)
    healthy_before, _ = _record("healthy", seed=23, duration=1.0)
    grown = diagnose_signal(signal, fs, geometry, model, rpm=1797.0, baseline=healthy_before)
    assert grown.verdict == "outer", grown.to_text()
    assert grown.baseline["novelty"] is None and grown.baseline["change_db"]["outer"] > 10.0
    assert re.search(r"\| since baseline dB: outer \+\d+\.\d, inner [-+]\d+\.\d, ball [-+]\d+\.\d; "
                     r"features' change not measured$", grown.to_line()), grown.to_line()
    assert re.search(r"the features' change is not measured: the recording holds \d+ and the baseline 1 ",
                     grown.baseline["summary"]), grown.baseline["summary"]
    same_machine, _ = _record("outer", seed=22, duration=1.0)
    unchanged = diagnose_signal(signal, fs, geometry, model, rpm=1797.0, baseline=same_machine)
    assert unchanged.verdict == UNCERTAIN and unchanged.baseline["change_db"]["outer"] < 3.0


def test_a_healthy_machine_like_its_baseline_stays_healthy(small_model):
    model, _ = small_model
    geometry, fs = bearing_by_name("6205"), 12000.0
    specs = [RecordSpec(fault="healthy", geometry=geometry, shaft_hz=1797.0 / 60, load_n=500.0,
                        resonances=(Resonance(3000.0, 0.05),), am_noise_level=0.3,
                        shaft_harmonic_levels=(0.3, 0.1), snr_db=5.0, seed=seed)
             for seed in (31, 32)]
    now, before = synthesize(specs, fs, 5.0)
    result = diagnose_signal(now, fs, geometry, model, rpm=1797.0, baseline=before)
    assert result.baseline["novelty"] < NOVEL_SHARE
    assert result.verdict == "healthy", result.to_text()


def test_windows_cover_the_record():
    x = np.arange(10_000.0)
    w = windows_of(x, 1000.0, 2.0)
    assert w.shape == (9, 2000)
    assert w[0, 0] == 0 and w[-1, -1] == 9999
    assert windows_of(x[:1500], 1000.0, 2.0).shape == (1, 1500)


def test_a_given_speed_off_the_shaft_lines_is_corrected_within_5_percent_else_doubted(small_model):
    """Clear shaft lines at 1797 rpm: a speed given 2.6 % off is replaced by theirs (named as
    read from them) and the fault is found; one 8 % off is beyond what the fault-line search
    allows, so the call is doubted and the lines' speed named, and so is one 20 % off (a 60 Hz
    nameplate on a 50 Hz supply); 30 % off, beyond the range searched, the speed is used as
    given."""
    model = small_model[0]
    geometry, fs = bearing_by_name("6205"), 12000.0
    spec = RecordSpec(fault="outer", geometry=geometry, shaft_hz=1797.0 / 60, load_n=500.0,
                      defect_length_m=1e-3, resonances=(Resonance(3000.0, 0.05),),
                      shaft_harmonic_levels=(0.3, 0.2, 0.1, 0.1, 0.1), snr_db=20.0, seed=8)
    signal = synthesize([spec], fs, 3.0)[0]
    exact = diagnose_signal(signal, fs, geometry, model, rpm=1797.0)
    assert exact.shaft_source == "given" and exact.shaft_hz == 1797.0 / 60
    nameplate = diagnose_signal(signal, fs, geometry, model, rpm=1750.0)
    assert nameplate.shaft_hz == pytest.approx(1797.0 / 60, rel=2e-3), nameplate.shaft_source
    assert nameplate.shaft_source.startswith("read from its shaft harmonics, +2.")
    assert nameplate.verdict == exact.verdict == "outer"
    off = diagnose_signal(signal, fs, geometry, model, rpm=1660.0)
    assert off.verdict == "uncertain" and off.shaft_hz == 1660.0 / 60
    assert any(re.search(r"sit at 179[67] rpm, \+8\.[23]% from the 1660 rpm given.*give --rpm 179[67]", r)
               for r in off.reasons), off.reasons
    nameplate_60_hz = diagnose_signal(signal, fs, geometry, model, rpm=1497.0)
    assert nameplate_60_hz.verdict == "uncertain"
    assert any("sit at 179" in r and "from the 1497 rpm given" in r for r in nameplate_60_hz.reasons)
    beyond = diagnose_signal(signal, fs, geometry, model, rpm=1380.0)
    assert beyond.shaft_hz == 1380.0 / 60 and not any("sit at" in r for r in beyond.reasons)


@pytest.mark.parametrize("fluctuation, changed", [(0.0, False), (0.004, False), (0.03, True)])
def test_a_speed_that_changes_during_the_recording_is_order_tracked(fluctuation, changed, small_model):
    """A slow swing of the shaft speed (period 20 s) over 10 s: its thirds run up to 1.4 % apart
    at 3 % amplitude, 0.2 % at 0.4 %. The changing one is order-tracked on a shaft line (so not
    warned of), though the drift warning, which a diagnosis gives when no shaft line can be
    tracked on, sees it."""
    geometry = bearing_by_name("6205")
    spec = RecordSpec(fault="outer", geometry=geometry, shaft_hz=29.95, load_n=500.0,
                      defect_length_m=1e-3, resonances=(Resonance(3000.0, 0.05),), snr_db=20.0,
                      shaft_harmonic_levels=(0.3, 0.2, 0.1, 0.1, 0.1), speed_fluctuation=fluctuation,
                      speed_fluctuation_hz=0.05, seed=8)
    signal = synthesize([spec], 12000.0, 10.0)[0]
    result = diagnose_signal(signal, 12000.0, geometry, small_model[0], rpm=1797.0)
    assert not any("shaft speed changes" in w for w in result.warnings), result.warnings
    assert ("order-tracked" in result.shaft_source) == changed, result.shaft_source
    assert any("shaft angle was read" in n for n in result.notes) == changed, result.notes
    assert (speed_drift_warning(signal, 12000.0, 29.95) is not None) == changed
    if changed:     # the speed read off the smeared comb is tracked as well, to the same mean
        auto = diagnose_signal(signal, 12000.0, geometry, small_model[0], rpm="auto")
        assert "order-tracked" in auto.shaft_source and "estimated from the signal" in auto.shaft_source
        assert auto.shaft_hz == pytest.approx(result.shaft_hz, rel=1e-3)
    assert speed_drift_warning(signal[:24000], 12000.0, 29.95) is None    # 2 s: parts too short


def test_missing_speed_is_refused(small_model):
    signal, fs = _record("healthy", seed=1, duration=1.0)
    with pytest.raises(InputError, match="--rpm"):
        diagnose_signal(signal, fs, bearing_by_name("6205"), small_model[0], rpm=None)
    with pytest.raises(InputError, match="plausible"):
        diagnose_signal(signal, fs, bearing_by_name("6205"), small_model[0], rpm=math.inf)


def test_labels_of_the_small_set_cover_every_class(small_training_set):
    _, labels = load_dataset(small_training_set)
    assert set(labels["fault"]) == {"healthy", "outer", "inner", "ball"}


def _evidence_on(found_orders: dict[str, float], harmonics_db: dict[str, list[float]], comb_db: float = 10.0,
                 shaft_hz=35.0, sidebands_db: dict[str, list[float]] | None = None,
                 orders_db: dict[int, float] | None = None):
    """Hand-made envelope evidence: each family's comb found at ``found_orders`` (shaft orders),
    its harmonics read at ``harmonics_db`` (their sidebands at ``sidebands_db``, default 0), and
    every shaft order standing ``comb_db`` (those of ``orders_db`` as it says)."""
    families = {"outer": "bpfo", "inner": "bpfi", "ball": "two_bsf"}
    freqs = np.arange(0.0, 1500.0, 0.25)
    ses = np.ones_like(freqs)
    levels = {order: comb_db for order in range(1, 40)} | (orders_db or {})
    for order, db in levels.items():
        ses[round(order * shaft_hz / 0.25)] = 10 ** (db / 20)
    ev = EnvelopeEvidence(
        shaft_hz=shaft_hz,
        fault_hz={**{families[f]: o * shaft_hz for f, o in found_orders.items()}, "ftf": 0.4 * shaft_hz},
        found_hz={families[f]: o * shaft_hz for f, o in found_orders.items()},
        prominence_db={}, clean_prominence_db={}, dominance_db={},
        harmonics_db={families[f]: np.array(db) for f, db in harmonics_db.items()},
        clean_mask={families[f]: np.ones(len(db), bool) for f, db in harmonics_db.items()},
        sidebands_db={families[f]: np.array((sidebands_db or {}).get(f, np.zeros(len(db))), dtype=float)
                      for f, db in harmonics_db.items()},
        band=None, freqs_hz=freqs, ses=ses, background=np.ones_like(freqs), analysis_fs_hz=9000.0)
    lines = [LineEvidence(f, found_orders[f] * shaft_hz, tuple(db), float(np.mean(db)))
             for f, db in harmonics_db.items()]
    return lines, ev


ON_SHAFT_ORDERS = {"outer": 3.0, "inner": 4.92, "ball": 4.0}
LINES_DB = {"outer": [32, 28, 26, 23, 18], "inner": [24, 22, 18, 14, 11], "ball": [35, 34, 33, 30, 30]}


def test_a_fault_call_stands_against_lines_its_own_sidebands_explain():
    """An outer comb on shaft orders (slip) above a weak shaft comb: the 2 x BSF comb at BPFO + 1
    order is its sideband series, the BPFI comb sits on shaft orders; neither contradicts."""
    lines, ev = _evidence_on(ON_SHAFT_ORDERS, LINES_DB, comb_db=10.0)
    assert weigh_evidence("outer", lines, ev) == ("outer", None)


def test_a_fault_call_on_shaft_orders_no_higher_than_the_shaft_comb_is_uncertain():
    lines, ev = _evidence_on(ON_SHAFT_ORDERS, LINES_DB, comb_db=30.0)
    verdict, reason = weigh_evidence("outer", lines, ev)
    assert verdict == UNCERTAIN
    assert "no higher than the shaft harmonics beside them (25.4 vs 30.0 dB)" in reason


def test_an_inner_call_on_shaft_orders_is_weighed_against_the_orders_beyond_its_sidebands():
    """BPFI on 5 orders (slip): a narrow load zone puts +-1 order sidebands beside every line, up
    to as strong as the line. They are the fault's own; the shaft orders beyond them decide."""
    found = {"outer": 3.3, "inner": 5.0, "ball": 4.4}
    carriers = [30, 28, 26, 24, 22]
    levels = {"outer": [5] * 5, "inner": carriers, "ball": [5] * 5}
    sidebands = {n: float(db) for k, db in enumerate(carriers, 1) for n in (5 * k - 1, 5 * k + 1)}
    lines, ev = _evidence_on(found, levels, comb_db=10.0, orders_db=sidebands)
    assert weigh_evidence("inner", lines, ev) == ("inner", None)
    beyond = {n: 27.0 for k in range(1, 6) for n in (5 * k - 2, 5 * k + 2)}
    lines, ev = _evidence_on(found, levels, comb_db=10.0, orders_db=sidebands | beyond)
    verdict, reason = weigh_evidence("inner", lines, ev)
    assert verdict == UNCERTAIN and "(26.0 vs 27.0 dB)" in reason


def test_a_call_on_shaft_orders_barely_above_the_comb_warns_of_a_knock():
    """Inner lines on shaft orders only 2 dB over the orders beyond their sidebands: the call
    stands, and the warning says that a part knocking once a turn would give the same lines."""
    found = {"outer": 3.3, "inner": 5.0, "ball": 4.4}
    carriers = [30, 28, 26, 24, 22]
    levels = {"outer": [5] * 5, "inner": carriers, "ball": [5] * 5}
    sidebands = {n: float(db) for k, db in enumerate(carriers, 1) for n in (5 * k - 1, 5 * k + 1)}
    warnings = {}
    for beyond_db in (24.0, 10.0):
        beyond = {n: beyond_db for k in range(1, 6) for n in (5 * k - 2, 5 * k + 2)}
        lines, ev = _evidence_on(found, levels, comb_db=10.0, orders_db=sidebands | beyond)
        assert weigh_evidence("inner", lines, ev) == ("inner", None)
        warnings[beyond_db] = shaft_comb_warning("inner", ev)
        assert shaft_comb_warning("healthy", ev) is None
    assert "only 2.0 dB over the shaft harmonics beside them" in warnings[24.0]
    assert "knocking once a turn" in warnings[24.0]
    assert warnings[10.0] is None
    off_orders = {"outer": 3.3, "inner": 5.4, "ball": 4.4}          # a clean inner line: no comb to doubt
    assert shaft_comb_warning("inner", _evidence_on(off_orders, levels, comb_db=30.0)[1]) is None


def test_a_sound_call_at_a_read_speed_is_uncertain_when_enough_shaft_orders_stand_in_the_envelope():
    """A "healthy" call at a speed read from the signal is doubted once MIN_SHAFT_LINES of the first
    SHAFT_HARMONICS shaft orders stand EVIDENCE_DB out of the envelope (the comb read may be a
    fault's); one fewer standing leaves it healthy. A fault call is not weighed here."""
    found = {"outer": 3.3, "inner": 5.4, "ball": 4.4}
    levels = {"outer": [5] * 5, "inner": [5] * 5, "ball": [5] * 5}
    orders = list(range(1, SHAFT_HARMONICS + 1))
    standing = orders[:1] + orders[2:]                              # all but the 2nd order
    assert len(standing) == MIN_SHAFT_LINES
    for n_standing, expected in ((MIN_SHAFT_LINES, UNCERTAIN), (MIN_SHAFT_LINES - 1, "healthy")):
        tall = {n: EVIDENCE_DB + 1.0 for n in standing[:n_standing]}
        _, ev = _evidence_on(found, levels, comb_db=0.0, orders_db=tall)
        verdict, reason = weigh_estimated_shaft("healthy", ev)
        assert verdict == expected
        if expected == UNCERTAIN:
            assert reason.startswith(f"the envelope repeats at the shaft rate read from the signal "
                                     f"({ev.shaft_hz * 60:.0f} rpm: {n_standing} of its first "
                                     f"{SHAFT_HARMONICS} orders stand {EVIDENCE_DB:.0f} dB out)")
        else:
            assert reason is None
        assert weigh_estimated_shaft("outer", ev) == ("outer", None)


def test_a_fault_call_reads_the_evidence_as_it_weighs_it(small_model):
    """The report shows the levels the checks compare: the 2 x BSF comb at BPFO + 1 order is the
    outer lines' sideband series, so no ball level counts against the outer call; the outer
    lines all sit on shaft orders and count all."""
    _, ev = _evidence_on(ON_SHAFT_ORDERS, LINES_DB, comb_db=10.0)
    read = {line.family: line for line in lines_read_from("outer", ev)}
    assert read["outer"].prominence_db == pytest.approx(np.mean(LINES_DB["outer"]))
    assert not any(read["outer"].clean)
    assert read["ball"].prominence_db is None and not any(read["ball"].clean)
    assert own_line_levels("outer", ev)["ball"] is None
    signal, fs = _record("outer", seed=3)
    result = diagnose_signal(signal, fs, bearing_by_name("6205"), small_model[0], rpm=1797.0)
    shown = dataclasses.replace(result, evidence=list(read.values()), evidence_read_from="outer")
    assert "ball none" in shown.to_line()
    text = shown.to_text()
    assert "Hz:     none  [" in text and "on the outer lines or shaft sidebands" in text
    assert json.loads(json.dumps(shown.to_dict()))["evidence"][2]["prominence_db"] is None


def test_a_fault_call_is_uncertain_when_another_family_stands_higher_unexplained():
    lines, ev = _evidence_on({**ON_SHAFT_ORDERS, "ball": 4.4}, {**LINES_DB, "ball": [40, 38, 6, 5, 4]})
    verdict, reason = weigh_evidence("outer", lines, ev)
    assert verdict == UNCERTAIN and "ball lines that the outer lines" in reason
    assert "27.7 vs 25.4" in reason                   # 2 x BSF harmonics k = 1, 2, 4 are clear
    weak, ev = _evidence_on({"outer": 3.3, "inner": 4.92, "ball": 4.4},
                            {"outer": [9, 8, 7, 6, 5], "inner": [5] * 5, "ball": [5] * 5})
    verdict, reason = weigh_evidence("outer", weak, ev)
    assert verdict == UNCERTAIN and "outer lines stand only 7.3 dB" in reason   # k = 1, 2, 5 clear


def test_a_ball_call_counts_the_cage_sidebands_of_its_lines():
    """A ball defect is carried round by the cage: its 2 x BSF lines may hold less than their
    FTF sidebands. Off the shaft orders, weak carriers with strong sidebands back the call."""
    found = {"outer": 3.3, "inner": 5.6, "ball": 4.45}
    carriers = {"outer": [4, 3, 5, 4, 3], "inner": [5, 4, 3, 4, 5], "ball": [9, 8, 10, 9, 8]}
    lines, ev = _evidence_on(found, carriers, comb_db=0.0, sidebands_db={"ball": [20, 18, 17, 16, 15]})
    assert weigh_evidence("ball", lines, ev) == ("ball", None)
    lines, ev = _evidence_on(found, carriers, comb_db=0.0, sidebands_db={"ball": [6, 5, 6, 5, 4]})
    verdict, reason = weigh_evidence("ball", lines, ev)
    assert verdict == UNCERTAIN and "ball lines stand only" in reason
    # the sidebands count for a ball call only: an outer call is not backed by them
    lines, ev = _evidence_on(found, {**carriers, "outer": [9, 8, 10, 9, 8]}, comb_db=0.0,
                             sidebands_db={"outer": [20, 18, 17, 16, 15]})
    assert weigh_evidence("outer", lines, ev)[0] == UNCERTAIN


def test_the_evidence_reports_the_modulation_sidebands(small_model):
    """An inner-race defect turns through the load zone once a turn: its lines carry 1x
    sidebands as strong as themselves under a radial load. The outer race stands still, so
    an outer-race fault's lines carry none. The report shows both, the JSON too."""
    sidebands = {}
    for fault in ("inner", "outer"):
        signal, fs = _record(fault, seed=101)
        result = diagnose_signal(signal, fs, bearing_by_name("6205"), small_model[0], rpm=1797.0)
        line = next(e for e in result.evidence if e.family == fault)
        sidebands[fault] = line.sidebands_db
        assert line.modulation == "1x"
        assert f"1x sidebands {line.sidebands_db:+5.1f} dB" in result.to_text()
        ball = json.loads(json.dumps(result.to_dict()))["evidence"][2]
        assert ball["family"] == "ball" and ball["sidebands_db"] is not None
        assert "FTF sidebands" in result.to_text()
    assert sidebands["inner"] >= EVIDENCE_DB > sidebands["outer"]


def test_the_training_report_states_what_diagnose_will_do(small_model):
    """The confident share is at the probability diagnose needs; a missing class, no confident
    call or no size model are said in words, not as nan."""
    from dataclasses import replace

    from ballpass.diagnose.model import MIN_CONFIDENCE
    from ballpass.diagnose.training import format_report

    _, report = small_model
    text = format_report(report)
    assert f"confident calls (p >= {max(report.uncertain_below, MIN_CONFIDENCE):.2f}, as diagnose" in text
    assert "warning" not in text and "nan" not in text
    bare = replace(report, per_class_accuracy={k: v for k, v in report.per_class_accuracy.items()
                                               if k != "healthy"},
                   confident_share=0.0, confident_accuracy=float("nan"), size_skill={})
    text = format_report(bare)
    assert "warning: the set holds no healthy records" in text
    assert "of records, none right" in text and "no fault type has the 20 sized records" in text
    assert "nan" not in text


def test_a_step_or_dropout_is_left_out_and_the_rest_diagnosed(small_model):
    """A level step of 1000 times the rms (a cable jolt) is one impulse whose flat spectrum would
    bury every line; a 1.5 s dropout leaves windows of nothing. Both are left out, said in
    seconds, and the fault on both sides of them is found with its lines."""
    model, _ = small_model
    geometry = bearing_by_name("6205")
    signal, fs = _record("outer", seed=21, duration=6.0)
    clean = diagnose_signal(signal, fs, geometry, model, rpm=1797.0)
    stepped = signal.copy()
    stepped[round(2.0 * fs):] += 1000 * np.std(signal)
    dropped = signal.copy()
    dropped[round(3.5 * fs):round(5.0 * fs)] = 0.0
    for spoiled, what in [(stepped, "a burst"), (dropped, "dead, silent")]:
        result = diagnose_signal(spoiled, fs, geometry, model, rpm=1797.0)
        assert result.verdict == clean.verdict == "outer", result.to_text()
        assert any(what in w and "left out of the analysis" in w for w in result.warnings)
        outer = next(e for e in result.evidence if e.family == "outer")
        assert outer.prominence_db > 10.0
        starts = [w["start_s"] for w in result.windows]
        assert starts[0] < 1.0 and starts[-1] > 4.0           # windows on both sides are read


def test_white_noise_with_shaft_lines_is_a_turning_machine_not_a_dead_sensor(small_model):
    """A spectrum flat but for the shaft's 1x-3x (a sound machine under a noisy sensor) shows a
    machine turning: it is diagnosed, with a warning that no resonance shows; without the
    lines (a sensor hearing only its own noise), or with mains hum for them at a 2-pole motor's
    3000 rpm, the call is uncertain."""
    model, _ = small_model
    fs, shaft_hz = 25600.0, 1797.0 / 60.0
    rng = np.random.default_rng(1)
    t = np.arange(round(10 * fs)) / fs
    noise = rng.standard_normal(t.size)
    lines = sum(0.3 / k * np.sin(2 * np.pi * k * shaft_hz * t + k) for k in (1, 2, 3))
    turning = diagnose_signal(noise + lines, fs, bearing_by_name("6205"), model, rpm=1797.0)
    dead = diagnose_signal(noise, fs, bearing_by_name("6205"), model, rpm=1797.0)
    assert any("flat like white noise" in w and "but for its shaft lines" in w for w in turning.warnings)
    assert not any("white-noise spectrum" in r for r in turning.reasons)
    assert dead.verdict == UNCERTAIN and any("white-noise spectrum" in r for r in dead.reasons)
    hum = sum(level * np.sin(2 * np.pi * 50.0 * k * t)
              for k, level in ((1, 0.3), (2, 0.05), (3, 0.15), (5, 0.08)))
    humming = diagnose_signal(noise + hum, fs, bearing_by_name("6205"), model, rpm=3000.0)
    assert humming.verdict == UNCERTAIN and any("white-noise spectrum" in r for r in humming.reasons)


def test_a_spike_in_a_short_recording_is_left_out_when_the_speed_is_estimated_too(small_model):
    """A 4 s recording holds too few blocks of the slowest shaft ``--rpm auto`` searches (5 Hz) to
    find a burst in, so a spike 10000 times the rms was kept, flattened the spectrum ("white
    noise") and the lines; it is looked for again in turns of the speed estimated, left out as
    with the speed given, and the speed estimated again without it."""
    model, _ = small_model
    geometry = bearing_by_name("6205")
    signal, fs = _record("outer", seed=21, duration=4.0)
    signal[round(1.6 * fs)] = 1e4 * np.std(signal)
    given = diagnose_signal(signal, fs, geometry, model, rpm=1797.0)
    auto = diagnose_signal(signal, fs, geometry, model, rpm="auto")
    for result in (given, auto):
        assert any("a burst" in w and "left out of the analysis" in w for w in result.warnings)
        assert not any("white noise" in w for w in result.warnings)
        assert next(e for e in result.evidence if e.family == "outer").prominence_db > 10.0
    assert auto.shaft_hz == pytest.approx(1797.0 / 60.0, rel=0.01)


def test_a_loud_part_left_out_leaves_no_sound_machine(small_model):
    """Half a second of a fault 25 dB louder than the sound machine around it is left out as a
    burst, but it may be the fault itself: the rest cannot call the machine healthy."""
    model, _ = small_model
    geometry = bearing_by_name("6205")
    sound, fs = _record("healthy", seed=23, duration=8.0)
    loud, _ = _record("outer", seed=21, duration=0.5)
    sound[round(4.0 * fs):round(4.5 * fs)] = loud * 10 ** (25 / 20) * np.std(sound) / np.std(loud)
    result = diagnose_signal(sound, fs, geometry, model, rpm=1797.0)
    assert result.verdict == UNCERTAIN, result.to_text()
    assert any("may be the fault itself" in r for r in result.reasons)


def test_a_fault_in_the_last_quarter_of_a_long_recording_is_not_called_healthy(small_model):
    """45 s sound, then 15 s of an outer-race fault: three windows in four call it healthy, but
    they do so in one run and the fault in another, so the recording is no sound machine; the
    reason names both parts in seconds, and the evidence says which part it was read from."""
    model, _ = small_model
    geometry = bearing_by_name("6205")
    sound, fs = _record("healthy", seed=23, duration=45.0)
    faulty, _ = _record("outer", seed=21, duration=15.0)
    joined = diagnose_signal(np.concatenate([sound, faulty]), fs, geometry, model, rpm=1797.0)
    assert joined.verdict == UNCERTAIN and joined.fault_type == "healthy", joined.to_text()
    assert any("mostly healthy" in r and "mostly outer" in r for r in joined.reasons), joined.reasons
    assert any("evidence is read from 0-" in n and "of the 60 s recording" in n for n in joined.notes)
    types = [w["type"] for w in joined.windows]
    assert types[0] == "healthy" and types[-1] == "outer" and joined.windows[-1]["start_s"] > 45.0
    assert [w["start_s"] for w in joined.windows] == sorted(w["start_s"] for w in joined.windows)
    alone = diagnose_signal(sound, fs, geometry, model, rpm=1797.0)
    assert alone.verdict == "healthy" and not any("calls change" in w for w in alone.warnings)


def test_a_baseline_at_another_speed_is_warned_of(small_model):
    """A baseline whose shaft lines run at 1200 rpm, against a recording at 1797 rpm: its lines
    were read at a speed it did not run at, which the report says; one at the same speed is not
    warned of."""
    model, _ = small_model
    geometry, fs = bearing_by_name("6205"), 12000.0

    def sound(rpm: float, seed: int) -> np.ndarray:
        spec = RecordSpec(fault="healthy", geometry=geometry, shaft_hz=rpm / 60, load_n=500.0,
                          resonances=(Resonance(3000.0, 0.05),),
                          shaft_harmonic_levels=(0.3, 0.2, 0.1, 0.1, 0.1), snr_db=20.0, seed=seed)
        return synthesize([spec], fs, 6.0)[0]

    now = sound(1797.0, 41)
    slower = diagnose_signal(now, fs, geometry, model, rpm=1797.0, baseline=sound(1200.0, 42))
    assert any("baseline's shaft harmonics sit at 1200 rpm" in w and "not at the recording's 1797 rpm" in w
               for w in slower.warnings), slower.warnings
    same = diagnose_signal(now, fs, geometry, model, rpm=1797.0, baseline=sound(1797.0, 43))
    assert not any("baseline's shaft harmonics" in w for w in same.warnings), same.warnings


def test_an_outer_or_ball_call_says_when_the_two_families_share_their_lines():
    """A full complement of large balls (10 x 19.2 mm on a 69.5 mm pitch) puts BPFO 8.4 % from
    2xBSF, inside the 5 % either side each is searched: an outer-race or ball call says the
    envelope cannot tell them apart; no catalogue bearing does, nor a healthy or inner call."""
    def evidence(geometry):
        return dataclasses.make_dataclass("Ev", ["fault_hz"])(fault_frequencies(geometry, 8.0))

    full = evidence(parse_geometry("balls=10,d=19.192,D=69.490,angle=7.88"))
    for fault in ("outer", "ball"):
        assert "BPFO lies only 8.4% from 2xBSF" in outer_ball_warning(fault, full)
    assert outer_ball_warning("healthy", full) is None and outer_ball_warning("inner", full) is None
    assert all(outer_ball_warning(fault, evidence(g)) is None for g in CATALOGUE.values()
               for fault in ("outer", "ball"))


def _random_impulses(n: int, fs: float, rate_hz: float, amplitude: float, seed: int) -> np.ndarray:
    """``n`` samples (at ``fs`` Hz) of zeros but for one-sample impulses of +-``amplitude`` at
    ``rate_hz`` random times: electrical spikes, or the strikes of knocks."""
    rng = np.random.default_rng(seed)
    at = rng.choice(n, round(rate_hz * n / fs), replace=False)
    impulses = np.zeros(n)
    impulses[at] = amplitude * rng.choice([-1.0, 1.0], len(at))
    return impulses


def test_spikes_that_would_bury_a_faults_lines_are_left_out(tmp_path):
    """Five one-sample spikes a second at 50 x the rms raise the envelope's background under every
    line of a weak inner-race fault (realistic, 10 dB under the noise): read with them, the shipped
    model, whose impulsiveness trims them, called it HEALTHY (p 0.98). Left out, the fault is
    diagnosed as without them, and a warning names them."""
    path = tmp_path / "inner.npy"
    assert main(["simulate", "--bearing", "6205", "--rpm", "1797", "--fault", "inner", "--size", "0.3",
                 "--realistic", "--model", "impulse", "--snr", "-10", "--fs", "12000", "--duration", "4",
                 "--seed", "2", "--out", str(path)]) == 0
    signal, fs, geometry, model = np.load(path), 12000.0, bearing_by_name("6205"), load_default_model()
    clean = diagnose_signal(signal, fs, geometry, model, rpm=1797.0)
    assert clean.verdict == "inner" and not any("spike" in w for w in clean.warnings)
    spiky = signal + _random_impulses(len(signal), fs, 5.0, 50.0 * signal.std(), seed=1)
    result = diagnose_signal(spiky, fs, geometry, model, rpm=1797.0)
    assert result.verdict == "inner", result.to_text()
    assert any("20 isolated spike sample(s)" in w and "left out" in w for w in result.warnings), \
        result.warnings


REAL = Path(__file__).resolve().parents[2] / "shared" / "data" / "real"


def _with_knocks(signal: np.ndarray, fs: float) -> np.ndarray:
    """``signal`` (at ``fs`` Hz) with five knocks a second at random times, each ringing 3 kHz
    (5 % damping) from 100 x its rms."""
    t = np.arange(round(0.01 * fs)) / fs
    ring = np.exp(-0.05 * 2 * np.pi * 3000.0 * t) * np.cos(2 * np.pi * 3000.0 * t)
    impulses = _random_impulses(len(signal), fs, 5.0, 100.0 * signal.std(), seed=1)
    return signal + np.convolve(impulses, ring)[:len(signal)]


def test_knocks_that_bury_a_faults_lines_leave_no_sound_machine():
    """Fifty knocks ringing 3 kHz at 100 x the rms in CWRU's B007_0 (a 0.007 in ball fault, 10 s,
    *uncertain* as recorded) recur as often as a slow fault's impacts, so they are not left out as
    isolated spikes, and its spike-trimmed impulsiveness stays under a sound machine's: read with
    them, the shipped model called it HEALTHY (p 0.99). Read again without every loud event, fault
    lines stand out, so the call is uncertain and says why."""
    path = REAL / "cwru_12k_de" / "B007_0_118.csv"
    if not path.exists():
        pytest.skip("shared real recordings not available")
    signal = pd.read_csv(path).iloc[:, 0].to_numpy(dtype=float)
    result = diagnose_signal(_with_knocks(signal, 12000.0), 12000.0, bearing_by_name("6205"),
                             load_default_model(), rpm=1796.0)
    assert result.verdict == UNCERTAIN and result.fault_type == "healthy", result.to_text()
    assert any("loud sample(s)" in r and "lines stand" in r for r in result.reasons), result.reasons


def test_a_knocks_ring_down_is_left_out_when_a_sound_call_is_read_again(tmp_path):
    """Five knocks a second ringing 3 kHz at 100 x the rms over a weak realistic inner-race fault
    (15 dB under the noise): the model calls it HEALTHY (p 0.98). Read again without the knocks'
    samples over 10 deviations alone, their rings kept the kurtogram on the knocks' band, no line
    stood out and the call stayed HEALTHY; without the rings too, the fault's lines stand out
    and the call is uncertain."""
    path = tmp_path / "inner.npy"
    assert main(["simulate", "--bearing", "6205", "--rpm", "1797", "--fault", "inner", "--size", "0.3",
                 "--realistic", "--model", "impulse", "--snr", "-15", "--fs", "12000", "--duration", "4",
                 "--seed", "1", "--out", str(path)]) == 0
    result = diagnose_signal(_with_knocks(np.load(path), 12000.0), 12000.0, bearing_by_name("6205"),
                             load_default_model(), rpm=1797.0)
    assert result.verdict == UNCERTAIN and result.fault_type == "healthy", result.to_text()
    assert any("loud sample(s)" in r and "inner lines stand" in r for r in result.reasons), result.reasons


def test_a_sound_call_on_a_knocking_recording_says_it_was_read_without_the_knocks(tmp_path):
    """A realistic sound 6205 with five knocks a second at 100 x the rms stays HEALTHY, and a
    note names the loud samples it was read again without; the same record without knocks
    has no such note."""
    path = tmp_path / "sound.npy"
    assert main(["simulate", "--bearing", "6205", "--rpm", "1797", "--fault", "none", "--realistic",
                 "--model", "impulse", "--fs", "12000", "--duration", "4", "--seed", "1",
                 "--out", str(path)]) == 0
    signal, geometry, model = np.load(path), bearing_by_name("6205"), load_default_model()
    clean = diagnose_signal(signal, 12000.0, geometry, model, rpm=1797.0)
    knocked = diagnose_signal(_with_knocks(signal, 12000.0), 12000.0, geometry, model, rpm=1797.0)
    assert clean.verdict == knocked.verdict == "healthy", knocked.to_text()
    assert not any("loud sample" in n for n in clean.notes)
    note = [n for n in knocked.notes if "loud sample(s)" in n]
    assert len(note) == 1 and "no fault line either" in note[0], knocked.notes
    assert 50 < int(re.search(r"up to (\d+) times", note[0]).group(1)) < 150     # the knocks' 100 x rms


class _FixedModel:
    """A stand-in model whose windows get the probabilities given (classes outer, inner)."""

    classes_ = np.array(["outer", "inner"])

    def __init__(self, proba, uncertain_below: float) -> None:
        self._proba, self.uncertain_below_ = np.asarray(proba), uncertain_below

    def predict_proba(self, features):
        return self._proba


def test_the_model_call_is_uncertain_where_windows_disagree_or_below_its_held_out_threshold():
    from ballpass.diagnose.diagnosis import _model_call

    split = [[0.95, 0.05], [0.95, 0.05], [0.45, 0.55], [0.45, 0.55]]   # mean 0.70 outer, half the windows
    call = _model_call(_FixedModel(split, 0.0), None, None)
    assert call.fault_type == "outer" and call.verdict == UNCERTAIN
    assert call.reasons == ["only 50% of the windows agree"]
    agreed = [[0.75, 0.25]] * 4
    assert _model_call(_FixedModel(agreed, 0.0), None, None).verdict == "outer"
    below = _model_call(_FixedModel(agreed, 0.8), None, None)      # held-out calls unreliable under 0.8
    assert below.verdict == UNCERTAIN and "below 0.80" in below.reasons[0]
    doubted = _model_call(_FixedModel(agreed, 0.0), None, "the speed is in doubt")
    assert doubted.verdict == UNCERTAIN and doubted.reasons == ["the speed is in doubt"]


def test_a_sound_call_more_impulsive_than_a_sound_machine_is_uncertain():
    assert weigh_impulsiveness("healthy", 1.2, 1.0)[0] == UNCERTAIN
    assert weigh_impulsiveness("healthy", 1.0, 1.0) == ("healthy", None)
    assert weigh_impulsiveness("outer", 10.0, 1.0) == ("outer", None)     # impacts are a fault's


def test_the_confidence_threshold_is_the_lowest_probability_that_keeps_the_precision():
    """Held-out calls sorted by their top probability: right, right, right, wrong, wrong. At 75 %
    precision the four most confident calls may be kept, so the threshold is the fourth's."""
    from ballpass.diagnose.model import _confidence_threshold

    top = np.array([0.99, 0.9, 0.8, 0.7, 0.6])
    proba = np.column_stack([top, 1 - top])
    classes, truth = np.array(["outer", "inner"]), np.array(["outer"] * 3 + ["inner"] * 2)
    assert _confidence_threshold(proba, classes, truth, 0.75) == pytest.approx(0.7)
    assert _confidence_threshold(proba, classes, truth, 1.0) == pytest.approx(0.8)
    assert _confidence_threshold(proba, classes, np.array(["inner"] * 5), 0.5) == 1.0   # never right


def test_a_model_no_better_than_always_calling_the_commonest_type_is_refused():
    """60 records, 36 healthy: a model right 60 % of the time, with no confident call, has
    learnt nothing (its trees could not split); one right 98 % of the time is kept."""
    from types import SimpleNamespace

    from ballpass.diagnose.training import _refuse_no_better_than_a_guess

    fault = pd.Series(["healthy"] * 36 + ["outer"] * 24)
    with pytest.raises(InputError, match=r"no better than always calling healthy .*generate a larger set"):
        _refuse_no_better_than_a_guess(SimpleNamespace(accuracy=0.6, confident_share=0.0), fault)
    with pytest.raises(InputError, match="makes no confident call"):
        _refuse_no_better_than_a_guess(SimpleNamespace(accuracy=0.9, confident_share=0.0), fault)
    _refuse_no_better_than_a_guess(SimpleNamespace(accuracy=0.98, confident_share=0.99), fault)


def test_a_model_trained_without_some_types_says_it_cannot_call_them(small_model):
    """The shipped and the small model know every type: no warning; one that lacks two says so."""
    from ballpass.diagnose.diagnosis import _types_unknown_warning

    model, _ = small_model
    assert _types_unknown_warning(model) == []
    partial = copy.copy(model)        # the session's model stays as it is
    partial.classes_ = np.array(["healthy", "outer"])
    (warning,) = _types_unknown_warning(partial)
    assert "without inner or ball records" in warning and "it knows healthy, outer" in warning
