"""Lazy loading: the SignalSet indexes like the whole array without holding it."""

import json
import shutil

import numpy as np
import pytest

from ballpass.datasets import SignalSet, generate_dataset, load_config, load_dataset
from ballpass.errors import InputError


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("load") / "set"
    generate_dataset(load_config(n=10, chunk_size=3, duration_s=0.05, seed=5), root)
    signals, labels = load_dataset(root)
    whole = np.concatenate([np.load(p) for p in sorted((root / "signals").glob("chunk-*.npy"))])
    return root, signals, labels, whole


def test_shape_len_and_labels(dataset):
    _, signals, labels, whole = dataset
    assert isinstance(signals, SignalSet)
    assert len(signals) == 10 and signals.shape == whole.shape == (10, 450)
    assert signals.dtype == np.float32 and signals.fs_hz == 9000.0
    assert list(labels["record"]) == list(range(10))
    assert list(labels["chunk"]) == [0, 0, 0, 1, 1, 1, 2, 2, 2, 3]


@pytest.mark.parametrize("key", [
    0, 4, -1, np.int64(7),
    slice(None), slice(2, 8), slice(None, None, -3), slice(9, 100),
    [9, 0, 4, 4], np.array([], dtype=int), np.arange(10) % 2 == 0,
    (slice(1, 5), slice(10, 20)), (3, slice(None, 7)),
])
def test_indexing_matches_the_whole_array(dataset, key):
    _, signals, _, whole = dataset
    got = signals[key]
    expected = whole[key] if not isinstance(key, list) else whole[np.array(key)]
    assert isinstance(got, np.ndarray) and not isinstance(got, np.memmap)
    assert got.shape == expected.shape and np.array_equal(got, expected)


@pytest.mark.parametrize("key", [10, -11, [0, 10], np.ones(9, dtype=bool), 1.5, (1, 2, 3)])
def test_bad_indices_raise_index_error(dataset, key):
    with pytest.raises(IndexError):
        dataset[1][key]


def test_iteration_record_by_record_and_by_chunk(dataset):
    _, signals, _, whole = dataset
    assert np.array_equal(np.stack(list(signals)), whole)
    blocks = list(signals.chunks())
    assert [len(b) for b in blocks] == [3, 3, 3, 1]
    assert all(isinstance(b, np.memmap) for b in blocks)  # mapped, not read
    assert np.array_equal(np.concatenate(blocks), whole)
    assert np.array_equal(np.asarray(signals), whole)


def test_memory_maps_stay_bounded(dataset):
    root, _, _, whole = dataset
    signals = SignalSet(root, json.loads((root / "manifest.json").read_text()), open_chunks=2)
    for i in range(10):
        assert np.array_equal(signals[i], whole[i])
    assert len(signals._open) == 2


def test_incomplete_or_foreign_folders_are_input_errors(dataset, tmp_path):
    root = dataset[0]
    with pytest.raises(InputError, match=r"no manifest\.json"):
        load_dataset(tmp_path)
    manifest = json.loads((root / "manifest.json").read_text())
    (tmp_path / "manifest.json").write_text(json.dumps({**manifest, "complete": False}))
    with pytest.raises(InputError, match="incomplete; run the same generate command"):
        load_dataset(tmp_path)
    (tmp_path / "manifest.json").write_text("{not json")
    with pytest.raises(InputError, match="cannot read"):
        load_dataset(tmp_path)
    with pytest.raises(InputError, match="not found"):
        load_dataset(tmp_path / "absent")
    with pytest.raises(InputError, match="is a file, not a dataset folder"):
        load_dataset(tmp_path / "manifest.json")


@pytest.mark.parametrize("damage, named", [
    (lambda root: (root / "labels.csv").unlink(), "labels.csv"),
    (lambda root: (root / "signals" / "chunk-00001.npy").unlink(), "signals/chunk-00001.npy"),
    (lambda root: (root / "signals" / "chunk-00003.npy").write_bytes(
        (root / "signals" / "chunk-00003.npy").read_bytes()[:200]), "signals/chunk-00003.npy"),
])
def test_a_missing_or_cut_file_is_named_and_regenerating_restores_it(dataset, tmp_path, damage, named):
    """Not a FileNotFoundError from deep in the training: the file, and how to get it back."""
    root = tmp_path / "set"
    shutil.copytree(dataset[0], root)
    (root / "labels" / "chunk-00002.csv").unlink()     # not read once merged: no matter
    assert load_dataset(root)[0].shape == dataset[1].shape
    damage(root)
    with pytest.raises(InputError, match=f"{named} missing or damaged; run the same generate command"):
        load_dataset(root)
    generate_dataset(load_config(n=10, chunk_size=3, duration_s=0.05, seed=5), root)
    np.testing.assert_array_equal(np.asarray(load_dataset(root)[0]), dataset[3])
