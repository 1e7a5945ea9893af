"""Benchmark the diagnostic features against the truth of a simulated dataset.

:func:`compute_benchmark` computes the features of every record of a generated set (block by
block, memory bounded), then measures:

- **separation** of the classes by each feature: per-class summary statistics, the Fisher
  ratio (between-class over within-class sum of squares, multi-class), one-vs-rest ROC AUC per
  class and the mutual information with the class (:func:`separability`);
- **trends**: the key comparative features (per-family clean dominance and prominence)
  against SNR, defect size, speed, the first resonance frequency and how close the fault
  families' frequencies lie (:func:`family_gap`), median and interquartile range per class in
  bins of equal counts (:func:`binned_trends`);
- **a reference classifier** (gradient boosting on the gain-independent features) under
  cross-validation grouped by simulated condition, so that records of one condition never sit
  on both sides of a split (:func:`condition_groups`, :func:`grouped_splits`), next to the
  fixed-threshold rules of :mod:`ballpass.diagnose.rules` on the same records, and both
  against the conditions (:func:`accuracy_by_condition`);
- **envelope spectra** of one typical record per class with the fault bands marked.

:mod:`ballpass.diagnose.benchmark_report` writes it all to a report folder
(``ballpass benchmark``). Records whose fault lines lie beyond what the sampling rate shows (see
:func:`ballpass.diagnose.features.max_shaft_hz`) are left out and counted.

References
----------
Fisher, R. A. (1936). The use of multiple measurements in taxonomic problems. Annals of
Eugenics 7, 179-188.
Randall, R. B., Antoni, J. (2011). Rolling element bearing diagnostics - a tutorial.
Mechanical Systems and Signal Processing 25, 485-520.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from sklearn.base import ClassifierMixin, clone
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.feature_selection import mutual_info_classif
from sklearn.metrics import roc_auc_score
from sklearn.model_selection import GroupKFold

from ..datasets import SignalSet, specs_from_labels
from ..errors import InputError
from ..fault_types import FAULT_TYPES as CLASS_ORDER
from ..simulate.geometry import BearingGeometry
from .fault_bands import FAULT_FAMILIES, family_orders
from .features import (
    GAIN_DEPENDENT_FEATURES,
    EnvelopeEvidence,
    FeatureOptions,
    envelope_evidence,
    feature_names,
)
from .held_out import check_held_out_conditions
from .rules import rule_diagnosis
from .set_features import features_of_set

MIN_RECORDS_PER_CLASS = 5
"""Records of each class a benchmark needs: every training fold's early-stopping split (10 %,
stratified) must keep two of each class, whatever the number of folds."""

KEY_FEATURES = (*(f"{f}_clean_dominance_db" for f in FAULT_FAMILIES),
                *(f"{f}_clean_prominence_db" for f in FAULT_FAMILIES))
"""The comparative features followed against the conditions."""

CONDITION_VARIABLES = ("snr_db", "size_mm", "rpm", "resonance_1_hz", "family_gap")
"""Condition variables the features and accuracies are binned by (see :func:`condition_variables`)."""

LOG_VARIABLES = ("size_mm",)
"""Condition variables drawn on a logarithmic axis."""

CONDITION_KEYS = ("bearing", "n_balls", "ball_diameter_m", "pitch_diameter_m", "contact_angle_rad",
                  "shaft_hz", "fault", "defect_length_m")
"""Label columns that make a condition when the labels carry no ``condition`` id."""

TOP_FEATURES = 10
"""Rows of each top-feature table in the report."""

DISTRIBUTION_PANELS = 8
"""Features shown in the distribution figure."""


def condition_groups(labels: pd.DataFrame) -> NDArray[np.int64]:
    """The simulated condition of every record, as an integer group id.

    The dataset's ``condition`` column (its grid point; every record under random sampling)
    when present, else the tuple of :data:`CONDITION_KEYS` found in ``labels`` (geometry,
    speed, fault and defect size).

    Parameters
    ----------
    labels : pandas.DataFrame, shape (N, ...)
        Labels table of :func:`ballpass.datasets.load_dataset`.

    Returns
    -------
    ndarray of int, shape (N,)
    """
    if "condition" in labels.columns:
        return pd.factorize(labels["condition"])[0].astype(np.int64)
    keys = [k for k in CONDITION_KEYS if k in labels.columns]
    if not keys:
        raise InputError(f"labels have no 'condition' column and none of {list(CONDITION_KEYS)}")
    return labels.groupby(keys, dropna=False, sort=False).ngroup().to_numpy(dtype=np.int64)


def grouped_splits(groups: ArrayLike, n_splits: int = 5) -> list[tuple[NDArray, NDArray]]:
    """Train/test index pairs of a grouped K-fold: no group on both sides of a split.

    Parameters
    ----------
    groups : array_like, shape (N,)
        Condition of every record (:func:`condition_groups`).
    n_splits : int
        Folds wanted; fewer if there are fewer groups.

    Returns
    -------
    list of (ndarray, ndarray)
        Row indices of the training and the test records of each fold.
    """
    groups = np.asarray(groups)
    n_groups = len(np.unique(groups))
    if n_splits < 2 or n_groups < 2:
        raise InputError(f"grouped cross-validation needs >= 2 folds and >= 2 conditions, got "
                         f"{n_splits} folds and {n_groups} condition(s); use a larger dataset")
    folds = GroupKFold(n_splits=min(n_splits, n_groups))
    return list(folds.split(np.zeros((len(groups), 1)), groups=groups))


def fisher_ratio(X: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
    """Multi-class Fisher ratio of every column: between-class over within-class sum of squares.

    ``sum_c n_c (m_c - m)^2 / sum_c sum_{i in c} (x_i - m_c)^2`` over the finite values of
    each column (``m_c`` class means, ``m`` the overall mean). About ``(C - 1) / (N - C)`` for a
    column unrelated to the class; large when the classes sit apart.

    Parameters
    ----------
    X : array_like, shape (N, F)
    y : array_like, shape (N,)
        Class of every row.

    Returns
    -------
    ndarray, shape (F,)
        0 for a constant column, inf for one that is constant within every class but not
        between them.
    """
    X = np.asarray(X, dtype=float)
    if X.ndim == 1:
        X = X[:, None]
    y = np.asarray(y)
    finite = np.isfinite(X)
    values = np.where(finite, X, 0.0)
    total_n = finite.sum(axis=0)
    mean = values.sum(axis=0) / np.maximum(total_n, 1)
    between = np.zeros(X.shape[1])
    within = np.zeros(X.shape[1])
    for c in np.unique(y):
        rows = y == c
        n_c = finite[rows].sum(axis=0)
        mean_c = values[rows].sum(axis=0) / np.maximum(n_c, 1)
        between += n_c * (mean_c - mean) ** 2
        within += (np.where(finite[rows], X[rows] - mean_c, 0.0) ** 2).sum(axis=0)
    scale = np.maximum(between, within)
    small = within <= 1e-12 * np.where(scale > 0, scale, 1.0)
    ratio = np.divide(between, within, out=np.zeros_like(between), where=~small)
    ratio[small & (between > 0)] = np.inf
    return ratio


def one_vs_rest_auc(X: pd.DataFrame, y: ArrayLike, classes: tuple[str, ...]) -> pd.DataFrame:
    """ROC AUC of every column for each class against the rest (finite values only).

    Parameters
    ----------
    X : pandas.DataFrame, shape (N, F)
    y : array_like, shape (N,)
    classes : tuple of str

    Returns
    -------
    pandas.DataFrame, shape (F, len(classes))
        Columns ``auc_{class}``; above 0.5 where the feature is higher for the class, NaN
        where a side is empty.
    """
    y = np.asarray(y)
    out = pd.DataFrame(index=X.columns, columns=[f"auc_{c}" for c in classes], dtype=float)
    for column in X.columns:
        values = X[column].to_numpy(dtype=float)
        finite = np.isfinite(values)
        for c in classes:
            positive = y[finite] == c
            if 0 < positive.sum() < positive.size:
                out.loc[column, f"auc_{c}"] = roc_auc_score(positive, values[finite])
    return out


def separability(features: pd.DataFrame, y: ArrayLike, classes: tuple[str, ...],
                 seed: int = 0) -> pd.DataFrame:
    """How well each feature separates the classes.

    Parameters
    ----------
    features : pandas.DataFrame, shape (N, F)
        Numeric feature columns.
    y : array_like, shape (N,)
        True class of every row.
    classes : tuple of str
        Classes present, in report order.
    seed : int
        Seed of the mutual-information estimator (k-nearest neighbours, jittered).

    Returns
    -------
    pandas.DataFrame, shape (F, ...)
        Index ``feature``; ``gain_dependent``, ``fisher_ratio``, ``mutual_info_nats``,
        ``auc_{class}``, ``best_class`` (the class whose one-vs-rest AUC is furthest from 0.5),
        ``best_auc`` (that AUC) and ``best_separation`` (``max(AUC, 1 - AUC)``).
    """
    y = np.asarray(y)
    X = features.to_numpy(dtype=float)
    imputed = np.where(np.isfinite(X), X, np.nan)
    medians = np.nan_to_num(np.nanmedian(imputed, axis=0)) if len(X) else np.zeros(X.shape[1])
    imputed = np.where(np.isfinite(imputed), imputed, medians)
    table = pd.DataFrame(index=pd.Index(features.columns, name="feature"))
    table["gain_dependent"] = [c in GAIN_DEPENDENT_FEATURES for c in features.columns]
    table["fisher_ratio"] = fisher_ratio(X, y)
    table["mutual_info_nats"] = mutual_info_classif(imputed, y, random_state=seed)
    auc = one_vs_rest_auc(features, y, classes)
    table = table.join(auc)
    distance = (auc - 0.5).abs().fillna(-1.0).to_numpy()
    best = distance.argmax(axis=1)
    table["best_class"] = np.asarray(classes, dtype=object)[best]
    table["best_auc"] = auc.to_numpy()[np.arange(len(auc)), best]
    table["best_separation"] = 0.5 + distance[np.arange(len(auc)), best]
    return table


def class_statistics(features: pd.DataFrame, y: ArrayLike, classes: tuple[str, ...]) -> pd.DataFrame:
    """Summary statistics of every feature per class.

    Returns
    -------
    pandas.DataFrame
        One row per (feature, class): ``n`` (finite values), ``mean``, ``std``, ``q05``,
        ``q25``, ``median``, ``q75``, ``q95``.
    """
    y = np.asarray(y)
    rows = []
    for column in features.columns:
        values = features[column].to_numpy(dtype=float)
        for c in classes:
            v = values[(y == c) & np.isfinite(values)]
            q = np.quantile(v, [0.05, 0.25, 0.5, 0.75, 0.95]) if v.size else np.full(5, np.nan)
            rows.append({"feature": column, "class": c, "n": v.size,
                         "mean": v.mean() if v.size else np.nan, "std": v.std() if v.size else np.nan,
                         "q05": q[0], "q25": q[1], "median": q[2], "q75": q[3], "q95": q[4]})
    return pd.DataFrame(rows)


def family_gap(geometries: list[BearingGeometry]) -> NDArray[np.float64]:
    """How close the fault families of each bearing lie: the smallest ``|ln(f_a / f_b)|``.

    Over the pairs of fundamental orders of :data:`~ballpass.diagnose.fault_bands.FAULT_FAMILIES`
    (BPFO, BPFI, 2 x BSF); about the relative distance of the nearest two. Below the slip
    tolerance the two families' search bands overlap and their lines cannot be told apart by
    position (BPFO ~ 2 x BSF is common when the balls fill much of the pitch circle).

    Parameters
    ----------
    geometries : list of BearingGeometry, length N

    Returns
    -------
    ndarray, shape (N,)
    """
    log_orders = np.log(family_orders(geometries, len(geometries))[:, :len(FAULT_FAMILIES)])
    pairs = [(a, b) for a in range(len(FAULT_FAMILIES)) for b in range(a + 1, len(FAULT_FAMILIES))]
    return np.min(np.abs(np.column_stack([log_orders[:, a] - log_orders[:, b] for a, b in pairs])), axis=1)


def condition_variables(labels: pd.DataFrame,
                        geometries: list[BearingGeometry] | None = None) -> pd.DataFrame:
    """The condition variables of every record (NaN where the labels do not say).

    Parameters
    ----------
    labels : pandas.DataFrame, shape (N, ...)
    geometries : list of BearingGeometry, length N, optional
        Each record's bearing; without it ``family_gap`` is NaN.

    Returns
    -------
    pandas.DataFrame, shape (N, 5)
        ``snr_db`` (dB), ``size_mm`` (defect length, mm; NaN for healthy records), ``rpm``
        (shaft speed), ``resonance_1_hz`` (first housing resonance, Hz) and ``family_gap``
        (:func:`family_gap`).
    """

    def column(name: str) -> pd.Series:
        if name in labels.columns:
            return pd.to_numeric(labels[name], errors="coerce")
        return pd.Series(np.nan, index=labels.index)

    size_mm = column("defect_length_m") * 1e3
    return pd.DataFrame({
        "snr_db": column("snr_db"),
        "size_mm": size_mm.where(size_mm > 0),
        "rpm": column("shaft_hz") * 60.0,
        "resonance_1_hz": column("resonance_1_hz"),
        "family_gap": np.nan if geometries is None else family_gap(geometries),
    }, index=labels.index)


def equal_count_bins(values: ArrayLike, n_bins: int) -> tuple[NDArray[np.int64], NDArray[np.float64]] | None:
    """Bin of every value (-1 where not finite) and the bin edges, bins of about equal counts.

    Returns None when the finite values take fewer than two distinct bins.
    """
    values = np.asarray(values, dtype=float)
    finite = np.isfinite(values)
    if finite.sum() < 2:
        return None
    edges = np.unique(np.quantile(values[finite], np.linspace(0.0, 1.0, n_bins + 1)))
    if len(edges) < 3:
        return None
    index = np.full(values.shape, -1, dtype=np.int64)
    index[finite] = np.clip(np.searchsorted(edges, values[finite], side="right") - 1, 0, len(edges) - 2)
    return index, edges


def binned_trends(features: pd.DataFrame, y: ArrayLike, variables: pd.DataFrame,
                  columns: tuple[str, ...], classes: tuple[str, ...], n_bins: int = 6) -> pd.DataFrame:
    """Median and quartiles of feature ``columns`` per class in bins of each condition variable.

    Parameters
    ----------
    features : pandas.DataFrame, shape (N, F)
    y : array_like, shape (N,)
    variables : pandas.DataFrame, shape (N, V)
        :func:`condition_variables`.
    columns, classes : tuple of str
    n_bins : int
        Bins of about equal counts per variable (over every class).

    Returns
    -------
    pandas.DataFrame
        Rows ``variable``, ``bin``, ``low``, ``high`` (bin edges), ``x`` (median of the
        variable in the bin and class), ``class``, ``feature``, ``n``, ``median``, ``q25``,
        ``q75``.
    """
    y = np.asarray(y)
    rows = []
    for variable, x, b, in_bin, low, high in _variable_bins(variables, n_bins):
        for c in classes:
            members = in_bin & (y == c)
            if not members.any():
                continue
            for column in columns:
                v = features[column].to_numpy(dtype=float)[members]
                v = v[np.isfinite(v)]
                if not v.size:
                    continue
                q25, median, q75 = np.quantile(v, [0.25, 0.5, 0.75])
                rows.append({"variable": variable, "bin": b, "low": low, "high": high,
                             "x": float(np.median(x[members])), "class": c, "feature": column,
                             "n": v.size, "median": median, "q25": q25, "q75": q75})
    return pd.DataFrame(rows, columns=["variable", "bin", "low", "high", "x", "class", "feature", "n",
                                       "median", "q25", "q75"])


def accuracy_by_condition(truth: ArrayLike, model: ArrayLike, rules: ArrayLike, variables: pd.DataFrame,
                          classes: tuple[str, ...], n_bins: int = 6) -> pd.DataFrame:
    """Share of right calls, model and rules, and per-class model recall, in bins of each variable.

    Returns
    -------
    pandas.DataFrame
        Rows ``variable``, ``bin``, ``low``, ``high``, ``x`` (median of the variable), ``n``,
        ``model_accuracy``, ``rule_accuracy``, ``recall_{class}`` (the model's) and
        ``rule_recall_{class}`` (NaN where the bin has no record of the class).
    """
    truth, model, rules = (np.asarray(a, dtype=object) for a in (truth, model, rules))
    rows = []
    for variable, x, b, members, low, high in _variable_bins(variables, n_bins):
        row = {"variable": variable, "bin": b, "low": low, "high": high,
               "x": float(np.median(x[members])), "n": int(members.sum()),
               "model_accuracy": float(np.mean(model[members] == truth[members])),
               "rule_accuracy": float(np.mean(rules[members] == truth[members]))}
        for prefix, calls in (("recall", model), ("rule_recall", rules)):
            for c in classes:
                of_class = members & (truth == c)
                row[f"{prefix}_{c}"] = float(np.mean(calls[of_class] == c)) if of_class.any() else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def _variable_bins(variables: pd.DataFrame, n_bins: int):
    """``(variable, values, bin, members, low, high)`` for every equal-count bin of every column
    of ``variables`` that can be binned (:func:`equal_count_bins`) and holds a record (a
    variable of few distinct values, as on a grid, leaves bins between them empty)."""
    for variable in variables.columns:
        x = variables[variable].to_numpy(dtype=float)
        binned = equal_count_bins(x, n_bins)
        if binned is None:
            continue
        index, edges = binned
        for b in range(len(edges) - 1):
            if np.any(index == b):
                yield variable, x, b, index == b, edges[b], edges[b + 1]


def reference_classifier(seed: int = 0) -> HistGradientBoostingClassifier:
    """The benchmark's reference model: gradient-boosted trees, default settings, early stopping.

    Early stopping (10 rounds without gain on a 10 % validation split of the training fold)
    keeps the cost low; the split only decides when to stop, the held-out fold stays unseen.
    """
    return HistGradientBoostingClassifier(max_iter=300, early_stopping=True, random_state=seed)


def cross_validated_predictions(X: ArrayLike, y: ArrayLike, groups: ArrayLike, n_splits: int = 5,
                                classifier: ClassifierMixin | None = None
                                ) -> tuple[NDArray[np.object_], NDArray[np.int64]]:
    """Held-out class of every record, the folds grouped by condition (:func:`grouped_splits`).

    Parameters
    ----------
    X : array_like, shape (N, F)
    y : array_like, shape (N,)
    groups : array_like, shape (N,)
        Condition of every record.
    n_splits : int
    classifier : scikit-learn classifier, optional
        Cloned and fitted per fold; default :func:`reference_classifier`.

    Returns
    -------
    predicted : ndarray of str, shape (N,)
    fold : ndarray of int, shape (N,)
        The fold in which each record was held out.
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=object)
    predicted = np.empty(len(y), dtype=object)
    fold = np.full(len(y), -1, dtype=np.int64)
    template = classifier if classifier is not None else reference_classifier()
    for k, (train, test) in enumerate(grouped_splits(groups, n_splits)):
        model = clone(template).fit(X[train], y[train])
        predicted[test] = model.predict(X[test])
        fold[test] = k
    return predicted, fold


