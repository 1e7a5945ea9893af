"""Generate a labelled training set in chunks: parallel, resumable, byte-for-byte reproducible.

Each chunk is rendered by a joblib task (:func:`render_chunk`: specs, synthesis, label rows)
and written by the calling process, so workers need no access to the output folder. A killed
run is resumed by running the same command again: finished chunks are kept, the chunk that was
being written is redone, and the result is identical to an uninterrupted run.

Parallel backends
-----------------
``jobs`` worker processes run on the local machine (joblib's ``loky`` backend). Any joblib
backend active around the call is used as is, so large runs go to a Dask cluster without code
changes::

    # command line: a running scheduler (dask-scheduler / dask-worker, or any Dask deployment)
    ballpass generate --n 1000000 --out train/ --backend dask --scheduler tcp://10.0.0.5:8786

    # Python
    import joblib
    from dask.distributed import Client
    from ballpass.datasets import generate_dataset, load_config

    client = Client("tcp://10.0.0.5:8786")        # or Client() for a local cluster
    with joblib.parallel_config(backend="dask"):
        generate_dataset(load_config(n=1_000_000), "train/", jobs=-1)

The workers need ballpass installed (the same version); only the client writes files. With
``--backend dask`` and no ``--scheduler``, a local Dask cluster is started.
"""

from __future__ import annotations

import contextlib
import shutil
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InputError
from ..fault_types import FAULT_TYPES
from ..simulate.records import synthesize
from ..workers import workers_for
from . import storage
from .config import DatasetConfig
from .sampling import label_columns, label_row, record_spec
from .storage import Layout

BACKENDS = ("loky", "threading", "dask")
"""joblib backends that hand results back as they come (chunks are written, and an interrupted
run keeps them, as each finishes); joblib's "multiprocessing" one returns only a list at the
end, and loky runs the same worker processes."""
LABEL_BYTES_PER_RECORD = 3000
"""Disk a record's labels take, bytes: its rows in the chunk CSV and in labels.csv (about 1 kB
each with the default ranges), with room for more resonances and tones."""


@dataclass(frozen=True)
class GenerationSummary:
    """What a call of :func:`generate_dataset` did.

    Attributes
    ----------
    path : Path
    n_records : int
        Records in the dataset.
    n_generated : int
        Records rendered by this call (fewer than ``n_records`` when resuming).
    class_counts : dict of str to int
        Records per fault type in the dataset.
    seconds : float
        Wall time of this call, s.
    """

    path: Path
    n_records: int
    n_generated: int
    class_counts: dict[str, int]
    seconds: float

    @property
    def records_per_s(self) -> float:
        return self.n_generated / self.seconds if self.seconds > 0 else float("inf")


def render_chunk(config: DatasetConfig, chunk: int) -> tuple[int, np.ndarray, list[dict]]:
    """Synthesise chunk ``chunk``: (chunk, float32 signals (records, samples), label rows)."""
    indices = config.chunk_records(chunk)
    specs = [record_spec(config, i) for i in indices]
    signals = np.asarray(synthesize(specs, config.fs_hz, config.duration_s), dtype=storage.SIGNAL_DTYPE)
    if signals.shape != (len(indices), config.n_samples):
        raise RuntimeError(f"synthesize returned shape {signals.shape}, expected "
                           f"{(len(indices), config.n_samples)}")
    return chunk, signals, [label_row(config, i, s) for i, s in zip(indices, specs, strict=True)]


def manifest(config: DatasetConfig, complete: bool, class_counts: dict[str, int] | None = None) -> dict:
    """The manifest of a dataset made from ``config`` (no timings: reruns give the same bytes)."""
    data = {
        "format": storage.FORMAT,
        "ballpass_version": __version__,
        "complete": complete,
        "n_records": config.n_records,
        "n_samples": config.n_samples,
        "fs_hz": config.fs_hz,
        "duration_s": config.duration_s,
        "seed": config.seed,
        "chunk_size": config.chunk_size,
        "n_chunks": config.n_chunks,
        "dtype": np.dtype(storage.SIGNAL_DTYPE).name,
        "signals": "signals/chunk-NNNNN.npy",
        "labels": "labels.csv",
        "config": config.to_dict(),
    }
    if class_counts is not None:
        data["class_counts"] = class_counts
    return data


def _differences(old: dict, new: dict, prefix: str = "") -> list[str]:
    """Dotted names of the entries that differ between two nested dicts."""
    changed = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            changed += _differences(a, b, f"{prefix}{key}.")
        elif a != b:
            changed.append(f"{prefix}{key}")
    return changed


def prepare_output(config: DatasetConfig, root: Path, force: bool) -> Layout:
    """Make ``root`` ready: new, or resuming the same configuration, or cleared with ``force``.

    A dataset that holds no record yet (a run that failed or was stopped before its first
    chunk) is replaced without ``force``: there is nothing in it to lose.
    """
    layout = Layout(root)
    if root.exists() and not root.is_dir():
        raise InputError(f"{root} is a file, not a folder; choose another output folder")
    wanted = manifest(config, complete=False)
    if layout.manifest.is_file():
        found = storage.read_json(layout.manifest)
        changed = _differences(found.get("config", {}), wanted["config"])
        if found.get("ballpass_version") != wanted["ballpass_version"]:
            changed.append(f"made by ballpass {found.get('ballpass_version')}")
        if changed and not force and layout.holds_records():
            raise InputError(f"{root} holds a dataset with a different configuration "
                             f"({', '.join(changed)}); choose another folder or add --force")
        if changed:
            layout.remove_dataset()
    elif root.is_dir() and any(root.iterdir()):
        if not force:
            raise InputError(f"{root} is not empty and holds no ballpass dataset; choose an "
                             "empty folder or add --force")
        layout.remove_dataset()
    layout.make_folders()
    layout.remove_temporaries()
    if not layout.manifest.is_file():
        storage.write_json(layout.manifest, wanted)
    return layout


