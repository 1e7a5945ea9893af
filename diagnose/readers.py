"""Read a recording file into one clean signal: a 1-D float64 array and its sampling rate.

:func:`read_recording` is the one entry point. The format comes from the file's first bytes
(the extension only breaks ties): NumPy ``.npy``, MATLAB ``.mat`` (v4-v7; v7.3 with h5py), NI
``.tdms`` (with npTDMS), WAV, and otherwise a text table (see
:mod:`ballpass.diagnose.text_tables`). Every problem with
the file raises :class:`~ballpass.errors.InputError` with a one-line message naming the problem
and the fix; how the file was interpreted (where the rate came from, which column was read,
the encoding) is recorded in :attr:`Recording.notes`.
"""

from __future__ import annotations

import logging
import math
import numbers
import stat
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.io
from scipy.io import wavfile

from ..errors import ColumnNotFound, InputError, SeveralSignals, missing_file
from .text_tables import TIME_COLUMN_ORIGIN, FileSignal, listing, looks_like_time, read_text_table

MAX_SAMPLES = 20_000_000
"""Default largest signal accepted (160 MB of float64: over 6 min at 51.2 kHz)."""
MAX_TEXT_BYTES = 1 << 30
"""Default largest text file accepted (1 GiB)."""

_TEXT_SUFFIXES = frozenset({"", ".csv", ".txt", ".tsv", ".tab", ".dat", ".asc"})
_FORMAT_SUFFIXES = {"npy": ".npy", "mat": ".mat", "wav": ".wav", "tdms": ".tdms"}
_FOREIGN_MAGIC = ((b"PK\x03\x04", "a zip archive (.npz, .xlsx, ...)"), (b"\x1f\x8b", "gzip-compressed"),
                  (b"\x89HDF\r\n\x1a\n", "an HDF5 file"), (b"\xd0\xcf\x11\xe0", "an old Excel/Office file"),
                  (b"fLaC", "FLAC audio"), (b"OggS", "Ogg audio"))
_MAT_NUMERIC = frozenset({"double", "single", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
                          "uint64"})
_MAT_SIGNAL_WORDS = ("vib", "acc")
"""Words in a MATLAB variable's name that mark it as the accelerometer signal among several."""
_TIME_CHANNEL = "channel 0, read as time in seconds"
"""Where the rate of an array whose first channel rises evenly comes from."""
SHAFT_RATE_MAX_SHARE = 0.01
"""Largest share of a file's sampling rate its stored shaft rate (Hz) may be: the fault lines
read reach 25-40 shaft orders and need 4 times that rate, so a faster shaft could not be
analysed (MFPT: 25 Hz at 97656 or 48828 Hz)."""
_MAT_FS_NAMES = frozenset({"fs", "fs_hz", "sr", "fsamp", "fsample", "sample_rate", "samplerate",
                           "sampling_rate", "samplingrate", "sampling_frequency"})


@dataclass(frozen=True, eq=False)
class Recording:
    """One channel of a recording file, ready for analysis.

    Attributes
    ----------
    signal : ndarray, shape (n_samples,)
        float64, finite, in the file's units (WAV integer PCM: full scale = 1).
    fs_hz : float or None
        Sampling rate, Hz: the caller's, else the file's (time column, WAV header, MATLAB ``fs``
        variable, TDMS ``wf_increment``); None when neither gives it.
    source : str
        The path read.
    column : str
        The column, variable or channel read.
    format : {"text", "npy", "mat", "wav", "tdms"}
        The format the file was read as.
    notes : tuple of str
        How the file was interpreted, one sentence each (rate origin, column choice, encoding...).
    channels : tuple of str
        Every signal the file holds, as ``column`` values (empty: only the one read).
    stored_rpm : tuple of (str, float) or None
        A shaft speed the file stores (a MATLAB scalar ``*RPM`` variable, e.g. CWRU's
        ``X105RPM``; MFPT's ``bearing.rate`` in Hz beside its ``bearing.sr``): its name and
        value, rpm.
    fs_origin : str or None
        Where the rate was read, when it came from the file (e.g. "the WAV header"); None when
        the caller gave it or nothing did.
    warnings : tuple of str
        What in the file may make a diagnosis wrong (a rate given that the file contradicts).
    """

    signal: np.ndarray
    fs_hz: float | None
    source: str
    column: str
    format: str
    notes: tuple[str, ...] = ()
    channels: tuple[str, ...] = ()
    stored_rpm: tuple[str, float] | None = None
    fs_origin: str | None = None
    warnings: tuple[str, ...] = ()

    @property
    def duration_s(self) -> float | None:
        """Length of the record, s (None without a sampling rate)."""
        return None if self.fs_hz is None else self.signal.size / self.fs_hz


