"""read_recording: every format to a clean float64 signal, every bad input to one InputError line."""

from __future__ import annotations

import csv
import os
import re
import time
import wave
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from scipy.io import wavfile

from ballpass.diagnose.readers import Recording, read_recording
from ballpass.errors import InputError

REAL = Path(__file__).resolve().parents[2] / "shared" / "data" / "real"
RNG = np.random.default_rng(7)


def write(path: Path, text: str, encoding: str = "utf-8") -> Path:
    path.write_bytes(text.encode(encoding))
    return path


def column_text(values, header: str | None = "accel") -> str:
    lines = ([header] if header else []) + [repr(v) for v in np.asarray(values).tolist()]
    return "\n".join(lines) + "\n"


def refused(path, match: str, **kwargs) -> str:
    """The one-line InputError message for ``path`` (asserted to contain ``match``)."""
    with pytest.raises(InputError, match=match) as info:
        read_recording(path, **kwargs)
    message = str(info.value)
    assert "\n" not in message and ";" in message   # one line: the problem; the fix
    return message


# ----------------------------------------------------------------------------- text tables

def test_one_column_with_header_reads_exactly(tmp_path):
    x = RNG.standard_normal(1000)
    rec = read_recording(write(tmp_path / "a.csv", column_text(x)))
    assert isinstance(rec, Recording)
    assert rec.signal.dtype == np.float64 and rec.signal.shape == (1000,)
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz is None and rec.column == "accel" and rec.format == "text" and rec.duration_s is None


def test_headerless_column_and_given_fs(tmp_path):
    x = RNG.standard_normal(500)
    rec = read_recording(write(tmp_path / "a.txt", column_text(x, header=None)), fs_hz=12000)
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz == 12000 and rec.column == "0"
    assert rec.duration_s == pytest.approx(500 / 12000)


@pytest.mark.parametrize("sep", [",", ";", "\t", " ", "|"])
@pytest.mark.parametrize("header", [True, False])
def test_time_column_gives_fs_for_every_separator(tmp_path, sep, header):
    fs, x = 25600.0, RNG.standard_normal(300)
    t = 3.5 + np.arange(x.size) / fs
    rows = [f"{a!r}{sep}{b!r}" for a, b in zip(t.tolist(), x.tolist(), strict=True)]
    lines = ([f"time{sep}accel"] if header else []) + rows
    rec = read_recording(write(tmp_path / "t.csv", "\n".join(lines) + "\n"))
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz == pytest.approx(fs, rel=1e-9) and rec.fs_origin == ("the time column 'time'" if header
                                                                           else "the time column '0'")
    assert any("time column" in note for note in rec.notes)


def test_time_in_milliseconds_from_the_header(tmp_path):
    fs, x = 8000.0, RNG.standard_normal(100)
    rows = "\n".join(f"{1e3 * i / fs!r},{v!r}" for i, v in enumerate(x.tolist()))
    rec = read_recording(write(tmp_path / "ms.csv", "t [ms],a\n" + rows + "\n"))
    assert rec.fs_hz == pytest.approx(fs, rel=1e-9)
    assert any("milliseconds" in note for note in rec.notes)


def test_rounded_time_stamps_still_give_the_rate(tmp_path):
    fs, n = 48000.0, 4800
    x = RNG.standard_normal(n)
    rows = "\n".join(f"{i / fs:.6f},{v!r}" for i, v in enumerate(x.tolist()))   # steps of 2.0 or 2.1e-5 s
    rec = read_recording(write(tmp_path / "r.csv", "time,accel\n" + rows + "\n"))
    assert rec.fs_hz == pytest.approx(fs, rel=1e-5)


def test_decimal_comma_semicolon_latin1_header(tmp_path):
    fs, x = 10000.0, np.round(RNG.standard_normal(200), 6)
    rows = "\n".join(f"{i / fs:.7f};{v:.6f}".replace(".", ",") for i, v in enumerate(x))
    path = write(tmp_path / "de.csv", "Zeit [s];Beschleunigung [m/s²]\n" + rows + "\n", encoding="latin-1")
    rec = read_recording(path)
    np.testing.assert_allclose(rec.signal, x, rtol=0, atol=1e-12)
    assert rec.fs_hz == pytest.approx(fs, rel=1e-6)
    assert rec.column == "Beschleunigung [m/s²]"
    assert any("Latin-1" in note for note in rec.notes) and any("decimal" in note for note in rec.notes)


def test_decimal_comma_single_column(tmp_path):
    rec = read_recording(write(tmp_path / "dc.txt", "-0,5\n0,25\n1,75\n-2,125\n"))
    np.testing.assert_array_equal(rec.signal, [-0.5, 0.25, 1.75, -2.125])


def test_two_integer_columns_stay_two_columns(tmp_path):
    rec = read_recording(write(tmp_path / "ints.csv", "12,-40\n-3,17\n8,5\n"))
    np.testing.assert_array_equal(rec.signal, [12, -3, 8])
    assert any("2 signal columns" in note for note in rec.notes)


@pytest.mark.parametrize("encoding", ["utf-16", "utf-8-sig"])
def test_byte_order_marks(tmp_path, encoding):
    rec = read_recording(write(tmp_path / "bom.txt", "accel\n1.5\n-2.5\n", encoding=encoding))
    np.testing.assert_array_equal(rec.signal, [1.5, -2.5])
    assert rec.column == "accel"


@pytest.mark.parametrize("newline", ["\r\n", "\r"])
def test_windows_and_old_mac_line_ends(tmp_path, newline):
    text = newline.join(["accel", "1", "2", "3"]) + newline
    np.testing.assert_array_equal(read_recording(write(tmp_path / "n.csv", text)).signal, [1, 2, 3])


