"""Order tracking: tacho pulse times, angular resampling, and `diagnose --tacho` end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.io
from scipy.signal import periodogram

from ballpass.cli import diagnose_main
from ballpass.diagnose.order_tracking import SPEED_MARKS_PER_REV, angular_resample, pulse_times, speed_marks
from ballpass.errors import InputError
from ballpass.simulate.catalogue import bearing_by_name
from ballpass.simulate.kinematics import fault_orders

FS = 12000.0


def ramp_revolutions(duration_s: float, start_hz: float, end_hz: float, fs_hz: float = FS) -> np.ndarray:
    """Shaft revolutions at every sample of a linear speed ramp."""
    t = np.arange(0.0, duration_s, 1.0 / fs_hz)
    return start_hz * t + 0.5 * (end_hz - start_hz) / duration_s * t**2


def tacho_of(revolutions: np.ndarray, pulses_per_rev: int = 1, high=5.0, low=0.0) -> np.ndarray:
    """A pulse train: ``high`` for the first tenth of each pulse period, else ``low``."""
    return np.where(np.mod(revolutions * pulses_per_rev, 1.0) < 0.1, high, low)


def edge_times(duration_s, start_hz, end_hz, pulses_per_rev):
    """Exact times of the pulses' rising edges (revolutions k / ppr) on the ramp."""
    slope = (end_hz - start_hz) / duration_s
    k = np.arange(1, int((start_hz + 0.5 * slope * duration_s) * duration_s * pulses_per_rev))
    revs = k / pulses_per_rev
    return (-start_hz + np.sqrt(start_hz**2 + 2 * slope * revs)) / slope


@pytest.mark.parametrize(("pulses_per_rev", "gain", "offset"), [(1, 1.0, 0.0), (4, 2e3, -7.0)])
def test_pulse_times_are_the_rising_edges_whatever_the_level(pulses_per_rev, gain, offset):
    rng = np.random.default_rng(1)
    revs = ramp_revolutions(3.0, 10.0, 30.0)
    tacho = gain * (tacho_of(revs, pulses_per_rev) + 0.05 * rng.standard_normal(revs.size)) + offset
    found = pulse_times(tacho, FS)
    exact = edge_times(3.0, 10.0, 30.0, pulses_per_rev)
    assert found.size == exact.size
    np.testing.assert_allclose(found, exact, atol=1.0 / FS)


def test_angular_resampling_turns_a_swept_order_into_one_line():
    revs = ramp_revolutions(4.0, 10.0, 30.0)
    vibration = np.sin(2 * np.pi * 7.3 * revs)                # order 7.3 of a shaft sweeping 10-30 Hz
    tracked = angular_resample(vibration, FS, pulse_times(tacho_of(revs), FS), 1)
    assert tracked.shaft_hz == pytest.approx(20.0, rel=0.02)
    per_revolution = 1.0 / np.diff(edge_times(4.0, 10.0, 30.0, 1))   # mean speed over each turn
    assert tracked.speed_range_hz == pytest.approx((per_revolution.min(), per_revolution.max()), rel=1e-3)
    f, power = periodogram(tracked.signal, FS, window="hann")
    line = 7.3 * tracked.shaft_hz
    near = np.abs(f - line) <= 1.0
    assert abs(f[np.argmax(power)] - line) <= 0.5
    assert power[near].sum() > 0.95 * power.sum()             # the sweep is gone: one sharp line
    f_raw, power_raw = periodogram(vibration, FS, window="hann")
    assert power_raw[np.abs(f_raw - line) <= 1.0].sum() < 0.2 * power_raw.sum()
    fixed = angular_resample(vibration, FS, pulse_times(tacho_of(revs), FS), 1, shaft_hz=25.0)
    assert fixed.shaft_hz == 25.0
    assert fixed.signal.size == pytest.approx(tracked.signal.size * tracked.shaft_hz / 25.0, rel=1e-3)


def test_tacho_problems_are_refused():
    revs = ramp_revolutions(2.0, 20.0, 20.0)
    with pytest.raises(InputError, match="flat"):
        pulse_times(np.ones(1000), FS)
    with pytest.raises(InputError, match="2 pulse"):
        angular_resample(np.zeros(revs.size), FS, np.array([0.1, 0.2]), 1)
    pulses = pulse_times(tacho_of(revs), FS)
    with pytest.raises(InputError, match="missed or doubled"):
        angular_resample(np.zeros(revs.size), FS, np.delete(pulses, 10), 1)
    with pytest.raises(InputError, match="positive integer"):
        angular_resample(np.zeros(revs.size), FS, pulses, 0)