def read_recording(path: str | Path, *, fs_hz: float | None = None, column: str | int | None = None,
                   max_samples: int = MAX_SAMPLES, max_text_bytes: int = MAX_TEXT_BYTES) -> Recording:
    """Read one channel of a recording file and its sampling rate.

    Parameters
    ----------
    path : str or Path
        CSV/TXT table (any separator, optional header and time column), ``.npy``, ``.mat``, ``.wav``
        or ``.tdms``.
    fs_hz : float, optional
        Sampling rate, Hz. Overrides the file's (a disagreement is warned of); needed when the file has none.
    column : str or int, optional
        Which signal: a column name or 0-based index (text), a variable name, ``"name:channel"`` or a
        channel index (.mat), ``"group/channel"`` (.tdms), a channel index (.npy 2-D, .wav). Default:
        the first signal column or channel (noted when there are several); in .mat and .tdms the
        ``*_DE_time`` variable, the only numeric one, or the one named as vibration/acceleration.
    max_samples : int
        Largest number of samples accepted; a longer file is refused before it is loaded.
    max_text_bytes : int
        Largest text file accepted, bytes.

    Returns
    -------
    Recording
        ``signal`` shape (n_samples,), float64, finite.

    Raises
    ------
    InputError
        Any problem with the file or the arguments, in one line naming the fix.
    """
    path = Path(path)
    if fs_hz is not None and not (isinstance(fs_hz, numbers.Real) and math.isfinite(fs_hz) and fs_hz > 0):
        raise InputError(f"sampling rate {fs_hz!r} Hz is not a positive number; give --fs in Hz, e.g. 12000")
    kind, notes = _detect_format(path, _head(path))
    if kind == "npy":
        found = _read_npy(path, column, max_samples)
    elif kind == "wav":
        found = _read_wav(path, column, max_samples)
    elif kind == "mat":
        found = _read_mat(path, column, max_samples)
    elif kind == "tdms":
        found = _read_tdms(path, column, max_samples)
    else:
        found = read_text_table(path, column=column, fs_given=fs_hz is not None, max_samples=max_samples,
                                max_bytes=max_text_bytes)
    fs, fs_notes, fs_warnings = _resolve_fs(path, fs_hz, found.fs_hz, found.fs_origin)
    return Recording(found.signal, fs, str(path), found.column, kind, (*notes, *found.notes, *fs_notes),
                     found.channels, found.stored_rpm, found.fs_origin if fs_hz is None else None,
                     fs_warnings)


# ----------------------------------------------------------------------------- file and format

def _head(path: Path) -> bytes:
    """The first bytes of a readable, non-empty regular file."""
    try:
        info = path.stat()
        if stat.S_ISREG(info.st_mode) and info.st_size:
            with open(path, "rb") as f:
                return f.read(512)
    except FileNotFoundError:
        raise missing_file(path) from None
    except (OSError, ValueError) as exc:   # permissions, a NUL in the name, a name too long...
        reason = getattr(exc, "strerror", None) or str(exc)
        raise InputError(f"cannot open {path} ({reason}); check the path and its permissions") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{path} is a folder; give a recording file inside it")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{path} is not a regular file (a device or pipe); save the recording to a file")
    raise InputError(f"{path} is empty (0 bytes); give the file that holds the recording")