def test_quoted_cells_trailing_separator_and_spaces(tmp_path):
    text = '"time","accel",\n"0.0", "1.5",\n"0.5" ,"-2.5",\n'
    rec = read_recording(write(tmp_path / "q.csv", text), fs_hz=2)
    np.testing.assert_array_equal(rec.signal, [1.5, -2.5])


def test_preamble_lines_are_skipped(tmp_path):
    text = "# exported by logger 3.1\nSample rate: 25600 Hz\n\ntime\taccel\n0\t0.5\n0.5\t0.25\n1\t-1\n"
    rec = read_recording(write(tmp_path / "p.txt", text))
    np.testing.assert_array_equal(rec.signal, [0.5, 0.25, -1])
    assert rec.fs_hz == pytest.approx(2.0)
    assert any("skipped 2 line(s)" in note for note in rec.notes)


@pytest.mark.parametrize("preamble", ["Sensor,PCB\nDate,2024-01-01\n", "sep=,\n"])
def test_a_preamble_over_the_names_is_not_taken_for_names_over_units(tmp_path, preamble):
    """An instrument's preamble, or Excel's ``sep=`` line, above ``time,accel``: those stay the names."""
    x = RNG.standard_normal(300)
    body = "\n".join(f"{i / 1000:.4f},{v!r}" for i, v in enumerate(x.tolist()))
    rec = read_recording(write(tmp_path / "pre.csv", preamble + "time,accel\n" + body + "\n"), column="accel")
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz == pytest.approx(1000.0)


def test_line_of_units_under_the_names(tmp_path):
    rows = "\n".join(f"{i!r};{v!r}" for i, v in enumerate(RNG.standard_normal(30).tolist()))
    path = write(tmp_path / "units.csv", "Time;Accel\nms;g\n" + rows + "\n")
    rec = read_recording(path)
    assert rec.column == "Accel [g]" and rec.fs_hz == pytest.approx(1000.0)
    assert read_recording(path, column="accel").column == "Accel [g]"


def test_blank_aligned_columns_without_header(tmp_path):
    x = np.round(RNG.standard_normal(40), 4)
    text = "".join(f"   {i / 2000:10.6f}  {v:9.4f}\n" for i, v in enumerate(x.tolist()))
    rec = read_recording(write(tmp_path / "aligned.txt", text))
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz == pytest.approx(2000.0) and any("increases evenly" in note for note in rec.notes)


def test_pandas_index_column_is_ignored(tmp_path):
    x = RNG.standard_normal(20)
    text = ",accel\n" + "\n".join(f"{i},{v!r}" for i, v in enumerate(x.tolist())) + "\n"
    rec = read_recording(write(tmp_path / "pd.csv", text))
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz is None and any("index" in note for note in rec.notes)


def test_several_signal_columns_first_is_read_and_noted(tmp_path):
    data = RNG.standard_normal((50, 3))
    path = tmp_path / "xyz.csv"
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["x", "y", "z"])
        writer.writerows(data.tolist())
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.signal, data[:, 0])
    assert rec.column == "x" and any("3 signal columns" in note for note in rec.notes)
    for column, j in [("y", 1), ("Z", 2), (2, 2), ("2", 2)]:
        np.testing.assert_array_equal(read_recording(path, column=column).signal, data[:, j])


def test_text_timestamps_are_skipped(tmp_path):
    text = "stamp,accel\n2024-01-01 10:00:00.000,0.5\n2024-01-01 10:00:00.001,-0.5\n"
    rec = read_recording(write(tmp_path / "s.csv", text))
    np.testing.assert_array_equal(rec.signal, [0.5, -0.5])
    refused(tmp_path / "s.csv", "holds no numbers", column="stamp")


def test_single_row_file_is_the_signal(tmp_path):
    x = RNG.standard_normal(40)
    rec = read_recording(write(tmp_path / "row.csv", ",".join(map(repr, x.tolist())) + "\n"))
    np.testing.assert_array_equal(rec.signal, x)


def test_time_column_chosen_as_signal_reads_it(tmp_path):
    path = write(tmp_path / "t.csv", "time,accel\n0,5\n1,6\n2,7\n")
    rec = read_recording(path, column="time")
    np.testing.assert_array_equal(rec.signal, [0, 1, 2])
    assert rec.fs_hz is None


def test_fs_given_overrides_the_time_column_and_says_so(tmp_path):
    path = write(tmp_path / "t.csv", "time,accel\n0,5\n0.001,6\n0.002,7\n")
    rec = read_recording(path, fs_hz=500)
    assert rec.fs_hz == 500 and any("the file says 1000 Hz" in warning for warning in rec.warnings)
    scipy.io.savemat(tmp_path / "fs0.mat", {"accel": np.arange(100.0), "fs": 0.0})   # no rate at all
    rec = read_recording(tmp_path / "fs0.mat", fs_hz=12000)
    assert rec.fs_hz == 12000 and rec.warnings == ()
    assert rec.fs_origin is None            # the rate given is the caller's, not the file's


def test_unknown_extension_read_as_text(tmp_path):
    rec = read_recording(write(tmp_path / "rec.data", "1\n2\n3\n"))
    np.testing.assert_array_equal(rec.signal, [1, 2, 3])
    assert any("unknown extension" in note for note in rec.notes)


