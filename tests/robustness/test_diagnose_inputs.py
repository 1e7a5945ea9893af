"""Bad input to `ballpass diagnose`, `evaluate` and `train`: one line on stderr, exit 2, no traceback.

Every refusal names the problem and the fix. Doubtful but usable recordings (clipped, drowned in
noise, non-UTF-8) are diagnosed with a warning instead. A few cases run the real console script
in subprocesses (concurrently) to prove that no traceback reaches the terminal and that nothing
hangs; the rest call :func:`ballpass.cli.main` in-process with the model load memoised (loading
re-parses the whole archive, ~2 s, and is tested on its own in test_untrusted.py).
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
import time
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.lib import format as npy_format

from ballpass.cli import main
from ballpass.diagnose import model_store
from ballpass.simulate.catalogue import bearing_by_name
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

pytestmark = pytest.mark.xdist_group("model")

FS = 12000.0
RPM = 1797.0
GIB = 1 << 30
MAX_RSS_JUMP_KB = 100_000
"""Peak memory a refused multi-gigabyte file may add (ru_maxrss is in KiB on Linux)."""


# ----------------------------------------------------------------------------- fixtures


_cached_load = lru_cache(maxsize=4)(model_store.load_model)


@pytest.fixture(autouse=True)
def _memoised_model_load(monkeypatch):
    """Each CLI call would re-read the model archive: read each file once per module."""
    monkeypatch.setattr(model_store, "load_model", _cached_load)


def _record(fault: str, seed: int, duration_s: float = 2.0) -> np.ndarray:
    spec = RecordSpec(fault=fault, geometry=bearing_by_name("6205"), shaft_hz=RPM / 60,
                      load_n=500.0, defect_length_m=1e-3 if fault != "healthy" else 0.0,
                      resonances=(Resonance(3000.0, 0.05),), snr_db=20.0, slip_jitter=0.01, seed=seed)
    return synthesize([spec], FS, duration_s)[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """Good and bad recordings, written once for the module."""
    d = tmp_path_factory.mktemp("inputs")
    outer = _record("outer", seed=3)
    healthy = _record("healthy", seed=5)
    rng = np.random.default_rng(0)
    paths = {name: d / name for name in (
        "outer.npy", "healthy.npy", "clipped.npy", "noisy.npy", "constant.npy", "short.npy",
        "slow_rate.npy", "empty.csv", "header.csv", "text_cell.csv", "nan.csv", "binary.csv",
        "latin1.csv", "bad_bytes.csv", "huge.csv", "big_zeros.csv", "huge.npy", "lying_header.npy",
        "object.npy", "two_d.npy", "tiny.npy", "enormous.npy")}
    np.save(paths["outer.npy"], outer)
    np.save(paths["healthy.npy"], healthy)
    limit = 0.3 * np.abs(outer).max()
    np.save(paths["clipped.npy"], np.clip(outer, -limit, limit))
    np.save(paths["noisy.npy"], outer + 100 * outer.std() * rng.standard_normal(outer.size))
    np.save(paths["constant.npy"], np.full(outer.size, 0.25))
    np.save(paths["short.npy"], outer[: round(0.1 * FS)])
    np.save(paths["slow_rate.npy"], outer[::6])                     # 2 kHz without anti-aliasing
    paths["empty.csv"].write_bytes(b"")
    paths["header.csv"].write_text("accel\n")
    paths["text_cell.csv"].write_text("accel\n0.1\n0.2\nabc\n0.3\n")
    paths["nan.csv"].write_text("accel\n" + "0.1\nnan\n-0.2\ninf\n" * 100)
    paths["binary.csv"].write_bytes(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
    body = "\n".join(f"{v:.6f}" for v in outer)
    paths["latin1.csv"].write_bytes(f"Beschleunigung (m/s²) über Zeit\n{body}\n".encode("latin-1"))
    paths["bad_bytes.csv"].write_bytes(b"accel\n" + "\n".join(f"{v:.6f}" for v in outer[:200]).encode()
                                       + b"\n\xe9\xff\xfe\xfa\n")
    with open(paths["huge.csv"], "wb") as f:        # sparse: costs no disk
        f.truncate(3 * GIB)
    with open(paths["big_zeros.csv"], "wb") as f:   # under the text size limit, all NUL bytes
        f.truncate(GIB // 2)
    with open(paths["huge.npy"], "wb") as f:        # a valid header for 400 M samples, sparse data
        npy_format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False,
                                              "shape": (400_000_000,)})
        f.truncate(3 * GIB + 128)
    with open(paths["lying_header.npy"], "wb") as f:   # claims 400 M samples, holds 64 bytes
        npy_format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False,
                                              "shape": (400_000_000,)})
        f.write(bytes(64))
    np.save(paths["object.npy"], np.array([1, "a", None], dtype=object), allow_pickle=True)
    np.save(paths["two_d.npy"], np.stack([outer, healthy], axis=1))
    np.save(paths["tiny.npy"], outer * 1e-200)      # kurtosis would underflow to 0 / 0
    np.save(paths["enormous.npy"], outer * 1e200)   # ... or overflow to inf / inf
    paths["folder"] = d
    paths["missing"] = d / "no_such_recording.csv"
    return paths


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_refused(code: int, out: str, err: str, *fragments: str) -> str:
    """Exit 2, nothing on stdout, exactly one line on stderr holding every fragment."""
    lines = err.strip().splitlines()
    assert code == 2, (code, err)
    assert "Traceback" not in err
    assert out == ""
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


def diagnose_args(path, model, *extra, fs=FS, rpm=RPM, bearing="6205") -> list:
    args = ["diagnose", path, "--model", model]
    args += ["--fs", fs] if fs is not None else []
    args += ["--rpm", rpm] if rpm is not None else []
    args += ["--bearing", bearing] if bearing is not None else []
    return [*args, *extra]


# ----------------------------------------------------------------------------- files


FILE_CASES = {
    "missing": ["does not exist", "check the file name"],
    "folder": ["is a folder", "give a recording file"],
    "empty.csv": ["is empty (0 bytes)"],
    "header.csv": ["only a header line", "no numbers"],
    "text_cell.csv": ["line 4", "'abc'", "not a number", "fix or delete that line"],
    "nan.csv": ["non-finite", "first at line 3", "remove or fill them"],
    "binary.csv": ["binary data", "give a CSV/TXT table"],
    "bad_bytes.csv": ["not a number", "fix or delete that line"],
    "constant.npy": ["constant", "check the sensor"],
    "short.npy": ["too short", "at least 6000 (0.5 s)", "record longer"],
    "slow_rate.npy": ["2000 Hz is too low", "needs at least 3532 Hz", "(record at that rate or higher)"],
    "huge.csv": ["3221 MB", "limit", "cut a shorter record"],
    "big_zeros.csv": ["binary data"],
    "huge.npy": ["400000000 samples", "above the limit", "cut a shorter record"],
    "lying_header.npy": ["damaged .npy", "save it again"],
    "object.npy": ["Python objects", "never unpickled"],
    "tiny.npy": ["largest magnitude", "outside 1e-60..1e+60", "rescale it"],
    "enormous.npy": ["largest magnitude", "outside 1e-60..1e+60", "rescale it"],
}


@pytest.mark.parametrize("name", FILE_CASES)
def test_bad_recording_is_one_line(name, files, small_model_file, capsys):
    fs = 2000.0 if name == "slow_rate.npy" else FS
    line = assert_refused(*run(diagnose_args(files[name], small_model_file, fs=fs), capsys),
                          *FILE_CASES[name])
    assert str(files[name]) in line                       # the message names the file


@pytest.mark.parametrize("name", ["huge.csv", "big_zeros.csv", "huge.npy", "lying_header.npy"])
def test_multi_gigabyte_files_are_refused_quickly_in_bounded_memory(name, files, small_model_file,
                                                                    capsys):
    assert_refused(*run(diagnose_args(files["empty.csv"], small_model_file), capsys))  # warm up
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    assert_refused(*run(diagnose_args(files[name], small_model_file), capsys))
    elapsed = time.perf_counter() - start
    assert elapsed < 5.0, elapsed
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < MAX_RSS_JUMP_KB


# ----------------------------------------------------------------------------- arguments


ARGUMENT_CASES = {
    "rpm zero": (dict(rpm=0), ["--rpm", "must be a positive number"]),
    "rpm negative": (dict(rpm=-1797), ["--rpm", "must be a positive number"]),
    "rpm text": (dict(rpm="fast"), ["--rpm", "'fast' is not a number"]),
    "rpm nan": (dict(rpm="nan"), ["--rpm", "must be a positive number"]),
    "rpm absurd": (dict(rpm=1e7), ["--rpm", "1e+07 rpm is faster than any", "up to 1000000"]),
    "rpm too fast for the rate": (dict(rpm=60000), ["12000 Hz is too low", "needs at least"]),
    "rpm too slow for the record": (dict(rpm=20), ["at 20 rpm", "too close to separate",
                                                   "windows of", "record at least that long"]),
    "no rpm": (dict(rpm=None), ["--rpm RPM", "--rpm auto"]),
    "no bearing": (dict(bearing=None), ["--bearing NAME", "--geometry"]),
    "unknown bearing": (dict(bearing="6205-XYZ"), ["unknown bearing '6205-XYZ'", "known: 6305, 6205"]),
    "no rate": (dict(fs=None), ["sampling rate is unknown", "--fs HZ"]),
    "rate zero": (dict(fs=0), ["--fs", "must be a positive number"]),
    "rate text": (dict(fs="12k"), ["--fs", "'12k' is not a number"]),
    "absurd rate": (dict(fs=1e9), ["too short", "record longer"]),
    # refused for the fault lines, not for an empty stretch the speed step was given
    "rate far too low": (dict(fs=0.01), ["0.01 Hz is too low", "needs at least 3532 Hz"]),
    "rate far too low, speed unknown": (dict(fs=0.01, rpm="auto"), ["0.01 Hz is too low", "needs at least"]),
}


@pytest.mark.parametrize("case", ARGUMENT_CASES)
def test_bad_argument_is_one_line(case, files, small_model_file, capsys):
    kwargs, fragments = ARGUMENT_CASES[case]
    assert_refused(*run(diagnose_args(files["outer.npy"], small_model_file, **kwargs), capsys), *fragments)


GEOMETRY_CASES = {
    "balls=9,d=40,D=39": "must be smaller than the pitch diameter",
    "balls=900,d=7,D=39": "do not fit on a 39 mm pitch circle (at most 17)",
    "balls=2,d=7,D=39": "at least 3 balls",
    "balls=9.5,d=7,D=39": "must be an integer",
    "balls=9,d=-7,D=39": "must be a positive length, got -7 mm",
    "balls=9,d=7,D=39,angle=85": "the races cannot be told apart (check the angle",     # 3.9 % apart
    "balls=9,d=0.001,D=39": "a ball diameter of 2.6e-05 x the pitch diameter the inner-race lines",
    "balls=9,d=7,D=39,angle=95": "contact angle must be in [0, 90)",
    "balls=9,d=seven,D=39": "is not a number",
    "balls=9,D=39": "geometry lacks d",
    "balls=9,d=7,D=39,colour=red": "bad geometry item 'colour=red'",
}


@pytest.mark.parametrize("geometry", GEOMETRY_CASES)
def test_geometry_that_cannot_exist_is_one_line(geometry, files, small_model_file, capsys):
    argv = diagnose_args(files["outer.npy"], small_model_file, "--geometry", geometry, bearing=None)
    assert_refused(*run(argv, capsys), GEOMETRY_CASES[geometry])


def test_other_options_are_checked(files, small_model_file, tmp_path, capsys):
    argv = diagnose_args(files["two_d.npy"], small_model_file, "--column", "5")
    assert_refused(*run(argv, capsys), "2 channel(s)", "--column as a number from 0 to 1")
    argv = diagnose_args(files["outer.npy"], small_model_file, "--baseline", files["missing"])
    assert_refused(*run(argv, capsys), "does not exist")
    argv = diagnose_args("-", small_model_file)                 # no file named "-": standard input
    assert_refused(*run(argv, capsys), "(standard input) is not read", "save the recording to a file")
    argv = diagnose_args(files["outer.npy"], small_model_file, "--baseline", files["short.npy"])
    assert_refused(*run(argv, capsys), str(files["outer.npy"]), "its baseline", "too short")
    # a baseline at another rate: --fs is the recording's; --baseline-fs the baseline's
    slow = tmp_path / "baseline_6k.npy"
    np.save(slow, np.load(files["healthy.npy"])[::2])         # 6 kHz (the record is band-limited)
    timed = tmp_path / "timed.csv"                             # its rate from its time column
    outer = np.load(files["outer.npy"])
    np.savetxt(timed, np.column_stack([np.arange(outer.size) / FS, outer]), delimiter=",",
               header="time_s,accel", comments="")
    argv = diagnose_args(timed, small_model_file, "--baseline", slow, fs=None)
    assert_refused(*run(argv, capsys), str(slow), "sampling rate is unknown", "--baseline-fs HZ")
    argv = diagnose_args(files["outer.npy"], small_model_file, "--baseline", slow, "--baseline-fs",
                         str(FS / 2), "--json")
    code, out, _ = run(argv, capsys)
    assert code == 0 and '"novelty"' in out
    argv = diagnose_args(files["outer.npy"], tmp_path / "absent.skops")
    assert_refused(*run(argv, capsys), "not found", "ballpass train")
    argv = ["diagnose", files["outer.npy"], "--bearing", "6205", "--geometry", "balls=9,d=7,D=39"]
    assert_refused(*run(argv, capsys), "not allowed with argument")


# ----------------------------------------------------------------------------- doubtful input


def diagnose_json(path, model, capsys, *extra) -> dict:
    code, out, err = run(diagnose_args(path, model, "--json", *extra), capsys)
    assert code == 0 and "Traceback" not in err, err
    return json.loads(out)


def test_clean_records_carry_no_warning(files, small_model_file, capsys):
    outer = diagnose_json(files["outer.npy"], small_model_file, capsys)
    healthy = diagnose_json(files["healthy.npy"], small_model_file, capsys)
    assert outer["verdict"] == "outer" and healthy["verdict"] != "outer"
    assert outer["warnings"] == [] and healthy["warnings"] == []


def test_clipped_record_is_diagnosed_with_a_clipping_warning(files, small_model_file, capsys):
    result = diagnose_json(files["clipped.npy"], small_model_file, capsys)
    assert result["verdict"] in ("outer", "uncertain")
    assert any("clipped" in w and "top value" in w and "bottom value" in w for w in result["warnings"])
    code, out, _ = run(diagnose_args(files["clipped.npy"], small_model_file), capsys)
    assert code == 0 and "warning: the signal looks clipped" in out


def test_record_drowned_in_noise_is_flagged_and_not_a_confident_call(files, small_model_file, capsys):
    result = diagnose_json(files["noisy.npy"], small_model_file, capsys)
    assert result["verdict"] == "uncertain"
    assert any("white noise" in w for w in result["warnings"])
    assert any("white-noise spectrum" in r for r in result["reasons"])


def test_non_utf8_text_is_read(files, small_model_file, capsys):
    result = diagnose_json(files["latin1.csv"], small_model_file, capsys)
    reference = diagnose_json(files["outer.npy"], small_model_file, capsys)
    assert result["verdict"] == reference["verdict"] == "outer"
    assert result["probabilities"] == pytest.approx(reference["probabilities"], abs=1e-3)


def test_one_bad_file_does_not_stop_the_others(files, small_model_file, capsys):
    argv = ["diagnose", files["outer.npy"], files["constant.npy"], files["healthy.npy"], "--model",
            small_model_file, "--fs", FS, "--rpm", RPM, "--bearing", "6205", "--json"]
    code, out, err = run(argv, capsys)
    assert code == 2 and "Traceback" not in err
    objects = [json.loads(line) for line in out.splitlines()]      # one per file, in order
    assert [o["source"] for o in objects] == [str(files[name]) for name in
                                              ("outer.npy", "constant.npy", "healthy.npy")]
    assert "verdict" in objects[0] and "verdict" in objects[2] and "constant" in objects[1]["error"]
    (line,) = err.strip().splitlines()
    assert str(files["constant.npy"]) in line and "constant" in line
    assert run([*argv, "--jobs", "2"], capsys) == (code, out, err)    # the same from two workers


def test_an_unknown_bearing_with_several_files_is_one_line(files, small_model_file, capsys):
    argv = ["diagnose", files["outer.npy"], files["healthy.npy"], "--model", small_model_file,
            "--fs", FS, "--rpm", RPM, "--bearing", "6999"]
    assert_refused(*run(argv, capsys), "unknown bearing '6999'")


# ----------------------------------------------------------------------------- evaluate


MANIFEST_ROW = {"file": "outer.npy", "fs_hz": FS, "rpm": RPM, "fault": "outer", "size_mm": 1.0,
                "balls": 9, "ball_diameter_mm": 7.94, "pitch_diameter_mm": 39.04,
                "contact_angle_deg": 0.0}

MANIFEST_CASES = {
    "missing column": ({"drop": "rpm"}, ["lacks the columns rpm", "it needs file, fs_hz"]),
    "unknown label": ({"fault": "cracked"}, ["line 3", "fault 'cracked' is not one of healthy"]),
    "missing file": ({"file": "gone.npy"}, ["line 3", "gone.npy is not a file", "fix the file column"]),
    "folder listed": ({"file": "."}, ["line 3", "is not a file"]),
    "empty file cell": ({"file": ""}, ["line 3", "the file column is empty"]),
    "rate text": ({"fs_hz": "fast"}, ["line 3", "fs_hz 'fast' is not a positive number"]),
    "rpm text": ({"rpm": "fast"}, ["line 3", "rpm 'fast' is not a positive number (or empty: unknown)"]),
    "rpm zero": ({"rpm": 0}, ["line 3", "rpm 0.0 is not a positive number"]),
    "negative size": ({"size_mm": -1.0}, ["line 3", "size_mm -1.0 is not a number >= 0"]),
    "angle empty": ({"contact_angle_deg": None},
                    ["line 3", "contact_angle_deg (empty) is not a number >= 0"]),
    "baseline rate text": ({"baseline": "healthy.npy", "baseline_fs_hz": "fast"},
                           ["line 3", "baseline_fs_hz 'fast' is not a positive number (or empty)"]),
    "impossible geometry": ({"balls": 2}, ["line 3", "at least 3 balls"]),
    "fractional balls": ({"balls": 9.5}, ["line 3", "must be an integer"]),
}


def write_manifest(folder: Path, name: str, second: dict) -> Path:
    row = {**MANIFEST_ROW, **second}
    table = pd.DataFrame([MANIFEST_ROW, row])
    if "drop" in second:
        table = table.drop(columns=[second["drop"], "drop"])
    path = folder / name
    table.to_csv(path, index=False)
    return path


@pytest.mark.parametrize("case", MANIFEST_CASES)
def test_bad_manifest_is_one_line(case, files, small_model_file, capsys):
    second, fragments = MANIFEST_CASES[case]
    manifest = write_manifest(files["folder"], f"manifest_{case.replace(' ', '_')}.csv", second)
    line = assert_refused(*run(["evaluate", "--manifest", manifest, "--model", small_model_file], capsys),
                          *fragments)
    assert str(manifest) in line


@pytest.mark.parametrize("content, fragment", [
    (b"", "not a readable CSV"),
    (",".join(MANIFEST_ROW).encode() + b"\n", "lists no recordings"),
    (bytes(range(256)) * 8, "not a readable CSV"),
    (b"file,fs_hz\n\xff\xfe\xe9,1\n", "not a readable CSV"),
])
def test_unreadable_manifest_is_one_line(content, fragment, tmp_path, small_model_file, capsys):
    manifest = tmp_path / "manifest.csv"
    manifest.write_bytes(content)
    assert_refused(*run(["evaluate", "--manifest", manifest, "--model", small_model_file], capsys), fragment)


def test_missing_manifest_is_one_line(tmp_path, small_model_file, capsys):
    for manifest, problem in ((tmp_path / "absent.csv", "not found"), (tmp_path, "is a folder")):
        assert_refused(*run(["evaluate", "--manifest", manifest, "--model", small_model_file], capsys),
                       problem, "manifest CSV")


def test_a_refused_recording_is_kept_as_refused(files, small_model_file, capsys):
    manifest = write_manifest(files["folder"], "manifest_flat.csv", {"file": "constant.npy"})
    code, out, err = run(["evaluate", "--manifest", manifest, "--model", small_model_file, "--json"], capsys)
    assert code == 0, err
    result = json.loads(out)
    first, flat = result["records"]
    assert first["verdict"] == "outer" and first["refused_because"] is None
    assert flat["verdict"] == "refused" and flat["probability"] is None
    assert "line 3" in flat["refused_because"] and "constant" in flat["refused_because"]
    assert result["summary"]["refused"] == 1 and result["summary"]["confident_wrong"] == 0
    assert result["summary"]["overall_accuracy"] == 0.5
    code, out, err = run(["evaluate", "--manifest", manifest, "--model", small_model_file], capsys)
    assert code == 0 and "refused 1;" in out
    assert any(line.startswith("refused: line 3: ") for line in out.splitlines()), out


def test_a_manifest_nothing_of_which_can_be_diagnosed_is_refused(files, small_model_file, capsys):
    table = pd.DataFrame([{**MANIFEST_ROW, "file": "constant.npy"}] * 2)
    table.to_csv(files["folder"] / "manifest_all_flat.csv", index=False)
    assert_refused(*run(["evaluate", "--manifest", files["folder"] / "manifest_all_flat.csv",
                         "--model", small_model_file], capsys),
                   "no recording could be diagnosed", "line 2", "constant")


def test_empty_cells_are_unknowns_and_labels_may_be_synonyms(files, small_model_file, capsys):
    spec = RecordSpec(fault="outer", geometry=bearing_by_name("6205"), shaft_hz=RPM / 60, load_n=500.0,
                      defect_length_m=1e-3, resonances=(Resonance(3000.0, 0.05),), snr_db=20.0,
                      shaft_harmonic_levels=(0.3, 0.2, 0.1, 0.1, 0.1), seed=3)
    np.save(files["folder"] / "outer_shaft_lines.npy", synthesize([spec], FS, 2.0)[0])
    table = pd.DataFrame([MANIFEST_ROW, {**MANIFEST_ROW, "file": "outer_shaft_lines.npy",
                                         "fault": " Outer Race", "rpm": None},
                          {**MANIFEST_ROW, "fault": "OR", "fs_hz": None}])
    table.to_csv(files["folder"] / "manifest_unknowns.csv", index=False)
    code, out, err = run(["evaluate", "--manifest", files["folder"] / "manifest_unknowns.csv",
                          "--model", small_model_file, "--json"], capsys)
    assert code == 0, err
    given, auto, no_rate = json.loads(out)["records"]
    assert {r["truth"] for r in (given, auto, no_rate)} == {"outer"}
    assert auto["rpm"] == pytest.approx(RPM, rel=0.01)       # read from the signal
    assert no_rate["verdict"] == "refused"
    assert "sampling rate is unknown; give it with the manifest's fs_hz column" in no_rate["refused_because"]


def test_a_manifest_column_picks_the_signal_of_a_file_of_several(files, small_model_file, capsys):
    outer, healthy = np.load(files["outer.npy"]), np.load(files["healthy.npy"])
    pd.DataFrame({"DE": healthy, "FE": outer}).to_csv(files["folder"] / "two.csv", index=False)
    table = pd.DataFrame([{**MANIFEST_ROW, "file": "two.csv", "column": c} for c in ("FE", 1, None)])
    table.to_csv(files["folder"] / "manifest_columns.csv", index=False)
    code, out, err = run(["evaluate", "--manifest", files["folder"] / "manifest_columns.csv",
                          "--model", small_model_file, "--json"], capsys)
    assert code == 0, err
    by_name, by_index, default = (r["verdict"] for r in json.loads(out)["records"])
    assert by_name == by_index == "outer" and default != "outer"      # the default reads DE


def test_a_manifest_without_sizes_is_evaluated_without_scoring_them(files, small_model_file, capsys):
    table = pd.DataFrame([MANIFEST_ROW, {**MANIFEST_ROW, "file": "healthy.npy", "fault": "healthy"}])
    table.drop(columns="size_mm").to_csv(files["folder"] / "manifest_no_sizes.csv", index=False)
    code, out, err = run(["evaluate", "--manifest", files["folder"] / "manifest_no_sizes.csv",
                          "--model", small_model_file], capsys)
    assert code == 0, err
    assert out.rstrip().endswith("no size scored (no fault called right of a known size)")
    assert "outer" in out.splitlines()[1]


def test_evaluate_json_is_strict_json(files, small_model_file, capsys):
    manifest = write_manifest(files["folder"], "manifest_unknown_size.csv", {"size_mm": None})
    code, out, err = run(["evaluate", "--manifest", manifest, "--model", small_model_file, "--json"], capsys)
    assert code == 0, err

    def refuse(constant):
        raise AssertionError(f"{constant} is not JSON")

    result = json.loads(out, parse_constant=refuse)
    assert result["summary"]["n_records"] == 2
    assert result["records"][1]["size_mm"] is None


# ----------------------------------------------------------------------------- train


def test_train_refuses_before_working(small_training_set, tmp_path, monkeypatch, capsys):
    from ballpass.diagnose import training

    assert_refused(*run(["train", "--data", tmp_path, "--out", tmp_path / "m.skops", "--quiet"], capsys),
                   "not a ballpass dataset")

    def never(*args, **kwargs):
        raise AssertionError("training started on a request that will be refused")

    monkeypatch.setattr(training, "train_from_dataset", never)
    cases = [
        (["--data", small_training_set, "--out", tmp_path / "model.pkl"], ["model.pkl", ".skops"]),
        (["--data", small_training_set, "--out", tmp_path / "model.skops", "--jobs", "0"],
         ["argument --jobs: 0 means no workers"]),
        (["--data", small_training_set, "--out", tmp_path / "nowhere" / "m.skops"], ["does not exist"]),
        (["--data", small_training_set], ["give --out model.skops"]),
        (["--out", tmp_path / "m.skops"], ["--data DIR"]),
    ]
    for extra, fragments in cases:
        assert_refused(*run(["train", *extra, "--quiet"], capsys), *fragments)
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- subprocesses


def _command() -> list[str]:
    """The installed console script (beside this interpreter, else on PATH), else ``-m``."""
    beside = Path(sys.executable).with_name("ballpass")
    script = str(beside) if beside.is_file() else shutil.which("ballpass")
    return [script] if script else [sys.executable, "-m", "ballpass.cli"]


@pytest.fixture(scope="module")
def console_runs(files, small_model_file) -> dict[str, subprocess.CompletedProcess]:
    """The console script on bad inputs, both runs started at once (each pays the imports)."""
    fifo = files["folder"] / "pipe.csv"
    os.mkfifo(fifo)                                   # opening it would block
    manifest = write_manifest(files["folder"], "manifest_console.csv", {"file": "gone.npy"})
    model = ["--model", str(small_model_file)]
    bad = [str(files[name]) for name in ("binary.csv", "missing", "huge.csv")] + [str(fifo)]
    cases = {
        "diagnose": ["diagnose", *bad, "--fs", "12000", "--bearing", "6205", "--rpm", "1797", *model],
        "evaluate": ["evaluate", "--manifest", str(manifest), *model],
    }
    started = {name: subprocess.Popen([*_command(), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      text=True) for name, argv in cases.items()}
    done = {}
    for name, process in started.items():
        try:
            out, err = process.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            process.kill()
            out, err = process.communicate()
            err += "\nTIMED OUT"
        done[name] = subprocess.CompletedProcess(process.args, process.returncode, out, err)
    return done


def test_console_script_reports_each_bad_file_in_one_line(console_runs):
    run_ = console_runs["diagnose"]
    lines = run_.stderr.strip().splitlines()
    assert run_.returncode == 2 and run_.stdout == "" and "Traceback" not in run_.stderr
    assert [line.split(":")[0] for line in lines] == ["error"] * 4, run_.stderr
    for fragment, line in zip(["binary data", "does not exist", "limit", "not a regular file"], lines,
                              strict=True):
        assert fragment in line


def test_console_script_evaluate_names_the_missing_file(console_runs):
    run_ = console_runs["evaluate"]
    assert_refused(run_.returncode, run_.stdout, run_.stderr, "line 3", "gone.npy is not a file")
