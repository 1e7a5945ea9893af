"""Dataset generation: files, byte-for-byte determinism, resume, refusal, write failures."""

import errno
import json
from pathlib import Path

import numpy as np
import pytest

from ballpass.cli import main
from ballpass.datasets import generate_dataset, load_config, load_dataset, specs_from_labels
from ballpass.datasets.generate import BACKENDS
from ballpass.datasets.sampling import label_columns
from ballpass.datasets.storage import Layout
from ballpass.errors import InputError
from ballpass.simulate.records import synthesize

FS_HZ = 9000.0
DURATION_S = 0.1


def small_config(n=11, chunk_size=4, seed=3, **kwargs):
    return load_config(n=n, chunk_size=chunk_size, seed=seed, duration_s=DURATION_S, **kwargs)


def files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """A small dataset made in one uninterrupted sequential run."""
    root = tmp_path_factory.mktemp("reference") / "set"
    summary = generate_dataset(small_config(), root)
    return root, summary


def test_layout_and_manifest(reference):
    root, summary = reference
    names = set(files(root))
    assert names == {"manifest.json", "labels.csv",
                     *(f"signals/chunk-{c:05d}.npy" for c in range(3)),
                     *(f"labels/chunk-{c:05d}.csv" for c in range(3))}
    manifest = json.loads((root / "manifest.json").read_text())
    assert manifest["complete"] and manifest["n_records"] == 11 and manifest["n_chunks"] == 3
    assert manifest["fs_hz"] == FS_HZ and manifest["duration_s"] == DURATION_S
    assert manifest["seed"] == 3 and manifest["chunk_size"] == 4
    assert manifest["config"] == small_config().to_dict()
    assert sum(manifest["class_counts"].values()) == 11 == summary.n_records == summary.n_generated
    chunk = np.load(root / "signals/chunk-00002.npy", mmap_mode="r")
    assert chunk.dtype == np.float32 and chunk.shape == (3, round(FS_HZ * DURATION_S))


def test_same_config_and_seed_give_identical_bytes(reference, tmp_path):
    root, _ = reference
    generate_dataset(small_config(), tmp_path / "again")
    assert files(tmp_path / "again") == files(root)


def test_parallel_jobs_give_identical_bytes(reference, tmp_path):
    root, _ = reference
    generate_dataset(small_config(), tmp_path / "parallel", jobs=2)
    assert files(tmp_path / "parallel") == files(root)


def test_chunking_does_not_change_the_records(reference, tmp_path):
    root, _ = reference
    generate_dataset(small_config(chunk_size=5), tmp_path / "other")
    signals_a, labels_a = load_dataset(root)
    signals_b, labels_b = load_dataset(tmp_path / "other")
    assert np.array_equal(np.asarray(signals_a), np.asarray(signals_b))
    assert labels_a.drop(columns="chunk").equals(labels_b.drop(columns="chunk"))


def test_another_seed_gives_other_records(reference, tmp_path):
    root, _ = reference
    generate_dataset(small_config(seed=4), tmp_path / "seed4")
    assert not np.array_equal(np.asarray(load_dataset(root)[0]),
                              np.asarray(load_dataset(tmp_path / "seed4")[0]))


def test_labels_regenerate_the_stored_signals(reference):
    signals, labels = load_dataset(reference[0])
    specs = specs_from_labels(labels)
    assert [s.fault for s in specs] == list(labels["fault"])
    again = synthesize(specs, FS_HZ, DURATION_S).astype(np.float32)
    assert np.array_equal(again, signals[:])


def test_resume_redoes_only_the_missing_and_partial_chunks(reference, tmp_path):
    root, _ = reference
    target = tmp_path / "resumed"
    generate_dataset(small_config(), target)
    layout = Layout(target)
    layout.chunk_signals(1).unlink()                      # a chunk lost
    layout.chunk_labels(2).unlink()                       # killed between its two files
    layout.chunk_signals(0).write_bytes(b"\x93NUMPY garbage")  # not a valid array
    (layout.signals_dir / ".chunk-00001.npy.abcd.tmp").write_bytes(b"half")  # a dead temporary
    layout.labels.unlink()
    summary = generate_dataset(small_config(), target)
    assert summary.n_generated == 4 + 3 + 4
    assert files(target) == files(root)