def _detect_format(path: Path, head: bytes) -> tuple[str, list[str]]:
    """"npy", "wav", "mat", "tdms" or "text", from the first bytes, then the extension."""
    suffix = path.suffix.lower()
    if head.startswith(b"\x93NUMPY"):
        kind = "npy"
    elif head[:4] in (b"RIFF", b"RIFX", b"RF64") and head[8:12] == b"WAVE":
        kind = "wav"
    elif head.startswith(b"MATLAB") or (suffix == ".mat" and _v4_mat_like(head)):
        kind = "mat"
    elif head.startswith(b"TDSm"):
        kind = "tdms"
    else:
        foreign = next((what for magic, what in _FOREIGN_MAGIC if head.startswith(magic)), None)
        if foreign:
            raise InputError(f"{path} is {foreign}, not a format read here; save the signal as CSV (one "
                             "value per line), .npy, .mat (v7) or .wav")
        if suffix in (".npy", ".wav"):
            raise InputError(f"{path} is not a valid {suffix} file (its header is missing); re-export it")
        kind = "text"
    if kind != "text" and suffix != _FORMAT_SUFFIXES[kind]:
        return kind, [f"read as .{kind} (its content) despite the {suffix or 'missing'} extension"]
    if kind == "text" and suffix in _FORMAT_SUFFIXES.values():      # e.g. a CSV saved as .mat
        return kind, [f"read as a text table (its content) despite the {suffix} extension"]
    if kind == "text" and suffix not in _TEXT_SUFFIXES:
        return kind, [f"unknown extension {suffix}: read as a text table"]
    return kind, []


def _v4_mat_like(head: bytes) -> bool:
    """Whether a file's first bytes may be a v4 MAT file, which has no text header but NUL bytes
    in its int32 header words (text has none, but for UTF-16, told by its byte-order mark)."""
    return b"\0" in head and not head.startswith((b"\xff\xfe", b"\xfe\xff"))


def _resolve_fs(path: Path, given: float | None, from_file: float | None,
                origin: str | None) -> tuple[float | None, list[str], tuple[str, ...]]:
    """The caller's rate, else the file's (checked); the note saying which was used and why (the
    ``origin`` of the file's rate; a time channel of an array names its rate itself); and a
    warning when the rate given is not the one the file states: every frequency read scales with
    the rate, so one of them is wrong (but 1000 times a time column's: a time in ms read as s)."""
    stated = from_file is not None and math.isfinite(from_file) and from_file > 0
    if given is not None:
        if not stated or _times(given, from_file, 1.0):
            return float(given), [], ()         # no other rate that the file states
        if rate_from_time(origin) and _times(given, from_file, 1000.0):
            return float(given), [f"fs {given:g} Hz as given: the file's time runs in milliseconds"], ()
        where = f" ({origin})" if origin else ""
        return float(given), [], (f"fs {given:g} Hz as given, but the file says {from_file:.6g} Hz{where}: "
                                   f"every frequency read scales by {given / from_file:.4g}; if the file's "
                                   "rate is right, give that one",)
    if from_file is not None and not stated:
        raise InputError(f"{path} gives a sampling rate of {from_file!r} Hz; give the right one with --fs")
    told = from_file is not None and origin is not None and origin != _TIME_CHANNEL
    return from_file, [f"fs {from_file:.6g} Hz from {origin}"] if told else [], ()


def _times(rate_hz: float, other_hz: float, factor: float) -> bool:
    """Whether ``rate_hz`` is ``factor`` times ``other_hz``, to 0.1 %."""
    return math.isclose(rate_hz, factor * other_hz, rel_tol=1e-3)


# ----------------------------------------------------------------------------- arrays

def rate_from_time(origin: str | None) -> bool:
    """Whether a recording's ``fs_origin`` is a time column or channel (whose unit is taken as s)."""
    return origin is not None and (origin == _TIME_CHANNEL or origin.startswith(TIME_COLUMN_ORIGIN))