def test_a_text_table_saved_as_mat_is_read_as_text_and_a_v4_mat_as_mat(tmp_path):
    for encoding in ("utf-8", "utf-16"):      # UTF-16 holds NUL bytes, as a v4 MAT file does
        path = tmp_path / f"rec-{encoding}.mat"
        path.write_text("time,accel\n0,1\n0.001,2\n0.002,3\n", encoding=encoding)
        rec = read_recording(path)
        np.testing.assert_array_equal(rec.signal, [1, 2, 3])
        assert rec.fs_hz == pytest.approx(1000.0)
        assert any("read as a text table (its content) despite the .mat extension" in n for n in rec.notes)
    scipy.io.savemat(tmp_path / "v4.mat", {"accel": np.arange(5.0)}, format="4")   # no text header
    np.testing.assert_array_equal(read_recording(tmp_path / "v4.mat", fs_hz=100.0).signal, np.arange(5.0))


def test_480k_line_csv_reads_fast(tmp_path):
    fs, x = 48000.0, RNG.standard_normal(480_000)
    t = np.arange(x.size) / fs
    path = write(tmp_path / "big.csv", "time,accel\n" + "\n".join(
        f"{a!r},{b!r}" for a, b in zip(t.tolist(), x.tolist(), strict=True)) + "\n")
    start = time.perf_counter()
    rec = read_recording(path)
    elapsed = time.perf_counter() - start
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz == pytest.approx(fs, rel=1e-9)
    assert elapsed < 2.0


# ----------------------------------------------------------------------------- bad text input

def test_missing_file_folder_and_empty_file(tmp_path, monkeypatch):
    refused(tmp_path / "nope.csv", "does not exist")
    monkeypatch.chdir(tmp_path)
    refused(Path("-"), r"standard input\) is not read; save the recording to a file")
    assert "cannot open" not in refused(tmp_path, "is a folder; give a recording file")
    (tmp_path / "empty.csv").touch()
    assert "cannot open" not in refused(tmp_path / "empty.csv", r"is empty \(0 bytes\)")
    refused(write(tmp_path / "blank.csv", "\n  \n\n"), "only blank lines")


def test_header_only(tmp_path):
    refused(write(tmp_path / "h.csv", "accel\n"), "only a header line")
    refused(write(tmp_path / "h2.csv", "time,accel\n"), "only a header line")


def test_non_numeric_cell_names_its_line(tmp_path):
    lines = ["accel", *map(str, range(10)), "", "12", "1.2.3", "14"]   # blank line 12 counts
    message = refused(write(tmp_path / "bad.csv", "\n".join(lines) + "\n"), "line 14")
    assert "'1.2.3'" in message


def test_non_numeric_cell_after_the_sniffed_block(tmp_path):
    lines = ["accel", *(repr(v) for v in RNG.standard_normal(5000).tolist())]
    lines[4000] = "oops"
    refused(write(tmp_path / "late.csv", "\n".join(lines) + "\n"), "line 4001: 'oops'")


@pytest.mark.parametrize("bad", ["nan", "NaN", "inf", "-Infinity", "", "1e999"])
def test_nan_inf_and_empty_cells_are_counted_and_located(tmp_path, bad):
    lines = ["time,accel"] + [f"{i / 100},{i % 7}" for i in range(30)]
    for row in (9, 20, 21):
        lines[row + 1] = f"{row / 100},{bad}"
    message = refused(write(tmp_path / "nan.csv", "\n".join(lines) + "\n"), "3 row")
    assert "line 11" in message          # header = line 1, row 9 = line 11


@pytest.mark.parametrize("header", ["accel\n", ""])
@pytest.mark.parametrize("bad", ["nan", "inf", ","])
def test_missing_values_before_the_first_number_are_data_not_a_header(tmp_path, header, bad):
    """Leading NaN rows are refused like any others, not skipped as a preamble or taken for a header."""
    values = "\n".join(repr(v) for v in RNG.standard_normal(600).tolist())
    first = 2 if header else 1
    for n_bad in (1, 450):                                 # within and beyond the sniffed lines
        path = write(tmp_path / "lead.csv", header + f"{bad}\n" * n_bad + values + "\n")
        refused(path, f"missing or non-finite values .* before its first row of numbers, at line {first}")


def test_blank_lines_inside_the_samples_are_refused_and_at_the_end_ignored(tmp_path):
    samples = RNG.standard_normal(600)
    values = [repr(v) for v in samples.tolist()]
    inside = write(tmp_path / "inside.csv", "accel\n" + "\n".join(values[:300]) + "\n\n\n"
                   + "\n".join(values[300:]) + "\n")
    refused(inside, r"2 row\(s\) with missing or non-finite values or blank lines, the first at line 302")
    end = write(tmp_path / "end.csv", "accel\n" + "\n".join(values) + "\n\n\n  \n")
    np.testing.assert_array_equal(read_recording(end, fs_hz=1000.0).signal, samples)
    long_values = [repr(v) for v in RNG.standard_normal(20000).tolist()]      # beyond the tail read
    for bom, codec in ((b"\xfe\xff", "utf-16-be"), (b"\xff\xfe", "utf-16-le")):
        utf16 = tmp_path / f"{codec}.csv"
        utf16.write_bytes(bom + ("accel\n" + "\n".join(long_values) + "\n\n\n").encode(codec))
        assert read_recording(utf16, fs_hz=1000.0).signal.size == 20000


def test_blank_lines_with_tabs_end_a_table_unread_and_inside_it_are_refused_by_line(tmp_path):
    """Blank lines holding a tab, which pandas reads as a cell after a separator: at the end of
    the file they are no samples, as blank lines are; among the samples they are refused, named."""
    samples = RNG.standard_normal((400, 2))
    rows = [f"{a!r},{b!r}" for a, b in samples.tolist()]
    end = write(tmp_path / "end.csv", "a,b\n" + "\n".join(rows) + "\n  \n \t\n\t\n")
    np.testing.assert_array_equal(read_recording(end, fs_hz=1000.0, column="b").signal, samples[:, 1])
    inside = write(tmp_path / "inside.csv", "a,b\n" + "\n".join(rows[:100]) + "\n\t \n"
                   + "\n".join(rows[100:]) + "\n")
    refused(inside, "inside.csv line 102 is blank \\(only blanks and tabs\\) among the samples; delete it")