@pytest.fixture(scope="module")
def ramp_csv(tmp_path_factory):
    """An outer-race fault on a 6205 during a 20 -> 30 Hz run-up: time, accel and tacho columns."""
    rng = np.random.default_rng(0)
    revs = ramp_revolutions(6.0, 20.0, 30.0)
    t = np.arange(revs.size) / FS
    impacts = np.interp(np.arange(1, int(revs[-1] * fault_orders(bearing_by_name("6205")).bpfo))
                        / fault_orders(bearing_by_name("6205")).bpfo, revs, t)
    x = np.zeros(revs.size)
    x[np.minimum(np.rint(impacts * FS).astype(int), revs.size - 1)] = 1.0
    tau = np.arange(0.0, 0.01, 1 / FS)
    x = np.convolve(x, np.exp(-2 * np.pi * 0.05 * 3000 * tau) * np.sin(2 * np.pi * 3000 * tau))[: revs.size]
    x += 0.2 * x.std() * rng.standard_normal(revs.size)
    path = tmp_path_factory.mktemp("ramp") / "runup.csv"
    np.savetxt(path, np.column_stack([t, x, tacho_of(revs)]), delimiter=",", header="time,accel,tacho",
               comments="")
    return path


@pytest.mark.xdist_group("model")
def test_a_run_up_is_diagnosed_with_its_tacho_and_not_without(ramp_csv, small_model_file, capsys):
    common = [str(ramp_csv), "--bearing", "6205", "--column", "accel", "--model", str(small_model_file),
              "--json"]
    assert diagnose_main([*common, "--tacho", "tacho"]) == 0
    tracked = json.loads(capsys.readouterr().out)
    assert tracked["verdict"] == "outer"
    assert tracked["shaft_hz"] == pytest.approx(25.0, rel=0.02)
    assert "order-tracked" in tracked["shaft_source"]
    assert tracked["speed_range_rpm"] == pytest.approx([1200, 1800], rel=0.01)
    assert diagnose_main([*common, "--rpm", "1500"]) == 0
    smeared = json.loads(capsys.readouterr().out)
    assert smeared["verdict"] != "outer" and smeared["speed_range_rpm"] is None
    outer = {e["family"]: e["prominence_db"] for e in tracked["evidence"]}["outer"]
    assert outer > {e["family"]: e["prominence_db"] for e in smeared["evidence"]}["outer"] + 20


@pytest.fixture(scope="module")
def runup_shaft_csv(ramp_csv, tmp_path_factory):
    """The same run-up with a shaft comb (1x..5x) in the vibration, and no tacho column."""
    table = np.loadtxt(ramp_csv, delimiter=",", skiprows=1)
    revs = ramp_revolutions(6.0, 20.0, 30.0)[: len(table)]
    comb = sum(level * np.sin(2 * np.pi * k * revs + k)
               for k, level in enumerate((0.5, 0.3, 0.2, 0.2, 0.1), start=1))
    path = tmp_path_factory.mktemp("ramp") / "runup_shaft.csv"
    np.savetxt(path, np.column_stack([table[:, 0], table[:, 1] + comb * table[:, 1].std()]),
               delimiter=",", header="time,accel", comments="")
    return path