def _pick_channel(path: Path, array: np.ndarray, column: str | int | None, max_samples: int, *,
                  frames: bool = False):
    """One channel (float64 copy) of a 1-D or 2-D array, its index, notes, and every channel's
    index (as ``--column`` values).

    ``frames``: the array is (samples, channels) as it is (WAV); otherwise singleton axes are
    dropped and samples run along the longer axis, channels along the shorter.
    """
    if not frames:
        array = np.atleast_1d(np.squeeze(array))
    if array.ndim > 2:
        raise InputError(f"{path} holds an array of shape {array.shape}; save a 1-D signal or a 2-D "
                         "(samples, channels) array")
    sample_axis = 0 if array.ndim == 1 or frames or array.shape[0] >= array.shape[1] else 1
    n_channels = 1 if array.ndim == 1 else array.shape[1 - sample_axis]
    if array.shape[sample_axis] > max_samples:
        raise InputError(f"{path} holds {array.shape[sample_axis]} samples, above the limit of "
                         f"{max_samples}; cut a shorter record")
    index, notes, time_fs_hz = 0, [], None
    if column is not None:
        index = _channel_index(column)
        if index is None or index >= n_channels:
            raise ColumnNotFound(f"{path} has {n_channels} channel(s) (shape {array.shape}): no "
                                 f"channel {column!r}; give --column as a number from 0 to {n_channels - 1}")
    elif n_channels > 1:
        first = np.asarray(np.take(array, 0, axis=1 - sample_axis), dtype=np.float64)
        if not frames and looks_like_time(first):
            index, time_fs_hz = 1, (first.size - 1) / (first[-1] - first[0])
            notes.append(f"channel 0 rises evenly: read as time in seconds (fs {time_fs_hz:.6g} Hz), and "
                         f"channel 1 of {n_channels} (shape {array.shape}); choose another with --column")
        else:
            notes.append(f"{n_channels} channels (shape {array.shape}): read channel 0; choose another with "
                         "--column")
    channel = array if array.ndim == 1 else np.take(array, index, axis=1 - sample_axis)
    channels = tuple(map(str, range(n_channels)))
    return np.array(channel, dtype=np.float64), str(index), notes, channels, time_fs_hz


def _channel_index(column: str | int) -> int | None:
    if isinstance(column, str):
        return int(column) if column.strip().isdigit() else None
    return column if column >= 0 else None


def _refuse_nonfinite(path: Path, signal: np.ndarray) -> None:
    bad = np.flatnonzero(~np.isfinite(signal))
    if bad.size:
        raise InputError(f"{path} has {bad.size} non-finite value(s) (NaN or inf), the first at sample "
                         f"{bad[0]}; remove or fill them")


def _numeric_dtype_problem(dtype: np.dtype) -> str | None:
    """Why an array of this dtype is no signal (None: it is one)."""
    if dtype.names:
        return f"a structured array (fields {', '.join(dtype.names)}); save one field as a plain array"
    if dtype.kind == "c":
        return "complex numbers; save the real signal"
    if dtype.kind not in "iuf":
        return f"{dtype} values, not numbers; save a float or integer array"
    return None


# ----------------------------------------------------------------------------- formats

def _read_npy(path: Path, column: str | int | None, max_samples: int) -> FileSignal:
    """A NumPy .npy array (never unpickled; memory-mapped, so only the chosen channel is loaded)."""
    try:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
    except Exception as exc:
        if "allow_pickle" in str(exc) or "Python objects" in str(exc):
            raise InputError(f"{path} holds Python objects (an object array), which are never unpickled; "
                             "save a float array with numpy.save") from None
        raise InputError(f"{path} is a damaged .npy file ({exc}); save it again with numpy.save") from None
    problem = _numeric_dtype_problem(array.dtype)
    if problem:
        raise InputError(f"{path} holds {problem}")
    if array.size == 0:
        raise InputError(f"{path} holds an empty array (shape {array.shape}); save the recorded samples")
    signal, channel, notes, channels, time_fs_hz = _pick_channel(path, array, column, max_samples)
    _refuse_nonfinite(path, signal)
    return FileSignal(signal, channel, time_fs_hz, tuple(notes), channels,
                      fs_origin=_TIME_CHANNEL if time_fs_hz else None)