@pytest.mark.parametrize(("text", "line"), [("time,accel\n0,1\n1,2\n2\n3,4\n", 4),
                                            ("time,accel\n0,1\n1\n2,3\n", 3)])
def test_short_row_names_its_line(tmp_path, text, line):
    refused(write(tmp_path / "r.csv", text), f"line {line} has 1 field")


@pytest.mark.parametrize(("rows", "bad", "fragment"), [
    ([f"{i},{i % 7}" for i in range(40)], "20,2,9", "line 22 has 3 field(s) where the table has 2"),
    ([f"{i % 7}.5" for i in range(40)], "-505,13", "line 22 has 2 field(s) where the table has 1"),
    ([f"{i % 7} {100 + i}.25" for i in range(40)], "1 020 346.42", "thousands separators"),
])
def test_a_row_of_another_width_is_refused_not_cut(tmp_path, rows, bad, fragment):
    """pandas would drop the extra cell, or read -505 of a stray -505,13 among decimal points,
    without a word."""
    rows[20] = bad
    header = "time,accel" if "," in rows[0] else "accel"
    refused(write(tmp_path / "r.csv", "\n".join([header, *rows]) + "\n"), re.escape(fragment))


@pytest.mark.parametrize("bad", ["2500,2,9", "2500,2,note", "2500,2,3,4,5"])
def test_a_longer_row_far_below_what_is_sniffed_is_refused_with_its_line(tmp_path, bad):
    """Line 2502 lies far below the 400 lines the layout is read from; pandas, asked for the used
    columns only, would cut the row to the table's width."""
    rows = [f"{i},{i % 7}" for i in range(3000)]
    rows[2500] = bad
    width = len(bad.split(","))
    refused(write(tmp_path / "r.csv", "\n".join(["time,accel", *rows]) + "\n"),
            f"line 2502 has {width} field\\(s\\) where the table has 2")


def test_a_stray_word_far_down_an_unused_column_does_not_stop_the_read(tmp_path):
    rows = [f"{i / 1000!r},{i % 7},{i % 3}" for i in range(3000)]
    rows[2500] = f"2.5,{2500 % 7},n/a?"
    rec = read_recording(write(tmp_path / "r.csv", "\n".join(["time,accel,other", *rows]) + "\n"),
                         column="accel")
    np.testing.assert_array_equal(rec.signal, [i % 7 for i in range(3000)])


GROUPED = [1885.95, -1981.57, 960.61, 157.3, -803.52, -21456.04]


def _german(value: float) -> str:
    return f"{value:,.2f}".replace(",", " ").replace(".", ",").replace(" ", ".")


@pytest.mark.parametrize(("lines", "cell"), [
    ([_german(v) for v in GROUPED], "'1.885,95'"),                                 # one column
    ([f"0,{i:03d};{_german(v)}" for i, v in enumerate(GROUPED)], "'1.885,95'"),   # time;signal
    ([f'"{v:,.2f}"' for v in GROUPED], "'\"1,885.95\"'"),                          # quoted US
    ([f'0.{i:03d},"{v:,.2f}"' for i, v in enumerate(GROUPED)], "'\"1,885.95\"'"),
])
def test_numbers_with_thousands_separators_are_refused_naming_one(tmp_path, lines, cell):
    """They were read as two columns (1.885 and 95: the thousands as the signal), or as text, so
    that the time column was taken for the signal."""
    message = refused(write(tmp_path / "t.csv", "\n".join(["accel", *lines]) + "\n"), "thousands separators")
    assert f"line 2: {cell}" in message


def test_a_time_and_a_count_that_look_like_grouped_thousands_are_read_as_two_columns(tmp_path):
    rec = read_recording(write(tmp_path / "t.csv", "time,count\n0,5\n0.001,6\n0.002,17\n"), column="count")
    np.testing.assert_array_equal(rec.signal, [5, 6, 17])


def test_a_quote_left_open_above_the_numbers_is_refused_not_read_as_no_samples(tmp_path):
    """Found by the readers' fuzz test: pandas, reading every column, returned no row at all."""
    refused(write(tmp_path / "q.csv", '"\n0.0'), "unclosed quote")


def test_irregular_time_column_is_refused_unless_fs_is_given(tmp_path):
    t = np.arange(100) / 1000.0
    t[60:] += 0.05                                   # a 50 ms gap before row 60
    x = RNG.standard_normal(100)
    text = "time,accel\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(t.tolist(), x.tolist(), strict=True))
    path = write(tmp_path / "gap.csv", text + "\n")
    message = refused(path, "not|steps")
    assert "line 62" in message and "--fs" in message
    rec = read_recording(path, fs_hz=1000)
    assert rec.fs_hz == 1000 and any("ignored the time column" in note for note in rec.notes)


def test_drifting_time_column_is_refused(tmp_path):
    t = np.concatenate([[0.0], np.cumsum(np.linspace(1e-3, 1.2e-3, 199))])   # the rate falls by 17 %
    text = "time,accel\n" + "".join(f"{a!r},{i % 5}\n" for i, a in enumerate(t.tolist()))
    refused(write(tmp_path / "drift.csv", text), "drifts by up to")


def test_time_going_backwards_is_refused(tmp_path):
    refused(write(tmp_path / "b.csv", "time,accel\n0,1\n1,2\n1,3\n2,4\n"), "does not increase at line 4")


