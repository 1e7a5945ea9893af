"""`ballpass benchmark`: separation measures, grouped cross-validation, the report folder, CLI errors."""

import json
import re
import warnings

import numpy as np
import pandas as pd
import pytest
from sklearn.feature_selection import f_classif

from ballpass.cli import main
from ballpass.datasets import generate_dataset, load_config, load_dataset, specs_from_labels
from ballpass.diagnose.benchmark import (
    accuracy_by_condition,
    condition_groups,
    equal_count_bins,
    family_gap,
    fisher_ratio,
    grouped_splits,
)
from ballpass.diagnose.benchmark_report import FIGURES, TABLES, check_report_folder
from ballpass.diagnose.features import extract_features, max_shaft_hz
from ballpass.diagnose.set_features import features_of_set
from ballpass.errors import InputError
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.geometry import BearingGeometry
from ballpass.simulate.kinematics import fault_orders

N_RECORDS = 60


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "train"
    generate_dataset(load_config(None, n=N_RECORDS, seed=11), out, jobs=2)
    return out


@pytest.fixture(scope="module")
def report(dataset):
    out = dataset.parent / "report"
    argv = ["benchmark", "--data", str(dataset), "--out", str(out), "--jobs", "2", "--folds", "3", "--quiet"]
    assert main(argv) == 0
    return out


