"""The files of a dataset folder, each written atomically.

Layout::

    manifest.json               configuration, version, fs, duration, seed, n, chunking
    signals/chunk-00000.npy     float32 array (records, samples), memory-mappable
    labels/chunk-00000.csv      one row per record of that chunk
    labels.csv                  all rows, merged once every chunk is done

A chunk counts as done when both of its files exist with the right shape; every file appears
under its name whole or not at all (temporary name in the same folder, fsync, ``os.replace``).
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..fileio import atomic_path

FORMAT = "ballpass-dataset/1"
SIGNAL_DTYPE = np.float32


@contextlib.contextmanager
def writing(path: Path) -> Iterator[None]:
    """Turn an OSError while writing ``path`` (full disk, no permission) into InputError."""
    try:
        yield
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise InputError(f"cannot write {path}: {reason}; free some space or choose another "
                         "output folder") from exc


@dataclass(frozen=True)
class Layout:
    """Paths of the files of the dataset in ``root``."""

    root: Path

    @property
    def manifest(self) -> Path:
        return self.root / "manifest.json"

    @property
    def labels(self) -> Path:
        return self.root / "labels.csv"

    @property
    def signals_dir(self) -> Path:
        return self.root / "signals"

    @property
    def labels_dir(self) -> Path:
        return self.root / "labels"

    def chunk_signals(self, chunk: int) -> Path:
        return self.signals_dir / f"chunk-{chunk:05d}.npy"

    def chunk_labels(self, chunk: int) -> Path:
        return self.labels_dir / f"chunk-{chunk:05d}.csv"

    def folders(self) -> tuple[Path, ...]:
        return (self.root, self.signals_dir, self.labels_dir)

    def make_folders(self) -> None:
        for folder in self.folders():
            with writing(folder):
                folder.mkdir(parents=True, exist_ok=True)

    def remove_temporaries(self) -> None:
        """Delete the temporary files an interrupted run left behind."""
        for folder in self.folders():
            for tmp in folder.glob(".*.tmp"):
                tmp.unlink()

    def chunk_files(self) -> list[Path]:
        """The chunk files (signals and labels) in the folder."""
        return [*self.signals_dir.glob("chunk-*.npy"), *self.labels_dir.glob("chunk-*.csv")]

    def holds_records(self) -> bool:
        """Whether any record is stored (a chunk's signals, or the merged labels)."""
        return self.labels.is_file() or any(self.signals_dir.glob("chunk-*.npy"))

    def stored_bytes(self) -> int:
        """Bytes of the chunks' signals in the folder (0 if none)."""
        return sum(path.stat().st_size for path in self.signals_dir.glob("chunk-*.npy"))

    def remove_dataset(self) -> None:
        """Delete the files of a dataset in ``root`` (chunks, labels, manifest), nothing else."""
        for path in (*self.chunk_files(), self.manifest, self.labels):
            with writing(path):
                path.unlink(missing_ok=True)
        self.remove_temporaries()


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with writing(path), atomic_path(path) as tmp:
        tmp.write_bytes(data)


def write_json(path: Path, data: dict) -> None:
    write_bytes(path, (json.dumps(data, indent=2) + "\n").encode())


def read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read {path} ({exc}); is it a ballpass dataset?") from None


def _csv_bytes(rows: Sequence[dict], columns: Sequence[str]) -> bytes:
    """CSV of ``rows`` in ``columns`` (absent cells empty); each cell's text depends only on its
    value (object dtype: no per-chunk int/float promotion), floats in round-trip form."""
    extra = set().union(*rows) - set(columns)
    if extra:
        raise ValueError(f"label rows carry columns outside the table: {sorted(extra)}")
    buffer = io.StringIO()
    pd.DataFrame(list(rows), columns=list(columns), dtype=object).to_csv(
        buffer, index=False, lineterminator="\n")
    return buffer.getvalue().encode()


def write_chunk(layout: Layout, chunk: int, signals: np.ndarray, rows: Sequence[dict],
                columns: Sequence[str]) -> None:
    """Store one chunk: the float32 signals first, then the labels that mark it done."""
    if len(rows) != len(signals):
        raise ValueError(f"chunk {chunk}: {len(signals)} signals but {len(rows)} label rows")
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.ascontiguousarray(signals, dtype=SIGNAL_DTYPE),
                              allow_pickle=False)
    write_bytes(layout.chunk_signals(chunk), buffer.getvalue())
    write_bytes(layout.chunk_labels(chunk), _csv_bytes(rows, columns))


def open_chunk(layout: Layout, chunk: int) -> np.ndarray:
    """The signals of ``chunk`` as a read-only memory map, shape (records, samples)."""
    return np.load(layout.chunk_signals(chunk), mmap_mode="r", allow_pickle=False)


def chunk_done(layout: Layout, chunk: int, shape: tuple[int, int]) -> bool:
    """Whether ``chunk`` is stored whole: labels present and signals of ``shape``, float32."""
    return layout.chunk_labels(chunk).is_file() and signals_whole(layout, chunk, shape)


def signals_whole(layout: Layout, chunk: int, shape: tuple[int, int]) -> bool:
    """Whether the signals of ``chunk`` are stored, of ``shape`` and float32."""
    try:
        stored = open_chunk(layout, chunk)
    except (OSError, ValueError):
        return False
    return stored.shape == shape and stored.dtype == SIGNAL_DTYPE


def merge_labels(layout: Layout, n_chunks: int) -> None:
    """Concatenate the chunks' label files into ``labels.csv`` (one header), atomically.

    The chunks share their columns, so they are joined as text: exact, in constant memory.
    """
    with writing(layout.labels), atomic_path(layout.labels) as tmp, \
            open(tmp, "w", encoding="utf-8") as out:
        for chunk in range(n_chunks):
            with open(layout.chunk_labels(chunk), encoding="utf-8") as handle:
                header = handle.readline()
                if chunk == 0:
                    out.write(header)
                    first_header = header
                elif header != first_header:
                    raise InputError(f"{layout.chunk_labels(chunk)} has other columns than chunk 0; "
                                     "regenerate the dataset with --force")
                shutil.copyfileobj(handle, out)


# pandas 3 parses floats exactly by default (and deprecates asking for it)
_EXACT_FLOATS = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def read_labels(path: Path, columns: Sequence[str] | None = None) -> pd.DataFrame:
    """A labels CSV with its floats exactly as written (round-trip parsing)."""
    return pd.read_csv(path, usecols=columns, keep_default_na=False, na_values=[""], **_EXACT_FLOATS)