def confusion(truth: ArrayLike, predicted: ArrayLike, rows: tuple[str, ...],
              columns: tuple[str, ...]) -> pd.DataFrame:
    """Counts of (truth, predicted) pairs, every listed class shown even when empty."""
    table = pd.crosstab(pd.Series(np.asarray(truth), name="truth"),
                        pd.Series(np.asarray(predicted), name="predicted"))
    return table.reindex(index=list(rows), columns=list(columns), fill_value=0).astype(int)


@dataclass
class Benchmark:
    """Everything :func:`compute_benchmark` measured (tables as in the module docstring)."""

    classes: tuple[str, ...]
    n_dataset: int
    features: pd.DataFrame
    labels: pd.DataFrame
    truth: NDArray[np.object_]
    variables: pd.DataFrame
    separability: pd.DataFrame
    class_statistics: pd.DataFrame
    trends: pd.DataFrame
    predictions: pd.DataFrame
    accuracy: pd.DataFrame
    confusion_model: pd.DataFrame
    confusion_rules: pd.DataFrame
    per_class: pd.DataFrame
    evidence: dict[str, EnvelopeEvidence]
    n_splits: int
    model_name: str
    fs_hz: float
    duration_s: float
    dataset_seed: int | None
    options: FeatureOptions

    @property
    def model_accuracy(self) -> float:
        return float(np.mean(self.predictions["model"] == self.predictions["truth"]))

    @property
    def rule_accuracy(self) -> float:
        return float(np.mean(self.predictions["rules"] == self.predictions["truth"]))

    def summary(self) -> dict:
        """Headline numbers as plain JSON-ready values."""
        ranked = gain_free(self.separability)

        def top(column: str) -> list[dict]:
            best = ranked.sort_values(column, ascending=False).head(TOP_FEATURES)
            return [{"feature": name, column: float(value)} for name, value in best[column].items()]

        snr = self.accuracy[self.accuracy["variable"] == "snr_db"]
        return {
            "n_dataset": self.n_dataset,
            "n_records": len(self.truth),
            "n_skipped": self.n_dataset - len(self.truth),
            "n_conditions": int(self.predictions["condition"].nunique()),
            "n_folds": self.n_splits,
            "class_counts": {c: int(np.sum(self.truth == c)) for c in self.classes},
            "model_accuracy": self.model_accuracy,
            "rule_accuracy": self.rule_accuracy,
            "rule_uncertain_share": float(np.mean(self.predictions["rules"] == "uncertain")),
            "per_class": self.per_class.reset_index().to_dict(orient="records"),
            "top_by_auc": top("best_separation"),
            "top_by_mutual_info": top("mutual_info_nats"),
            "top_by_fisher": top("fisher_ratio"),
            "accuracy_by_snr": snr[["low", "high", "n", "model_accuracy", "rule_accuracy"]]
            .to_dict(orient="records"),
        }