def test_report_folder_holds_every_file_and_the_markdown_links_resolve(report):
    for name in (*TABLES, *FIGURES.values(), "summary.json", "report.md"):
        assert (report / name).stat().st_size > 0, name
    for name in FIGURES.values():
        assert (report / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    links = re.findall(r"\]\(([^)]+)\)", (report / "report.md").read_text())
    assert set(links) == set(FIGURES.values())
    assert not list(report.glob(".*"))  # no temporary file left behind


def test_summary_agrees_with_the_per_record_table(report):
    summary = json.loads((report / "summary.json").read_text())
    predictions = pd.read_csv(report / "predictions.csv")
    assert summary["n_records"] + summary["n_skipped"] == N_RECORDS == summary["n_dataset"]
    assert len(predictions) == summary["n_records"] == sum(summary["class_counts"].values())
    assert summary["model_accuracy"] == pytest.approx(np.mean(predictions["model"] == predictions["truth"]))
    assert summary["rule_accuracy"] == pytest.approx(np.mean(predictions["rules"] == predictions["truth"]))
    confusion = pd.read_csv(report / "confusion_model.csv", index_col="truth")
    per_class = pd.read_csv(report / "per_class.csv", index_col="class")
    recall = np.diag(confusion.loc[per_class.index, per_class.index]) / confusion.sum(axis=1)[per_class.index]
    assert np.allclose(recall, per_class["model_recall"])
    # every record held out exactly once, and each condition in one fold only
    assert predictions["fold"].between(0, 2).all()
    assert (predictions.groupby("condition")["fold"].nunique() == 1).all()


def test_binned_tables_are_consistent_with_the_records(report):
    predictions = pd.read_csv(report / "predictions.csv")
    accuracy = pd.read_csv(report / "accuracy_by_condition.csv")
    for variable, rows in accuracy.groupby("variable"):
        known = predictions[variable].notna()
        assert rows["n"].sum() == known.sum()
        right = (predictions["model"] == predictions["truth"])[known].mean()
        assert np.average(rows["model_accuracy"], weights=rows["n"]) == pytest.approx(right)
        assert (rows["low"] < rows["high"]).all()
    trends = pd.read_csv(report / "trends.csv")
    assert (trends["q25"] <= trends["median"]).all() and (trends["median"] <= trends["q75"]).all()
    assert set(trends["variable"]) == {"snr_db", "size_mm", "rpm", "resonance_1_hz", "family_gap"}
    assert "healthy" not in set(trends.loc[trends["variable"] == "size_mm", "class"])


def test_outer_race_dominance_separates_outer_from_the_rest(report):
    table = pd.read_csv(report / "separability.csv", index_col="feature")
    # ~0.92 on 1500 records; 0.83 is the 1st percentile of 60-record subsets
    assert table.loc["bpfo_clean_dominance_db", "auc_outer"] > 0.75
    aucs = table.loc["bpfo_clean_dominance_db", [f"auc_{c}" for c in ("healthy", "outer", "inner", "ball")]]
    assert aucs.idxmax() == "auc_outer"
    # the families compare: inner-race records sit low on the outer-race dominance
    assert table.loc["bpfo_clean_dominance_db", "auc_inner"] < 0.5
    # the sensor gain (log-uniform over four decades) says nothing about the class
    assert table.loc["time_rms", "fisher_ratio"] < 0.3 < table.loc["bpfo_clean_dominance_db", "fisher_ratio"]


def test_set_features_in_blocks_equal_one_batch_and_leave_out_too_fast_records(dataset):
    signals, labels = load_dataset(dataset)
    geometries = [spec.geometry for spec in specs_from_labels(labels)]
    shaft_hz = labels["shaft_hz"].to_numpy().copy()
    fits = shaft_hz <= [max_shaft_hz(g, signals.fs_hz) for g in geometries]
    shaft_hz[[3, 11]] = 2000.0  # fault lines far beyond what 9 kHz shows
    fits[[3, 11]] = False
    table, kept = features_of_set(signals, shaft_hz, geometries, block_records=17)
    assert np.array_equal(kept, np.flatnonzero(fits))
    with pytest.raises(InputError, match="one geometry per record"):
        features_of_set(signals, shaft_hz[:5], geometries[:5])
    whole = extract_features(signals[kept], signals.fs_hz, shaft_hz[kept], [geometries[i] for i in kept])
    pd.testing.assert_frame_equal(table, whole)


def test_fisher_ratio_is_zero_for_noise_large_for_a_label_and_matches_anova():
    rng = np.random.default_rng(0)
    y = rng.choice(["healthy", "outer", "inner", "ball"], size=4000)
    codes = pd.factorize(y)[0]
    X = np.column_stack([rng.normal(size=y.size), codes + 0.1 * rng.normal(size=y.size)])
    ratio = fisher_ratio(X, y)
    assert ratio[0] < 0.005 and ratio[1] > 50
    # F statistic = ratio x (N - C) / (C - 1)
    assert np.allclose(ratio * (y.size - 4) / 3, f_classif(X, y)[0])
    # non-finite values are left out; constant columns give 0, class-constant ones inf
    X_nan = X.copy()
    X_nan[::7, 0] = np.nan
    keep = np.isfinite(X_nan[:, 0])
    assert fisher_ratio(X_nan, y)[0] == pytest.approx(fisher_ratio(X[keep, 0], y[keep])[0])
    assert fisher_ratio(np.ones((10, 1)), np.arange(10) % 2)[0] == 0
    assert fisher_ratio((np.arange(10) % 2).astype(float), np.arange(10) % 2)[0] == np.inf


def test_grouped_splits_never_put_a_condition_on_both_sides():
    rng = np.random.default_rng(1)
    groups = rng.permutation(np.repeat(np.arange(40), 3))
    splits = grouped_splits(groups, n_splits=5)
    assert len(splits) == 5
    held_out = np.concatenate([test for _, test in splits])
    assert np.array_equal(np.sort(held_out), np.arange(groups.size))
    for train, test in splits:
        assert not set(groups[train]) & set(groups[test])
    assert len(grouped_splits(np.array([4, 4, 9, 9, 2, 2]), n_splits=5)) == 3  # one fold per condition
    with pytest.raises(InputError, match="conditions"):
        grouped_splits(np.zeros(10), n_splits=5)


def test_condition_groups_use_the_condition_id_or_the_physical_condition():
    labels = pd.DataFrame({"condition": [7, 7, 3, 9, 3], "fault": ["outer"] * 5})
    groups = condition_groups(labels)
    assert groups[0] == groups[1] and groups[2] == groups[4] and len(set(groups)) == 3
    physical = pd.DataFrame({"bearing": ["6205"] * 4, "shaft_hz": [20.0, 20.0, 20.0, 30.0],
                             "fault": ["outer", "outer", "inner", "outer"],
                             "defect_length_m": [1e-3, 1e-3, 1e-3, 1e-3]})
    groups = condition_groups(physical)
    assert groups[0] == groups[1] and len(set(groups)) == 3


def test_family_gap_is_zero_where_bpfo_meets_two_bsf():
    # radial contact: BPFO = Z/2 (1 - r), 2 BSF = (1 - r^2) / r, equal for r = 2 / (Z - 2)
    coincident = BearingGeometry(n_balls=12, ball_diameter_m=0.008, pitch_diameter_m=0.04)
    orders = fault_orders(CATALOGUE["6205"])
    lines = sorted([orders.bpfo, orders.bpfi, 2 * orders.bsf])
    expected = min(np.log(lines[1] / lines[0]), np.log(lines[2] / lines[1]))
    gap = family_gap([coincident, CATALOGUE["6205"]])
    assert gap[0] < 1e-12 and gap[1] == pytest.approx(expected)


def test_equal_count_bins_split_evenly_and_skip_missing_values():
    values = np.random.default_rng(2).uniform(-5, 30, 600)
    values[:30] = np.nan
    index, edges = equal_count_bins(values, 6)
    assert len(edges) == 7 and np.all(index[:30] == -1)
    counts = np.bincount(index[index >= 0])
    assert counts.max() - counts.min() <= 2 and counts.sum() == 570
    assert equal_count_bins(np.full(50, 3.0), 6) is None


def test_a_variable_of_a_few_grid_values_leaves_no_empty_bin():
    """Three speeds in six equal-count bins: the bins between them hold nothing and are left out
    (they gave NaN rows and numpy's 'mean of empty slice' warnings)."""
    rpm = np.repeat([1000.0, 1500.0, 2000.0], 12)
    truth = np.array(["outer", "inner"] * 18, dtype=object)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        table = accuracy_by_condition(truth, truth, truth, pd.DataFrame({"rpm": rpm}), ("outer", "inner"), 6)
    assert sorted(table["x"]) == [1000.0, 1500.0, 2000.0] and (table["n"] == 12).all()


def test_benchmark_cli_bad_input_exits_2_with_one_line(tmp_path, capsys, dataset):
    assert main(["benchmark", "--data", str(tmp_path / "absent"), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not found" in err
    (tmp_path / "empty").mkdir()
    assert main(["benchmark", "--data", str(tmp_path / "empty"), "--out", str(tmp_path / "r")]) == 2
    assert "manifest.json" in capsys.readouterr().err
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    assert main(["benchmark", "--data", str(dataset), "--out", str(busy)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--force" in err
    assert (busy / "notes.txt").read_text() == "mine"
    for option, value in (("--bins", "1"), ("--folds", "1"), ("--jobs", "0")):
        assert main(["benchmark", "--data", str(dataset), "--out", str(tmp_path / "r"), option, value]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and option.strip("-") in err and not (tmp_path / "r").exists()
    assert main(["benchmark", "--out", str(tmp_path / "r")]) == 2
    assert "--data" in capsys.readouterr().err


def test_report_folder_check_accepts_a_non_empty_folder_with_force(tmp_path):
    (tmp_path / "old.csv").write_text("x")
    assert check_report_folder(tmp_path, force=True) == tmp_path
    with pytest.raises(InputError, match="--force"):
        check_report_folder(tmp_path, force=False)
    assert check_report_folder(tmp_path / "new", force=False) == tmp_path / "new"
    with pytest.raises(InputError, match="is a file"):
        check_report_folder(tmp_path / "old.csv", force=True)


def test_the_weakest_class_sentence_names_its_commonest_confusion_or_none():
    from ballpass.diagnose.benchmark_report import weakest_class_sentence

    labels = ["healthy", "outer"]
    mixed = pd.DataFrame([[30, 6], [2, 22]], index=labels, columns=labels)
    assert weakest_class_sentence(mixed, "healthy") == (
        "The weakest class, healthy, is most often taken for outer (6 of 36 records).")
    perfect = pd.DataFrame([[36, 0], [0, 24]], index=labels, columns=labels)   # a tiny, separable set
    assert weakest_class_sentence(perfect, "healthy") == "No class is taken for another."
