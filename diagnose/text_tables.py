"""Text tables of numbers (CSV, TSV, TXT, ...) read into one signal column.

The layout -- encoding, separator, decimal mark, preamble and header lines, time and index
columns -- is sniffed from the first lines of the file; the whole file is then parsed by pandas'
C reader, so a 480 000-line file reads in a fraction of a second with memory bounded by the
sample limit. Every problem is reported with the line it is on.
"""

from __future__ import annotations

import codecs
import csv
import math
import re
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..errors import ColumnNotFound, InputError

TIME_COLUMN_ORIGIN = "the time column"
"""How the rate read from a table's time column is introduced (its name follows)."""
SNIFF_BYTES = 1 << 20
"""Bytes read to sniff the layout; the first line must end within them."""
SNIFF_LINES = 400
"""Non-blank lines of the sniffed block that decide the layout."""

TAIL_BYTES = 1 << 16
"""Bytes read from a table's end to count the blank lines that close it."""
EXACT_WIDTH = 4
"""Widest table (columns) whose every row's width is checked as it is read (:func:`_parse`)."""
_MISSING_SPLIT = re.compile(r"\s*[,;\t ]\s*")
"""Splits a line into cells under any separator, to tell a row of missing values from a header."""
# pandas' default missing-value tokens: read as NaN, then refused with their line number.
_NA_TOKENS = frozenset({"", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN", "-NaN", "-nan", "1.#IND",
                        "1.#QNAN", "<NA>", "N/A", "NA", "NULL", "NaN", "None", "n/a", "nan", "null"})
_INF = re.compile(r"[+-]?inf(inity)?", re.IGNORECASE)
_NUMBER = {".": re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?"),
           ",": re.compile(r"[+-]?\d+(,\d*)?([eE][+-]?\d+)?")}
_LEADING_ZERO = re.compile(r"0\d")
_BINARY_BYTES = re.compile(rb"[\x00-\x08\x0e-\x19\x1b-\x1f\x7f]")
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_WHITESPACE = " "  # separator code: runs of blanks and tabs

# (separator, decimal mark), in order of preference when two read the file equally well.
_DIALECTS = ((",", "."), (";", "."), ("\t", "."), ("|", "."), (_WHITESPACE, "."),
             (";", ","), ("\t", ","), ("|", ","), (_WHITESPACE, ","))
_SEPARATOR_NAMES = {",": "','", ";": "';'", "\t": "tab", "|": "'|'", _WHITESPACE: "blanks"}

_TIME_WORDS = frozenset({"t", "time", "times", "timestamp", "sec", "secs", "second", "seconds", "zeit",
                         "temps", "tiempo", "tempo", "elapsed"})
_INDEX_WORDS = frozenset({"", "#", "i", "n", "no", "nr", "num", "idx", "index", "sample", "samples",
                          "point", "unnamed: 0"})
_TIME_UNITS = ((re.compile(r"(?<![a-z])(ms|msec|millisec\w*)(?![a-z])"), 1e-3, "milliseconds"),
               (re.compile(r"(?<![a-z])(us|µs|μs|usec|microsec\w*)(?![a-z])"), 1e-6, "microseconds"))


class FileSignal(NamedTuple):
    """One signal read from a file: the samples, its column or channel, the rate the file gives,
    notes, every signal the file holds (as ``--column`` values; empty: just this one), a shaft
    speed the file stores (name, rpm), if any, and where in the file the rate was read (a phrase
    such as "the WAV header"; None without a rate)."""

    signal: np.ndarray
    column: str
    fs_hz: float | None
    notes: tuple[str, ...]
    channels: tuple[str, ...] = ()
    stored_rpm: tuple[str, float] | None = None
    fs_origin: str | None = None


@dataclass(frozen=True)
class _Layout:
    """How a text table is written, as sniffed from its first lines."""

    encoding: str
    sep: str
    decimal: str
    start: int                      # physical line index (0-based) of the first data line
    kinds: tuple[str, ...]          # per column: "num", "text" or "empty"
    names: tuple[str, ...] | None   # header names, one per column
    sample: tuple[tuple[str, ...], ...]   # the sniffed data rows (cells)
    complete: bool                  # the sniffed block is the whole file


