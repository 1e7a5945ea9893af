"""Whether a labelled set can be cross-validated over held-out conditions at all."""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from ..errors import InputError

MIN_RECORDS_PER_TYPE = 20
"""Fewest records of a fault type a set must hold: the held-out figures and the calibration
need conditions of every type on both sides of each split."""


def check_held_out_conditions(fault: Sequence[str], groups: Sequence, n_folds: int,
                              min_records: int = MIN_RECORDS_PER_TYPE) -> None:
    """InputError unless the records hold two fault types, ``min_records`` of each, and span
    ``n_folds`` conditions, two of each fault type.

    A condition (``groups``: a grid point, or each record under random sampling) held out
    must leave one of its fault type in the training folds, or that type is never learnt
    before it is tested.
    """
    table = pd.DataFrame({"fault": list(fault), "condition": list(groups)})
    counts = table["fault"].value_counts()
    if len(counts) < 2:
        held = f"only {counts.index[0]}" if len(counts) else "no"
        raise InputError(f"the set holds {held} records; it needs at least two fault types (generate it "
                         "with --classes giving two or more a share, or a grid with two or more faults)")
    if counts.min() < min_records:
        raise InputError(f"the set holds only {counts.min()} {counts.idxmin()} record(s); each fault type "
                         f"needs at least {min_records} to hold conditions out (generate more: --n, or "
                         "repeats with a grid)")
    per_type = table.groupby("fault")["condition"].nunique()
    n_conditions = table["condition"].nunique()
    if per_type.min() < 2 or n_conditions < n_folds:
        raise InputError(f"the set's {per_type.idxmin()} records span {per_type.min()} condition(s), of "
                         f"{n_conditions} in all; holding conditions out needs 2 of each fault type and "
                         f"{n_folds} in all: grid more values (raising repeats adds none), or sample at "
                         "random with --n")
