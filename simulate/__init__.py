"""Physics of a ball bearing with a localized defect (Patil et al. 2010, extended).

Geometry and catalogue, kinematics (fault frequencies), Hertz contact stiffness, the 2-DOF
nonlinear rotor and its batch integrators, and the realistic records of the housing
accelerometer (:class:`RecordSpec`, :func:`synthesize`). Imports nothing from
:mod:`ballpass.diagnose`.

The names below are loaded on first use (PEP 562), so that reading the catalogue or the
kinematics (``ballpass --help``, ``ballpass frequencies``) does not import scipy.signal and
numba, which only the integrator needs.
"""

from __future__ import annotations

from ..lazy_names import lazy_attributes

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
    "RecordSpec": "records",
    "Resonance": "records",
    "Tone": "records",
    "synthesize": "records",
}
"""Public name -> the submodule defining it."""

__all__ = sorted(_HOME)
__getattr__, __dir__ = lazy_attributes(__name__, _HOME, globals())
