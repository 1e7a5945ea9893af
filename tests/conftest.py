"""Shared fixtures: a small simulated training set and a model trained on it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# The suite runs one pytest worker per core: a worker's OpenMP threads (model fitting) would
# only contend with the other worker's. Set before scikit-learn loads; the workers inherit it.
os.environ.setdefault("OMP_NUM_THREADS", "1")

from ballpass.datasets import generate_dataset, load_config


@pytest.fixture(scope="session")
def small_training_set(tmp_path_factory) -> Path:
    """300 one-second records from the default ranges, speeds capped for a quick set."""
    out = tmp_path_factory.mktemp("train") / "set"
    config = load_config(n=300, seed=11, classes="healthy=0.4,outer=0.2,inner=0.2,ball=0.2",
                         params=["rpm=uniform:900,2400", "snr_db=uniform:5,30"])
    generate_dataset(config, out, jobs=2)
    return out


@pytest.fixture(scope="session")
def small_model(small_training_set):
    """A model trained on :func:`small_training_set`, and its held-out report."""
    from ballpass.diagnose.training import train_from_dataset

    return train_from_dataset(small_training_set, n_jobs=1)


@pytest.fixture(scope="session")
def small_model_file(small_model, tmp_path_factory) -> Path:
    from ballpass.diagnose.model_store import save_model

    path = tmp_path_factory.mktemp("model") / "small.skops"
    save_model(small_model[0], path)
    return path
