"""How many parallel workers a job gets: what was asked for, but none left idle."""

from __future__ import annotations


def workers_for(n_jobs: int | None, n_tasks: int) -> int | None:
    """joblib ``n_jobs`` for ``n_tasks`` tasks: a positive ``n_jobs`` capped at the number of
    tasks, so that ``--jobs 1000`` does not start hundreds of processes for a few recordings.
    None (joblib's active configuration) and negative counts (-1: all cores, as the active
    backend counts them, a Dask cluster's included) are left to joblib."""
    if n_jobs is None or n_jobs < 0:
        return n_jobs
    return max(1, min(n_jobs, n_tasks))
