"""The JSON ``ballpass simulate`` writes beside its recording: reading it, guarding it, and what
``diagnose`` takes from it (the bearing, the shaft speed, the sampling rate).

A file is read only if it says it was written by ballpass, and only for a recording of the
type it names (``x.json`` of ``x.csv`` says nothing of ``x.npy``); a value edited by hand
that is not a finite positive number is ignored.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .errors import InputError
from .simulate.geometry import BearingGeometry


def read_sidecar(sidecar: Path) -> dict:
    """The parameters in a JSON that ``ballpass simulate`` wrote; {} for any other file."""
    try:
        meta = json.loads(sidecar.read_text())
    except (OSError, ValueError):
        return {}
    return meta if isinstance(meta, dict) and "ballpass_version" in meta else {}


def check_sidecar_owner(sidecar: Path, out: Path, force: bool) -> None:
    """Refuse, unless ``force``, to replace a JSON that describes another file than ``out``
    (``x.json`` of ``x.csv`` when writing ``x.npy``)."""
    if force or not sidecar.is_file():
        return
    owner = read_sidecar(sidecar).get("data_file")
    if isinstance(owner, str) and owner != out.name:
        raise InputError(f"{sidecar} holds the parameters of {owner}; choose another --out name, "
                         f"or add --force to replace them (then {owner} loses them)")


def sidecar_metadata(path: Path) -> dict:
    """The JSON ``ballpass simulate`` writes beside its recording (geometry, shaft speed), if it
    describes a file of this one's type (``x.json`` of ``x.csv`` says nothing of ``x.npy``)."""
    sidecar = path.with_suffix(".json")
    if path.suffix == ".json" or not sidecar.is_file():
        return {}
    meta = read_sidecar(sidecar)
    return meta if Path(str(meta.get("data_file", ""))).suffix == path.suffix else {}


def sidecar_number(meta: dict, key: str) -> float | None:
    """``meta[key]`` if it is a finite positive number (a rate in Hz, a shaft speed in Hz), else
    None: a JSON edited by hand may hold anything."""
    value = meta.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if math.isfinite(value) and value > 0 else None


def geometry_from_metadata(meta: dict) -> BearingGeometry | None:
    """The bearing geometry recorded in a ``ballpass simulate`` JSON."""
    fields = meta.get("geometry")
    if not isinstance(fields, dict):
        return None
    try:
        return BearingGeometry(**fields)
    except (TypeError, InputError):
        return None