def _read_wav(path: Path, column: str | int | None, max_samples: int) -> FileSignal:
    """A WAV file; integer PCM is scaled to full scale = 1, the rate comes from its header."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", wavfile.WavFileWarning)
            try:
                fs, data = wavfile.read(path, mmap=True)
            except ValueError:   # 24-bit and a few other encodings cannot be memory-mapped
                if path.stat().st_size > 8 * max_samples:
                    raise InputError(f"{path} is too large to read ({path.stat().st_size} bytes); cut a "
                                     "shorter record") from None
                fs, data = wavfile.read(path)
    except InputError:
        raise
    except Exception as exc:
        reason = "no format or data chunk" if isinstance(exc, NameError) else exc   # scipy's own slip
        raise InputError(f"{path} is not a readable WAV file ({reason}); export it again as PCM "
                         "WAV") from None
    if data.size == 0:
        raise InputError(f"{path} holds no samples; give the recording")
    signal, channel, notes, channels, _ = _pick_channel(path, data, column, max_samples, frames=True)
    if any("prematurely" in str(w.message) for w in caught):
        notes.append(f"the file ends before the length its WAV header states (a truncated copy?); read "
                     f"the {len(signal)} samples it holds")
    if data.dtype.kind in "iu":
        bits = 8 * data.dtype.itemsize   # 24-bit samples come left-justified in 32 bits
        offset = 2.0 ** (bits - 1) if data.dtype.kind == "u" else 0.0
        signal = (signal - offset) / 2.0 ** (bits - 1)
        notes.append(f"{_wav_sample_bits(path) or bits}-bit PCM scaled to full scale = 1 (relative units)")
    _refuse_nonfinite(path, signal)
    return FileSignal(signal, channel, float(fs), tuple(notes), channels, fs_origin="the WAV header")


def _wav_sample_bits(path: Path) -> int | None:
    """Bits per sample that the WAV header's ``fmt`` chunk states (None if not found)."""
    with path.open("rb") as f:
        head = f.read(4096)
    at = head.find(b"fmt ", 12)
    if at < 0 or len(head) < at + 24:
        return None
    return int.from_bytes(head[at + 22:at + 24], "little")


def _read_mat(path: Path, column: str | int | None, max_samples: int) -> FileSignal:
    """A MATLAB .mat file: the ``*_DE_time`` variable, the only numeric one, or the one named.

    Numeric fields of structs and cells count as variables, named by their path
    (``bearing.gs``; ``Y(vibration_1).Data`` for an element of a struct array with a ``Name``).
    """
    try:
        entries = scipy.io.whosmat(path)
        load = _loadmat_variable
    except NotImplementedError:   # v7.3 = HDF5
        entries, load = _hdf5_mat(path)
    except Exception as exc:
        raise InputError(f"cannot read {path} as a MATLAB file ({exc}); re-save it with save(file, '-v7') "
                         "or export the signal to CSV") from None
    entries, load = _with_container_fields(path, entries, load)
    candidates = {name: shape for name, shape, cls in entries if cls in _MAT_NUMERIC and math.prod(shape) > 1}
    name, channel, notes = _choose_variable(path, candidates, column, entries)
    shape = candidates[name]
    if max(shape) > max_samples:
        raise InputError(f"{path}: {name} holds {max(shape)} samples, above the limit of {max_samples}; "
                         "cut a shorter record")
    array = load(path, name)
    problem = _numeric_dtype_problem(np.asarray(array).dtype)
    if problem:
        raise InputError(f"{path}: {name} holds {problem}")
    signal, index, channel_notes, _, time_fs_hz = _pick_channel(path, array, channel, max_samples)
    _refuse_nonfinite(path, signal)
    notes += channel_notes
    stored_fs = _mat_fs(path, entries, load)
    fs_hz, fs_origin = ((stored_fs[1], f"the variable {stored_fs[0]}") if stored_fs else
                        (time_fs_hz, _TIME_CHANNEL if time_fs_hz else None))
    speed = (_mat_scalar(path, entries, load, lambda name: name.lower().endswith("rpm"))
             or _mat_shaft_rate(path, entries, load, stored_fs))
    label = name if np.squeeze(array).ndim == 1 else f"{name}:{index}"
    return FileSignal(signal, label, fs_hz, tuple(notes), _channel_names(candidates), speed, fs_origin)