def gain_free(table: pd.DataFrame) -> pd.DataFrame:
    """Rows of a :func:`separability` table whose feature does not scale with the sensor gain."""
    return table[~table["gain_dependent"]]


def typical_records(features: pd.DataFrame, truth: ArrayLike, classes: tuple[str, ...]) -> dict[str, int]:
    """Per class, the row nearest the class median of the clean dominances (robustly scaled)."""
    truth = np.asarray(truth)
    columns = [f"{f}_clean_dominance_db" for f in FAULT_FAMILIES]
    chosen = {}
    for c in classes:
        rows = np.flatnonzero(truth == c)
        values = features.iloc[rows][columns].to_numpy(dtype=float)
        median = np.nanmedian(values, axis=0)
        spread = np.subtract(*np.nanpercentile(values, [75, 25], axis=0))
        distance = np.nansum(np.abs(values - median) / np.where(spread > 0, spread, 1.0), axis=1)
        chosen[c] = int(rows[np.argmin(distance)])
    return chosen


def compute_benchmark(signals: SignalSet, labels: pd.DataFrame, *, n_jobs: int = 1, n_splits: int = 5,
                      n_bins: int = 6, seed: int = 0, progress: bool = False,
                      classifier: ClassifierMixin | None = None, **options) -> Benchmark:
    """Features of a labelled dataset and how well they, a model and the rules find the truth.

    Parameters
    ----------
    signals : SignalSet, shape (N, T)
    labels : pandas.DataFrame, shape (N, ...)
        :func:`ballpass.datasets.load_dataset`'s pair.
    n_jobs : int
        Processes for the feature extraction.
    n_splits : int
        Grouped cross-validation folds.
    n_bins : int
        Bins per condition variable.
    seed : int
        Seed of the default classifier and of the mutual-information estimator.
    progress : bool
        Progress bar on stderr.
    classifier : scikit-learn classifier, optional
        Model cross-validated on the gain-independent features; default
        :func:`reference_classifier` seeded with ``seed``.
    **options
        :class:`~ballpass.diagnose.features.FeatureOptions` fields.

    Returns
    -------
    Benchmark
    """
    opts = FeatureOptions(**options)
    if n_bins < 2:
        raise InputError(f"bins per condition variable must be >= 2, got {n_bins}")
    if n_splits < 2:
        raise InputError(f"cross-validation needs >= 2 folds, got {n_splits}")
    if n_jobs == 0:
        raise InputError("jobs must be a number of processes >= 1, or -1 for every core")
    check_held_out_conditions(labels["fault"], condition_groups(labels), 2, min_records=MIN_RECORDS_PER_CLASS)
    geometries = [spec.geometry for spec in specs_from_labels(labels)]
    table, kept = features_of_set(signals, labels["shaft_hz"], geometries, n_jobs=n_jobs,
                                   progress=progress, **options)
    geometries = [geometries[i] for i in kept]
    used = labels.iloc[kept].reset_index(drop=True)
    truth = used["fault"].to_numpy(dtype=object)
    classes = tuple(c for c in CLASS_ORDER if np.any(truth == c))
    if len(classes) < 2:
        raise InputError(f"the dataset holds only class {classes}; a benchmark needs at least two")
    names = feature_names(opts.harmonics)
    features = table[names]
    model_columns = [c for c in names if c not in GAIN_DEPENDENT_FEATURES]
    groups = condition_groups(used)
    model = classifier if classifier is not None else reference_classifier(seed)
    predicted, fold = cross_validated_predictions(features[model_columns], truth, groups, n_splits, model)
    rules = rule_diagnosis(table)["label"].to_numpy(dtype=object)
    variables = condition_variables(used, geometries)
    predictions = pd.DataFrame({"record": used["record"] if "record" in used else kept, "condition": groups,
                                "fold": fold, "truth": truth, "model": predicted, "rules": rules})
    predictions = pd.concat([predictions, variables], axis=1)
    rule_labels = (*classes, "uncertain")
    per_class = pd.DataFrame({
        "n": [int(np.sum(truth == c)) for c in classes],
        "model_recall": [float(np.mean(predicted[truth == c] == c)) for c in classes],
        "model_precision": [float(np.mean(truth[predicted == c] == c)) if np.any(predicted == c) else np.nan
                            for c in classes],
        "rule_recall": [float(np.mean(rules[truth == c] == c)) for c in classes],
        "rule_uncertain": [float(np.mean(rules[truth == c] == "uncertain")) for c in classes],
    }, index=pd.Index(classes, name="class"))
    evidence = {c: envelope_evidence(signals[int(kept[row])].astype(float), signals.fs_hz,
                                     float(used["shaft_hz"].iloc[row]), geometries[row], **options)
                for c, row in typical_records(features, truth, classes).items()}
    return Benchmark(
        classes=classes, n_dataset=len(labels), features=features, labels=used, truth=truth,
        variables=variables, separability=separability(features, truth, classes, seed),
        class_statistics=class_statistics(features, truth, classes),
        trends=binned_trends(features, truth, variables, KEY_FEATURES, classes, n_bins),
        predictions=predictions,
        accuracy=accuracy_by_condition(truth, predicted, rules, variables, classes, n_bins),
        confusion_model=confusion(truth, predicted, classes, classes),
        confusion_rules=confusion(truth, rules, classes, rule_labels),
        per_class=per_class, evidence=evidence, n_splits=int(fold.max()) + 1, model_name=repr(model),
        fs_hz=signals.fs_hz, duration_s=signals.shape[1] / signals.fs_hz,
        dataset_seed=signals.manifest.get("seed"), options=opts,
    )
