"""Physics of a ball bearing with a localized defect (Patil et al. 2010, extended).

Geometry and catalogue, kinematics (fault frequencies), Hertz contact stiffness, the 2-DOF
nonlinear rotor and its batch integrators. Imports nothing from :mod:`ballpass.diagnose`.

The names below are loaded on first use (PEP 562), so that reading the catalogue or the
kinematics (``ballpass --help``, ``ballpass frequencies``) does not import scipy.signal and
numba, which only the integrator needs.
"""

from __future__ import annotations

import importlib
from typing import Any

_HOME = {
    "CATALOGUE": "catalogue",
    "bearing_by_name": "catalogue",
    "parse_geometry": "catalogue",
    "BearingCase": "dynamics",
    "Defect": "dynamics",
    "BearingGeometry": "geometry",
    "computed_load_deflection_constant": "hertz",
    "load_deflection_constant": "hertz",
    "Simulation": "integrator",
    "simulate": "integrator",
    "FaultOrders": "kinematics",
    "fault_frequencies": "kinematics",
    "fault_orders": "kinematics",
}
"""Public name -> the submodule defining it."""

__all__ = sorted(_HOME)


def __getattr__(name: str) -> Any:
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))