# ----------------------------------------------------------------------------- public entry

def read_text_table(path: Path, *, column: str | int | None, fs_given: bool, max_samples: int,
                    max_bytes: int) -> FileSignal:
    """Read one signal column (and the time column, if any) of a text table.

    Parameters
    ----------
    path : Path
        A regular, non-empty file.
    column : str, int or None
        Column name or 0-based index; None picks the first signal column (noted when there are several).
    fs_given : bool
        The caller gives the sampling rate: an irregular time column is then noted, not refused.
    max_samples, max_bytes : int
        Largest number of rows and largest file size accepted.

    Returns
    -------
    FileSignal
        ``signal`` shape (n_samples,) float64, finite; ``fs_hz`` from the time column or None.
    """
    size = path.stat().st_size
    if size > max_bytes:
        raise InputError(f"{path} is {_megabytes(size)}, above the {_megabytes(max_bytes)} limit for text "
                         "files; save the signal as .npy or cut a shorter record")
    with open(path, "rb") as f:
        raw = f.read(SNIFF_BYTES + 1)
    layout, notes = _sniff(path, raw[:SNIFF_BYTES], complete=len(raw) <= SNIFF_BYTES)
    names = _display_names(layout)
    numeric = [j for j, kind in enumerate(layout.kinds) if kind == "num"]
    if column is None and _is_row_vector(layout, numeric):
        values = np.array([_to_float(layout.sample[0][j], layout.decimal) for j in numeric])
        _refuse_nonfinite_samples(path, values)
        return FileSignal(values, "row 1", None, (*notes, f"read the single row of {values.size} values "
                                                              "as the signal"))
    chosen = _resolve_column(path, layout, names, column)
    time_col, scale, index_cols, role_notes = _column_roles(layout, numeric, names, chosen)
    signals = [j for j in numeric if j != time_col and j not in index_cols]
    value, pick_notes = (chosen, []) if chosen is not None else _signal_column(names, signals)
    usecols = [value] if time_col is None else [time_col, value]
    frame = _parse(path, layout, usecols, names, max_samples)
    values = frame[value].to_numpy(dtype=np.float64)
    notes = [*notes, *role_notes, *pick_notes]
    fs_hz = origin = None
    if time_col is not None:
        origin = f"{TIME_COLUMN_ORIGIN} {names[time_col]!r}"
        fs_hz = _fs_from_time(path, layout, frame[time_col].to_numpy() * scale, names[time_col], fs_given,
                              notes)
    return FileSignal(values, names[value], fs_hz, tuple(notes), tuple(names[j] for j in signals),
                      fs_origin=origin if fs_hz is not None else None)


def _megabytes(n_bytes: int) -> str:
    return f"{n_bytes / 1e6:.4g} MB"


# ----------------------------------------------------------------------------- sniffing

