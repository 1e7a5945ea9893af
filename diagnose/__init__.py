"""Diagnosis of a recording: reading files, envelope features, the classifier and its verdict.

:func:`diagnose_file` (or :func:`diagnose_signal` on an array) is what ``diagnose`` runs;
:func:`extract_features` and :class:`FeatureExtractor` (a scikit-learn transformer) give the
features (the kurtogram is in :mod:`ballpass.diagnose.kurtogram`); :func:`load_model` reads a
model file, :func:`model_at` the shipped one (None) or a file, cached; :func:`train_from_dataset`
trains on a set from :mod:`ballpass.datasets`; :func:`evaluate_manifest` scores a labelled
manifest. The names load on first use (PEP 562).
"""

from __future__ import annotations

from ..lazy_names import lazy_attributes

_HOME = {
    "diagnose_file": "file_diagnosis",
    "diagnose_signal": "diagnosis",
    "Diagnosis": "verdict",
    "read_recording": "readers",
    "extract_features": "features",
    "envelope_evidence": "features",
    "FeatureExtractor": "features",
    "bandpass": "envelope",
    "squared_envelope_spectrum": "envelope",
    "BearingDiagnosisModel": "model",
    "load_model": "model_store",
    "model_at": "model_store",
    "save_model": "model_store",
    "train_from_dataset": "training",
    "train_model": "training",
    "evaluate_manifest": "evaluate",
}
"""Public name -> the submodule defining it."""

__all__ = sorted(_HOME)
__getattr__, __dir__ = lazy_attributes(__name__, _HOME, globals())
