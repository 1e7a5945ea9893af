"""`diagnose` / `ballpass diagnose` and `ballpass evaluate` end to end on simulated files."""

from __future__ import annotations

import json
import wave
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import scipy.io

from ballpass.cli import diagnose_main, main
from ballpass.diagnose.diagnosis_plot import _focus
from ballpass.diagnose.evaluate import format_evaluation, summarise
from ballpass.diagnose.verdict import LineEvidence
from ballpass.simulate.catalogue import bearing_by_name
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

pytestmark = pytest.mark.xdist_group("model")

FS = 12000.0


@pytest.fixture(scope="module")
def outer_csv(tmp_path_factory):
    """A realistic simulated outer-race record written by `ballpass simulate`."""
    folder = tmp_path_factory.mktemp("sim")
    out = folder / "outer.csv"
    assert main(["simulate", "--bearing", "6205", "--rpm", "1797", "--load", "500", "--fault",
                 "outer", "--size", "1", "--model", "impulse", "--resonance", "3000:0.05",
                 "--snr", "20", "--shaft-harmonics", "0.3,0.2,0.1,0.1,0.1", "--slip-jitter", "0.01",
                 "--fs", str(FS), "--duration", "3", "--seed", "4", "--out", str(out)]) == 0
    return out


def _signal(fault: str, seed: int) -> np.ndarray:
    spec = RecordSpec(fault=fault, geometry=bearing_by_name("6205"), shaft_hz=29.95,
                      load_n=500.0, defect_length_m=1e-3 if fault != "healthy" else 0.0,
                      resonances=(Resonance(3000.0, 0.05),), snr_db=20.0, slip_jitter=0.01,
                      seed=seed)
    return synthesize([spec], FS, 3.0)[0]