def test_unknown_column_lists_the_columns(tmp_path):
    path = write(tmp_path / "c.csv", "time,accel\n0,1\n1,2\n")
    message = refused(path, "no column 'vib'", column="vib")
    assert "0 'time', 1 'accel'" in message
    refused(path, "no column 5", column=5)


def test_binary_file_named_csv(tmp_path):
    path = tmp_path / "bin.csv"
    path.write_bytes(bytes(RNG.integers(0, 256, 4000, dtype=np.uint8)))
    refused(path, "binary data")


def test_garbage_high_bytes_are_refused(tmp_path):
    path = tmp_path / "junk.txt"
    path.write_bytes(bytes(RNG.integers(0x80, 0x100, 300, dtype=np.uint8)) + b"\n")
    refused(path, "not text")


def test_line_longer_than_the_sniffed_block(tmp_path):
    path = write(tmp_path / "long.csv", "1," * 600_000 + "1\n2\n")
    refused(path, "longer than")


def test_size_and_sample_limits(tmp_path):
    path = write(tmp_path / "n.csv", column_text(RNG.standard_normal(1000)))
    refused(path, "limit for text files", max_text_bytes=1000)
    refused(path, "more than 999 samples", max_samples=999)
    assert read_recording(path, max_samples=1000).signal.size == 1000


def test_multi_gigabyte_files_are_refused_without_reading(tmp_path):
    text, npy = tmp_path / "huge.csv", tmp_path / "huge.npy"
    header = b"accel\n0.5\n"
    try:
        with open(text, "wb") as f:
            f.write(header)
            f.truncate(3 << 30)                       # sparse: 3 GiB on paper, nothing on disk
        array = np.lib.format.open_memmap(npy, mode="w+", dtype=np.float64, shape=(400_000_000,))
        del array
    except OSError:
        pytest.skip("no sparse files here")
    start = time.perf_counter()
    refused(text, "MB limit")
    refused(npy, "above the limit")
    assert time.perf_counter() - start < 1.0


@pytest.mark.parametrize(("magic", "what"), [(b"PK\x03\x04", "zip"), (b"\x1f\x8b\x08", "gzip"),
                                             (b"\x89HDF\r\n\x1a\n", "HDF5")])
def test_foreign_binary_formats_are_named(tmp_path, magic, what):
    path = tmp_path / "x.csv"
    path.write_bytes(magic + bytes(100))
    refused(path, what)


def test_bad_fs_argument(tmp_path):
    path = write(tmp_path / "a.csv", "1\n2\n")
    for fs in (0, -5, float("nan"), float("inf"), "12000"):
        refused(path, "not a positive number", fs_hz=fs)


# ----------------------------------------------------------------------------- NumPy .npy

@pytest.mark.parametrize("dtype", [np.float64, np.float32, np.float16, np.int16, np.uint8, np.int64])
def test_npy_1d_any_numeric_dtype(tmp_path, dtype):
    x = (RNG.standard_normal(300) * 50).astype(dtype)
    np.save(tmp_path / "x.npy", x)
    rec = read_recording(tmp_path / "x.npy", fs_hz=1000)
    np.testing.assert_array_equal(rec.signal, x.astype(np.float64))
    assert rec.format == "npy" and rec.signal.dtype == np.float64


def test_npy_2d_channels_along_the_short_axis(tmp_path):
    data = RNG.standard_normal((1000, 3))
    for name, array in [("cols.npy", data), ("rows.npy", data.T), ("fortran.npy", np.asfortranarray(data))]:
        np.save(tmp_path / name, array)
        rec = read_recording(tmp_path / name)
        np.testing.assert_array_equal(rec.signal, data[:, 0])
        assert any("3 channels" in note for note in rec.notes)
        np.testing.assert_array_equal(read_recording(tmp_path / name, column="2").signal, data[:, 2])
    refused(tmp_path / "cols.npy", "3 channel", column=3)
    np.save(tmp_path / "single.npy", data[:, :1])
    np.testing.assert_array_equal(read_recording(tmp_path / "single.npy").signal, data[:, 0])


def test_a_time_channel_gives_the_rate_and_the_next_channel_is_read(tmp_path):
    """[time, signal] saved as one matrix (.npy, .mat): the evenly rising channel is time."""
    signal = RNG.standard_normal(3000)
    table = np.stack([0.5 + np.arange(3000) / 20480.0, signal], axis=1)
    np.save(tmp_path / "ts.npy", table)
    scipy.io.savemat(tmp_path / "ts.mat", {"data": table.T})
    for name in ("ts.npy", "ts.mat"):
        rec = read_recording(tmp_path / name)
        np.testing.assert_array_equal(rec.signal, signal)
        assert rec.fs_hz == pytest.approx(20480.0, rel=1e-9)
        assert any("rises evenly: read as time" in note for note in rec.notes)
        assert rec.fs_origin == "channel 0, read as time in seconds"
        np.testing.assert_array_equal(read_recording(tmp_path / name, column=1).signal, signal)
    np.save(tmp_path / "given.npy", table)
    assert read_recording(tmp_path / "given.npy", fs_hz=20480.0).fs_hz == 20480.0


@pytest.mark.parametrize(("array", "match"), [
    (np.array([1.0, "a"], dtype=object), "never unpickled"),
    (np.zeros(5, dtype=[("t", "f8"), ("a", "f8")]), "structured"),
    (np.ones(5, dtype=complex), "complex"),
    (np.ones(5, dtype=bool), "not numbers"),
    (np.array(["1", "2"]), "not numbers"),
    (np.zeros((0,)), "empty array"),
    (np.zeros((4, 5, 6)), "shape"),
    (np.array([0.0, 1.0, np.nan, np.inf]), r"2 non-finite value\(s\) .*sample 2"),
])
def test_npy_refusals(tmp_path, array, match):
    np.save(tmp_path / "bad.npy", array, allow_pickle=True)
    refused(tmp_path / "bad.npy", match)


