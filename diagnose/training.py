"""Train the diagnosis model on a generated (simulated) training set.

:func:`dataset_features` computes the features of every record of a set, chunk by chunk;
:func:`train_model` fits :class:`~ballpass.diagnose.model.BearingDiagnosisModel` on them with
folds grouped by simulated condition; :func:`build_default_model` regenerates the default
training set from :data:`DEFAULT_MODEL_CONFIG` and trains the model shipped with the package,
so ``ballpass train --default`` rebuilds it reproducibly.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from .. import __version__
from ..errors import InputError
from ..fault_types import FAULT_TYPES
from .features import GAIN_DEPENDENT_FEATURES, INFO_COLUMNS, feature_names
from .held_out import check_held_out_conditions
from .model import (
    DEFAULT_FOLDS,
    MIN_CONFIDENCE,
    MIN_LEAF_RECORDS,
    MIN_SIZED_RECORDS,
    BearingDiagnosisModel,
    TrainingReport,
)

DEFAULT_MODEL_CONFIG = "default-model.toml"
"""Training-set configuration of the shipped model (in ``ballpass.datasets``)."""
EXCLUDED_STATISTICS = ("kurtosis", "crest", "impulse", "shape", "skewness", "sk")
"""Absolute impulsiveness levels: they did not transfer from simulation to real machines
(a sim-to-real feasibility study in the project's reference notes, outside this repository),
so the model leaves them out."""


def model_feature_columns(names: Sequence[str] | None = None) -> list[str]:
    """The feature columns the model reads: gain-independent, comparative line features.

    Time-domain statistics (absolute levels and impulsiveness) are left out; what remains are
    the envelope-spectrum line prominences, their sidebands and the family comparisons, all in
    dB relative to the record's own background.
    """
    names = feature_names() if names is None else list(names)
    keep = []
    for name in names:
        if name in INFO_COLUMNS or name in GAIN_DEPENDENT_FEATURES or name.startswith(("time_", "band_")):
            continue
        if any(stat in name.split("_") for stat in EXCLUDED_STATISTICS):
            continue
        keep.append(name)
    return keep


def dataset_features(path: Path, n_jobs: int = 1,
                     progress: bool = False) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Features and labels of every record of the generated set in ``path``.

    Raises InputError if some records cannot be analysed at the set's sampling rate.
    """
    from ..datasets import load_dataset

    signals, labels = load_dataset(path)
    return _features_of(signals, labels, path, n_jobs, progress), labels


def _features_of(signals, labels: pd.DataFrame, path: Path, n_jobs: int, progress: bool) -> pd.DataFrame:
    """Features of every record of a loaded set (``signals``, ``labels``; ``path`` names it in
    the refusal of records the set's rate cannot show)."""
    from ..datasets import specs_from_labels
    from .set_features import features_of_set

    geometries = [spec.geometry for spec in specs_from_labels(labels)]
    features, kept = features_of_set(signals, labels["shaft_hz"], geometries, n_jobs=n_jobs,
                                    progress=progress)
    if len(kept) < len(labels):
        raise InputError(f"{path}: {len(labels) - len(kept)} records have fault lines beyond what "
                         f"{signals.fs_hz:g} Hz can show; regenerate them at a higher --fs or "
                         "lower --set rpm")
    return features


def size_labels_mm(labels: pd.DataFrame) -> np.ndarray:
    """Defect length in mm of every record (0 for healthy)."""
    size = labels["defect_length_m"].to_numpy(dtype=float) * 1e3
    return np.where(labels["fault"].to_numpy() == "healthy", 0.0, size)


def _conditions(labels: pd.DataFrame) -> np.ndarray:
    """Each record's condition: its grid point, or the record itself."""
    return labels["condition"].to_numpy() if "condition" in labels else np.arange(len(labels))


def train_model(features: pd.DataFrame, labels: pd.DataFrame, *, fs_hz: float,
                duration_s: float, seed: int = 0,
                source: str = "") -> tuple[BearingDiagnosisModel, TrainingReport]:
    """Fit the model on simulated features; the report is on held-out conditions."""
    model = BearingDiagnosisModel(model_feature_columns(features.columns), seed=seed)
    check_held_out_conditions(labels["fault"], _conditions(labels), model.n_folds)
    groups = _conditions(labels)
    knock_free = labels["rub_level"].to_numpy() == 0 if "rub_level" in labels else None
    report = model.fit(features, labels["fault"].to_numpy(), size_labels_mm(labels), groups,
                       impulsiveness_reference=knock_free)
    _refuse_no_better_than_a_guess(report, labels["fault"])
    model.metadata_ = {
        "ballpass_version": __version__,
        "record_duration_s": float(duration_s),
        "fs_hz": float(fs_hz),
        "n_records": len(labels),
        "class_counts": {str(k): int(v) for k, v in labels["fault"].value_counts().items()},
        "training_set": source,
        "cv_accuracy": report.accuracy,
        "uncertain_below": report.uncertain_below,
    }
    return model, report


def _refuse_no_better_than_a_guess(report: TrainingReport, fault: pd.Series) -> None:
    """Refuse a model that on held-out conditions does no better than always calling the most
    common type, or makes no confident call: its trees found nothing to split on."""
    counts = fault.value_counts()
    guess_share = counts.iloc[0] / len(fault)
    if report.accuracy <= guess_share:
        raise InputError(
            f"a model trained on these {len(fault)} records does no better than always calling "
            f"{counts.index[0]} (held-out accuracy {report.accuracy:.0%}, that guess {guess_share:.0%}): the "
            f"set is too small for its trees, whose leaves hold at least {MIN_LEAF_RECORDS} records each; "
            "generate a larger set")
    if report.confident_share == 0:
        raise InputError(
            f"a model trained on these {len(fault)} records makes no confident call on held-out "
            f"conditions (held-out accuracy {report.accuracy:.0%}, but no probability at which its calls "
            "are right often enough for diagnose): generate a larger set, or one whose types differ more")


def train_from_dataset(path: Path, *, n_jobs: int = 1, seed: int = 0, progress: bool = False,
                       source: str | None = None) -> tuple[BearingDiagnosisModel, TrainingReport]:
    """Features of the set in ``path``, then :func:`train_model`."""
    from ..datasets import load_dataset

    signals, labels = load_dataset(path)
    check_held_out_conditions(labels["fault"], _conditions(labels), DEFAULT_FOLDS)   # before the features
    features = _features_of(signals, labels, path, n_jobs, progress)
    manifest = signals.manifest
    config = manifest.get("config", {})
    return train_model(features, labels, fs_hz=float(manifest["fs_hz"]),
                       duration_s=float(config.get("duration_s", manifest.get("duration_s"))),
                       seed=seed, source=str(path) if source is None else source)


def default_model_config_path() -> Path:
    """The packaged training-set configuration of the default model."""
    return Path(str(resources.files("ballpass.datasets") / DEFAULT_MODEL_CONFIG))


def build_default_model(*, n_jobs: int = 1, workdir: Path | None = None, n: int | None = None,
                        progress: bool = False) -> tuple[BearingDiagnosisModel, TrainingReport]:
    """Generate the default training set (deterministic) and train the default model on it."""
    from ..datasets import generate_dataset, load_config

    config = load_config(default_model_config_path(), n=n)
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        generate_dataset(config, Path(tmp) / "train", jobs=n_jobs, progress=progress)
        return train_from_dataset(Path(tmp) / "train", n_jobs=n_jobs, progress=progress,
                                  source=f"{DEFAULT_MODEL_CONFIG} (n={config.n_records})")


def format_report(report: TrainingReport) -> str:
    """The held-out figures as a few lines of text."""
    per_class = ", ".join(f"{k} {v:.1%}" for k, v in report.per_class_accuracy.items())
    right = "none" if report.confident_share == 0 else f"{report.confident_accuracy:.1%}"
    size = (f"defect size: no fault type has the {MIN_SIZED_RECORDS} sized records a size model needs"
            if not report.size_skill else
            f"defect size: median absolute error {report.size_median_abs_error_mm:.3f} mm (guessing the "
            f"median: {report.size_prior_error_mm:.3f} mm; skill "
            + ", ".join(f"{k} {v:.0%}" for k, v in report.size_skill.items()) + ")")
    missing = [fault for fault in FAULT_TYPES if fault not in report.per_class_accuracy]
    return "\n".join([
        f"{report.n_records} simulated records; held-out (grouped by condition) accuracy "
        f"{report.accuracy:.1%} ({per_class})",
        *([f"warning: the set holds no {' or '.join(missing)} records, so the model can never call "
           "them"] if missing else []),
        f"confident calls (p >= {max(report.uncertain_below, MIN_CONFIDENCE):.2f}, as diagnose "
        f"needs): {report.confident_share:.1%} of records, {right} right",
        f"calibration error (top-label ECE on held-out conditions): "
        f"{report.calibration_error_raw:.3f} raw -> {report.calibration_error:.3f} calibrated",
        size,
        "confusion (rows truth, columns predicted):",
        report.confusion.to_string(),
    ])
