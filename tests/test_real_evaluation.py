"""The shipped model on the shared real recordings (validation only; skipped without them).

These guard what the default model achieves on the CWRU and IMS data; the README shows the
full table. The recordings are never used for training or to set any threshold.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ballpass.diagnose.evaluate import evaluate_manifest
from ballpass.diagnose.file_diagnosis import diagnose_file
from ballpass.diagnose.model_store import default_model_path, load_default_model
from ballpass.diagnose.training import model_feature_columns

MANIFEST = Path(__file__).resolve().parents[2] / "shared" / "data" / "real" / "manifest.csv"

# one worker evaluates each setting once for every test here (each evaluation takes ~30 s)
pytestmark = pytest.mark.xdist_group("real")


def test_shipped_model_loads_and_reads_current_features():
    assert default_model_path().is_file()
    model = load_default_model()
    assert model.feature_columns == model_feature_columns()
    assert set(model.classes_) == {"healthy", "outer", "inner", "ball"}
    assert model.metadata_["record_duration_s"] > 0


def _evaluate(resample_hz: float | None, rpm_auto: bool) -> pd.DataFrame:
    """The per-record table (a copy: tests may change it) of the default model's evaluation."""
    if not MANIFEST.is_file():
        pytest.skip("shared real recordings not available")
    return _cached_evaluation(resample_hz, rpm_auto).copy()


@cache
def _cached_evaluation(resample_hz: float | None, rpm_auto: bool) -> pd.DataFrame:
    model = load_default_model()

    def diagnose(path, *, rpm, **options):
        return diagnose_file(path, model, rpm="auto" if rpm_auto else rpm, **options)

    return evaluate_manifest(MANIFEST, diagnose, resample_hz=resample_hz).records


@pytest.fixture(scope="module", params=[None, 9000.0], ids=["native", "9kHz"])
def evaluation(request):
    return _evaluate(request.param, rpm_auto=False)


def test_speeds_read_from_the_signal_are_right_or_reported_unreadable():
    given, auto = _evaluate(None, rpm_auto=False), _evaluate(None, rpm_auto=True)
    cwru = given["file"].str.startswith("cwru")
    np.testing.assert_allclose(auto.loc[cwru, "rpm"], given.loc[cwru, "rpm"], rtol=0.005)
    # a verdict changes only where the speed read is doubted (ambiguous), to "uncertain"
    same = auto.loc[cwru, "verdict"] == given.loc[cwru, "verdict"]
    assert (same | (auto.loc[cwru, "verdict"] == "uncertain")).all(), auto[cwru].to_string()
    assert same.mean() >= 0.9, auto[cwru].to_string()
    # the IMS records (1 s each) hold no clear shaft series: never a call on a misread speed
    assert (auto.loc[~cwru, "verdict"] == "uncertain").all(), auto[~cwru].to_string()


def _series(records, prefix):
    return records[records["file"].str.contains(prefix, regex=False)]


def test_clear_race_faults_are_named(evaluation):
    for prefix, fault in [("IR007", "inner"), ("IR021", "inner"), ("OR007", "outer"),
                          ("OR021", "outer")]:
        series = _series(evaluation, prefix)
        assert len(series) == 4
        assert (series["verdict"] == fault).all(), series.to_string()


def test_healthy_machines_are_never_called_faulty(evaluation):
    healthy = evaluation[evaluation["truth"] == "healthy"]
    assert len(healthy) == 17
    assert healthy["verdict"].isin(["healthy", "uncertain"]).all(), healthy.to_string()
    assert (healthy["verdict"] == "healthy").mean() >= 16 / 17


def test_ball_faults_are_rarely_called_healthy(evaluation):
    # the 0.014 in ball records hold impacts but no fault lines: "uncertain", not "healthy"
    ball = evaluation[evaluation["truth"] == "ball"]
    assert len(ball) == 12
    assert (ball["verdict"] == "healthy").sum() <= 1, ball.to_string()


def test_race_faults_are_never_called_the_wrong_race(evaluation):
    races = evaluation[evaluation["truth"].isin(["inner", "outer"])]
    wrong = races[(races["verdict"] != races["truth"]) & (races["verdict"] != "uncertain")]
    assert wrong.empty, wrong.to_string()


def test_a_baseline_of_the_same_rig_keeps_clear_faults_and_passes_unchanged_machines(tmp_path):
    if not MANIFEST.is_file():
        pytest.skip("shared real recordings not available")
    from ballpass.diagnose.novelty import NOVEL_SHARE

    table = pd.read_csv(MANIFEST)
    table["file"] = [str(MANIFEST.parent / f) for f in table["file"]]
    clear = table["file"].str.contains(r"(?:IR|OR)0(?:07|21)\S*_0_", regex=True)
    later = table["file"].str.contains("164413")
    table["baseline"] = np.where(clear, str(MANIFEST.parent / "cwru_normal" / "Normal_0_97.csv"),
                                 table["file"].str.replace("164413", "120624"))
    table["baseline_fs_hz"] = np.where(clear, 48000.0, np.nan)   # the CWRU normal record's rate
    table[clear | later].to_csv(tmp_path / "pairs.csv", index=False)
    model = load_default_model()
    records = evaluate_manifest(tmp_path / "pairs.csv",
                                lambda path, **options: diagnose_file(path, model, **options)).records
    assert len(records) == 4 + 8
    faults = records[records["truth"] != "healthy"]
    assert (faults["verdict"] == faults["truth"]).all(), faults.to_string()
    assert (faults["novelty"] >= NOVEL_SHARE).all(), faults.to_string()
    healthy = records[records["truth"] == "healthy"]       # the same channels five hours earlier
    assert healthy["novelty"].isna().all(), healthy.to_string()   # 1 s records: too short to measure
    assert healthy["verdict"].isin(["healthy", "uncertain"]).all()