def test_simulated_file_is_diagnosed_from_its_sidecar(outer_csv, small_model_file, capsys):
    assert diagnose_main([str(outer_csv), "--model", str(small_model_file), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["verdict"] == "outer"
    assert result["bearing"] == "6205"
    assert result["shaft_hz"] == pytest.approx(29.95)
    outer = next(e for e in result["evidence"] if e["family"] == "outer")
    assert outer["fundamental_hz"] == pytest.approx(107.36, abs=0.01)
    assert outer["prominence_db"] > 10
    # both taken from the JSON beside it, and said to be (not "given")
    sidecar = outer_csv.with_suffix(".json").name
    assert result["shaft_source"] == f"from {sidecar}" and f"bearing 6205 from {sidecar}" in result["notes"]
    assert diagnose_main([str(outer_csv), "--model", str(small_model_file), "--json", "--rpm", "1797",
                          "--bearing", "6205"]) == 0
    given = json.loads(capsys.readouterr().out)
    assert given["shaft_source"] == "given" and not any("bearing" in n for n in given["notes"])


def test_json_output_is_byte_identical(outer_csv, small_model_file, capsys):
    argv = [str(outer_csv), "--model", str(small_model_file), "--json"]
    diagnose_main(argv)
    first = capsys.readouterr().out
    diagnose_main(argv)
    assert capsys.readouterr().out == first


def test_every_format_gives_the_same_verdict(tmp_path, small_model_file, capsys):
    signal = _signal("inner", seed=12)
    np.save(tmp_path / "x.npy", signal)
    scipy.io.savemat(tmp_path / "x.mat", {"X105_DE_time": signal[:, None]})
    pcm = np.round(signal / np.abs(signal).max() * 32000).astype("<i2")
    with wave.open(str(tmp_path / "x.wav"), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(int(FS))
        w.writeframes(pcm.tobytes())
    pd.DataFrame({"accel": signal}).to_csv(tmp_path / "x.csv", index=False, sep=";")
    verdicts = {}
    for name in ("x.npy", "x.mat", "x.wav", "x.csv"):
        argv = [str(tmp_path / name), "--model", str(small_model_file), "--bearing", "6205",
                "--rpm", "1797", "--json"]
        if name != "x.wav":
            argv += ["--fs", str(FS)]
        assert diagnose_main(argv) == 0
        verdicts[name] = json.loads(capsys.readouterr().out)["verdict"]
    assert set(verdicts.values()) == {"inner"}, verdicts
    # a CWRU-style .mat stores the speed: without --rpm it is used, and said so
    scipy.io.savemat(tmp_path / "rpm.mat", {"X105_DE_time": signal[:, None], "X105RPM": np.array([[1797]])})
    assert diagnose_main([str(tmp_path / "rpm.mat"), "--model", str(small_model_file), "--bearing", "6205",
                          "--fs", str(FS), "--json"]) == 0
    stored = json.loads(capsys.readouterr().out)
    assert stored["verdict"] == "inner" and stored["shaft_source"] == "from the file's X105RPM"
    assert stored["shaft_hz"] == pytest.approx(1797 / 60)
    assert diagnose_main([str(tmp_path / "x.mat"), "--model", str(small_model_file), "--bearing", "6205",
                          "--fs", str(FS)]) == 2            # no speed anywhere: refused
    assert "give the shaft speed" in capsys.readouterr().err


def test_text_output_and_plot(outer_csv, small_model_file, tmp_path, capsys):
    plot = tmp_path / "env.png"
    assert main(["diagnose", str(outer_csv), "--model", str(small_model_file), "--plot",
                 str(plot)]) == 0
    text = capsys.readouterr().out
    assert "OUTER-RACE DEFECT" in text and "107.36 Hz" in text
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["diagnose", str(outer_csv), "--model", str(small_model_file), "--plot",
                 str(plot)]) == 2  # exists, no --force


def test_plot_targets_that_are_no_png_file_are_refused_even_with_force(outer_csv, small_model_file, tmp_path,
                                                                       capsys):
    """--plot names a .png: never the recording itself (named .png too), another format's name,
    or a device or pipe."""
    import os

    recording = tmp_path / "rec.png"
    recording.write_bytes(outer_csv.read_bytes())
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    base = ["diagnose", "--model", str(small_model_file), "--bearing", "6205", "--rpm", "1797", "--force"]
    for source, plot, message in [(outer_csv, tmp_path / "env.pdf", "--plot writes a PNG"),
                                  (recording, recording, "is one of the recordings read"),
                                  (outer_csv, fifo, "is not a regular file")]:
        before = source.read_bytes()
        assert main([*base[:1], str(source), *base[1:], "--plot", str(plot)]) == 2
        assert message in capsys.readouterr().err
        assert source.read_bytes() == before
    assert fifo.exists() and not fifo.is_file()


def test_plot_into_a_folder_writes_one_png_per_recording(outer_csv, small_model_file, tmp_path, capsys):
    """Named after each file, numbered where names repeat; nothing overwritten without --force,
    and that refused before any work."""
    other = tmp_path / "b" / outer_csv.name
    other.parent.mkdir()
    for source in (outer_csv, outer_csv.with_suffix(".json")):        # the recording, its sidecar
        (other.parent / source.name).write_bytes(source.read_bytes())
    folder = tmp_path / "plots"
    folder.mkdir()
    argv = ["diagnose", str(outer_csv), str(other), "--model", str(small_model_file), "--plot", str(folder)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    names = sorted(p.name for p in folder.iterdir())
    assert names == sorted([outer_csv.stem + ".png", outer_csv.stem + "-2.png"])
    assert f"  plot: {folder / (outer_csv.stem + '-2.png')}" in out.splitlines()   # which is which
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in folder.iterdir())
    before = {p: p.stat().st_mtime_ns for p in folder.iterdir()}
    assert main(argv) == 2
    assert "exists; choose another name or add --force" in capsys.readouterr().err
    assert {p: p.stat().st_mtime_ns for p in folder.iterdir()} == before
    assert main([*argv, "--force"]) == 0


def test_rpm_auto_reports_its_estimate(outer_csv, small_model_file, capsys):
    assert diagnose_main([str(outer_csv), "--model", str(small_model_file), "--rpm", "auto",
                          "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert "estimated" in result["shaft_source"]
    assert result["shaft_hz"] == pytest.approx(1797.0 / 60, rel=0.01)
    assert result["verdict"] == "outer"


def test_rpm_auto_without_shaft_lines_is_uncertain(small_model_file, tmp_path, capsys):
    # a fault with no shaft harmonics in the spectrum: the speed cannot be read, so neither
    # can the fault frequencies
    path = tmp_path / "no_shaft.csv"
    spec = RecordSpec(fault="outer", geometry=bearing_by_name("6205"), shaft_hz=29.95,
                      load_n=500.0, defect_length_m=1e-3, resonances=(Resonance(3000.0, 0.05),),
                      snr_db=20.0, seed=3)
    np.savetxt(path, synthesize([spec], FS, 3.0)[0])
    assert diagnose_main([str(path), "--model", str(small_model_file), "--fs", str(FS),
                          "--bearing", "6205", "--rpm", "auto", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["verdict"] == "uncertain"
    assert any("could not be read" in r and "--rpm" in r for r in result["reasons"])


@pytest.mark.parametrize("extra, fragment", [
    ([], "--bearing"),                      # no sidecar, no bearing
    (["--bearing", "6205"], "--rpm"),       # no speed
    (["--bearing", "nope", "--rpm", "100"], "unknown bearing"),
])
def test_missing_context_is_a_one_line_error(tmp_path, small_model_file, capsys, extra, fragment):
    path = tmp_path / "bare.csv"
    pd.DataFrame({"accel": _signal("healthy", 1)}).to_csv(path, index=False)
    code = diagnose_main([str(path), "--fs", str(FS), "--model", str(small_model_file), *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and fragment in err[0]


def test_the_time_column_chosen_as_the_signal_is_named_as_such(tmp_path, small_model_file, capsys):
    path = tmp_path / "txyz.csv"
    t = np.arange(12000) / FS
    pd.DataFrame({"time": t, "x": _signal("healthy", 1)[:12000], "y": np.sin(t)}).to_csv(path, index=False)
    for column in ("time", "0"):
        assert diagnose_main([str(path), "--column", column, "--bearing", "6205", "--rpm", "1797",
                              "--model", str(small_model_file)]) == 2
        err = capsys.readouterr().err.strip()
        assert "'time', is its time column" in err and "with --column: 'x', 'y'" in err


@pytest.mark.parametrize("junk", [None, "30", "auto", True, -5.0])
def test_a_hand_edited_sidecar_speed_is_not_used(outer_csv, tmp_path, small_model_file, capsys, junk):
    """A sidecar's shaft speed that is not a positive number is ignored: the speed is then asked
    for, in one line, as if there were none."""
    copy = tmp_path / "edited.csv"
    copy.write_bytes(outer_csv.read_bytes())
    meta = json.loads(outer_csv.with_suffix(".json").read_text())
    meta["shaft_hz"] = junk
    copy.with_suffix(".json").write_text(json.dumps(meta))
    code = diagnose_main([str(copy), "--model", str(small_model_file)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--rpm" in err[0]


def test_evaluate_on_a_simulated_manifest(tmp_path, small_model_file, capsys):
    rows = []
    for i, fault in enumerate(["healthy", "outer", "inner", "outer"]):
        name = f"r{i}.csv"
        pd.DataFrame({"accel": _signal(fault, 30 + i)}).to_csv(tmp_path / name, index=False)
        rows.append({"file": name, "fs_hz": FS, "rpm": 1797, "fault": fault,
                     "size_mm": 0 if fault == "healthy" else 1.0, "balls": 9,
                     "ball_diameter_mm": 7.94, "pitch_diameter_mm": 39.04,
                     "contact_angle_deg": 0})
    pd.DataFrame(rows).to_csv(tmp_path / "manifest.csv", index=False)
    assert main(["evaluate", "--manifest", str(tmp_path / "manifest.csv"), "--model",
                 str(small_model_file), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["summary"]["n_records"] == 4
    verdicts = [r["verdict"] for r in result["records"]]
    assert verdicts[1:] == ["outer", "inner", "outer"]
    assert result["summary"]["overall_accuracy"] >= 0.75
    assert all(r["novelty"] is None for r in result["records"])     # no baselines given
    assert main(["evaluate", "--manifest", str(tmp_path / "manifest.csv"), "--model",
                 str(small_model_file), "--json", "--jobs", "2"]) == 0
    assert json.loads(capsys.readouterr().out) == result           # the same, in two workers
    assert main(["evaluate", "--manifest", str(tmp_path / "nope.csv")]) == 2
    assert main(["evaluate", "--manifest", str(tmp_path), "--model", str(small_model_file)]) == 2
    assert "is a folder" in capsys.readouterr().err
    # counted before resampling: 1e9 Hz would make 2.2e9 samples of each 20 s record
    assert main(["evaluate", "--manifest", str(tmp_path / "manifest.csv"), "--model",
                 str(small_model_file), "--resample", "1e9"]) == 2
    assert "more than a recording may hold" in capsys.readouterr().err
    # a baseline column: the healthy record as the others' baseline; a missing one is refused
    table = pd.DataFrame(rows).assign(baseline=["", "r0.csv", "r0.csv", "r0.csv"])
    table.to_csv(tmp_path / "with_baseline.csv", index=False)
    assert main(["evaluate", "--manifest", str(tmp_path / "with_baseline.csv"), "--model",
                 str(small_model_file), "--json"]) == 0
    records = json.loads(capsys.readouterr().out)["records"]
    assert records[0]["novelty"] is None
    assert all(0 < r["novelty"] <= 1 for r in records[1:]), records    # faults vs healthy
    table.assign(baseline=["", "gone.csv", "", ""]).to_csv(tmp_path / "bad.csv", index=False)
    assert main(["evaluate", "--manifest", str(tmp_path / "bad.csv")]) == 2
    assert "baseline column" in capsys.readouterr().err
    # a bearing column instead of the geometry columns gives the same evaluation
    geometry = ["balls", "ball_diameter_mm", "pitch_diameter_mm", "contact_angle_deg"]
    named = pd.DataFrame(rows).drop(columns=geometry).assign(bearing="SKF 6205-2RS JEM")
    named.to_csv(tmp_path / "named.csv", index=False)
    assert main(["evaluate", "--manifest", str(tmp_path / "named.csv"), "--model",
                 str(small_model_file), "--json"]) == 0
    assert [r["verdict"] for r in json.loads(capsys.readouterr().out)["records"]] == verdicts
    for separator, decimal in ((";", "."), (";", ","), ("\t", ".")):   # as spreadsheets save them
        named.assign(rpm=1797.0).to_csv(tmp_path / "other_separator.csv", index=False, sep=separator,
                                        decimal=decimal)
        assert main(["evaluate", "--manifest", str(tmp_path / "other_separator.csv"), "--model",
                     str(small_model_file), "--json"]) == 0
        assert [r["verdict"] for r in json.loads(capsys.readouterr().out)["records"]] == verdicts
    named.assign(bearing=["6205", "6205", "6999", "6205"]).to_csv(tmp_path / "unknown.csv", index=False)
    assert main(["evaluate", "--manifest", str(tmp_path / "unknown.csv")]) == 2
    err = capsys.readouterr().err     # the fix a manifest can take, not the command line's --geometry
    assert "line 4: unknown bearing '6999'" in err and "or give the geometry columns balls" in err
    assert "--geometry" not in err
    pd.DataFrame(rows).drop(columns=geometry).to_csv(tmp_path / "neither.csv", index=False)
    assert main(["evaluate", "--manifest", str(tmp_path / "neither.csv")]) == 2
    assert "lacks the columns balls" in capsys.readouterr().err


def test_evaluation_says_when_the_sizes_scored_are_not_stated():
    def records(stated: bool) -> pd.DataFrame:
        return pd.DataFrame({
            "file": ["a", "b"], "truth": ["inner", "inner"], "size_mm": [0.2, 0.5],
            "rpm": [1797.0, 1797.0], "verdict": ["inner", "inner"], "most_likely": ["inner", "inner"],
            "probability": [0.9, 0.9], "predicted_size_mm": [0.3, 0.4], "size_stated": [stated, stated],
            "agreement": [1.0, 1.0], "novelty": [np.nan, np.nan]})
    unstated, stated = (format_evaluation(summarise(records(flag))) for flag in (False, True))
    assert "size order concordance 1.00 (of size estimates diagnose does not state" in unstated
    assert stated.rstrip().endswith("size order concordance 1.00")
    assert "size_stated" not in stated
    one_size = records(True).assign(size_mm=[0.2, 0.2])
    assert format_evaluation(summarise(one_size)).rstrip().endswith(
        "size order concordance n/a (no two sizes of one type called right)")
    # a speed read from the signal is starred and said to be; none given, no footnote
    sourced = records(True).assign(rpm_source=["given", "estimated from the signal (shaft lines)"])
    text = format_evaluation(summarise(sourced)).splitlines()
    assert [line.split()[3] for line in text[1:3]] == ["1797", "1797*"]
    assert text[3].startswith("* the speed diagnose used is not the manifest's")
    assert "* the speed" not in format_evaluation(summarise(sourced.assign(rpm_source="given")))


def test_evaluation_is_broken_down_per_bearing_when_it_covers_several():
    records = pd.DataFrame({
        "file": list("abc"), "truth": ["inner", "inner", "healthy"], "size_mm": [0.2, 0.2, 0.0],
        "rpm": [1797.0] * 3, "verdict": ["inner", "uncertain", "healthy"], "most_likely": ["inner"] * 3,
        "probability": [0.9] * 3, "predicted_size_mm": [None] * 3, "size_stated": [False] * 3,
        "agreement": [1.0] * 3, "novelty": [np.nan] * 3, "bearing": ["6205", "6205", "6203"]})
    ev = summarise(records)
    assert ev.per_bearing.loc["6205", "accuracy"] == 0.5 and ev.per_bearing.loc["6203", "n"] == 1
    assert "per bearing:" in format_evaluation(ev)
    assert "per bearing:" not in format_evaluation(summarise(records.assign(bearing="6205")))


def test_column_all_diagnoses_every_channel(tmp_path, small_model_file, capsys):
    """A two-channel file (a faulty and a sound bearing): one verdict per channel, labelled."""
    path = tmp_path / "two.csv"
    pd.DataFrame({"de": _signal("outer", 7), "fe": _signal("healthy", 8)}).to_csv(path, index=False)
    argv = [str(path), "--fs", str(FS), "--bearing", "6205", "--rpm", "1797", "--column", "all",
            "--model", str(small_model_file), "--json"]
    assert diagnose_main(argv) == 0
    results = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["source"] for r in results] == [f"{path} [de]", f"{path} [fe]"]
    assert results[0]["verdict"] == "outer" and results[1]["verdict"] != "outer"
    npy = tmp_path / "two.npy"
    np.save(npy, np.column_stack([_signal("outer", 7), _signal("healthy", 8)]))
    assert diagnose_main([str(npy), *argv[1:]]) == 0
    assert [json.loads(line)["source"] for line in capsys.readouterr().out.splitlines()] == [
        f"{npy} [0]", f"{npy} [1]"]
    mat = tmp_path / "two.mat"       # a MATLAB file of several variables: none is read by default
    both = np.stack([_signal("healthy", 8), _signal("outer", 7)])
    scipy.io.savemat(mat, {"de": _signal("outer", 7), "both": both})
    assert diagnose_main([str(mat), *argv[1:]]) == 0
    assert [json.loads(line)["source"] for line in capsys.readouterr().out.splitlines()] == [
        f"{mat} [de]", f"{mat} [both:0]", f"{mat} [both:1]"]
    assert diagnose_main([*argv, "--plot", str(tmp_path / "p.png")]) == 2
    assert "--plot FILE.png takes one recording" in capsys.readouterr().err
    plots = tmp_path / "plots"
    plots.mkdir()
    assert diagnose_main([*argv, "--plot", str(plots)]) == 0
    assert sorted(p.name for p in plots.iterdir()) == [f"{path.stem}_de.png", f"{path.stem}_fe.png"]


def test_brief_gives_one_line_per_file_that_agrees_with_the_json(outer_csv, small_model_file, tmp_path,
                                                                  capsys):
    healthy = tmp_path / "healthy.npy"
    np.save(healthy, _signal("healthy", seed=3))
    files = [str(outer_csv), str(healthy)]
    common = ["--model", str(small_model_file), "--fs", str(FS), "--bearing", "6205", "--rpm", "1797"]
    assert diagnose_main([*files, *common, "--json"]) == 0
    full = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert diagnose_main([*files, *common, "--brief"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2
    for line, result in zip(lines, full, strict=True):
        assert line.startswith(f"{result['source']}: ")
        assert f"p = {result['probability']:.2f}" in line
        assert f" | {result['shaft_hz'] * 60:.0f} rpm | " in line
        for ev in result["evidence"]:
            level = "none" if ev["prominence_db"] is None else f"{ev['prominence_db']:+.1f}"
            assert f"{ev['family']} {level}" in line
        assert f"of {result['n_windows']} window(s) agree" in line
    assert "OUTER-RACE DEFECT" in lines[0]


def test_a_wildcard_the_shell_left_is_expanded_in_order(small_model_file, tmp_path, capsys):
    # Windows' cmd passes "*.npy" as it is: diagnose expands it itself, sorted.
    for name, seed in (("b.npy", 4), ("a.npy", 5)):
        np.save(tmp_path / name, _signal("healthy", seed=seed))
    (tmp_path / "notes.txt").write_text("not a recording")
    common = ["--model", str(small_model_file), "--fs", str(FS), "--bearing", "6205", "--rpm", "1797"]
    assert diagnose_main([str(tmp_path / "*.npy"), *common, "--brief"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(": ")[0] for line in lines] == [str(tmp_path / "a.npy"), str(tmp_path / "b.npy")]
    assert diagnose_main([str(tmp_path / "*.wav"), *common]) == 2
    err = capsys.readouterr().err.strip()
    assert "matches no file" in err and len(err.splitlines()) == 1


def test_brief_and_json_exclude_each_other(outer_csv, small_model_file, capsys):
    assert diagnose_main([str(outer_csv), "--model", str(small_model_file), "--json", "--brief"]) == 2
    assert "not allowed" in capsys.readouterr().err


def test_the_plot_zooms_on_the_called_or_most_likely_family_else_the_strongest():
    lines = [LineEvidence("outer", 107.0, (20.0,), 20.0), LineEvidence("inner", 162.0, (25.0,), 25.0),
             LineEvidence("ball", 141.0, (9.0,), None)]
    called = SimpleNamespace(verdict="outer", fault_type="outer", evidence=lines)
    assert _focus(called).family == "outer"
    def focus(verdict, fault_type, evidence=lines):
        return _focus(SimpleNamespace(verdict=verdict, fault_type=fault_type, evidence=evidence)).family
    assert focus("uncertain", "ball") == "ball"
    assert focus("uncertain", "healthy") == "inner"
    assert focus("healthy", "healthy", lines[2:]) == "ball"


def test_a_rate_too_low_says_where_it_came_from(small_model_file, tmp_path, capsys):
    """A time column in ms read as seconds gives 12 Hz: the refusal names the column as the rate's
    source and --fs as the fix; a rate the user gave is not second-guessed."""
    x = np.random.default_rng(3).standard_normal(24000)
    path = tmp_path / "ms.csv"
    path.write_text("time,accel\n" + "\n".join(f"{i / 12:.6f},{v:.6f}" for i, v in enumerate(x)) + "\n")
    base = ["diagnose", str(path), "--model", str(small_model_file), "--bearing", "6205", "--rpm", "1796"]
    assert main(base) == 2
    assert ("(fs 12 Hz from the time column 'time': if that is not the recording's rate, give --fs HZ; a "
            "time in milliseconds would give 12000 Hz)") in capsys.readouterr().err
    assert main([*base, "--fs", "1000"]) == 2
    assert "from the time column" not in capsys.readouterr().err
    assert main([*base, "--fs", "12000", "--json"]) == 0     # the rate a time in ms gives: no warning
    result = json.loads(capsys.readouterr().out)
    assert "fs 12000 Hz as given: the file's time runs in milliseconds" in result["notes"]
    assert not any(w.startswith("fs ") for w in result["warnings"])
    # a rate given over the time column's: one note, not one per rate
    np.savetxt(tmp_path / "us.csv", np.column_stack([np.arange(24000) / 12000, x]), delimiter=",",
               header="time,accel", comments="")
    assert main(["diagnose", str(tmp_path / "us.csv"), *base[2:], "--fs", "12500", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert any(w.startswith("fs 12500 Hz as given, but the file says 12000 Hz (the time column 'time'): "
                            "every frequency read scales by 1.042") for w in result["warnings"]), result
    assert not any("from the time column" in n or n.startswith("fs ") for n in result["notes"])
    scipy.io.wavfile.write(tmp_path / "us.wav", 12000, x.astype(np.float32))   # and over a WAV header
    for given, told in ((["--fs", "12500"], "fs 12500 Hz as given, but the file says 12000 Hz (the WAV "
                                            "header)"), ([], "fs 12000 Hz from the WAV header")):
        assert main(["diagnose", str(tmp_path / "us.wav"), *base[2:], *given, "--json"]) == 0
        result = json.loads(capsys.readouterr().out)
        said = [n for n in result["notes"] + result["warnings"] if n.startswith("fs ")]
        assert len(said) == 1 and said[0].startswith(told)
    matrix = tmp_path / "ms.npy"             # the same [time, accel] as an array: its time channel
    np.save(matrix, np.column_stack([np.arange(x.size) / 12.0, x]))
    assert main(["diagnose", str(matrix), *base[2:]]) == 2
    assert "(fs 12 Hz from channel 0, read as time in seconds: if that is not the recording's rate" in (
        capsys.readouterr().err)
    from ballpass.diagnose.file_diagnosis import diagnose_file
    from ballpass.diagnose.model_store import load_model
    from ballpass.errors import InputError
    from ballpass.simulate.catalogue import bearing_by_name

    with pytest.raises(InputError, match=r"after resampling to 500 Hz: resample to a higher rate"):
        diagnose_file(path, load_model(small_model_file), geometry=bearing_by_name("6205"), rpm=1796.0,
                      fs_hz=12000.0, resample_hz=500.0)
    with pytest.raises(InputError, match=r"is a folder; give the \.skops file in it"):
        load_model(tmp_path)


def test_json_gives_one_object_per_file_a_refused_one_included(outer_csv, small_model_file, tmp_path, capsys):
    missing = tmp_path / "gone.csv"
    argv = ["diagnose", str(outer_csv), str(missing), "--model", str(small_model_file), "--json"]
    assert main(argv) == 2
    captured = capsys.readouterr()
    first, second = (json.loads(line) for line in captured.out.splitlines())
    assert first["verdict"] == "outer"
    assert second == {"source": str(missing),
                      "error": f"{missing} does not exist; check the file name and folder"}
    assert captured.err.strip() == f"error: {second['error']}"


def test_a_baseline_file_that_states_its_rate_is_read_at_it_not_at_the_recordings_fs(small_model_file,
                                                                                       tmp_path, capsys):
    """The recording has no rate (--fs 12000); its baseline, the same signal at 48 kHz with a time
    column, is read at its own 48 kHz: its fault lines are the recording's, to a dB."""
    from scipy.signal import resample_poly

    geometry = bearing_by_name("6205")
    spec = RecordSpec(fault="outer", geometry=geometry, shaft_hz=1797.0 / 60, load_n=500.0,
                      defect_length_m=1e-3, resonances=(Resonance(3000.0, 0.05),), snr_db=10.0, seed=4)
    x = synthesize([spec], 12000.0, 4.0)[0]
    np.save(tmp_path / "now.npy", x)
    fast = resample_poly(x, 4, 1)
    (tmp_path / "before.csv").write_text(
        "time,accel\n" + "\n".join(f"{i / 48000:.7f},{v:.6g}" for i, v in enumerate(fast)) + "\n")
    assert main(["diagnose", str(tmp_path / "now.npy"), "--fs", "12000", "--bearing", "6205", "--rpm", "1797",
                 "--model", str(small_model_file), "--baseline", str(tmp_path / "before.csv"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert abs(result["baseline"]["change_db"]["outer"]) < 1.0, result["baseline"]
    assert not any("baseline" in note for note in result["notes"])      # its rate is its own
    assert main(["diagnose", str(tmp_path / "now.npy"), "--fs", "12000", "--bearing", "6205", "--rpm", "1797",
                 "--model", str(small_model_file), "--baseline", str(tmp_path / "before.csv"),
                 "--baseline-fs", "12000", "--json"]) == 0        # against the file's own 48 kHz: warned
    warnings = json.loads(capsys.readouterr().out)["warnings"]
    told = "the baseline: fs 12000 Hz as given, but the file says 48000 Hz"
    assert any(w.startswith(told) for w in warnings), warnings
    np.save(tmp_path / "before.npy", x)     # no rate of its own: read at the recording's, and said so
    assert main(["diagnose", str(tmp_path / "now.npy"), "--fs", "12000", "--bearing", "6205", "--rpm", "1797",
                 "--model", str(small_model_file), "--baseline", str(tmp_path / "before.npy"), "--json"]) == 0
    notes = json.loads(capsys.readouterr().out)["notes"]
    assert any("before.npy is read at 12000 Hz" in n and "--baseline-fs" in n for n in notes), notes


def test_a_baseline_without_the_column_read_names_its_columns_and_baseline_column(small_model_file,
                                                                                  tmp_path, capsys):
    x = _signal("outer", 5)
    pd.DataFrame({"a": x, "b": x[::-1]}).to_csv(tmp_path / "two.csv", index=False)
    pd.DataFrame({"accel": _signal("healthy", 6)}).to_csv(tmp_path / "one.csv", index=False)
    argv = ["diagnose", str(tmp_path / "two.csv"), "--fs", str(FS), "--bearing", "6205", "--rpm", "1797",
            "--model", str(small_model_file), "--baseline", str(tmp_path / "one.csv")]
    assert main([*argv, "--column", "b"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "its baseline" in err[0] and "has no column 'b' (it holds accel)" in err[0]
    assert "give the baseline's with --baseline-column" in err[0]
    assert main([*argv, "--column", "b", "--baseline-column", "nope"]) == 2
    err = capsys.readouterr().err.strip()
    assert "has no column 'nope' (it holds accel)" in err and "--baseline-column" not in err


def test_baseline_column_reads_another_column_of_the_baseline(small_model_file, tmp_path, capsys):
    """--baseline-column picks the baseline's channel, by name or index, for one column or all."""
    x = _signal("outer", 5)
    pd.DataFrame({"a": x, "b": _signal("healthy", 7)}).to_csv(tmp_path / "two.csv", index=False)
    pd.DataFrame({"accel": _signal("healthy", 6)}).to_csv(tmp_path / "one.csv", index=False)
    argv = ["diagnose", str(tmp_path / "two.csv"), "--fs", str(FS), "--bearing", "6205", "--rpm", "1797",
            "--model", str(small_model_file), "--baseline", str(tmp_path / "one.csv"), "--json"]
    changes = []
    for column in ("accel", "0"):
        assert main([*argv, "--column", "a", "--baseline-column", column]) == 0
        changes.append(json.loads(capsys.readouterr().out)["baseline"]["change_db"]["outer"])
    assert changes[0] == changes[1] > 10.0            # the outer lines grew over the sound baseline
    assert main([*argv, "--column", "all", "--baseline-column", "accel"]) == 0
    by_column = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["source"].split()[-1] for r in by_column] == ["[a]", "[b]"]
    assert by_column[0]["baseline"]["change_db"]["outer"] == changes[0]
    assert abs(by_column[1]["baseline"]["change_db"]["outer"]) < 6.0


@pytest.mark.parametrize(("extra", "message"), [
    (["--baseline-column", "accel"], "describe the baseline; give it with --baseline FILE"),
    (["--baseline-fs", "12000"], "describe the baseline; give it with --baseline FILE"),
    (["--baseline", "BASE", "--baseline-column", "all"], "--baseline-column names one column"),
])
def test_baseline_options_without_a_baseline_or_for_every_column_are_refused(extra, message, small_model_file,
                                                                             tmp_path, capsys):
    np.save(tmp_path / "x.npy", _signal("outer", 5))
    np.save(tmp_path / "base.npy", _signal("healthy", 6))
    extra = [str(tmp_path / "base.npy") if e == "BASE" else e for e in extra]
    assert main(["diagnose", str(tmp_path / "x.npy"), "--fs", str(FS), "--bearing", "6205", "--rpm", "1797",
                 "--model", str(small_model_file), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
