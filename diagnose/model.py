"""The diagnosis model: features -> fault type (calibrated) and defect size (with an interval).

A :class:`BearingDiagnosisModel` holds two scikit-learn parts, both fitted on simulated records
only:

- ``classifier_``: a Pipeline (column selection, gradient boosting) whose probabilities are
  calibrated by temperature scaling fitted on out-of-fold predictions, the folds grouped by
  simulated condition, so calibration is learnt on conditions the trees did not see;
- ``size_models_``: per fault type, three gradient-boosting quantile regressors (10 %, 50 %,
  90 %) of the defect size in mm on a log scale, and ``size_skill_``: how much their held-out
  median error undercuts that of guessing the training median (0: no better, 1: exact). The
  envelope-line features carry little of the size when the noise scales with the fault signal,
  so a diagnosis only states a size where the skill reaches
  :data:`~ballpass.diagnose.verdict.MIN_SIZE_SKILL`.

It also keeps two thresholds learnt from the simulation, never from real data:

- ``uncertain_below_``: the smallest top-class probability at which held-out simulated calls are
  right at least ``target_precision`` of the time. Below it, a call is "uncertain".
- ``healthy_peak_sk_``: the :data:`HEALTHY_IMPULSIVENESS_QUANTILE` quantile of the spike-trimmed
  spectral kurtosis (``demod_peak_sk``) over the simulated healthy records, whose nuisances
  include modulated noise and isolated spikes, but not those with a knocking part (a set's
  ``rub_level`` > 0: their impacts are what the check looks for). A record more impulsive than
  that holds impacts; if no fault family's lines stand out it is not called "healthy".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.ensemble import HistGradientBoostingClassifier, HistGradientBoostingRegressor
from sklearn.model_selection import GroupKFold, cross_val_predict
from sklearn.pipeline import Pipeline
from threadpoolctl import threadpool_limits

from ..fault_types import FAULT_TYPES

SIZE_QUANTILES = (0.1, 0.5, 0.9)


class ColumnSelector(TransformerMixin, BaseEstimator):
    """Keep the named columns of a DataFrame, in order, as a float array."""

    def __init__(self, columns: Sequence[str] = ()):
        self.columns = columns

    def fit(self, X: pd.DataFrame, y=None) -> ColumnSelector:
        missing = [c for c in self.columns if c not in X.columns]
        if missing:
            raise ValueError(f"features lack columns {missing[:5]}")
        self.n_features_in_ = len(self.columns)
        return self

    def transform(self, X: pd.DataFrame) -> np.ndarray:
        return X.loc[:, list(self.columns)].to_numpy(dtype=float)

    def get_feature_names_out(self, input_features=None) -> np.ndarray:
        return np.asarray(self.columns, dtype=object)


MIN_LEAF_RECORDS = 30
"""Fewest training records a leaf of the classifier's trees holds."""


def _classifier(columns: Sequence[str], seed: int) -> Pipeline:
    trees = HistGradientBoostingClassifier(
        max_iter=300, learning_rate=0.06, max_leaf_nodes=31, min_samples_leaf=MIN_LEAF_RECORDS,
        l2_regularization=1.0, early_stopping=True, validation_fraction=0.15,
        n_iter_no_change=15, random_state=seed,
    )
    return Pipeline([("select", ColumnSelector(columns)), ("trees", trees)])


def _size_regressor(columns: Sequence[str], quantile: float, seed: int) -> Pipeline:
    trees = HistGradientBoostingRegressor(
        loss="quantile", quantile=quantile, max_iter=200, learning_rate=0.08,
        min_samples_leaf=20, early_stopping=True, validation_fraction=0.15,
        n_iter_no_change=15, random_state=seed,
    )
    return Pipeline([("select", ColumnSelector(columns)), ("trees", trees)])


@dataclass
class TrainingReport:
    """Cross-validated performance on held-out simulated conditions."""

    accuracy: float
    per_class_accuracy: dict[str, float]
    confusion: pd.DataFrame
    uncertain_below: float
    confident_share: float
    confident_accuracy: float
    calibration_error_raw: float
    calibration_error: float
    size_median_abs_error_mm: float
    size_prior_error_mm: float
    size_skill: dict[str, float]
    n_records: int


