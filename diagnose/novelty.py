"""How much a recording has changed from a baseline of the same machine, on the model's features.

Both recordings are cut into the same windows and described by the same (gain-free, dB)
features the model reads. A feature has *changed* when the median over the recording's windows
moved from the baseline's median by more than :data:`CHANGED_Z` standard errors of that
difference. The standard error takes the spread of the baseline's windows (1.4826 x MAD, but at
least :data:`READING_SD_DB`, the scatter of one dB reading of a noise bin, which is all that is
known when the baseline has few windows), the efficiency of a median, and the number of
independent windows on each side (half-overlapping windows: about half of them). The *novelty*
is the share of features that changed; from :data:`NOVEL_SHARE` on the machine is not what it
was. It is not measured when either side holds fewer than :data:`MIN_WINDOWS` windows. This is
change detection only: which fault it is still comes from the
simulation-trained model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

CHANGED_Z = 3.0
"""Standard errors beyond which a feature has changed (rare for window-to-window scatter)."""
READING_SD_DB = 10.0 / math.log(10.0) * math.pi / math.sqrt(6.0)
"""Standard deviation of ``10 log10`` of an exponential variable (a noise bin's power), dB
(5.57 dB)."""
MEDIAN_EFFICIENCY = math.sqrt(math.pi / 2.0)
"""Standard error of a median over that of a mean (Gaussian scatter)."""
NOVEL_SHARE = 0.25
"""Share of changed features at which a recording counts as changed from its baseline."""
MIN_WINDOWS = 5
"""Windows a side (3 independent ones) below which the features' change is not measured: with
fewer a feature would have to move by 19 dB or more (:data:`CHANGED_Z` standard errors at the
scatter of one reading, :data:`READING_SD_DB`) to count, 30 dB with one window a side, which
even a clear fault's features seldom do; 17 dB at five."""
MOST_CHANGED = 5
"""Features named in the report."""


@dataclass(frozen=True)
class Novelty:
    """A recording against its baseline.

    Attributes
    ----------
    share : float
        Share of features that changed (0-1).
    most_changed : dict of str to float
        The :data:`MOST_CHANGED` features with the largest robust z-scores (signed).
    windows : tuple of (int, int)
        Windows of the recording and of the baseline.
    """

    share: float
    most_changed: dict[str, float]
    windows: tuple[int, int] = (MIN_WINDOWS, MIN_WINDOWS)

    @property
    def measurable(self) -> bool:
        """Whether both sides hold :data:`MIN_WINDOWS` windows, enough to measure a change."""
        return min(self.windows) >= MIN_WINDOWS

    @property
    def novel(self) -> bool:
        return self.measurable and self.share >= NOVEL_SHARE


def novelty(features: pd.DataFrame, baseline: pd.DataFrame, columns: list[str]) -> Novelty:
    """The novelty of the windows ``features`` against the ``baseline`` windows (both from
    :func:`~ballpass.diagnose.features.extract_features`), over ``columns``."""
    now = features[columns].to_numpy(dtype=float)
    before = baseline[columns].to_numpy(dtype=float)
    centre = np.median(before, axis=0)
    spread = np.maximum(1.4826 * np.median(np.abs(before - centre), axis=0), READING_SD_DB)
    independent = np.sqrt(1.0 / _independent(len(now)) + 1.0 / _independent(len(before)))
    z = (np.median(now, axis=0) - centre) / (MEDIAN_EFFICIENCY * spread * independent)
    order = np.argsort(-np.abs(z), kind="stable")[:MOST_CHANGED]
    return Novelty(share=float(np.mean(np.abs(z) > CHANGED_Z)),
                   most_changed={columns[i]: float(z[i]) for i in order}, windows=(len(now), len(before)))


def _independent(n_windows: int) -> float:
    """Independent windows among ``n_windows`` half-overlapping ones."""
    return (n_windows + 1) / 2.0