def _sniff(path: Path, raw: bytes, *, complete: bool) -> tuple[_Layout, list[str]]:
    """Encoding, dialect, header and column kinds from the first block of the file."""
    text, encoding, notes = _decode(path, raw, complete)
    lines = [(i, line) for i, line in enumerate(_LINE_BREAK.split(text)) if line.strip()]
    if not lines:
        raise InputError(f"{path} holds no numbers (only blank lines); give a table with one sample per line")
    complete = complete and len(lines) <= SNIFF_LINES
    lines = lines[:SNIFF_LINES]
    grouped = _thousands_grouped(lines)
    if grouped is not None:
        raise InputError(f"{path} line {grouped[0] + 1}: {grouped[1]!r} is written with thousands separators "
                         "(groups of three digits set off by '.' or ','), which are not read; save the "
                         "numbers without them (e.g. 1885.95)")
    best = max((_try_dialect(lines, sep, decimal, rank) for rank, (sep, decimal) in enumerate(_DIALECTS)),
               key=lambda found: found[0] if found else (), default=None)
    missing = next((number for number, line in lines[:best[3] if best else len(lines)]
                    if all(_cell_kind(cell, ".") == "na" for cell in _MISSING_SPLIT.split(line.strip()))),
                   None)
    if missing is not None:      # a row of NaN, inf or empty cells is data, not a header or preamble
        raise InputError(f"{path} has missing or non-finite values (NaN, inf or empty) before its first row "
                         f"of numbers, at line {missing + 1}; remove or fill them")
    if not best:
        raise _no_table_error(path, lines, complete)
    _, sep, decimal, start_pos, kinds, sample = best
    start = lines[start_pos][0]
    ragged = next(((number, width) for number, line in lines[start_pos:]
                   if (width := len(_split(line, sep))) != len(kinds)), None)
    if ragged is not None:   # pandas would drop the extra cells unseen (thousands separators?)
        raise _field_count_error(path, ragged[0] + 1, ragged[1], len(kinds))
    names, header_lines = None, 0
    if start_pos > 0:
        header = _split(lines[start_pos - 1][1], sep)
        if len(header) == len(kinds) - 1:      # R-style: no name over the row-label column
            header = ["", *header]
        if len(header) == len(kinds):
            names, header_lines = tuple(header), 1
            above = _split(lines[start_pos - 2][1], sep) if start_pos > 1 else []
            if _is_unit_line(header, above):   # names over a line of units (LabVIEW, DEWESoft exports)
                names = tuple(f"{n} [{u}]" if u else n for n, u in zip(above, header, strict=True))
                header_lines = 2
        else:
            notes.append(f"ignored the header line ({len(header)} names for {len(kinds)} columns)")
        skipped = start_pos - max(header_lines, 1)
        if skipped:
            notes.append(f"skipped {skipped} line(s) before the header")
    if decimal == ",":
        notes.append("read ',' as the decimal mark")
    if sep != "," and len(kinds) > 1:
        notes.append(f"columns separated by {_SEPARATOR_NAMES[sep]}")
    return _Layout(encoding, sep, decimal, start, kinds, names, sample, complete), notes


_QUOTED_US_THOUSANDS = re.compile(r'"[+-]?\d{1,3}(,\d{3})+(\.\d*)?"')
"""A quoted number with ',' between thousands ("1,234.5"): quotes make it one cell."""
_GERMAN_THOUSANDS = re.compile(r"(?:^|[;\t| ])([+-]?\d{1,3}(?:\.\d{3})+,\d+)(?=$|[;\t| ])")
"""A number with '.' between thousands and a decimal comma (1.234,5), as a cell of a table not
separated by commas (or a whole line)."""
_GERMAN_NUMBER_LINE = re.compile(r"[+-]?\d{1,3}(\.\d{3})*,\d+")


def _thousands_grouped(lines: list[tuple[int, str]]) -> tuple[int, str] | None:
    """The first (line index, cell) of the sniffed ``lines`` whose number is written with
    thousands separators, where that reading is unambiguous; None if there is none. A quoted
    "1,234.5" is one; so is 1.234,5 between ';', tab, '|' or blank separators. A line such as
    1.234,5 alone could be two comma-separated columns (a time and a count): it counts only if
    every line of numbers reads as one such number, with as many decimals each, some negative and
    one with a group."""
    for number, line in lines:
        found = _QUOTED_US_THOUSANDS.search(line)
        if found:
            return number, found.group(0)
        found = _GERMAN_THOUSANDS.search(line)
        if found and found.group(1) != line.strip():       # a cell beside others
            return number, found.group(1)
    numeric = [(number, line.strip()) for number, line in lines if not re.search(r"[A-Za-z]", line)]
    if (numeric and all(_GERMAN_NUMBER_LINE.fullmatch(line) for _, line in numeric)
            and len({len(line.rpartition(",")[2]) for _, line in numeric}) == 1       # fixed decimals
            and any(line.startswith("-") for _, line in numeric)):     # a signal; a time is not negative
        return next(((number, line) for number, line in numeric if "." in line), None)
    return None


def _is_unit_line(line: list[str], names: list[str]) -> bool:
    """``line`` holds short unit labels ("s", "m/s^2") under a line of as many names, 2 or more
    (not column names such as "time" under a preamble line such as ``Date,2024-01-01``)."""
    return (len(names) == len(line) >= 2 and all(len(unit) <= 12 for unit in line)
            and not any(is_time_name(unit) for unit in line)
            and not any(_cell_kind(cell, mark) == "num" for cell in [*line, *names] for mark in ".,"))


