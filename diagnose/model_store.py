"""Saving and loading diagnosis models without executing untrusted code.

Models are stored with skops (``.skops``), which rebuilds objects from a declarative
description instead of unpickling them. On loading, every type the file names beyond skops'
own safe defaults must be on an exact allow-list (the classes of
:mod:`ballpass.diagnose.model` and the few scikit-learn internals a model holds); a file naming
anything else is refused before any object is built. The list names types, not packages: skops
calls some named types as constructors, so trusting a whole package (``builtins.``, ``numpy.``)
would let a file call ``builtins.exec`` or ``numpy.memmap``. Pickle and joblib files are
refused outright: they can run arbitrary code when loaded.
"""

from __future__ import annotations

import zipfile
from functools import lru_cache
from importlib import resources
from pathlib import Path

import skops.io as sio

from ..errors import InputError
from ..fileio import atomic_path
from . import model as model_module
from .model import BearingDiagnosisModel

TRUSTED_TYPES = frozenset({"sklearn.ensemble._hist_gradient_boosting.predictor.TreePredictor"})
"""Types outside :mod:`ballpass.diagnose.model` (and skops' defaults) a model file may name."""
MODEL_SUFFIX = ".skops"


def save_model(model: BearingDiagnosisModel, path: str | Path) -> None:
    """Write ``model`` to ``path`` (``.skops``) atomically."""
    path = Path(path)
    if path.suffix != MODEL_SUFFIX:
        raise InputError(f"model files are written as {MODEL_SUFFIX}; name it e.g. model.skops")
    with atomic_path(path) as tmp:
        sio.dump(model, tmp, compression=zipfile.ZIP_DEFLATED, compresslevel=9)


def _is_trusted(type_name: str) -> bool:
    """A type on the allow-list: :data:`TRUSTED_TYPES` or a class defined in the model module."""
    module, _, name = type_name.rpartition(".")
    if module == model_module.__name__:
        found = getattr(model_module, name, None)
        return isinstance(found, type) and found.__module__ == model_module.__name__
    return type_name in TRUSTED_TYPES


def load_model(path: str | Path) -> BearingDiagnosisModel:
    """Read a model written by :func:`save_model`; refuses files naming other types."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"model file {path} is a folder; give the {MODEL_SUFFIX} file in it")
    if not path.is_file():
        raise InputError(f"model file {path} not found; train one with `ballpass train`")
    if path.suffix.lower() in (".pkl", ".pickle", ".joblib"):
        raise InputError(f"{path}: pickle/joblib model files can execute code when loaded and "
                         f"are refused; use a {MODEL_SUFFIX} file from `ballpass train`")
    try:
        untrusted = sio.get_untrusted_types(file=path)
    except Exception as exc:  # skops raises many types for damaged files
        raise InputError(f"{path} is not a readable {MODEL_SUFFIX} model file ({exc})") from None
    refused = [t for t in untrusted if not _is_trusted(t)]
    if refused:
        raise InputError(f"{path} names types outside the allow-list ({', '.join(refused[:3])}); "
                         "refusing to load it")
    try:
        model = sio.load(path, trusted=untrusted)
    except Exception as exc:
        raise InputError(f"{path} could not be loaded as a model ({exc})") from None
    if not isinstance(model, BearingDiagnosisModel):
        raise InputError(f"{path} holds a {type(model).__name__}, not a ballpass model")
    return model


def default_model_path() -> Path:
    """Where the model shipped with the package lives."""
    return Path(str(resources.files("ballpass.diagnose") / "models" / f"default{MODEL_SUFFIX}"))


def model_at(path: str | Path | None) -> BearingDiagnosisModel:
    """The model at ``path`` (None: the shipped one), loaded once per process while the file is
    unchanged: worker processes given the path load it once, instead of receiving it pickled
    with every task, and a file written again (a model retrained in a notebook) is read again."""
    if path is None:
        return load_default_model()
    path = Path(path)
    try:
        stamp = path.stat()
    except OSError:
        return load_model(path)               # refused there, with the reason
    return _cached_model(path.resolve(), stamp.st_mtime_ns, stamp.st_size)


@lru_cache(maxsize=4)
def _cached_model(path: Path, mtime_ns: int, size: int) -> BearingDiagnosisModel:
    """:func:`load_model`, cached by the file's path, modification time and size."""
    return load_model(path)


@lru_cache(maxsize=1)
def load_default_model() -> BearingDiagnosisModel:
    """The shipped model (trained on simulation only; ``ballpass train --default`` rebuilds it)."""
    path = default_model_path()
    if not path.is_file():
        raise InputError(f"the default model {path} is missing; rebuild it with "
                         "`ballpass train --default` or give --model PATH")
    return load_model(path)