def check_free_space(config: DatasetConfig, root: Path) -> None:
    """InputError unless the disk of ``root`` has room for the signals of ``config`` (the
    chunks already in ``root`` count as room: kept when resuming, deleted when replaced)."""
    per_record = config.n_samples * np.dtype(storage.SIGNAL_DTYPE).itemsize + LABEL_BYTES_PER_RECORD
    needed = config.n_records * per_record
    existing = Layout(root).stored_bytes()
    folder = next(p for p in (root, *root.parents) if p.exists())
    free = shutil.disk_usage(folder).free
    if needed > free + existing:
        counted = f", counting the {existing / 1e9:.3g} GB of chunks already there" if existing else ""
        raise InputError(f"{config.n_records} records of {config.n_samples} samples need "
                         f"{needed / 1e9:.3g} GB, and {folder} has {(free + existing) / 1e9:.3g} GB free"
                         f"{counted}; free some space, choose another disk, or make a smaller set "
                         "(--n, --duration)")


def check_backend(backend: str | None, scheduler: str | None) -> None:
    """InputError unless ``backend`` is known and ``scheduler`` goes with the Dask backend."""
    if backend is not None and backend not in BACKENDS:
        raise InputError(f"unknown backend {backend!r}; use {', '.join(BACKENDS)}")
    if scheduler is not None and backend != "dask":
        raise InputError("--scheduler goes with --backend dask")


@contextlib.contextmanager
def parallel_backend(backend: str | None, scheduler: str | None) -> Iterator[None]:
    """Run the block under a joblib backend; ``"dask"`` connects to ``scheduler`` (or starts a
    local cluster). None leaves joblib's configuration as it is."""
    import joblib

    check_backend(backend, scheduler)
    if backend is None:
        yield
        return
    if backend != "dask":
        with joblib.parallel_config(backend=backend):
            yield
        return
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError("--backend dask needs dask[distributed]: pip install 'dask[distributed]'") \
            from None
    try:
        client = Client(scheduler) if scheduler else Client()
    except OSError as exc:
        raise InputError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
    with client, joblib.parallel_config(backend="dask"):
        yield


def generate_dataset(
    config: DatasetConfig,
    out: str | Path,
    *,
    jobs: int | None = None,
    force: bool = False,
    progress: bool = False,
    backend: str | None = None,
    scheduler: str | None = None,
) -> GenerationSummary:
    """Generate (or finish) the dataset of ``config`` in the folder ``out``.

    Parameters
    ----------
    config : DatasetConfig
    out : path
        Output folder; created if needed. Holding the same configuration, the run resumes;
        holding another, InputError unless ``force`` (which deletes the old dataset's files).
    jobs : int, optional
        Parallel tasks (joblib ``n_jobs``; -1 all cores or Dask workers). Default: joblib's
        active configuration, else 1 (-1 with the Dask backend).
    force : bool
        Replace a different dataset, or write into a non-empty folder.
    progress : bool
        Show a tqdm progress bar on stderr.
    backend : {None, "loky", "threading", "dask"}
        joblib backend; None uses the active one (see the module docstring).
    scheduler : str, optional
        Address of a Dask scheduler (``backend="dask"``).

    Returns
    -------
    GenerationSummary

    Raises
    ------
    InputError
        Unusable output folder (a file, not writable, full) or a different dataset in it.
    """
    from joblib import Parallel, delayed
    from tqdm import tqdm

    start = time.perf_counter()
    check_backend(backend, scheduler)
    check_free_space(config, Path(out))
    layout = prepare_output(config, Path(out), force)
    shape = {c: (len(config.chunk_records(c)), config.n_samples) for c in range(config.n_chunks)}
    todo = [c for c in range(config.n_chunks) if not storage.chunk_done(layout, c, shape[c])]
    n_todo = sum(shape[c][0] for c in todo)
    final = storage.read_json(layout.manifest)
    if not todo and final.get("complete") and layout.labels.is_file():
        return GenerationSummary(layout.root, config.n_records, 0, final["class_counts"],
                                 time.perf_counter() - start)
    if final.get("complete"):  # a chunk went missing: the set is incomplete until redone
        storage.write_json(layout.manifest, manifest(config, complete=False))
    if jobs is None and backend == "dask":
        jobs = -1
    bar = tqdm(total=config.n_records, initial=config.n_records - n_todo, unit="rec",
               desc="generate", disable=not progress, smoothing=0.1)
    with bar, parallel_backend(backend, scheduler):
        if todo:
            columns = label_columns(config)
            tasks = (delayed(render_chunk)(config, c) for c in todo)
            workers = workers_for(jobs, len(todo))
            for chunk, signals, rows in Parallel(n_jobs=workers, return_as="generator_unordered")(tasks):
                storage.write_chunk(layout, chunk, signals, rows, columns)
                bar.update(len(rows))
    storage.merge_labels(layout, config.n_chunks)
    counts = _class_counts(storage.read_labels(layout.labels, ["fault"])["fault"])
    storage.write_json(layout.manifest, manifest(config, complete=True, class_counts=counts))
    return GenerationSummary(layout.root, config.n_records, n_todo, counts,
                             time.perf_counter() - start)


def _class_counts(faults) -> dict[str, int]:
    counts = Counter(faults)
    return {name: int(counts.get(name, 0)) for name in FAULT_TYPES}