def _decode(path: Path, raw: bytes, complete: bool) -> tuple[str, str, list[str]]:
    """The sniffed block as text, and the encoding pandas must read the file with."""
    if raw.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        text = raw[:len(raw) // 2 * 2].decode("utf-16", errors="replace")
        encoding, notes = "utf-16", ["read as UTF-16 text"]
    else:
        binary = _BINARY_BYTES.search(raw)
        if binary:
            raise InputError(f"{path} holds binary data (byte 0x{raw[binary.start()]:02x} at offset "
                             f"{binary.start()}), not a text table; give a CSV/TXT table of numbers, "
                             ".npy, .mat or .wav file")
        if not complete:   # cut the block at a line break so no character is split
            raw = raw[:max(raw.rfind(b"\n"), raw.rfind(b"\r")) + 1]
        try:
            text, encoding, notes = raw.decode("utf-8-sig"), "utf-8-sig", []
        except UnicodeDecodeError:
            try:
                text, encoding = raw.decode("cp1252"), "cp1252"
            except UnicodeDecodeError:
                raise InputError(f"{path} is not text: its bytes are neither UTF-8 nor Latin-1/Windows-1252; "
                                 "save it as a UTF-8 CSV table") from None
            notes = ["not UTF-8: read as Latin-1 (Windows-1252)"]
    if not complete:
        last_break = max(text.rfind("\n"), text.rfind("\r"))
        if last_break < 0:
            raise InputError(f"{path}: line 1 is longer than {SNIFF_BYTES >> 20} MiB; write the signal "
                             "one value per line")
        text = text[:last_break]
    return text, encoding, notes


def _try_dialect(lines: list[tuple[int, str]], sep: str, decimal: str, rank: int):
    """Score of reading the lines with this separator and decimal mark (empty tuple: it does not fit)."""
    rows = [_split(line, sep) for _, line in lines]
    kinds = [[_cell_kind(cell, decimal) for cell in row] for row in rows]
    tail = range(len(rows) // 2, len(rows))
    widths = Counter(len(rows[i]) for i in tail)
    n_fields = max(widths, key=lambda n: (widths[n], n))   # the commonest width; the wider on a tie
    column_kinds = []
    for j in range(n_fields):
        counts = Counter(kinds[i][j] for i in tail if len(rows[i]) == n_fields)
        column_kinds.append("num" if counts["num"] and counts["num"] >= counts["text"]
                            else "text" if counts["text"] else "empty")
    numeric = [j for j, kind in enumerate(column_kinds) if kind == "num"]
    data = [i for i, row_kinds in enumerate(kinds)
            if len(row_kinds) == n_fields and all(row_kinds[j] != "text" for j in numeric)
            and any(row_kinds[j] == "num" for j in numeric)]
    if not numeric or not data:
        return ()
    start = data[0]
    # a header that splits into as many names as there are columns is the strongest evidence; a
    # "header" of numbers (in either notation) is a data line this dialect fails to read
    header = rows[start - 1] if start else []
    names = len(header)
    if header and all(any(_cell_kind(cell, mark) != "text" for mark in ".,") for cell in header):
        header_fit = 0
    else:
        header_fit = (3 if names == n_fields > 1 else 2 if names in (0, n_fields) else
                      1 if names == n_fields - 1 else 0)
    # "-0,25" with no other separator: decimal commas, not two integer columns (a fraction has no sign)
    split_decimals = (sep == "," and n_fields == 2 and numeric == [0, 1]
                      and all(_NUMBER[","].fullmatch(f"{rows[i][0]},{rows[i][1]}") for i in data)
                      and not any(rows[i][1].startswith(("+", "-")) for i in data)
                      and any(_LEADING_ZERO.match(rows[i][1]) or rows[i][0].startswith(("+", "-"))
                              for i in data))
    score = (not split_decimals, header_fit, len(data), len(numeric), -column_kinds.count("text"), -rank)
    sample = tuple(tuple(rows[i]) for i in data)
    return score, sep, decimal, start, tuple(column_kinds), sample


def _split(line: str, sep: str) -> list[str]:
    """The cells of one line, stripped of blanks and double quotes."""
    if sep == _WHITESPACE:
        cells = line.split()
    else:
        try:
            cells = next(csv.reader([line], delimiter=sep, skipinitialspace=True), [])
        except csv.Error:   # a field longer than the csv module accepts
            cells = line.split(sep)
    return [cell.strip().strip('"') for cell in cells]


def _cell_kind(cell: str, decimal: str) -> str:
    """"num" (a finite number), "na" (missing or infinite: read, then refused) or "text"."""
    if cell in _NA_TOKENS or _INF.fullmatch(cell):
        return "na"
    if not _NUMBER[decimal].fullmatch(cell):
        return "text"
    return "na" if math.isinf(float(cell.replace(",", "."))) else "num"   # 1e999 overflows to inf


def _to_float(cell: str, decimal: str) -> float:
    return float(cell.replace(",", ".")) if _cell_kind(cell, decimal) == "num" else np.nan


def _no_table_error(path: Path, lines: list[tuple[int, str]], complete: bool) -> InputError:
    first = lines[0][1].strip()
    if complete and len(lines) == 1:
        return InputError(f"{path} has only a header line ({first[:60]!r}) and no numbers under it; "
                          "give the file with its data")
    return InputError(f"{path} is not a table of numbers: no line of the first {len(lines)} is a row of "
                      f"numbers (line {lines[0][0] + 1} reads {first[:60]!r}); give one sample per line")


def _is_row_vector(layout: _Layout, numeric: list[int]) -> bool:
    """A whole file of one row of numbers (MATLAB's writematrix of a row vector)."""
    return (layout.complete and len(layout.sample) == 1 and layout.names is None and len(numeric) >= 3
            and "text" not in layout.kinds)


# ----------------------------------------------------------------------------- columns

def _display_names(layout: _Layout) -> list[str]:
    """Column names for messages: the header's, or the 0-based index."""
    if layout.names is None:
        return [str(j) for j in range(len(layout.kinds))]
    return [name or str(j) for j, name in enumerate(layout.names)]


def _sample_column(layout: _Layout, j: int) -> np.ndarray:
    return np.array([_to_float(row[j], layout.decimal) for row in layout.sample])


def _column_roles(layout: _Layout, numeric: list[int], names: list[str], chosen: int | None):
    """Index columns, and the time column with its scale to seconds, beside the signal columns.

    An index column is named so (or unnamed) and holds integers, or, without a header, counts
    0, 1, 2...; a time column is named so, or is the first column and rises on a uniform grid. The
    column the caller chose is neither, and one signal column always remains.
    """
    index_cols, notes = set(), []
    for j in numeric:
        if j == chosen or len(numeric) < 2:
            continue
        values = _sample_column(layout, j)
        if layout.names is None:
            is_index = values.size >= 3 and values[0] in (0, 1) and np.all(np.diff(values) == 1)
        else:
            is_index = layout.names[j].strip().lower() in _INDEX_WORDS and np.all(values == np.round(values))
        if is_index:
            index_cols.add(j)
    if chosen is None and len(index_cols) == len(numeric):
        index_cols.discard(numeric[-1])
    if index_cols:
        notes.append(f"ignored index column(s) {', '.join(repr(names[j]) for j in sorted(index_cols))}")
    rest = [j for j in numeric if j not in index_cols and j != chosen]
    if len(rest) < (2 if chosen is None else 1):
        return None, 1.0, index_cols, notes
    time_col = next((j for j in rest if layout.names and is_time_name(layout.names[j])), None)
    first = next(j for j in numeric if j not in index_cols)
    by_value = time_col is None and first in rest and looks_like_time(_sample_column(layout, first))
    if by_value:
        time_col = first
    if time_col is None:
        return None, 1.0, index_cols, notes
    name = names[time_col].lower()
    scale, unit = next(((factor, unit) for pattern, factor, unit in _TIME_UNITS if pattern.search(name)),
                       (1.0, "seconds"))
    if by_value or scale != 1.0:
        notes.append(f"column {names[time_col]!r} read as time in {unit}"
                     + (" (it increases evenly)" if by_value else ""))
    return time_col, scale, index_cols, notes


def is_time_name(name: str) -> bool:
    """Whether a column name says time ("time", "t [s]", "Zeit", ...)."""
    base = re.split(r"[\s_\[\(/,.:-]", name.strip().lower(), maxsplit=1)[0]
    return base in _TIME_WORDS


def looks_like_time(values: np.ndarray) -> bool:
    """Strictly increasing and on a uniform grid to within half a step over the sniffed rows."""
    if values.size < 10 or not np.all(np.isfinite(values)):
        return False
    steps = np.diff(values)
    if np.any(steps <= 0):
        return False
    step = (values[-1] - values[0]) / (values.size - 1)
    return bool(np.max(np.abs(values - values[0] - step * np.arange(values.size))) < 0.5 * step)


def _resolve_column(path: Path, layout: _Layout, names: list[str], column: str | int | None) -> int | None:
    """0-based index of the caller's column (None: not given), checked to hold numbers."""
    if column is None:
        return None
    columns = listing([f"{j} {name!r}" for j, name in enumerate(names)])
    j = _column_index(column, names)
    if j is None:
        raise ColumnNotFound(f"{path} has no column {column!r}; its columns are {columns} (give "
                             "--column as a name or 0-based index)")
    if layout.kinds[j] != "num":
        raise InputError(f"column {names[j]!r} of {path} holds no numbers; choose one of {columns}")
    return j


def _signal_column(names: list[str], signals: list[int]):
    """The first of the signal columns, and a note when there are several."""
    if len(signals) == 1:
        return signals[0], []
    return signals[0], [f"{len(signals)} signal columns ({listing([names[j] for j in signals])}): read "
                        f"{names[signals[0]]!r}; choose another with --column"]


def listing(items: list[str], most: int = 12) -> str:
    """Comma-separated items, the first ``most`` of them."""
    return ", ".join(items[:most]) + (f", ... ({len(items)} in all)" if len(items) > most else "")


def _column_index(column: str | int, names: list[str]) -> int | None:
    """0-based index of a column given by name (exact, case-insensitive, without its [unit]) or index."""
    if isinstance(column, str):
        key = column.strip().lower()
        lowered = [name.strip().lower() for name in names]
        for candidates, wanted in ((names, column), (lowered, key),
                                   ([re.sub(r"\s*\[[^\]]*\]$", "", name) for name in lowered], key)):
            if wanted in candidates:
                return candidates.index(wanted)
        if not key.isdigit():
            return None
        column = int(key)
    return column if 0 <= column < len(names) else None


# ----------------------------------------------------------------------------- parsing

def _parse(path: Path, layout: _Layout, usecols: list[int], names: list[str], max_samples: int):
    """The used columns of the whole file, float64, finite, at most ``max_samples`` rows.

    In a table of at most :data:`EXACT_WIDTH` columns with no text column, a row with a value
    past the table's width is refused wherever it lies: every column is read, and one more past
    them, empty in every row of the table's width (pandas, asked for some columns only, would
    cut such a row to the table's width without a word; a wider table is read so, to save
    memory). An extra cell that is empty or a missing-value token (NaN, NA) reads as no cell, and
    a row short of a column that is not read is not noticed: no value is lost either way."""
    width = len(layout.kinds)
    exact = width <= EXACT_WIDTH and "text" not in layout.kinds
    read = [*range(width + 1)] if exact else usecols
    options = {"sep": r"\s+" if layout.sep == _WHITESPACE else layout.sep, "decimal": layout.decimal,
               "header": None, "skiprows": layout.start, "nrows": max_samples + 1,
               "dtype": dict.fromkeys(usecols, np.float64), "engine": "c", "encoding": layout.encoding,
               "encoding_errors": "replace", "skip_blank_lines": False, "quotechar": '"',
               **({"names": read} if exact else {"usecols": usecols})}
    if layout.sep != _WHITESPACE:
        options["skipinitialspace"] = True
    try:
        frame = pd.read_csv(path, **options)
    except Exception as exc:   # pandas reports bad cells without their line: find it
        frame = _read_before_tab_blanks(path, layout, options, exc, usecols, names)
    if frame.empty:      # a quote left open above the data swallows it (pandas reads no row)
        raise InputError(f"cannot read {path} as a table: no row of numbers was read from line "
                         f"{layout.start + 1} on; check for an unclosed quote (\") above it")
    if exact:
        extra = frame[width].notna().to_numpy()
        if extra.any():
            row = int(np.argmax(extra))
            raise _locate_problem(path, layout, usecols, names, finite_ok=True) or InputError(
                f"{path} line {_line_of_row(path, layout, row)} has more fields than the table; fix or "
                "delete that line")
        frame = frame[usecols]
    trailing = _trailing_blank_lines(path, layout.encoding)
    if trailing and len(frame) >= trailing and frame.iloc[-trailing:].isna().all(axis=None):
        frame = frame.iloc[:-trailing]           # blank lines at the end are no samples
    if len(frame) > max_samples:
        raise InputError(f"{path} holds more than {max_samples} samples (the limit); cut a shorter record")
    bad = ~np.isfinite(frame.to_numpy(dtype=np.float64)).all(axis=1)
    if bad.any():
        count, first = int(bad.sum()), int(np.argmax(bad))
        raise _locate_problem(path, layout, usecols, names, finite_ok=False, count=count,
                              before=layout.start + first + 1) or InputError(
            f"{path} has {count} row(s) with missing or non-finite values or blank lines, the first at "
            f"line {layout.start + first + 1}; remove or fill them")
    return frame


def _trailing_blank_lines(path: Path, encoding: str) -> int:
    """How many blank lines end the file (read from its last :data:`TAIL_BYTES`)."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        bom = f.read(2)                           # the byte order of a UTF-16 file is at its start
        f.seek(max(0, size - TAIL_BYTES))
        raw = f.read()
    if encoding == "utf-16":
        raw = raw[len(raw) % 2:]
        codec = "utf-16-be" if bom == codecs.BOM_UTF16_BE else "utf-16-le"
    else:
        codec = encoding
    lines = _LINE_BREAK.split(raw.decode(codec, errors="replace"))
    if lines and lines[-1] == "":
        lines.pop()                               # after the last line break
    count = 0
    while count < len(lines) and not lines[-1 - count].strip():
        count += 1
    return count


def _data_lines(path: Path, layout: _Layout) -> Iterator[tuple[int, str]]:
    """(1-based line number, text) of the non-blank lines from the first data line on."""
    with open(path, encoding=layout.encoding, errors="replace", newline=None) as f:
        for number, line in enumerate(f, start=1):
            if number > layout.start and line.strip():
                yield number, line


def _read_before_tab_blanks(path: Path, layout: _Layout, options: dict, failure: Exception,
                            usecols: list[int], names: list[str]) -> pd.DataFrame:
    """The table pandas could not read (``failure``) read again without the blank lines that end
    the file if a tab among their blanks was the cause; otherwise what is wrong, and where."""
    problem = _locate_problem(path, layout, usecols, names, finite_ok=True)
    blank = None if problem else _tab_blank_line(path, layout)
    if blank is not None and not blank[1]:
        problem = InputError(f"{path} line {blank[0]} is blank (only blanks and tabs) among the samples; "
                             "delete it")
    if blank is not None and blank[1]:
        rows = min(options["nrows"], blank[0] - layout.start - 1)
        try:
            return pd.read_csv(path, **{**options, "nrows": rows})
        except Exception:   # something else is wrong too: said below
            pass
    raise problem or InputError(f"cannot read {path} as a table ({failure}); check that every line holds "
                                "the same columns") from None


def _tab_blank_line(path: Path, layout: _Layout) -> tuple[int, bool] | None:
    """Where blank data lines with a tab among their blanks lie (pandas skips the blanks after a
    separator, not tabs, and reads a tab as a cell): ``(first such line, False)`` (1-based) if
    numbers follow it, ``(first line of the blank lines that end the file, True)`` if only blank
    lines do. None if there is none."""
    run_start = tab_line = None
    with open(path, encoding=layout.encoding, errors="replace", newline=None) as f:
        for number, line in enumerate(f, start=1):
            if number <= layout.start:
                continue
            if line.strip():
                if tab_line is not None:
                    return tab_line, False
                run_start = None
                continue
            run_start = run_start or number
            if tab_line is None and "\t" in line:
                tab_line = number
    return None if tab_line is None else (run_start, True)


def _field_count_error(path: Path, number: int, width: int, n_fields: int) -> InputError:
    """A data line (1-based ``number``) of ``width`` fields in a table of ``n_fields``."""
    return InputError(f"{path} line {number} has {width} field(s) where the table has {n_fields}; fix or "
                      "delete that line (numbers written with thousands separators, such as 1 020 346.42 "
                      "or 1,020,346.42, are not read)")


def _locate_problem(path: Path, layout: _Layout, usecols: list[int], names: list[str], *, finite_ok: bool,
                    count: int = 0, before: int | None = None) -> InputError | None:
    """The first line (before line ``before``, if given) with more cells than the table, or whose
    used cells are not finite numbers (only text cells when ``finite_ok``)."""
    for number, line in _data_lines(path, layout):
        if before is not None and number > before:
            return None
        cells = _split(line, layout.sep)
        if len(cells) > len(layout.kinds):
            return _field_count_error(path, number, len(cells), len(layout.kinds))
        for j in usecols:
            if j >= len(cells):
                return _field_count_error(path, number, len(cells), len(layout.kinds))
            kind = _cell_kind(cells[j], layout.decimal)
            if kind == "text":
                return InputError(f"{path} line {number}: {cells[j][:40]!r} in column {names[j]!r} is not a "
                                  "number; fix or delete that line")
            if kind == "na" and not finite_ok:
                return InputError(f"{path} has {count} row(s) with missing or non-finite values (NaN, inf or "
                                  f"empty), the first at line {number}; remove or fill them")
    return None


def _line_of_row(path: Path, layout: _Layout, row: int) -> int:
    """1-based line number of data row ``row`` (0-based)."""
    for position, (number, _) in enumerate(_data_lines(path, layout)):
        if position == row:
            return number
    return -1


def _refuse_nonfinite_samples(path: Path, values: np.ndarray) -> None:
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InputError(f"{path} has {bad.size} missing or non-finite values (NaN, inf or empty), the first "
                         f"at sample {bad[0]}; remove or fill them")


# ----------------------------------------------------------------------------- time column

def _fs_from_time(path: Path, layout: _Layout, time_s: np.ndarray, name: str, fs_given: bool,
                  notes: list[str]) -> float | None:
    """Sampling rate of a uniformly spaced time column (s); refuse an irregular one unless fs is given."""
    if time_s.size < 2:
        return None
    steps = np.diff(time_s)
    problem, row = None, 0
    falling = np.flatnonzero(steps <= 0)
    if falling.size:
        problem, row = "does not increase", falling[0] + 1
    else:
        typical = np.median(steps)
        uneven = np.flatnonzero(np.abs(steps / typical - 1.0) > 0.5)
        fs_hz = (time_s.size - 1) / (time_s[-1] - time_s[0])
        drift = np.abs(time_s - time_s[0] - np.arange(time_s.size) / fs_hz) * fs_hz   # in samples
        if uneven.size:
            problem, row = (f"steps by {steps[uneven[0]]:.3g} s where the median step is {typical:.3g} s",
                            uneven[0] + 1)
        elif drift.max() > 0.5:
            problem, row = (f"drifts by up to {drift.max():.2g} samples from a uniform grid",
                            int(np.argmax(drift)))
    if problem is None:
        return float(fs_hz)
    where = f"at line {_line_of_row(path, layout, row)}"
    if fs_given:
        notes.append(f"ignored the time column {name!r}: it {problem} {where}")
        return None
    raise InputError(f"the time column {name!r} of {path} {problem} {where}; resample the record to a "
                     "uniform rate, or give --fs to take the samples as evenly spaced")
