"""`ballpass generate`: summary, config file and overrides, exit codes."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ballpass.cli import main
from ballpass.datasets import load_dataset, specs_from_labels
from ballpass.errors import InputError

QUICK = ["--duration", "0.05", "--quiet"]


def test_generate_with_default_ranges_prints_a_summary(tmp_path, capsys):
    out = tmp_path / "train"
    assert main(["generate", "--n", "9", "--chunk-size", "4", "--out", str(out), *QUICK]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith(f"{out}: 9 records (healthy ") and "records/s" in line
    signals, labels = load_dataset(out)
    assert signals.shape == (9, 450) and len(labels) == 9
    counts = json.loads((out / "manifest.json").read_text())["class_counts"]
    assert all(f"{name} {count}" in line for name, count in counts.items())


def test_generate_from_a_grid_file_with_jobs(tmp_path, capsys):
    config = tmp_path / "grid.toml"
    config.write_text("""
seed = 0
[params]
bearing = "6205"
[grid]
fault = ["healthy", "outer", "inner"]
size_mm = [0.18, 0.53]
rpm = [1797]
""")
    out = tmp_path / "train"
    argv = ["generate", "--config", str(config), "--out", str(out), "--jobs", "2", "--seed", "0",
            "--chunk-size", "2", *QUICK]
    assert main(argv) == 0
    _, labels = load_dataset(out)
    assert list(labels["fault"]) == ["healthy", "outer", "outer", "inner", "inner"]
    assert np.allclose(labels["shaft_hz"], 1797 / 60)
    assert main(argv) == 0  # the same command again: already complete, nothing redone
    assert "generated 0 in" in capsys.readouterr().out.splitlines()[-1]


@pytest.mark.parametrize("extra, fragment", [
    (["--n", "0"], "n must be an integer >= 1"),
    (["--n", "5", "--set", "rmp=100"], "did you mean 'rpm'"),
    (["--n", "5", "--set", "rpm=uniform:10,5"], "must not exceed"),
    (["--n", "5", "--classes", "healthy=x"], "not a number"),
    (["--n", "5", "--grid", "rpm=600,1200"], "both given"),
    (["--n", "5", "--scheduler", "tcp://x:1"], "--backend dask"),
    (["--n", "5", "--config", "absent.toml"], "not found"),
    ([], "--n"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, extra, fragment):
    assert main(["generate", "--out", str(tmp_path / "o"), *QUICK, *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and fragment in err and err.count("\n") == 1


def test_refuses_another_dataset_and_a_file_as_output(tmp_path, capsys):
    out = tmp_path / "train"
    assert main(["generate", "--n", "2", "--out", str(out), *QUICK]) == 0
    assert main(["generate", "--n", "3", "--out", str(out), *QUICK]) == 2
    assert "different configuration (n)" in capsys.readouterr().err
    assert main(["generate", "--n", "3", "--out", str(out), "--force", *QUICK]) == 0
    assert main(["generate", "--n", "2", "--out", str(out / "manifest.json" / "x"), *QUICK]) == 2


def test_module_entry_point_exits_2_without_traceback(tmp_path):
    # (a successful ``python -m ballpass.cli generate`` is run by tests/robustness)
    bad = subprocess.run([sys.executable, "-m", "ballpass.cli", "generate", "--out",
                          str(tmp_path / "t"), "--n", "2", "--set", "units=volts"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "units" in bad.stderr
    assert not (tmp_path / "t").exists()


def test_generate_says_when_its_records_are_too_short_to_train_on(tmp_path, capsys):
    """The note comes from the records drawn: a 6205 at 1797 rpm turns its cage at 11.93 Hz, and
    3 bins of it need 0.2515 s; at 2 kHz the ranges' 3000-3600 rpm are capped to what the rate
    shows, slower, so 0.4 s is too short, as the features then say too."""
    from ballpass.diagnose.set_features import features_of_set

    grid = ["generate", "--quiet", "--set", "bearing=6205", "--grid", "rpm=1797", "--grid", "fault=healthy"]
    assert main([*grid, "--out", str(tmp_path / "short"), "--duration", "0.25"]) == 0
    assert "note: records of 0.25 s are too short for train and benchmark" in capsys.readouterr().err
    assert main([*grid, "--out", str(tmp_path / "long"), "--duration", "0.26"]) == 0
    assert "too short" not in capsys.readouterr().err
    capped = tmp_path / "capped"
    assert main(["generate", "--quiet", "--n", "6", "--fs", "2000", "--duration", "0.4", "--out", str(capped),
                 "--set", "rpm=uniform:3000,3600", "--set", "resonance_hz=uniform:500,900"]) == 0
    err = capsys.readouterr().err
    assert "note: records of 0.4 s are too short" in err
    assert "note: 6 of 6 records turn slower than the speed drawn for them: at 2000 Hz" in err
    assert "turn slower" not in _generated_err(tmp_path / "uncapped", capsys, "--fs", "2000", "--set",
                                               "rpm=uniform:300,600", "--set", "resonance_hz=uniform:500,900")
    fast = _generated_err(tmp_path / "fast", capsys, "--set", "bearing=6205", "--set", "rpm=9000")
    assert "at 9000 Hz" in fast and "lower the rpm range" in fast     # a higher --fs would not help
    signals, labels = load_dataset(capped)
    with pytest.raises(InputError, match="too short"):
        features_of_set(signals, labels["shaft_hz"], [s.geometry for s in specs_from_labels(labels)])


def _generated_err(out: Path, capsys, *options: str) -> str:
    """What ``generate`` of six short records with ``options`` writes to stderr."""
    assert main(["generate", "--quiet", "--n", "6", "--duration", "0.4", "--out", str(out), *options]) == 0
    return capsys.readouterr().err


def _children(pid: int) -> set[int]:
    """PIDs of the processes whose parent is ``pid`` (from /proc)."""
    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:   # the process ended meanwhile
            continue
        if int(fields[1]) == pid:
            found.add(int(stat.parent.name))
    return found


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table in /proc")
def test_a_terminated_parallel_run_stops_its_workers(tmp_path):
    """SIGTERM to `generate --jobs 2` ends it with 143 and ends its workers with it (loky's
    workers outlived it, still computing, before SIGTERM was taken as an interrupt)."""
    run = subprocess.Popen([sys.executable, "-m", "ballpass.cli", "generate", "--out", str(tmp_path / "t"),
                            "--n", "4000", "--chunk-size", "8", "--jobs", "2", "--quiet"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not any((tmp_path / "t" / "signals").glob("*.npy")) and time.monotonic() < deadline:
        time.sleep(0.2)     # the workers are up once a chunk is written
    workers = _children(run.pid)
    assert workers, "no worker process started"
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=60)
    assert run.returncode == 143 and err.strip().endswith("terminated")
    assert "stopped; the same command again resumes it" in err
    deadline = time.monotonic() + 10
    while any(_running(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(_running(pid) for pid in workers)


def _running(pid: int) -> bool:
    """Whether process ``pid`` exists and has not exited (a zombie waiting to be reaped has)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False