def _channel_names(candidates: dict[str, tuple[int, ...]]) -> tuple[str, ...]:
    """Every signal of the variables ``candidates`` (name: shape) as ``--column`` names it: the
    variable, or ``variable:channel`` for each channel of one holding several."""
    return tuple(f"{var}:{i}" if count > 1 else var for var, shape in candidates.items()
                 for count in [_channel_count(shape)] for i in range(count))


def _channel_count(shape: tuple[int, ...]) -> int:
    """Channels of an array of ``shape`` as :func:`_pick_channel` reads it: 1 for a vector, in
    any orientation; else the shorter of its two non-singleton axes."""
    axes = [n for n in shape if n != 1]
    return min(axes) if len(axes) > 1 else 1


def _loadmat_variable(path: Path, name: str) -> np.ndarray:
    try:
        return scipy.io.loadmat(path, variable_names=[name])[name]
    except Exception as exc:
        raise InputError(f"cannot read variable {name} of {path} ({exc}); re-save the file with "
                         "MATLAB") from None


def _with_container_fields(path: Path, entries, load):
    """``entries`` with each struct or cell variable replaced by its numeric fields, and their loader."""
    fields: dict[str, np.ndarray] = {}
    for name, _, cls in entries:
        if cls in ("struct", "cell"):
            try:
                value = scipy.io.loadmat(path, variable_names=[name], simplify_cells=True)[name]
            except Exception as exc:
                raise InputError(f"cannot read the {cls} {name} of {path} ({exc}); re-save the file with "
                                 "MATLAB or export the signal to CSV") from None
            fields.update(_numeric_fields(name, value))
    if not fields:
        return entries, load
    kept = [entry for entry in entries if entry[2] not in ("struct", "cell")]

    def load_field(path: Path, name: str) -> np.ndarray:
        return fields[name] if name in fields else load(path, name)

    return kept + [(name, array.shape, "double") for name, array in fields.items()], load_field