MIN_CONFIDENCE = 2 / 3
"""A call needs at least 2:1 odds (calibrated probability 2/3), whatever the simulated
held-out threshold: the simulation is cleaner than real machines, so its threshold is a floor."""
DEFAULT_FOLDS = 4
"""Grouped folds for the calibration and the held-out estimates (``n_folds``'s default)."""
MIN_SIZED_RECORDS = 20
"""Faulty records of a type with a size that its size model needs."""
HEALTHY_IMPULSIVENESS_QUANTILE = 0.99
"""Share of simulated healthy records at most as impulsive as ``healthy_peak_sk_``: the same 1 %
false-alarm rate as the evidence level (the 99th percentile of noise)."""
IMPULSIVENESS_COLUMN = "demod_peak_sk"


class BearingDiagnosisModel:
    """Fault type and size from a features DataFrame (see module docstring).

    Parameters
    ----------
    feature_columns : sequence of str
        The feature columns the model reads (gain-independent, comparative ones).
    target_precision : float
        Precision wanted from confident calls on held-out simulated conditions; sets
        ``uncertain_below_``.
    n_folds : int
        Grouped folds for calibration and the held-out estimates.
    seed : int
    """

    def __init__(self, feature_columns: Sequence[str], target_precision: float = 0.95,
                 n_folds: int = DEFAULT_FOLDS, seed: int = 0):
        self.feature_columns = list(feature_columns)
        self.target_precision = target_precision
        self.n_folds = n_folds
        self.seed = seed

    def fit(self, features: pd.DataFrame, fault: Sequence[str], size_mm: Sequence[float],
            groups: Sequence, impulsiveness_reference: Sequence[bool] | None = None) -> TrainingReport:
        """Fit on simulated records; returns the held-out report.

        ``groups`` names each record's simulated condition: records of one condition never sit
        on both sides of a fold. ``impulsiveness_reference`` marks the records whose healthy
        ones set ``healthy_peak_sk_`` (default all): sound machines with no knocking part.
        """
        y = np.asarray(fault, dtype=object)
        size = np.asarray(size_mm, dtype=float)
        groups = np.asarray(groups)
        folds = GroupKFold(n_splits=self.n_folds)
        base = _classifier(self.feature_columns, self.seed)
        held_out = cross_val_predict(base, features, y, groups=groups, cv=folds,
                                     method="predict_proba")
        classes = np.array(sorted(set(y)), dtype=object)
        truth_index = np.searchsorted(classes, y)
        # Temperature fitted on half the conditions, checked on the other half, then refitted
        # on all of them.
        first_half = _group_half(groups)
        check_t = _fit_temperature(held_out[first_half], truth_index[first_half])
        ece_raw = _expected_calibration_error(held_out[~first_half], truth_index[~first_half])
        ece_cal = _expected_calibration_error(_temper(held_out[~first_half], check_t),
                                              truth_index[~first_half])
        self.temperature_ = _fit_temperature(held_out, truth_index)
        held_out = _temper(held_out, self.temperature_)
        self.uncertain_below_ = _confidence_threshold(held_out, classes, y,
                                                      self.target_precision)
        healthy = y == "healthy"
        if impulsiveness_reference is not None:
            healthy &= np.asarray(impulsiveness_reference, dtype=bool)
        peak_sk = features[IMPULSIVENESS_COLUMN].to_numpy(dtype=float)
        self.healthy_peak_sk_ = (float(np.quantile(peak_sk[healthy], HEALTHY_IMPULSIVENESS_QUANTILE))
                                 if healthy.any() else float("inf"))
        self.classifier_ = base.fit(features, y)
        self.classes_ = self.classifier_.classes_
        self.size_models_ = {}
        self.size_skill_ = {}
        size_pred = np.full(len(y), np.nan)
        size_prior = np.full(len(y), np.nan)
        for fault_type in FAULT_TYPES[1:]:
            mask = (y == fault_type) & (size > 0)
            if mask.sum() < MIN_SIZED_RECORDS:
                continue
            log_size = np.log(size[mask])
            models = [_size_regressor(self.feature_columns, q, self.seed).fit(
                features[mask], log_size) for q in SIZE_QUANTILES]
            self.size_models_[fault_type] = models
            median = _size_regressor(self.feature_columns, 0.5, self.seed)
            size_pred[mask] = np.exp(cross_val_predict(median, features[mask], log_size,
                                                       groups=groups[mask], cv=folds))
            size_prior[mask] = np.median(size[mask])
            self.size_skill_[fault_type] = _skill(size_pred[mask], size_prior[mask], size[mask])
        predicted = classes[held_out.argmax(axis=1)]
        confident = held_out.max(axis=1) >= max(self.uncertain_below_, MIN_CONFIDENCE)
        confusion = pd.crosstab(pd.Series(y, name="truth"), pd.Series(predicted, name="predicted"))
        per_class = {c: float(np.mean(predicted[y == c] == c)) for c in classes}
        faulty = np.isfinite(size_pred)
        return TrainingReport(
            accuracy=float(np.mean(predicted == y)),
            per_class_accuracy=per_class,
            confusion=confusion,
            uncertain_below=float(self.uncertain_below_),
            confident_share=float(confident.mean()),
            confident_accuracy=float(np.mean(predicted[confident] == y[confident]))
            if confident.any() else float("nan"),
            calibration_error_raw=ece_raw,
            calibration_error=ece_cal,
            size_median_abs_error_mm=float(np.median(np.abs(size_pred[faulty] - size[faulty])))
            if faulty.any() else float("nan"),
            size_prior_error_mm=float(np.median(np.abs(size_prior[faulty] - size[faulty])))
            if faulty.any() else float("nan"),
            size_skill=dict(self.size_skill_),
            n_records=len(y),
        )

    def predict_proba(self, features: pd.DataFrame) -> np.ndarray:
        """Calibrated class probabilities, columns in ``classes_`` order."""
        # One thread: a diagnosis predicts a few rows, and OpenMP threads only contend.
        with threadpool_limits(1, user_api="openmp"):
            return _temper(self.classifier_.predict_proba(features), self.temperature_)

    def predict_size_mm(self, features: pd.DataFrame, fault_type: str) -> np.ndarray | None:
        """Defect size quantiles (10, 50, 90 %) in mm per row, or None for healthy and for a fault
        type trained on too few sized records (:data:`MIN_SIZED_RECORDS`)."""
        models = self.size_models_.get(fault_type)
        if models is None:
            return None
        with threadpool_limits(1, user_api="openmp"):
            quantiles = np.column_stack([m.predict(features) for m in models])
        return np.exp(np.sort(quantiles, axis=1))


