"""Whether the windows of a long recording change their call part-way through it.

The verdict is the mean of the windows' probabilities, and their agreement the share whose own
top type it is. Windows that disagree at random (a noisy recording) are scattered through it;
windows that disagree in one run are a change: a fault that shows only at part of the load, a
machine that changed, or two recordings joined. :func:`call_change` finds the one point in time
that splits the windows into two parts each mostly of one type, the two types different; a
"healthy" verdict over a part mostly called a fault is then not confident.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import NamedTuple

MIN_PART_WINDOWS = 4
"""Windows a part needs (at least :data:`MIN_PART_SHARE` of them, too)."""
MIN_PART_SHARE = 0.1
"""Share of the windows a part needs."""
PART_PURITY = 0.8
"""Share of a part's windows that must have its type."""


class CallChange(NamedTuple):
    """The windows' calls before and after a change: each part's type, the share of its windows
    of that type, and where the change falls (s)."""

    before: str
    before_share: float
    after: str
    after_share: float
    start_s: float
    at_s: float
    stop_s: float

    def describe(self) -> str:
        return (f"the windows' calls change during the recording: {self.start_s:.0f}-{self.at_s:.0f} s "
                f"mostly {self.before} ({self.before_share:.0%} of its windows), {self.at_s:.0f}-"
                f"{self.stop_s:.0f} s mostly {self.after} ({self.after_share:.0%}): the machine, its load "
                "or its fault changed, or the fault shows part of the time; diagnose the parts apart")


def call_change(calls: Sequence[str], starts_s: Sequence[float], stop_s: float) -> CallChange | None:
    """The split of the windows' ``calls`` (their top types, in time order; windows starting at
    ``starts_s``, s, the last ending at ``stop_s``) into two parts of different types, each
    :data:`PART_PURITY` of one type and of :data:`MIN_PART_WINDOWS` windows or
    :data:`MIN_PART_SHARE` of them; the split whose parts hold the most windows of their type,
    None when there is none."""
    n = len(calls)
    least = max(MIN_PART_WINDOWS, math.ceil(MIN_PART_SHARE * n))
    best: tuple[int, int, str, int, str, int] | None = None
    for k in range(least, n - least + 1):
        (before, n_before), (after, n_after) = (Counter(calls[:k]).most_common(1)[0],
                                                Counter(calls[k:]).most_common(1)[0])
        if before != after and n_before >= PART_PURITY * k and n_after >= PART_PURITY * (n - k) and (
                best is None or n_before + n_after > best[0]):
            best = (n_before + n_after, k, before, n_before, after, n_after)
    if best is None:
        return None
    _, k, before, n_before, after, n_after = best
    return CallChange(before, n_before / k, after, n_after / (n - k), float(starts_s[0]), float(starts_s[k]),
                      float(stop_s))