def _numeric_fields(label: str, value):
    """(path, array) for every real numeric leaf of a simplified MATLAB struct/cell value."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _numeric_fields(f"{label}.{key}", item)
    elif isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.dtype == object):
        items = list(value) if isinstance(value, (list, tuple)) else list(value.ravel())
        names = [item.get("Name", item.get("name")) if isinstance(item, dict) else None for item in items]
        if not all(isinstance(tag, str) and tag for tag in names) or len(set(names)) < len(names):
            names = [str(i) for i in range(1, len(items) + 1)]   # MATLAB's 1-based index
        for tag, item in zip(names, items, strict=True):
            yield from _numeric_fields(f"{label}({tag})", item)
    elif isinstance(value, (np.ndarray, numbers.Real)) and not isinstance(value, bool):
        array = np.asarray(value)
        if array.dtype.kind in "iuf" and array.size:
            yield label, array


def _hdf5_mat(path: Path):
    """Variables of a MATLAB v7.3 (HDF5) file (struct fields as ``a.b``), read with h5py when installed."""
    try:
        import h5py
    except ImportError:
        raise InputError(f"{path} is a MATLAB v7.3 (HDF5) file; re-save it in MATLAB with save(file, '-v7'), "
                         "export the signal to CSV, or pip install h5py") from None

    where: dict[str, str] = {}          # variable name (a.b) -> the dataset's path in the file

    def load(path: Path, name: str) -> np.ndarray:
        with h5py.File(path, "r") as f:
            return np.asarray(f[where[name]])

    entries = []

    def visit(name: str, item) -> None:
        # an empty dataset has no shape; MATLAB writes [] as its dimensions, marked MATLAB_empty
        if (isinstance(item, h5py.Dataset) and not name.startswith("#") and item.shape is not None
                and not item.attrs.get("MATLAB_empty", 0)):
            where[name.replace("/", ".")] = name
            entries.append((name.replace("/", "."), item.shape, _h5_class(item)))

    try:
        with h5py.File(path, "r") as f:
            f.visititems(visit)
    except Exception as exc:
        raise InputError(f"cannot read {path} as a MATLAB v7.3 file ({exc}); re-save it with save(file, "
                         "'-v7')") from None
    return entries, load


def _h5_class(dataset) -> str:
    """MATLAB class of a v7.3 dataset (its MATLAB_class attribute; char arrays are stored as uint16)."""
    if dataset.dtype.kind not in "iuf":
        return "other"
    stored = dataset.attrs.get("MATLAB_class", b"double")
    return stored.decode() if isinstance(stored, bytes) else str(stored)


def _read_tdms(path: Path, column: str | int | None, max_samples: int) -> FileSignal:
    """An NI TDMS file (LabVIEW, DAQ software), read with npTDMS: channels named ``group/channel``,
    chosen as in .mat files; the rate from the channel's ``wf_increment``."""
    try:
        from nptdms import TdmsFile
    except ImportError:
        raise InputError(f"{path} is a TDMS file; pip install npTDMS to read it, or export the "
                         "signal to CSV") from None
    with _NptdmsMessages() as told:
        try:
            tdms = TdmsFile.read_metadata(path)
            channels = {f"{group.name}/{channel.name}": channel
                        for group in tdms.groups() for channel in group.channels()}
        except Exception as exc:
            channels, problem = {}, str(exc)
        else:
            problem = "no channels: empty or cut short"
    if not channels:
        raise InputError(f"cannot read {path} as a TDMS file ({problem}); export it again from the "
                         "acquisition software")
    entries = [(name, (len(channel),), _tdms_class(channel)) for name, channel in channels.items()]
    candidates = {name: shape for name, shape, cls in entries if cls in _MAT_NUMERIC and shape[0] > 1}
    name, _, notes = _choose_variable(path, candidates, column, entries)      # channels are 1-D
    if candidates[name][0] > max_samples:
        raise InputError(f"{path}: {name} holds {candidates[name][0]} samples, above the limit of "
                         f"{max_samples}; cut a shorter record")
    group, channel = channels[name].group_name, channels[name].name      # either may hold "/"
    with _NptdmsMessages() as read_told:
        try:
            with TdmsFile.open(path) as opened:
                signal = np.asarray(opened[group][channel][:], dtype=np.float64)
        except Exception as exc:
            raise InputError(f"cannot read the channel {name} of {path} ({exc}); export it again") from None
    _refuse_nonfinite(path, signal)
    if told or read_told:     # e.g. a copy cut short: its last segment holds less than it says
        notes.append(f"npTDMS: {(told or read_told)[0].rstrip('.')} (a truncated copy?); read "
                     f"{signal.size} samples")
    step = channels[name].properties.get("wf_increment")
    fs_hz = None
    if isinstance(step, numbers.Real) and step > 0:
        fs_hz = 1.0 / float(step)
    return FileSignal(signal, name, fs_hz, tuple(notes), _channel_names(candidates),
                      fs_origin="the channel's wf_increment" if fs_hz else None)


class _NptdmsMessages:
    """Collects what npTDMS logs (its warnings, e.g. of a file cut short) as a list of messages,
    instead of letting its own console handler (on each of its modules' loggers) print them."""

    def __enter__(self) -> list[str]:
        from nptdms import log

        self.messages: list[str] = []
        self.logger = logging.getLogger("nptdms")       # its modules' loggers propagate to it
        self.handler = _Collect(self.messages)
        self.console = getattr(getattr(log, "log_manager", None), "console_handler", logging.NullHandler())
        self.saved = (self.logger.propagate, self.console.level)
        self.logger.addHandler(self.handler)
        self.logger.propagate = False
        self.console.setLevel(logging.CRITICAL + 1)
        return self.messages

    def __exit__(self, *exc) -> None:
        self.logger.removeHandler(self.handler)
        self.logger.propagate, level = self.saved
        self.console.setLevel(level)


class _Collect(logging.Handler):
    """A logging handler that keeps each message (WARNING and above) in a list."""

    def __init__(self, messages: list[str]) -> None:
        super().__init__(logging.WARNING)
        self.messages = messages

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


def _tdms_class(channel) -> str:
    """The MATLAB-style class name of a TDMS channel's data ("other" when it is not numbers)."""
    try:
        dtype = np.dtype(channel.dtype)
    except TypeError:
        return "other"
    return {"f": "double", "i": "int32", "u": "uint32"}.get(dtype.kind, "other")