def _skill(predicted: np.ndarray, prior: np.ndarray, truth: np.ndarray) -> float:
    """1 - (median absolute error of ``predicted``) / (that of the constant ``prior``)."""
    prior_error = np.median(np.abs(prior - truth))
    return float(1.0 - np.median(np.abs(predicted - truth)) / prior_error) if prior_error > 0 else 0.0


def _confidence_threshold(proba: np.ndarray, classes: np.ndarray, truth: np.ndarray,
                          target_precision: float) -> float:
    """Smallest top probability above which held-out calls reach ``target_precision``."""
    top = proba.max(axis=1)
    right = classes[proba.argmax(axis=1)] == truth
    order = np.argsort(-top)
    precision = np.cumsum(right[order]) / np.arange(1, len(order) + 1)
    ok = np.nonzero(precision >= target_precision)[0]
    if len(ok) == 0:
        return 1.0
    return float(top[order][ok[-1]])


def _temper(proba: np.ndarray, temperature: float) -> np.ndarray:
    """Probabilities ``softmax(log p / T)``."""
    logits = np.log(np.clip(proba, 1e-12, 1.0)) / temperature
    logits -= logits.max(axis=1, keepdims=True)
    out = np.exp(logits)
    return out / out.sum(axis=1, keepdims=True)


def _fit_temperature(proba: np.ndarray, truth_index: np.ndarray) -> float:
    """The temperature minimising the log loss of ``proba`` against the true classes."""
    rows = np.arange(len(truth_index))

    def log_loss(log_t: float) -> float:
        return -np.mean(np.log(_temper(proba, np.exp(log_t))[rows, truth_index] + 1e-12))

    return float(np.exp(minimize_scalar(log_loss, bounds=(-3, 3), method="bounded").x))


def _expected_calibration_error(proba: np.ndarray, truth_index: np.ndarray,
                                n_bins: int = 10) -> float:
    """Top-label expected calibration error: mean |confidence - accuracy| over bins."""
    top = proba.max(axis=1)
    right = proba.argmax(axis=1) == truth_index
    bins = np.minimum((top * n_bins).astype(int), n_bins - 1)
    error = 0.0
    for b in np.unique(bins):
        in_bin = bins == b
        error += in_bin.mean() * abs(top[in_bin].mean() - right[in_bin].mean())
    return float(error)


def _group_half(groups: np.ndarray) -> np.ndarray:
    """A boolean mask selecting about half of the groups (deterministic)."""
    unique = np.unique(groups)
    chosen = set(unique[::2].tolist())
    return np.array([g in chosen for g in groups.tolist()])
