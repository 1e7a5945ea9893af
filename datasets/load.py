"""Open a generated dataset lazily: the signals stay in their memory-mapped chunk files."""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..simulate.kinematics import cage_order
from ..simulate.records import RecordSpec
from . import storage
from .sampling import LABEL_COLUMNS, fastest_shaft_hz
from .storage import Layout


class SignalSet:
    """The signals of a dataset, shape ``(records, samples)``, read from disk on demand.

    Supports ``len``, ``shape``, indexing by an integer (one record, shape ``(samples,)``), a
    slice, an integer array or a boolean mask (an array ``(k, samples)``), a further index on
    the samples axis (``signals[10:20, :1000]``), iteration record by record, and
    :meth:`chunks` for chunk-by-chunk processing. Only what is indexed is read into memory;
    ``np.asarray(signals)`` reads everything (on purpose only).

    Parameters
    ----------
    root : path
        Dataset folder.
    manifest : dict
        Its manifest (``n_records``, ``n_samples``, ``chunk_size``, ``fs_hz``).
    open_chunks : int
        Memory maps kept open at once (each holds a file descriptor).
    """

    def __init__(self, root: str | Path, manifest: dict, open_chunks: int = 16) -> None:
        self._layout = Layout(Path(root))
        self.manifest = manifest
        self.fs_hz = float(manifest["fs_hz"])
        self.shape = (int(manifest["n_records"]), int(manifest["n_samples"]))
        self._chunk_size = int(manifest["chunk_size"])
        self._open: OrderedDict[int, np.ndarray] = OrderedDict()
        self._max_open = open_chunks

    dtype = np.dtype(storage.SIGNAL_DTYPE)
    ndim = 2

    def __len__(self) -> int:
        return self.shape[0]

    def __repr__(self) -> str:
        return f"SignalSet({self._layout.root}, shape={self.shape}, fs_hz={self.fs_hz:g})"

    def _chunk(self, chunk: int) -> np.ndarray:
        if chunk in self._open:
            self._open.move_to_end(chunk)
            return self._open[chunk]
        mapped = storage.open_chunk(self._layout, chunk)
        self._open[chunk] = mapped
        if len(self._open) > self._max_open:
            self._open.popitem(last=False)
        return mapped

    @property
    def n_chunks(self) -> int:
        return -(-len(self) // self._chunk_size)

    def chunks(self) -> Iterator[np.ndarray]:
        """Each stored chunk in order, as a read-only array ``(records, samples)``."""
        for chunk in range(self.n_chunks):
            yield self._chunk(chunk)

    def __iter__(self) -> Iterator[np.ndarray]:
        for block in self.chunks():
            yield from (np.array(row) for row in block)

    def _rows(self, key) -> np.ndarray | int:
        n = len(self)
        if isinstance(key, slice):
            return np.arange(n)[key]
        if isinstance(key, int | np.integer) and not isinstance(key, bool):
            if not -n <= key < n:
                raise IndexError(f"record {key} out of range for {n} records")
            return int(key) % n
        rows = np.asarray(key)
        if rows.dtype == bool:
            if rows.shape != (n,):
                raise IndexError(f"boolean index of shape {rows.shape} for {n} records")
            return np.flatnonzero(rows)
        if rows.ndim != 1 or not np.issubdtype(rows.dtype, np.integer):
            raise IndexError("index records with an int, a slice, an integer array or a mask")
        if rows.size and not (rows.min() >= -n and rows.max() < n):
            raise IndexError(f"record index out of range for {n} records")
        return rows % n

    def _gather(self, rows: np.ndarray) -> np.ndarray:
        out = np.empty((len(rows), self.shape[1]), dtype=self.dtype)
        chunk_of = rows // self._chunk_size
        for chunk in np.unique(chunk_of):
            where = np.flatnonzero(chunk_of == chunk)
            out[where] = self._chunk(int(chunk))[rows[where] - chunk * self._chunk_size]
        return out

    def __getitem__(self, key) -> np.ndarray:
        samples = slice(None)
        if isinstance(key, tuple):
            if len(key) != 2:
                raise IndexError("index a SignalSet with [records] or [records, samples]")
            key, samples = key
        rows = self._rows(key)
        if isinstance(rows, int):
            chunk, local = divmod(rows, self._chunk_size)
            return np.array(self._chunk(chunk)[local, samples])
        return self._gather(rows)[:, samples]

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        whole = np.concatenate(list(self.chunks()), axis=0)
        return whole if dtype is None else whole.astype(dtype)


def read_manifest(path: str | Path) -> dict:
    """The manifest of the dataset in ``path``; InputError unless it is complete."""
    layout = Layout(Path(path))
    if not layout.root.exists():
        raise InputError(f"dataset folder {path} not found; give a folder made by `ballpass generate`")
    if not layout.root.is_dir():
        raise InputError(f"{path} is a file, not a dataset folder; give the folder `ballpass generate "
                         "--out` made")
    if not layout.manifest.is_file():
        raise InputError(f"{path} holds no manifest.json: not a ballpass dataset folder; make one "
                         "with `ballpass generate --out DIR`")
    manifest = storage.read_json(layout.manifest)
    if manifest.get("format") != storage.FORMAT:
        raise InputError(f"{layout.manifest} is not a {storage.FORMAT} manifest")
    if not manifest.get("complete"):
        raise InputError(f"the dataset in {path} is incomplete; run the same generate command "
                         "again to finish it")
    return manifest


def load_dataset(path: str | Path) -> tuple[SignalSet, pd.DataFrame]:
    """Open a dataset written by :func:`ballpass.datasets.generate_dataset`.

    Parameters
    ----------
    path : path
        Dataset folder.

    Returns
    -------
    signals : SignalSet
        Lazy ``(records, samples)`` float32 signals, in the units of each record's ``units``
        label; ``signals.fs_hz`` is the sampling rate, Hz.
    labels : pandas.DataFrame
        One row per record, in record order: ``record``, ``chunk``, ``condition`` and every
        parameter of :meth:`RecordSpec.to_row`.
    """
    manifest = read_manifest(path)
    signals = SignalSet(path, manifest)
    layout = Layout(Path(path))
    chunk_size, (n_records, n_samples) = int(manifest["chunk_size"]), signals.shape
    shapes = [(min(chunk_size, n_records - c * chunk_size), n_samples) for c in range(signals.n_chunks)]
    damaged = [layout.chunk_signals(c) for c, shape in enumerate(shapes)
               if not storage.signals_whole(layout, c, shape)]
    if not layout.labels.is_file():
        damaged.insert(0, layout.labels)
    if damaged:
        raise InputError(f"{path}: {damaged[0].relative_to(path)}"
                         + (f" and {len(damaged) - 1} more file(s)" if len(damaged) > 1 else "")
                         + " missing or damaged; run the same generate command again to restore the set")
    labels = storage.read_labels(layout.labels)
    if len(labels) != len(signals):
        raise InputError(f"{path}: labels.csv has {len(labels)} rows for {len(signals)} signals; "
                         "regenerate the dataset")
    return signals, labels


def slowest_cage_hz(path: str | Path) -> float:
    """The lowest cage frequency (FTF, Hz) among the records of the set in ``path``, from its
    labels (the speeds as drawn, after any cap the sampling rate put on them)."""
    table = pd.read_csv(Layout(Path(path)).labels,
                        usecols=["shaft_hz", "ball_diameter_m", "pitch_diameter_m", "contact_angle_rad"])
    ratio = table["ball_diameter_m"] / table["pitch_diameter_m"] * np.cos(table["contact_angle_rad"])
    return float((cage_order(ratio) * table["shaft_hz"]).min())


def capped_speed_count(path: str | Path) -> int:
    """How many records of the set in ``path`` turn at the fastest speed its rate allows
    (:func:`~ballpass.datasets.sampling.fastest_shaft_hz`) rather than the speed drawn."""
    fs_hz = float(read_manifest(path)["fs_hz"])
    specs = specs_from_labels(pd.read_csv(Layout(Path(path)).labels))
    return sum(math.isclose(s.shaft_hz, fastest_shaft_hz(s.geometry, fs_hz), rel_tol=1e-9) for s in specs)


def specs_from_labels(labels: pd.DataFrame) -> list[RecordSpec]:
    """The :class:`RecordSpec` of every row of a labels table (to re-render or inspect)."""
    spec_columns = [c for c in labels.columns if c not in LABEL_COLUMNS]
    return [RecordSpec.from_row(row) for row in labels[spec_columns].to_dict("records")]