def test_a_chunk_stored_in_another_dtype_is_regenerated_as_float32(reference, tmp_path):
    """A stored chunk counts as done only if its signals are float32 as well as of the chunk's
    shape: one saved as float64 is rendered again, and the folder ends byte-identical."""
    root, _ = reference
    target = tmp_path / "float64"
    generate_dataset(small_config(), target)
    layout = Layout(target)
    stored = np.load(layout.chunk_signals(0))
    np.save(layout.chunk_signals(0), stored.astype(np.float64))
    summary = generate_dataset(small_config(), target)
    assert summary.n_generated == stored.shape[0]
    assert np.load(layout.chunk_signals(0), mmap_mode="r").dtype == np.float32
    assert files(target) == files(root)


def test_an_interrupted_resume_leaves_the_set_marked_incomplete(monkeypatch, tmp_path):
    """Resuming a finished set that lost a chunk marks it incomplete before any work, so a run
    that fails part-way leaves a manifest the loader refuses, not one still saying complete."""
    target = tmp_path / "broken"
    generate_dataset(small_config(), target)
    Layout(target).chunk_signals(1).unlink()

    def crash(config, chunk):
        raise RuntimeError("killed while rendering")

    monkeypatch.setattr("ballpass.datasets.generate.render_chunk", crash)
    with pytest.raises(RuntimeError, match="killed"):
        generate_dataset(small_config(), target, jobs=1)
    assert json.loads((target / "manifest.json").read_text())["complete"] is False
    with pytest.raises(InputError, match="incomplete"):
        load_dataset(target)


def test_finished_dataset_is_not_regenerated(reference, tmp_path):
    target = tmp_path / "done"
    generate_dataset(small_config(), target)
    before = {p: p.stat().st_mtime_ns for p in target.rglob("*") if p.is_file()}
    summary = generate_dataset(small_config(), target)
    assert summary.n_generated == 0
    assert before == {p: p.stat().st_mtime_ns for p in target.rglob("*") if p.is_file()}


def test_different_config_is_refused_unless_forced(reference, tmp_path):
    target = tmp_path / "taken"
    generate_dataset(small_config(), target)
    with pytest.raises(InputError, match=r"different configuration \(n\)"):
        generate_dataset(small_config(n=12), target)
    with pytest.raises(InputError, match="seed"):
        generate_dataset(small_config(seed=9), target)
    with pytest.raises(InputError, match=r"\(params\.rpm\)"):
        generate_dataset(small_config(params=["rpm=1000"]), target)
    generate_dataset(small_config(n=6, chunk_size=3), target, force=True)
    assert set(files(target)) == {"manifest.json", "labels.csv", "signals/chunk-00000.npy",
                                  "signals/chunk-00001.npy", "labels/chunk-00000.csv",
                                  "labels/chunk-00001.csv"}


def test_a_run_that_stored_no_record_is_replaced_without_force(tmp_path):
    """A failed first run leaves only its manifest: the corrected command must not need --force."""
    target = tmp_path / "failed"
    failing = small_config(n=8)
    Layout(target).make_folders()
    (target / "manifest.json").write_text(json.dumps({"format": "ballpass-dataset/1",
                                                      "config": failing.to_dict(), "complete": False}))
    generate_dataset(small_config(n=5), target)
    assert load_dataset(target)[0].shape[0] == 5


def test_a_set_larger_than_the_free_disk_is_refused_before_any_file(monkeypatch, tmp_path):
    import shutil

    target = tmp_path / "huge"
    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage._replace(free=10_000))
    with pytest.raises(InputError, match=r"11 records of 900 samples need 7\.26e-05 GB.*smaller set"):
        generate_dataset(small_config(), target)
    assert not target.exists()
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage._replace(free=80_000))
    generate_dataset(small_config(), target)
    assert load_dataset(target)[0].shape[0] == 11


def test_foreign_folder_is_refused_unless_forced(tmp_path):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "notes.txt").write_text("keep me")
    (target / "signals").mkdir()
    (target / "signals" / "mine.npy").write_text("and me")
    with pytest.raises(InputError, match="not empty"):
        generate_dataset(small_config(n=2), target)
    generate_dataset(small_config(n=2), target, force=True)
    assert (target / "notes.txt").read_text() == "keep me"
    assert (target / "signals" / "mine.npy").read_text() == "and me"
    assert load_dataset(target)[0].shape[0] == 2


