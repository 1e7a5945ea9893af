"""Change against a baseline recording, on the model's features."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ballpass.diagnose.novelty import CHANGED_Z, MIN_WINDOWS, NOVEL_SHARE, READING_SD_DB, novelty

COLUMNS = [f"f{i}" for i in range(20)]


def _windows(n: int, seed: int, shift: np.ndarray | float = 0.0, sd: float = 2.0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    return pd.DataFrame(rng.normal(10.0, sd, (n, len(COLUMNS))) + shift, columns=COLUMNS)


def test_the_same_machine_has_not_changed():
    change = novelty(_windows(19, 1), _windows(19, 2), COLUMNS)
    assert change.share < NOVEL_SHARE and not change.novel
    assert len(change.most_changed) == 5


def test_features_that_moved_are_counted_and_named():
    shift = np.zeros(len(COLUMNS))
    shift[:8] = 15.0                                     # 8 of 20 features up 15 dB
    change = novelty(_windows(19, 1, shift), _windows(19, 2), COLUMNS)
    assert change.share == pytest.approx(8 / 20)
    assert change.novel
    assert set(change.most_changed) <= set(COLUMNS[:8])
    assert all(z > CHANGED_Z for z in change.most_changed.values())


def test_a_one_window_baseline_counts_only_changes_beyond_reading_scatter():
    # one window on each side: the spread is unknown, so the noise-bin scatter is assumed
    before = _windows(1, 1, sd=0.0)
    small = novelty(before + 2 * READING_SD_DB, before, COLUMNS)
    large = novelty(before + 10 * READING_SD_DB, before, COLUMNS)
    assert small.share == 0.0 and large.share == 1.0
    assert not large.measurable and not large.novel       # too few windows to call it a change


def test_a_change_is_measured_from_min_windows_a_side():
    shift = np.full(len(COLUMNS), 3 * READING_SD_DB)
    for n_now, n_before, measurable in [(MIN_WINDOWS, MIN_WINDOWS, True), (MIN_WINDOWS - 1, 19, False),
                                        (19, MIN_WINDOWS - 1, False), (19, 19, True)]:
        change = novelty(_windows(n_now, 1, shift), _windows(n_before, 2), COLUMNS)
        assert change.windows == (n_now, n_before) and change.measurable == measurable
        assert change.novel == measurable


def test_direction_is_kept_in_the_scores():
    shift = np.zeros(len(COLUMNS))
    shift[0] = -20.0
    change = novelty(_windows(19, 1, shift), _windows(19, 2), COLUMNS)
    assert change.most_changed["f0"] < -CHANGED_Z
