"""Parallel worker counts: what was asked for, capped at the tasks there are."""

import pytest

from ballpass.workers import workers_for


@pytest.mark.parametrize("n_jobs, n_tasks, expected", [
    (1000, 1, 1),      # not a thousand processes for one recording
    (40, 3, 3),
    (2, 10, 2),
    (4, 0, 1),         # joblib needs at least one
    (-1, 1, -1),       # "all cores" is counted by joblib under the active backend (Dask too)
    (None, 5, None),   # joblib's active configuration
])
def test_workers_are_capped_at_the_tasks(n_jobs, n_tasks, expected):
    assert workers_for(n_jobs, n_tasks) == expected