def test_output_under_a_file_is_an_input_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    for out in (blocker, blocker / "set"):
        with pytest.raises(InputError) as info:
            generate_dataset(small_config(n=2), out)
        assert "\n" not in str(info.value)


def test_full_disk_leaves_no_partial_chunk(monkeypatch, tmp_path):
    target = tmp_path / "full"
    real_write_bytes = Path.write_bytes
    calls = []

    def fill_up(self, data):
        calls.append(self)
        if len(calls) == 4:  # manifest, chunk 0 signals and labels; then the disk is full
            real_write_bytes(self, data[: len(data) // 2])  # half-way, as a real write stops
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_write_bytes(self, data)

    monkeypatch.setattr(Path, "write_bytes", fill_up)
    with pytest.raises(InputError, match="No space left on device") as info:
        generate_dataset(small_config(), target)
    monkeypatch.undo()
    assert "\n" not in str(info.value) and "chunk-00001.npy" in str(info.value)
    leftovers = {str(p.relative_to(target)) for p in target.rglob("*") if p.is_file()}
    assert leftovers == {"manifest.json", "signals/chunk-00000.npy", "labels/chunk-00000.csv"}
    generate_dataset(small_config(), target)  # space freed: the run resumes and completes
    assert load_dataset(target)[0].shape[0] == 11


def test_write_error_inside_atomic_write_removes_the_temporary(monkeypatch, tmp_path):
    def no_space(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr("os.fsync", no_space)
    with pytest.raises(InputError, match="cannot write"):
        generate_dataset(small_config(n=2), tmp_path / "set")
    monkeypatch.undo()
    assert [p for p in (tmp_path / "set").rglob("*") if p.is_file()] == []


@pytest.mark.xdist_group("dask")   # one at a time: each cluster serves HTTP on port 8787
def test_dask_backend_gives_identical_bytes(reference, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    import joblib

    root, _ = reference
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2,
                            dashboard_address=None), joblib.parallel_config(backend="dask"):
        generate_dataset(small_config(), tmp_path / "dask", jobs=-1)
    assert files(tmp_path / "dask") == files(root)


@pytest.mark.xdist_group("dask")   # one at a time: each cluster serves HTTP on port 8787
def test_dask_scheduler_option_connects_to_a_running_cluster(reference, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    root, _ = reference
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2,
                            dashboard_address=None) as cluster:
        generate_dataset(small_config(), tmp_path / "dask", backend="dask",
                         scheduler=cluster.scheduler.address)
    assert files(tmp_path / "dask") == files(root)



@pytest.mark.parametrize("backend", [b for b in BACKENDS if b != "dask"])
def test_every_local_backend_gives_identical_bytes(backend, reference, tmp_path):
    """Each backend `generate --backend` offers runs and gives the same set (joblib's
    "multiprocessing" one, which hands back no result before all are done, was offered and
    crashed with a traceback)."""
    root, _ = reference
    generate_dataset(small_config(), tmp_path / backend, jobs=2, backend=backend)
    assert files(tmp_path / backend) == files(root)
    assert main(["generate", "--backend", backend, "--n", "2", "--duration", "0.05", "--quiet",
                 "--out", str(tmp_path / f"cli-{backend}")]) == 0

def test_unknown_backend_and_lonely_scheduler_are_input_errors(tmp_path):
    with pytest.raises(InputError, match="unknown backend"):
        generate_dataset(small_config(n=2), tmp_path / "a", backend="spark")
    with pytest.raises(InputError, match="--backend dask"):
        generate_dataset(small_config(n=2), tmp_path / "b", scheduler="tcp://localhost:8786")
    assert list(tmp_path.iterdir()) == []  # refused before touching the disk


def test_both_signal_models_round_trip_through_the_labels(tmp_path):
    config = small_config(n=6, chunk_size=3, params=["model=choice:impulse,2dof"])
    generate_dataset(config, tmp_path / "models")
    signals, labels = load_dataset(tmp_path / "models")
    assert set(labels["model"]) == {"impulse", "2dof"}
    again = synthesize(specs_from_labels(labels), FS_HZ, DURATION_S).astype(np.float32)
    assert np.array_equal(again, signals[:])
    assert list(labels.columns) == list(label_columns(config))
