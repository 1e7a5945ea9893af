"""A change of the windows' calls part-way through a recording."""

from __future__ import annotations

import numpy as np

from ballpass.diagnose.window_changes import MIN_PART_WINDOWS, call_change


def _starts(n: int) -> np.ndarray:
    return np.arange(n) * 0.5


def test_a_run_of_fault_windows_after_healthy_ones_is_a_change_at_its_start():
    calls = ["healthy"] * 45 + ["outer"] * 19
    change = call_change(calls, _starts(64), 32.5)
    assert (change.before, change.after) == ("healthy", "outer")
    assert change.at_s == 22.5 and change.before_share == change.after_share == 1.0
    assert "0-22 s mostly healthy (100% of its windows), 22-32 s mostly outer (100%)" in change.describe()


def test_scattered_disagreement_is_no_change():
    rng = np.random.default_rng(0)
    calls = list(np.where(rng.random(64) < 0.3, "outer", "healthy"))   # 30 % at random
    assert call_change(calls, _starts(64), 32.5) is None
    assert call_change(["healthy"] * 19, _starts(19), 10.0) is None


def test_each_part_needs_its_windows_and_its_purity():
    short = ["healthy"] * 15 + ["outer"] * (MIN_PART_WINDOWS - 1)
    assert call_change(short, _starts(len(short)), 10.0) is None
    enough = ["healthy"] * 15 + ["outer"] * MIN_PART_WINDOWS
    assert call_change(enough, _starts(len(enough)), 10.0).after == "outer"
    mixed = ["healthy"] * 20 + ["outer", "healthy"] * 10            # the second part only half outer
    assert call_change(mixed, _starts(40), 20.0) is None


def test_a_few_odd_windows_inside_a_part_are_allowed():
    calls = ["inner"] * 20 + ["healthy"] * 20
    calls[5] = calls[30] = "ball"
    change = call_change(calls, _starts(40), 20.0)
    assert (change.before, change.after, change.at_s) == ("inner", "healthy", 10.0)
    assert change.before_share == change.after_share == 0.95