def _choose_variable(path: Path, candidates: dict[str, tuple], column: str | int | None, entries):
    """The variable to read and the channel asked for (None: default) in it, and a note."""
    variables = listing([f"{name} {shape}" for name, shape in candidates.items()])
    if not candidates:
        names = listing([f"{name} ({cls})" for name, _, cls in entries]) or "none"
        raise InputError(f"{path} holds no numeric signal (variables: {names}); save the signal as a numeric "
                         "vector")
    if isinstance(column, str):
        name, _, channel = column.rpartition(":")
        if column in candidates:
            return column, None, []
        if name in candidates and channel.strip().isdigit():
            return name, channel, []
        named = [c for c in candidates if _names_part(c, column)]
        if len(named) == 1:
            return named[0], None, [f"read {named[0]} for --column {column}"]
        if named:
            raise InputError(f"{path}: --column {column} could be any of {listing(named)}; give "
                             "one of them in full")
    if column is not None and not (len(candidates) == 1 and _channel_index(column) is not None):
        raise ColumnNotFound(f"{path} has no variable {column!r}; give --column as one of: {variables}")
    if len(candidates) == 1:
        return next(iter(candidates)), column, []
    for why, chosen in (("drive end", [name for name in candidates if name.lower().endswith("_de_time")]),
                        ("named as vibration", [name for name in candidates
                                                if any(word in name.lower() for word in _MAT_SIGNAL_WORDS)])):
        if len(chosen) == 1:
            return chosen[0], None, [f"read {chosen[0]} ({why}) of {listing(list(candidates))}; choose "
                                     "another with --column"]
    raise SeveralSignals(f"{path} holds several signals ({variables}); choose one with --column NAME",
                         _channel_names(candidates))


def _names_part(variable: str, part: str) -> bool:
    """Whether ``part`` names the end of the variable path ``variable`` (after a ``.``, ``/`` or
    ``_``: ``Y(speed).Data``, a TDMS channel without its group, ``DE_time``) or an element of a
    struct array in it (``speed`` in ``Y(speed).Data``)."""
    return variable.endswith((f".{part}", f"/{part}", f"_{part}")) or f"({part})" in variable


def _mat_fs(path: Path, entries, load) -> tuple[str, float] | None:
    """The variable and sampling rate (Hz) stored in a scalar such as ``fs`` or ``Fs``, if there
    is one."""
    return _mat_scalar(path, entries, load, lambda name: name.lower() in _MAT_FS_NAMES)


def _mat_shaft_rate(path: Path, entries, load,
                    stored_fs: tuple[str, float] | None) -> tuple[str, float] | None:
    """MFPT's convention: a struct holding the sampling rate (``bearing.sr``) and a scalar
    ``rate`` beside it, the shaft speed in Hz; as (name, rpm). None unless both are there and
    the rate is one the sampling rate could analyse (at most :data:`SHAFT_RATE_MAX_SHARE` of it:
    a second sampling rate, or a speed in rpm, is no shaft rate in Hz)."""
    struct = stored_fs[0].rpartition(".")[0] if stored_fs else ""
    found = _mat_scalar(path, entries, load, lambda name: name.lower() == "rate") if struct else None
    if (found is None or found[0].rpartition(".")[0] != struct
            or not 0 < found[1] <= SHAFT_RATE_MAX_SHARE * stored_fs[1]):
        return None
    return f"{found[0]} ({found[1]:g} Hz)", 60.0 * found[1]


def _mat_scalar(path: Path, entries, load, wanted) -> tuple[str, float] | None:
    """The one numeric scalar variable (or struct field) whose last name part is ``wanted``."""
    names = [name for name, shape, cls in entries if wanted(name.rpartition(".")[2])
             and cls in _MAT_NUMERIC and math.prod(shape) == 1]
    if len(names) != 1:
        return None
    value = float(np.asarray(load(path, names[0]), dtype=np.float64).ravel()[0])
    return (names[0], value) if math.isfinite(value) else None