def test_npy_scalar_is_a_one_sample_signal(tmp_path):
    np.save(tmp_path / "one.npy", np.float64(3.0))
    np.testing.assert_array_equal(read_recording(tmp_path / "one.npy").signal, [3.0])


def test_truncated_npy_and_npy_under_another_name(tmp_path):
    np.save(tmp_path / "x.npy", np.arange(1000.0))
    data = (tmp_path / "x.npy").read_bytes()
    (tmp_path / "cut.npy").write_bytes(data[:1000])
    refused(tmp_path / "cut.npy", "damaged")
    (tmp_path / "x.csv").write_bytes(data)
    rec = read_recording(tmp_path / "x.csv")
    assert rec.format == "npy" and any("despite" in note for note in rec.notes)
    write(tmp_path / "text.npy", "1\n2\n")
    refused(tmp_path / "text.npy", "not a valid .npy")


# ----------------------------------------------------------------------------- MATLAB .mat

def test_mat_cwru_layout_prefers_the_drive_end(tmp_path):
    de, fe = RNG.standard_normal((2, 5000, 1))
    scipy.io.savemat(tmp_path / "105.mat", {"X105_DE_time": de, "X105_FE_time": fe, "X105_BA_time": fe,
                                            "X105RPM": np.array([[1797]])})
    rec = read_recording(tmp_path / "105.mat", fs_hz=12000)
    np.testing.assert_array_equal(rec.signal, de[:, 0])
    assert rec.column == "X105_DE_time" and rec.format == "mat"
    assert rec.stored_rpm == ("X105RPM", 1797.0)
    assert any("drive end" in note for note in rec.notes)
    front = read_recording(tmp_path / "105.mat", column="X105_FE_time")
    np.testing.assert_array_equal(front.signal, fe[:, 0])
    assert "X105_BA_time" in refused(tmp_path / "105.mat", "no variable 'X1'", column="X1")
    short = read_recording(tmp_path / "105.mat", column="FE_time")     # the end of one name
    np.testing.assert_array_equal(short.signal, fe[:, 0])
    assert "read X105_FE_time for --column FE_time" in short.notes
    assert "X105_DE_time, X105_FE_time" in refused(tmp_path / "105.mat", "could be any of", column="time")


def test_mat_single_vector_matrix_channels_and_fs_variable(tmp_path):
    x, m = RNG.standard_normal(800), RNG.standard_normal((800, 2))
    scipy.io.savemat(tmp_path / "one.mat", {"vib": x, "Fs": 20000.0, "label": "run 3"})
    rec = read_recording(tmp_path / "one.mat")
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.fs_hz == 20000 and rec.column == "vib" and rec.fs_origin == "the variable Fs"
    scipy.io.savemat(tmp_path / "m.mat", {"data": m, "other": x})
    np.testing.assert_array_equal(read_recording(tmp_path / "m.mat", column="data:1").signal, m[:, 1])
    message = refused(tmp_path / "m.mat", "several signals")
    assert "data (800, 2)" in message and "other" in message
    scipy.io.savemat(tmp_path / "v4.mat", {"v": x}, format="4")
    np.testing.assert_array_equal(read_recording(tmp_path / "v4.mat").signal, x)


def test_mat_struct_fields_are_variables_and_carry_the_rate(tmp_path):
    """A struct (MFPT layout: bearing.gs with bearing.sr) and a struct array whose elements have a
    Name (Paderborn layout: Y(k).Name, Y(k).Data) are read by field path."""
    gs, force, vib = RNG.standard_normal(900), RNG.standard_normal(300), RNG.standard_normal(1200)
    scipy.io.savemat(tmp_path / "mfpt.mat", {"bearing": {"gs": gs[:, None], "sr": 97656.0, "rate": 25.0,
                                                         "load": 270.0}})
    rec = read_recording(tmp_path / "mfpt.mat")
    np.testing.assert_array_equal(rec.signal, gs)
    assert rec.column == "bearing.gs" and rec.fs_hz == 97656
    assert rec.stored_rpm == ("bearing.rate (25 Hz)", 1500.0)     # MFPT's shaft rate, Hz, beside sr
    for layout in ({"gs": gs[:, None], "rate": 25.0},            # no sampling rate beside it
                   {"gs": gs[:, None], "sr": 48000.0, "rate": 12000.0},    # a second sampling rate
                   {"gs": gs[:, None], "sr": 48828.0, "rate": 1797.0}):    # a speed in rpm
        scipy.io.savemat(tmp_path / "rate.mat", {"bearing": layout})
        assert read_recording(tmp_path / "rate.mat", fs_hz=97656).stored_rpm is None
    channels = np.zeros((1, 2), dtype=[("Name", "O"), ("Data", "O"), ("Unit", "O")])
    channels[0, 0] = ("force", force[None, :], "N")
    channels[0, 1] = ("vibration_1", vib[None, :], "m/s^2")
    scipy.io.savemat(tmp_path / "pu.mat", {"K001_1": {"Y": channels, "Info": "run"}})
    rec = read_recording(tmp_path / "pu.mat", fs_hz=64000)
    np.testing.assert_array_equal(rec.signal, vib)
    assert rec.column == "K001_1.Y(vibration_1).Data" and any("named as vibration" in n for n in rec.notes)
    assert rec.channels == ("K001_1.Y(force).Data", "K001_1.Y(vibration_1).Data")   # a vector is one
    other = read_recording(tmp_path / "pu.mat", column="K001_1.Y(force).Data")
    np.testing.assert_array_equal(other.signal, force)
    for part in ("force", "Y(force).Data"):      # a channel's name, or its path without the record's
        np.testing.assert_array_equal(read_recording(tmp_path / "pu.mat", column=part).signal, force)
    cells = np.empty((1, 2), dtype=object)
    cells[0, 0], cells[0, 1] = gs, force
    scipy.io.savemat(tmp_path / "cell.mat", {"runs": cells})
    message = refused(tmp_path / "cell.mat", "several signals")
    assert "runs(1) (900,)" in message and "runs(2) (300,)" in message
    np.testing.assert_array_equal(read_recording(tmp_path / "cell.mat", column="runs(2)").signal, force)
    scipy.io.savemat(tmp_path / "meta.mat", {"meta": {"operator": "x", "rpm": 1797.0}})
    refused(tmp_path / "meta.mat", "no numeric signal")


