"""`ballpass frequencies` and `ballpass simulate`: outputs, files and error paths."""

import json
import shlex
import subprocess
import sys

import numpy as np
import pytest

from ballpass import cli
from ballpass.cli import main


def run(*argv):
    return subprocess.run(["ballpass", *argv], capture_output=True, text=True)


def test_frequencies_json_matches_paper(capsys):
    assert main(["frequencies", "--bearing", "6305", "--rpm", "1200", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["hz"]["bpfo"] == pytest.approx(51.81, abs=0.01)
    assert data["hz"]["bpfi"] == pytest.approx(88.19, abs=0.01)


def test_frequencies_of_a_very_slow_shaft_are_not_printed_as_zero(capsys):
    assert main(["frequencies", "--bearing", "6205", "--rpm", "0.001"]) == 0
    rows = {line[:12].strip(): line[12:].split() for line in capsys.readouterr().out.splitlines()[2:-1]}
    bpfo_hz, bpfo_order = map(float, rows["BPFO"])
    assert bpfo_hz == pytest.approx(bpfo_order * 0.001 / 60, rel=1e-3)


def test_a_miniature_high_speed_bearing_is_accepted(capsys):
    """A dental-turbine bearing (3.2 mm pitch, 300000 rpm): neither in metres nor implausible."""
    assert main(["frequencies", "--geometry", "balls=7,d=0.794,D=3.2", "--rpm", "300000", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["hz"]["shaft"] == pytest.approx(5000.0)


def test_frequencies_custom_geometry_equals_catalogue(capsys):
    main(["frequencies", "--bearing", "6205", "--rpm", "1797", "--json"])
    by_name = json.loads(capsys.readouterr().out)
    main(["frequencies", "--geometry", "balls=9,d=7.94,D=39.04,angle=0", "--rpm", "1797", "--json"])
    by_geometry = json.loads(capsys.readouterr().out)
    assert by_name["hz"] == pytest.approx(by_geometry["hz"])


@pytest.mark.parametrize("argv, fragment", [
    (["frequencies", "--bearing", "nope", "--rpm", "100"], "unknown bearing"),
    (["frequencies", "--geometry", "balls=9,d=40,D=39", "--rpm", "100"], "smaller than the pitch"),
    (["frequencies", "--geometry", "balls=30,d=8,D=39", "--rpm", "100"], "do not fit"),
    (["frequencies", "--bearing", "6205", "--rpm", "0"], "positive"),
    (["frequencies", "--bearing", "6205"], "--rpm"),
    (["frequencies", "--bearing", "6205", "--rpm", "1e300"], "up to 1000000"),   # not 300 digits
    (["frequencies", "--geometry", "balls=9,d=0.00794,D=0.03904", "--rpm", "100"],
     "were the diameters given in metres"),
    (["simulate", "--angle", "nan", "--out", "x.csv"], "'nan' must be a finite number"),   # not a traceback
    (["simulate", "--fault", "cracked", "--out", "x.csv"], "invalid choice"),
    (["simulate", "--fault", "none", "--rub", "loud", "--out", "x.csv"], "--rub takes LEVEL[:ORDER]"),
    (["simulate", "--fault", "none", "--rub", "1:0", "--out", "x.csv"], "rub_order"),
    (["nonsense"], "invalid choice"),
    (["diagnose", "x.csv", "--bogus"], "ballpass diagnose: unrecognized arguments: --bogus"),
    (["diagnose", "x.csv", "--bearing", ""], "argument --bearing: is empty"),   # not: no --bearing
    (["diagnose", "x.csv", "--plot", " "], "argument --plot: is empty"),        # not: the current folder
    (["simulate", "--model", "impulse", "--fs", "100", "--out", "x.csv"], "--fs 100 Hz is too low"),
    (["simulate", "--bearing", "6205", "--fault", "ball", "--size", "20", "--out", "x.csv"],
     "not shorter than the ball's diameter, 7.94 mm"),
    (["simulate", "--fault", "outer", "--size", "50", "--out", "x.csv"], "spacing of the balls on that race"),
    (["simulate", "--fault", "inner", "--size", "0.5", "--depth", "10", "--out", "x.csv"],
     "as deep as the ball's radius"),
])
def test_bad_arguments_exit_2_with_one_line(argv, fragment):
    result = run(*argv)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0]


def test_a_path_the_system_refuses_is_one_line_not_a_traceback(tmp_path):
    """A file name longer than the file system allows, as input, plot or output: exit 2."""
    long_name = str(tmp_path / ("a" * 300))
    for argv in (["diagnose", f"{long_name}.csv", "--fs", "12000", "--bearing", "6205", "--rpm", "1797"],
                 ["simulate", "--duration", "0.1", "--out", f"{long_name}.csv"]):
        result = run(*argv)
        lines = result.stderr.strip().splitlines()
        assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
        assert len(lines) == 1 and "name too long" in lines[0].lower()
    fits = tmp_path / ("b" * 250 + ".csv")      # a name the file system takes, its temporary too
    assert main(["simulate", "--duration", "0.1", "--out", str(fits)]) == 0 and fits.is_file()


def test_a_folder_that_refuses_the_temporary_file_names_the_target(tmp_path):
    from ballpass.errors import InputError
    from ballpass.fileio import atomic_path

    target = tmp_path / "gone" / "x.csv"
    with pytest.raises(InputError, match=r"cannot write .*x\.csv"), atomic_path(target):
        pass


def test_simulate_says_when_its_record_has_no_noise(tmp_path, capsys):
    """The bare model is no measurement to diagnose; a record with noise gets no such note."""
    argv = ["simulate", "--bearing", "6205", "--rpm", "1797", "--fs", "12000", "--duration", "0.3",
            "--model", "impulse", "--out", str(tmp_path / "x.npy"), "--force"]
    assert main(argv) == 0
    assert "note: no measurement noise" in capsys.readouterr().out
    for extra in (["--snr", "20"], ["--realistic"]):
        assert main([*argv, *extra]) == 0
        assert "note: no measurement noise" not in capsys.readouterr().out
    assert main([*argv, "--realistic", "--snr", "inf"]) == 0          # every nuisance but the noise
    assert "note: no measurement noise" in capsys.readouterr().out


def test_simulate_writes_csv_json_and_refuses_overwrite(tmp_path):
    out = tmp_path / "sig.csv"
    argv = ["simulate", "--bearing", "6305", "--rpm", "1200", "--fault", "outer", "--size", "1",
            "--duration", "0.3", "--out", str(out), "--plot", str(tmp_path / "sig.png")]
    assert main(argv) == 0
    header = out.read_text().splitlines()[0]
    assert header == "time_s,acceleration_m_s2"
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert table.shape == (2700, 2)
    assert np.allclose(np.diff(table[:, 0]), 1 / 9000, rtol=1e-5)
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["defect"]["depth_model"] == "paper"
    assert (tmp_path / "sig.png").stat().st_size > 10_000
    before = out.read_bytes()
    assert main(argv) == 2  # exists, no --force
    assert out.read_bytes() == before
    assert main([*argv, "--force", "--seed", "3"]) == 0
    assert out.read_bytes() != before


def _strict_json(text: str):
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=refuse)


def test_simulate_json_is_strict_and_names_its_recording(tmp_path):
    """The realistic record's parameters hold missing values and unbounded ranges; they are null in
    the JSON, which any JSON reader parses, and the JSON names the file it describes."""
    out = tmp_path / "r.csv"
    assert main(["simulate", "--fault", "inner", "--realistic", "--model", "impulse", "--duration", "0.2",
                 "--out", str(out)]) == 0
    meta = _strict_json(out.with_suffix(".json").read_text())
    assert meta["data_file"] == "r.csv"
    assert None in meta["record"].values()
    assert meta["defect"]["depth_model"] == "geometric"     # as the training sets draw it


def test_realistic_records_cap_the_depth_as_the_training_sets_do_unless_told(tmp_path):
    """--realistic caps the 0.1 mm default depth at what a 6205 ball can sink into a 0.5 mm pit
    (L^2 / 4d = 7.9 um); --depth-model paper keeps it literal, as the paper's model does."""
    base = ["simulate", "--bearing", "6205", "--fault", "outer", "--size", "0.5", "--realistic",
            "--model", "impulse", "--duration", "0.2"]
    depths = {}
    for extra in ([], ["--depth-model", "paper"]):
        out = tmp_path / f"r{len(extra)}.csv"
        assert main([*base, *extra, "--out", str(out)]) == 0
        defect = json.loads(out.with_suffix(".json").read_text())["defect"]
        depths[defect["depth_model"]] = defect
    assert set(depths) == {"geometric", "paper"}
    assert depths["geometric"]["effective_depth_m"] == pytest.approx(0.5e-3 ** 2 / (4 * 7.94e-3))
    assert depths["paper"]["effective_depth_m"] == pytest.approx(1e-4)


def test_simulate_keeps_the_json_of_another_recording(tmp_path):
    """x.npy's JSON would replace x.csv's: refused without --force, naming x.csv; with it, x.csv's
    bearing and speed are no longer read from a JSON that describes x.npy."""
    from ballpass.sidecar import sidecar_metadata

    first, second = tmp_path / "x.csv", tmp_path / "x.npy"
    base = ["simulate", "--duration", "0.2", "--fault", "outer"]
    assert main([*base, "--out", str(first)]) == 0
    assert sidecar_metadata(first)["data_file"] == "x.csv"
    result = run(*base, "--rpm", "900", "--out", str(second))
    assert result.returncode == 2 and "holds the parameters of x.csv" in result.stderr
    assert not second.exists()
    assert main([*base, "--rpm", "900", "--out", str(second), "--force"]) == 0
    assert sidecar_metadata(second)["shaft_hz"] == pytest.approx(15.0)
    assert sidecar_metadata(first) == {}


def test_simulate_geometric_depth_is_recorded(tmp_path):
    out = tmp_path / "g.csv"
    assert main(["simulate", "--fault", "inner", "--size", "0.5", "--depth-model", "geometric",
                 "--duration", "0.2", "--out", str(out)]) == 0
    meta = json.loads(out.with_suffix(".json").read_text())
    d = meta["geometry"]["ball_diameter_m"]
    assert meta["defect"]["effective_depth_m"] == pytest.approx(0.5e-3**2 / (4 * d))


def test_simulate_into_missing_folder_is_refused(tmp_path, capsys):
    assert main(["simulate", "--out", str(tmp_path / "no" / "x.csv")]) == 2
    assert "does not exist; create it first" in capsys.readouterr().err
    (tmp_path / "a.csv").write_text("1\n")          # a file where a folder should be: said so
    for under_it in (tmp_path / "a.csv" / "x.csv", tmp_path / "a.csv" / "sub" / "x.csv"):
        assert main(["simulate", "--out", str(under_it)]) == 2
        assert f"{tmp_path / 'a.csv'} is a file, not a folder" in capsys.readouterr().err


@pytest.mark.parametrize("extra, fragment", [
    (["--seed", "-1"], "a seed is a whole number 0 or above"),
    (["--duration", "1e6"], "more than diagnose reads"),
    (["--duration", "1e-6"], "less than two samples"),
    (["--snr", "1e6"], "snr_db must be a number up to 300 dB"),
    (["--resonance", "1e8"], "over 10 times the sampling rate"),      # not 33000-fold oversampling
    (["--rub", "1e308"], "rub_level must lie between 0 and 1e+06"),   # not an infinite record
    (["--size", "0"], "a defect needs a length"),
    (["--out", "x.wav", "--fs", "12345.6"], "give --fs 12346"),         # the header would say 12346
    (["--plot", "x.csv"], "give a name ending in .png"),     # would write over the recording
    (["--plot", "x.json"], "give a name ending in .png"),    # or over its JSON
])
def test_simulate_refuses_what_it_cannot_or_should_not_write(tmp_path, extra, fragment):
    out = tmp_path / "x.csv"
    extra = [str(tmp_path / e) if e.startswith("x.") else e for e in extra]
    result = run("simulate", "--model", "impulse", "--duration", "0.2", "--out", str(out), *extra)
    assert result.returncode == 2 and fragment in result.stderr and "Traceback" not in result.stderr
    assert not out.exists()


def test_simulate_writes_the_format_its_extension_names(tmp_path):
    """.csv, .npy and .wav hold the same samples; diagnose's reader takes each, the rate from the
    file or (.npy) the JSON beside it; other extensions are refused before any work."""
    from ballpass.diagnose.file_diagnosis import _read_rated

    signals = {}
    for suffix in (".csv", ".npy", ".wav"):
        out = tmp_path / f"sig_{suffix[1:]}{suffix}"      # each its own JSON beside it
        assert main(["simulate", "--fault", "outer", "--duration", "0.2", "--fs", "12000", "--seed", "2",
                     "--out", str(out)]) == 0
        rec = _read_rated(out, None, None, "--fs HZ")
        assert rec.fs_hz == pytest.approx(12000, rel=1e-8)         # CSV: from the 9-digit time column
        assert rec.format == {".csv": "text"}.get(suffix, suffix[1:])
        signals[suffix] = rec.signal
    scale = np.abs(signals[".npy"]).max()
    np.testing.assert_allclose(signals[".csv"], signals[".npy"], rtol=1e-8, atol=1e-9 * scale)   # 9 digits
    np.testing.assert_allclose(signals[".wav"], signals[".npy"], rtol=1e-6, atol=1e-6 * scale)   # float32
    result = run("simulate", "--out", str(tmp_path / "x.mat"))
    assert result.returncode == 2 and "--out must end in .csv, .txt, .npy, .wav" in result.stderr
    assert not (tmp_path / "x.mat").exists() and not (tmp_path / "x.json").exists()
    # --size is ignored for a sound bearing, 0 included, as its help says
    assert main(["simulate", "--fault", "none", "--size", "0", "--duration", "0.2",
                 "--out", str(tmp_path / "sound.npy")]) == 0


def test_a_closed_pipe_ends_quietly():
    result = subprocess.run("ballpass frequencies --bearing 6205 --rpm 1797 --json | true", shell=True,
                            capture_output=True, text=True)
    assert "Traceback" not in result.stderr


def test_every_help_example_parses_to_its_command():
    """The examples under each ``--help`` name real options (a renamed option would break them)."""
    parser = cli.build_parser()
    for name, command in cli._COMMANDS.items():
        assert command.examples
        for example in command.examples:
            words = shlex.split(example)
            argv = words[1:] if words[0] == "ballpass" else ["diagnose", *words[1:]]
            args = parser.parse_args(argv)
            assert args.command == name and args.func.__name__ == f"_cmd_{name}", example


def test_help_describes_the_tool_not_the_module(capsys):
    with pytest.raises(SystemExit):
        main(["diagnose", "--help"])
    text = capsys.readouterr().out
    assert "uncertain" in text and "examples:" in text and "diagnose recording.csv" in text


def test_a_mistyped_file_name_is_refused_before_the_heavy_imports():
    """A missing file is answered in well under a second: the diagnosis (scikit-learn, the
    model) is not imported for it."""
    script = ("import sys\nfrom ballpass.cli import main\n"
              "code = main(['diagnose', 'no-such-file.csv', '--bearing', '6205', '--rpm', '1797'])\n"
              "print(code, 'ballpass.diagnose.diagnosis' in sys.modules, 'sklearn' in sys.modules)")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.stdout.split() == ["2", "False", "False"], result.stderr
    assert "no-such-file.csv does not exist" in result.stderr