@pytest.mark.xdist_group("model")
def test_a_run_up_showing_its_shaft_lines_is_order_tracked_without_a_tacho(runup_shaft_csv,
                                                                          small_model_file, capsys):
    """Its 1x line gives the angle."""
    assert diagnose_main([str(runup_shaft_csv), "--bearing", "6205", "--column", "accel", "--rpm",
                          "1500", "--model", str(small_model_file), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["verdict"] == "outer"
    low, high = result["speed_range_rpm"]
    assert low == pytest.approx(1200, rel=0.03) and high == pytest.approx(1800, rel=0.03)   # ends least sure
    assert f"{low:.0f}-{high:.0f} rpm over the record" in result["shaft_source"]
    assert any("shaft angle was read from the phase of the 1x shaft line" in n for n in result["notes"])


@pytest.mark.xdist_group("model")
def test_a_wandering_baseline_is_order_tracked_on_its_shaft_line_too(runup_shaft_csv,
                                                                     small_model_file, capsys):
    """The run-up against itself: both tracked to the same speed, nothing changed."""
    assert diagnose_main([str(runup_shaft_csv), "--bearing", "6205", "--column", "accel", "--rpm",
                          "1500", "--baseline", str(runup_shaft_csv), "--model", str(small_model_file),
                          "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["verdict"] == "uncertain" and result["baseline"]["novelty"] == 0.0
    assert any("the baseline's speed ran" in n for n in result["notes"])


@pytest.mark.xdist_group("model")
def test_a_wandering_baseline_leaves_out_its_dead_stretch_where_the_tracking_moved_it(
        runup_shaft_csv, tmp_path, small_model_file, capsys, monkeypatch):
    """The run-up with a dead stretch against itself: both are tracked alike, so the baseline's
    stretch is left out where the recording's is, found again once tracked (not where it was)."""
    from ballpass.diagnose import diagnosis

    table = np.loadtxt(runup_shaft_csv, delimiter=",", skiprows=1)
    table[round(2.6 * FS):round(2.9 * FS), 1] = 0.0     # tracked to 25 Hz, at 2.3-2.6 s
    path = tmp_path / "runup_dead.csv"
    np.savetxt(path, table, delimiter=",", header="time,accel", comments="")
    left_out = []
    clear_windows = diagnosis._clear_windows
    monkeypatch.setattr(diagnosis, "_clear_windows", lambda w, n, spoiled: (
        left_out.append(spoiled.stretches) or clear_windows(w, n, spoiled)))
    assert diagnose_main([str(path), "--bearing", "6205", "--column", "accel", "--rpm", "1500",
                          "--baseline", str(path), "--model", str(small_model_file), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert any("the baseline's speed ran" in n for n in result["notes"])
    recording, baseline = left_out
    (start, end), = recording
    assert 2.3 <= start / FS < end / FS <= 2.6                  # where the tracking moved it
    assert baseline == recording


@pytest.mark.xdist_group("model")
@pytest.mark.parametrize("tacho", ["tacho", "2"])
def test_every_column_leaves_out_the_tacho_named_or_numbered(ramp_csv, small_model_file, capsys, tacho):
    assert diagnose_main([str(ramp_csv), "--bearing", "6205", "--column", "all", "--tacho", tacho,
                          "--model", str(small_model_file), "--json"]) == 0
    results = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(results) == 1 and results[0]["verdict"] == "outer"


def test_tacho_and_rpm_together_are_a_usage_error(ramp_csv, capsys):
    assert diagnose_main([str(ramp_csv), "--bearing", "6205", "--tacho", "tacho", "--rpm", "1500"]) == 2
    assert "not allowed with argument --tacho" in capsys.readouterr().err


@pytest.mark.xdist_group("model")
def test_a_baseline_is_order_tracked_to_the_recordings_speed(ramp_csv, small_model_file, capsys):
    """The run-up against itself as baseline: nothing changed, so the fault call is uncertain."""
    assert diagnose_main([str(ramp_csv), "--bearing", "6205", "--column", "accel", "--tacho", "tacho",
                          "--baseline", str(ramp_csv), "--model", str(small_model_file), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["verdict"] == "uncertain" and result["baseline"]["novelty"] == 0.0


def test_a_missing_tacho_column_names_the_file(ramp_csv, capsys):
    assert diagnose_main([str(ramp_csv), "--bearing", "6205", "--column", "accel", "--tacho", "rpm"]) == 2
    err = capsys.readouterr().err
    assert str(ramp_csv) in err and "no column 'rpm'" in err and "Traceback" not in err


def test_a_baseline_without_the_speed_channel_says_so(ramp_csv, tmp_path, capsys):
    """The baseline is order-tracked with the recording's speed channel, which it must hold: the
    message names that channel, not --column."""
    baseline = tmp_path / "good.csv"
    baseline.write_text("accel\n" + "\n".join(map(str, np.random.default_rng(1).standard_normal(24000))))
    argv = [str(ramp_csv), "--bearing", "6205", "--column", "accel", "--tacho", "tacho", "--baseline",
            str(baseline), "--baseline-fs", str(FS)]
    assert diagnose_main(argv) == 2
    err = capsys.readouterr().err
    assert f"its baseline {baseline} holds no tacho channel 'tacho'" in err and "Traceback" not in err


def test_the_speed_channel_is_not_diagnosed_as_the_accelerometer(ramp_csv, capsys):
    assert diagnose_main([str(ramp_csv), "--bearing", "6205", "--column", "tacho", "--tacho", "tacho"]) == 2
    err = capsys.readouterr().err
    assert "the speed channel and --column name the same signal" in err and "Traceback" not in err


def test_speed_marks_integrate_a_speed_channel():
    revs = ramp_revolutions(3.0, 10.0, 30.0)
    t = np.arange(revs.size) / FS
    rpm = 60.0 * (10.0 + (30.0 - 10.0) / 3.0 * t)
    marks = speed_marks(rpm, FS, 100_000.0)
    exact = edge_times(3.0, 10.0, 30.0, SPEED_MARKS_PER_REV)
    np.testing.assert_allclose(marks[: exact.size], exact, atol=0.5 / FS)
    with pytest.raises(InputError, match="falls to 0 rpm"):
        speed_marks(np.r_[rpm[:100], 0.0], FS, 100_000.0)
    # not a speed in rpm (a channel of 1e9 would need 8 GB of marks): refused before they are counted
    with pytest.raises(InputError, match=r"reaches 1e\+09 rpm, above a plausible 100000 rpm"):
        speed_marks(np.r_[rpm[:100], 1e9], FS, 100_000.0)
    # a plausible speed, but faster than the samples follow: as many marks as samples at most
    with pytest.raises(InputError, match="faster than 12000 Hz sampling follows"):
        speed_marks(np.full(int(FS), 60_000.0), FS, 100_000.0)
    # a channel too slow to mark the record names itself, not --tacho
    with pytest.raises(InputError, match=r"turns the shaft 0\.0\d+ times .* check --speed-column"):
        speed_marks(np.full(int(FS), 1.0), FS, 100_000.0)


@pytest.mark.xdist_group("model")
def test_a_run_up_is_diagnosed_with_a_speed_channel(ramp_csv, tmp_path, small_model_file, capsys):
    table = np.loadtxt(ramp_csv, delimiter=",", skiprows=1)
    noise = 0.002 * np.random.default_rng(3).standard_normal(len(table))     # a noisy tach converter
    rpm = 60.0 * (20.0 + 10.0 / 6.0 * table[:, 0]) * (1 + noise)
    path = tmp_path / "with_rpm.csv"
    np.savetxt(path, np.column_stack([table[:, :2], rpm]), delimiter=",", header="time,accel,rpm",
               comments="")
    assert diagnose_main([str(path), "--bearing", "6205", "--column", "accel", "--speed-column", "rpm",
                          "--model", str(small_model_file), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["verdict"] == "outer" and "speed channel 'rpm'" in result["shaft_source"]
    assert result["shaft_hz"] == pytest.approx(25.0, rel=0.02)
    np.savetxt(path, np.column_stack([table[:, :2], np.full(len(table), 25.0)]), delimiter=",",
               header="time,accel,temp", comments="")     # a temperature taken for the speed
    assert diagnose_main([str(path), "--bearing", "6205", "--column", "accel", "--speed-column", "temp",
                          "--model", str(small_model_file)]) == 2
    assert "read from the speed channel 'temp': check that it is the shaft's" in capsys.readouterr().err
    np.savetxt(path, np.column_stack([table[:, 0], np.ones(len(table)), rpm]), delimiter=",",
               header="time,accel,rpm", comments="")        # a dead accelerometer: not the speed's fault
    assert diagnose_main([str(path), "--bearing", "6205", "--column", "accel", "--speed-column", "rpm",
                          "--model", str(small_model_file)]) == 2
    err = capsys.readouterr().err
    assert "constant" in err and "speed channel" not in err


def test_ppr_without_a_tacho_is_refused(ramp_csv, capsys):
    assert diagnose_main([str(ramp_csv), "--bearing", "6205", "--rpm", "1500", "--ppr", "4"]) == 2
    assert "give it with --tacho" in capsys.readouterr().err


@pytest.mark.xdist_group("model")
def test_a_speed_channel_at_a_lower_rate_spans_the_same_time(ramp_csv, tmp_path, small_model_file, capsys):
    """As in Paderborn files: the speed variable sampled 8 times slower than the vibration."""
    table = np.loadtxt(ramp_csv, delimiter=",", skiprows=1)
    slow_t = table[::8, 0]
    scipy.io.savemat(tmp_path / "run.mat", {"accel": table[:, 1],
                                             "rpm": 60.0 * (20.0 + 10.0 / 6.0 * slow_t)})
    assert diagnose_main([str(tmp_path / "run.mat"), "--fs", str(FS), "--bearing", "6205", "--column",
                          "accel", "--speed-column", "rpm", "--model", str(small_model_file),
                          "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["verdict"] == "outer" and result["shaft_hz"] == pytest.approx(25.0, rel=0.02)
    assert any("taken as recorded over the same time" in note for note in result["notes"])