def test_mat_refusals(tmp_path):
    scipy.io.savemat(tmp_path / "none.mat", {"name": "x", "rpm": 1797.0})
    refused(tmp_path / "none.mat", "no numeric signal")
    scipy.io.savemat(tmp_path / "nan.mat", {"x": np.array([1.0, np.nan, 2.0])})
    refused(tmp_path / "nan.mat", "1 non-finite value")
    scipy.io.savemat(tmp_path / "many.mat", {f"v{i}": np.zeros(100) for i in range(200)})
    message = refused(tmp_path / "many.mat", r"several signals .*\(200 in all\)")
    assert len(message) < 400                          # the first names, not every one
    scipy.io.savemat(tmp_path / "complex.mat", {"x": np.ones(100) + 1j})
    refused(tmp_path / "complex.mat", "x holds complex numbers")
    scipy.io.savemat(tmp_path / "big.mat", {"x": np.zeros(100)})
    refused(tmp_path / "big.mat", "above the limit", max_samples=99)
    header = b"MATLAB 5.0 MAT-file, corrupted".ljust(124, b" ") + b"\x00\x01IM"
    (tmp_path / "corrupt.mat").write_bytes(header + bytes(RNG.integers(0, 256, 500, dtype=np.uint8)))
    with pytest.raises(InputError):
        read_recording(tmp_path / "corrupt.mat")


def test_mat_v73_asks_to_resave(tmp_path):
    """Without h5py: the message to re-save; with it, the bare header is a damaged file (same fix)."""
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5 schema 1.00 .".ljust(116, b" ")
    path = tmp_path / "v73.mat"
    userblock = (header + bytes(8) + b"\x00\x02IM").ljust(512, b"\x00")
    path.write_bytes(userblock + b"\x89HDF\r\n\x1a\n" + bytes(64))
    refused(path, "'-v7'")


# ----------------------------------------------------------------------------- WAV

@pytest.mark.parametrize(("dtype", "full_scale", "offset"), [
    (np.int16, 2.0**15, 0.0), (np.int32, 2.0**31, 0.0), (np.uint8, 2.0**7, 2.0**7), (np.float32, 1.0, 0.0)])
def test_wav_scaled_to_full_scale_with_header_rate(tmp_path, dtype, full_scale, offset):
    info = np.iinfo(dtype) if np.dtype(dtype).kind in "iu" else None
    raw = (RNG.integers(info.min, info.max, (2000, 2), endpoint=True) if info
           else RNG.uniform(-1, 1, (2000, 2))).astype(dtype)
    wavfile.write(tmp_path / "a.wav", 44100, raw)
    rec = read_recording(tmp_path / "a.wav")
    np.testing.assert_array_equal(rec.signal, (raw[:, 0].astype(np.float64) - offset) / full_scale)
    assert rec.fs_hz == 44100 and rec.format == "wav" and rec.fs_origin == "the WAV header"
    assert np.all(np.abs(rec.signal) <= 1.0)
    right = read_recording(tmp_path / "a.wav", column=1, fs_hz=44100)
    np.testing.assert_array_equal(right.signal, (raw[:, 1].astype(np.float64) - offset) / full_scale)
    refused(tmp_path / "a.wav", "2 channel", column=2)


