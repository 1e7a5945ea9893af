"""The fault types ballpass simulates and diagnoses, and the kinematic line each defect repeats at.

:mod:`ballpass.simulate`, :mod:`ballpass.datasets` and :mod:`ballpass.diagnose` all name the
types from here; every table and figure lists them in :data:`FAULT_TYPES`' order.
"""

from __future__ import annotations

from typing import Literal, get_args

FaultType = Literal["healthy", "outer", "inner", "ball"]
FAULT_TYPES: tuple[str, ...] = get_args(FaultType)
"""healthy, outer, inner, ball: the order of every table and figure."""
FAMILY_OF_FAULT = {"outer": "bpfo", "inner": "bpfi", "ball": "two_bsf"}
"""The line each defect repeats at, by its key in
:func:`~ballpass.simulate.kinematics.fault_frequencies`: the ball pass frequency of the outer
race, of the inner race, and twice the ball spin frequency (a ball defect strikes both races)."""
FAULT_OF_FAMILY = {family: fault for fault, family in FAMILY_OF_FAULT.items()}
"""The defect each line family points to."""