def test_24_bit_wav_is_named_and_scaled_to_full_scale(tmp_path):
    samples = RNG.integers(-2**23, 2**23, 3000)
    with wave.open(str(tmp_path / "s24.wav"), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(3)
        out.setframerate(25600)
        out.writeframes(b"".join(int(v).to_bytes(3, "little", signed=True) for v in samples))
    rec = read_recording(tmp_path / "s24.wav")
    np.testing.assert_allclose(rec.signal, samples / 2.0**23)
    assert rec.fs_hz == 25600
    assert any(note.startswith("24-bit PCM") for note in rec.notes)


def test_wav_refusals(tmp_path):
    wavfile.write(tmp_path / "nan.wav", 8000, np.array([0.0, np.nan, 0.5], dtype=np.float32))
    refused(tmp_path / "nan.wav", "non-finite")
    wavfile.write(tmp_path / "ok.wav", 8000, np.zeros(1000, dtype=np.int16))
    data = (tmp_path / "ok.wav").read_bytes()
    (tmp_path / "cut.wav").write_bytes(data[:30])
    refused(tmp_path / "cut.wav", "not a readable WAV")
    (tmp_path / "junk.wav").write_bytes(b"RIFF\x10\x00\x00\x00WAVE" + b"junk" * 4)
    refused(tmp_path / "junk.wav", r"not a readable WAV file \(no format or data chunk\)")
    refused(tmp_path / "ok.wav", "above the limit", max_samples=999)


def test_a_truncated_wav_is_read_as_far_as_it_goes_and_said_so(tmp_path):
    samples = (RNG.standard_normal(4000) * 3000).astype(np.int16)
    wavfile.write(tmp_path / "whole.wav", 8000, samples)
    data = (tmp_path / "whole.wav").read_bytes()
    (tmp_path / "half.wav").write_bytes(data[: 44 + 4000])                 # header + 2000 samples
    rec = read_recording(tmp_path / "half.wav")
    np.testing.assert_array_equal(rec.signal, samples[:2000] / 2.0 ** 15)
    assert any("ends before the length its WAV header states" in note for note in rec.notes)
    assert not any("ends before" in note for note in read_recording(tmp_path / "whole.wav").notes)


# ----------------------------------------------------------------------------- the real recordings

@pytest.mark.skipif(not (REAL / "manifest.csv").exists(), reason="shared validation data absent")
def test_real_recordings_read_clean():
    with open(REAL / "manifest.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        rec = read_recording(REAL / row["file"], fs_hz=float(row["fs_hz"]))
        assert rec.signal.ndim == 1 and np.all(np.isfinite(rec.signal))
        assert 0.5 < rec.duration_s < 60
        assert np.std(rec.signal) > 0


def test_permission_denied(tmp_path):
    path = write(tmp_path / "locked.csv", "1\n2\n")
    path.chmod(0)
    try:
        if os.access(path, os.R_OK):
            pytest.skip("running as root: permissions are not enforced")
        refused(path, "cannot open")
    finally:
        path.chmod(0o644)


def test_mat_v73_read_with_h5py_when_installed(tmp_path):
    h5py = pytest.importorskip("h5py")
    x = RNG.standard_normal(300)
    path = tmp_path / "v73.mat"
    with h5py.File(path, "w", userblock_size=512) as f:
        f["X100_DE_time"] = x[None, :]                 # MATLAB stores a column vector as (1, n)
        f["X100_FE_time"] = x[None, :] * 2
    with open(path, "r+b") as f:
        f.write(b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5 schema 1.00 .".ljust(116, b" ")
                + bytes(8) + b"\x00\x02IM")
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.column == "X100_DE_time"
    with h5py.File(path, "r+") as f:                   # a struct is a group: fields read by path
        del f["X100_DE_time"], f["X100_FE_time"]
        f["bearing/gs"], f["bearing/sr"] = x[None, :], np.array([[48828.0]])
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.column == "bearing.gs" and rec.fs_hz == 48828
    with h5py.File(path, "r+") as f:    # empty variables are no signals; a group's name may hold a "."
        del f["bearing"]
        f["my.data/acc"] = x[None, :]
        f["note"] = np.zeros(2, dtype=np.uint64)          # MATLAB's [] : its dimensions, marked empty
        f["note"].attrs["MATLAB_empty"] = np.uint8(1)
        f.create_dataset("nothing", data=h5py.Empty("f8"))
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.signal, x)
    assert rec.column == "my.data.acc"


# ----------------------------------------------------------------------------- NI TDMS

def test_tdms_channels_by_group_and_name_with_the_rate_of_the_channel(tmp_path):
    nptdms = pytest.importorskip("nptdms")
    accel, tacho = RNG.standard_normal(2000), (RNG.random(2000) > 0.9).astype(float)
    path = tmp_path / "run.tdms"
    with nptdms.TdmsWriter(path) as writer:
        writer.write_segment([
            nptdms.ChannelObject("Rig", "Accel DE", accel, properties={"wf_increment": 1 / 25600}),
            nptdms.ChannelObject("Rig", "Tacho", tacho, properties={"wf_increment": 1 / 25600}),
            nptdms.ChannelObject("Rig", "Operator", np.array(["ann"]))])
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.signal, accel)
    assert rec.format == "tdms" and rec.column == "Rig/Accel DE" and rec.fs_hz == pytest.approx(25600)
    assert any("named as vibration" in note for note in rec.notes)
    np.testing.assert_array_equal(read_recording(path, column="Rig/Tacho").signal, tacho)
    np.testing.assert_array_equal(read_recording(path, column="Tacho").signal, tacho)   # group left out
    assert "Rig/Tacho (2000,)" in refused(path, "no variable 'Rig/Speed'", column="Rig/Speed")
    (tmp_path / "named.csv").write_bytes(path.read_bytes())    # found by content, not extension
    assert read_recording(tmp_path / "named.csv").format == "tdms"
    (tmp_path / "cut.tdms").write_bytes(path.read_bytes()[:40])
    refused(tmp_path / "cut.tdms", "cannot read .* as a TDMS file")


def test_tdms_cut_short_is_read_with_a_note_and_names_holding_a_slash_are_read(tmp_path, capfd):
    nptdms = pytest.importorskip("nptdms")
    accel = RNG.standard_normal(4000)
    path = tmp_path / "run.tdms"
    with nptdms.TdmsWriter(path) as writer:
        writer.write_segment([nptdms.ChannelObject("rig/1", "acc/x", accel,
                                                   properties={"wf_increment": 1e-4})])
    rec = read_recording(path)
    assert rec.column == "rig/1/acc/x"
    np.testing.assert_array_equal(rec.signal, accel)
    cut = tmp_path / "cut.tdms"
    cut.write_bytes(path.read_bytes()[:-8000])          # the last 1000 samples lost
    rec = read_recording(cut)
    np.testing.assert_array_equal(rec.signal, accel[:rec.signal.size])
    assert rec.signal.size < accel.size
    assert any("npTDMS: " in note and "truncated" in note for note in rec.notes), rec.notes
    assert capfd.readouterr().err == ""                 # npTDMS's own log lines do not reach the console
