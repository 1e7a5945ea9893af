"""Shaft speed refinement and estimation from the shaft-harmonic series."""

import numpy as np
import pytest
from _synthetic import impulse_records

from ballpass.diagnose.shaft_speed import (
    MIN_SHAFT_LINES,
    SHAFT_HARMONICS,
    SHAFT_LINE_DB,
    estimate_shaft_hz,
    estimate_shaft_speed,
    refine_shaft_hz,
    shaft_line_prominence_db,
)
from ballpass.diagnose.speed_source import SPEED_CONFIRM_OFFSET, baseline_speed_warning, resolve_speed
from ballpass.errors import InputError
from ballpass.simulate.catalogue import bearing_by_name
from ballpass.simulate.kinematics import fault_orders

FS = 9000.0
GEOMETRY = bearing_by_name("6205")


def _record(shaft_hz, levels=(1.0, 0.5, 0.3, 0.2), seed=0, duration_s=2.0):
    return impulse_records("outer", GEOMETRY, shaft_hz, shaft_lines=levels, snr_db=-3.0, seed=seed,
                           duration_s=duration_s)[0]


@pytest.mark.parametrize("true_hz", [24.3, 29.4, 47.0])
def test_refine_finds_the_shaft_within_five_percent(true_hz):
    nominal = true_hz * 1.04                                  # nameplate 4 % off
    found = refine_shaft_hz(_record(true_hz), FS, nominal)
    assert isinstance(found, float)
    assert found == pytest.approx(true_hz, abs=0.5 / 2.0 / 5)  # half a bin over 5 harmonics


def test_refine_is_vectorised_over_records_and_nominals():
    x = np.stack([_record(25.0, seed=1), _record(31.0, seed=2)])
    found = refine_shaft_hz(x, FS, [25.5, 30.0])
    np.testing.assert_allclose(found, [25.0, 31.0], atol=0.1)


@pytest.mark.parametrize("true_hz", [12.7, 29.4, 58.0])
def test_estimate_finds_the_shaft_when_its_harmonics_stand_out(true_hz):
    assert estimate_shaft_hz(_record(true_hz, seed=3), FS) == pytest.approx(true_hz, rel=0.01)


def test_estimate_prefers_the_fundamental_over_its_subharmonic_and_double():
    # strong even harmonics (misalignment): 2x is not mistaken for the shaft as long as 1x shows
    x = _record(20.0, levels=(0.5, 1.5, 0.3, 0.8, 0.2), seed=4)
    assert estimate_shaft_hz(x, FS) == pytest.approx(20.0, rel=0.01)


def test_estimate_prefers_the_shaft_over_a_slightly_stronger_series_above_it():
    # a structural or electrical series at 2.59x the shaft, 1-2 dB stronger than the shaft's own
    shaft_hz = 29.1
    x = _record(shaft_hz, levels=(1.0, 1.0, 1.0, 1.0, 1.0), seed=5)
    t = np.arange(len(x)) / FS
    x = x + sum(np.sin(2 * np.pi * 2.59 * k * shaft_hz * t) for k in range(1, 6)) * 2.0
    assert estimate_shaft_hz(x, FS) == pytest.approx(shaft_hz, rel=0.01)


def test_shaft_line_prominence_tells_a_shaft_from_noise():
    shaft_hz = 29.4
    x = _record(shaft_hz, seed=6)
    lines = shaft_line_prominence_db(x, FS, shaft_hz)
    assert lines.shape == (SHAFT_HARMONICS,)
    assert (lines[:4] >= SHAFT_LINE_DB).all()           # the four levels given
    noise = np.random.default_rng(0).standard_normal((20, len(x)))
    found = estimate_shaft_hz(noise, FS)
    seen = (shaft_line_prominence_db(noise, FS, found) >= SHAFT_LINE_DB).sum(axis=1)
    assert (seen < MIN_SHAFT_LINES).all()               # pure noise never passes for a shaft


def test_bad_search_ranges_are_refused():
    x = _record(30.0)
    with pytest.raises(InputError, match="0 < min < max"):
        estimate_shaft_hz(x, FS, 50.0, 10.0)
    with pytest.raises(InputError, match="cannot resolve"):
        estimate_shaft_hz(x[:900], FS, 5.0)
    with pytest.raises(InputError, match="positive"):
        refine_shaft_hz(x, FS, -3.0)
    with pytest.raises(InputError, match=r"needs a sampling rate above 1000 Hz .* give the speed with --rpm"):
        estimate_shaft_hz(x, 900.0)
    with pytest.raises(InputError, match="reach 630 Hz, above the Nyquist frequency 450 Hz: record at"):
        refine_shaft_hz(x, 900.0, 120.0)


def test_a_baseline_too_slowly_sampled_to_read_its_speed_gets_no_speed_warning():
    """The check that a baseline ran at the recording's speed only warns: at a rate too low to
    search its speed it is skipped, not an error."""
    assert baseline_speed_warning(_record(30.0)[:2000], 1000.0, 5.0, GEOMETRY) is None


def _ball_pass_comb(x, shaft_hz, level=3.0):
    """``x`` plus a strong comb at the 6205's BPFO, 2 % under kinematics (the varying-compliance
    vibration of a sound bearing, or an outer fault's lines in the raw spectrum)."""
    bpfo_hz = fault_orders(GEOMETRY).bpfo * shaft_hz * 0.98
    t = np.arange(len(x)) / FS
    return x + level * sum(np.sin(2 * np.pi * k * bpfo_hz * t + k) for k in range(1, 11)), bpfo_hz


def test_a_ball_pass_comb_is_not_taken_for_the_shaft_when_the_shaft_shows():
    shaft_hz = 14.2
    x, bpfo_hz = _ball_pass_comb(_record(shaft_hz, levels=(1.0, 0.8, 0.6, 0.5, 0.4), seed=7), shaft_hz)
    assert estimate_shaft_hz(x, FS) == pytest.approx(bpfo_hz, rel=0.01)     # the trap
    orders = fault_orders(GEOMETRY)
    found = estimate_shaft_speed(x, FS, (orders.bpfo, orders.bpfi, orders.two_bsf))
    assert found.shaft_hz == pytest.approx(shaft_hz, rel=0.01)
    assert found.behind_comb_order == orders.bpfo
    assert (found.lines_db >= SHAFT_LINE_DB).sum() >= MIN_SHAFT_LINES
    assert estimate_shaft_speed(x, FS).shaft_hz == pytest.approx(bpfo_hz, rel=0.01)   # no bearing given


def test_a_shaft_comb_stays_where_it_is_when_no_shaft_stands_behind_it():
    shaft_hz = 29.4
    x = _record(shaft_hz, seed=3)
    orders = fault_orders(GEOMETRY)
    found = estimate_shaft_speed(x, FS, (orders.bpfo, orders.bpfi, orders.two_bsf))
    assert found.shaft_hz == pytest.approx(shaft_hz, rel=0.01)
    assert found.behind_comb_order is None
    # a ball-pass comb alone (no shaft lines) is still read as the shaft: nothing shows it is not
    comb_only, bpfo_hz = _ball_pass_comb(np.random.default_rng(8).standard_normal(len(x)), 14.2)
    assert estimate_shaft_speed(comb_only, FS, (orders.bpfo,)).shaft_hz == pytest.approx(bpfo_hz, rel=0.01)


def test_rpm_auto_reports_a_shaft_found_behind_the_bearing_comb():
    shaft_hz = 14.2
    x, _ = _ball_pass_comb(_record(shaft_hz, levels=(1.0, 0.8, 0.6, 0.5, 0.4), seed=7), shaft_hz)
    speed = resolve_speed(x, FS, "auto", geometry=GEOMETRY)
    assert speed.shaft_hz == pytest.approx(shaft_hz, rel=0.01)
    assert speed.doubt is None
    assert f"{fault_orders(GEOMETRY).bpfo:.2f} orders, the bearing's own" in speed.source


def test_rpm_auto_doubts_a_comb_a_slower_shaft_could_own():
    """A ball-pass comb over a slower shaft that shows its 1x and two more lines (too few to
    take it): either could be the shaft, and the estimate says so instead of trusting the
    comb."""
    shaft_hz = 14.2
    x, bpfo_hz = _ball_pass_comb(_record(shaft_hz, levels=(1.0, 0.0, 0.6, 0.0, 0.4), seed=7), shaft_hz)
    orders = fault_orders(GEOMETRY)
    found = estimate_shaft_speed(x, FS, (orders.bpfo, orders.bpfi, orders.two_bsf))
    assert found.shaft_hz == pytest.approx(bpfo_hz, rel=0.01) and found.behind_comb_order is None
    assert found.rival_hz == pytest.approx(shaft_hz, rel=0.01)
    assert found.rival_comb == f"the bearing's own comb ({orders.bpfo:.2f} orders)"
    speed = resolve_speed(x, FS, "auto", geometry=GEOMETRY)
    assert speed.doubt is not None and "ambiguous" in speed.doubt
    assert f"{bpfo_hz * 60:.0f} rpm" in speed.doubt and f"{found.rival_hz * 60:.0f} rpm" in speed.doubt
    # its 1x alone and one more line do not make a rival
    x, _ = _ball_pass_comb(_record(shaft_hz, levels=(1.0, 0.0, 0.6), seed=7), shaft_hz)
    found = estimate_shaft_speed(x, FS, (orders.bpfo, orders.bpfi, orders.two_bsf))
    assert found.rival_hz is None


def test_a_comb_whose_half_shows_odd_harmonics_is_ambiguous():
    """A strong 2x over a 1x lost in the noise (misalignment) makes the comb at 2x score higher
    than the shaft's own; a shaft knocking every second turn fills the same multiples of half
    its speed. The odd harmonics of half the comb (3x, 5x here) show that it may be a 2x: the
    estimate is doubted, naming both speeds."""
    shaft_hz = 21.3
    x = _record(shaft_hz, levels=(0.0, 3.0, 0.2, 2.0, 0.2, 1.5, 0.0, 1.0, 0.0, 1.0), seed=9)   # 3x, 5x weak
    assert shaft_line_prominence_db(x, FS, shaft_hz)[0] < SHAFT_LINE_DB      # no 1x line
    found = estimate_shaft_speed(x, FS)
    assert found.shaft_hz == pytest.approx(2 * shaft_hz, rel=0.01)            # the comb at 2x
    assert found.rival_hz == pytest.approx(shaft_hz, rel=0.005) and "2x" in found.rival_comb
    speed = resolve_speed(x, FS, "auto", geometry=GEOMETRY)
    assert speed.doubt is not None and "ambiguous" in speed.doubt
    assert f"{found.rival_hz * 60:.0f} rpm" in speed.doubt
    # without odd harmonics the comb at 2x stands: nothing shows a slower shaft
    even_only = _record(shaft_hz, levels=(0.0, 3.0, 0.0, 2.0, 0.0, 1.5, 0.0, 1.0, 0.0, 1.0), seed=9)
    assert estimate_shaft_speed(even_only, FS).rival_hz is None


def _with_hum(x, line_hz=50.0, level=0.5, harmonics=6):
    t = np.arange(x.size) / FS
    hum = sum(np.sin(2 * np.pi * k * line_hz * t + k) / k for k in range(1, harmonics + 1))
    return x + level * np.std(x) * hum


def test_a_comb_on_the_line_frequency_is_never_taken_for_the_shaft():
    """Mains hum over a shaft whose lines are lost in the noise: `--rpm auto` reads the 50 Hz comb
    and doubts it as lying on the line frequency; a speed given 3 % from 50 Hz is not moved onto it,
    while the same comb off the mains grid (47 Hz) would have moved it."""
    x = _with_hum(_record(29.4, levels=(0.0,), seed=4))
    speed = resolve_speed(x, FS, "auto", geometry=GEOMETRY)
    assert speed.shaft_hz == pytest.approx(50.0, rel=0.002)
    assert speed.doubt is not None and "lies on the 50 Hz line frequency" in speed.doubt
    given = resolve_speed(x, FS, 48.5 * 60, geometry=GEOMETRY)
    assert (given.shaft_hz, given.source, given.doubt) == (48.5, "given", None)
    elsewhere = resolve_speed(_with_hum(_record(29.4, levels=(0.0,), seed=4), line_hz=47.0), FS, 48.5 * 60,
                              geometry=GEOMETRY)
    assert elsewhere.shaft_hz == pytest.approx(47.0, rel=0.002) and "read from its shaft harmonics" in (
        elsewhere.source)


def _tones(freqs_hz, duration_s=4.0, seed=5):
    t = np.arange(round(duration_s * FS)) / FS
    noise = np.random.default_rng(seed).standard_normal(t.size)
    return noise + sum(0.3 * np.sin(2 * np.pi * f * t + i) for i, f in enumerate(freqs_hz))


def test_a_comb_elsewhere_doubts_a_given_speed_only_when_its_own_lines_do_not_show():
    """A clear comb 9 % above the given 15 Hz doubts it; not when the given speed's own 1x and two
    more harmonics stand out, nor when the comb elsewhere lacks its fundamental (a series of
    intermodulation lines, not a shaft)."""
    far = [16.35 * k for k in range(1, 6)]
    doubted = resolve_speed(_tones(far), FS, 900.0, geometry=GEOMETRY)
    assert doubted.shaft_hz == 15.0 and "sit at 981 rpm, +9.0% from the 900 rpm given" in doubted.doubt
    own = resolve_speed(_tones([*far, 15.0, 30.0, 60.0]), FS, 900.0, geometry=GEOMETRY)
    assert (own.shaft_hz, own.doubt) == (15.0, None)
    no_fundamental = resolve_speed(_tones(far[1:]), FS, 900.0, geometry=GEOMETRY)
    assert (no_fundamental.shaft_hz, no_fundamental.doubt) == (15.0, None)


def test_a_given_speed_within_two_steps_of_the_combs_resolution_is_kept_as_given():
    """A 1 s record resolves its shaft comb to ``fs / N / SHAFT_HARMONICS``: a clear comb within
    two such steps of the given speed (here about 1.5 steps, 1 % off, beyond the 0.5 % of
    SPEED_CONFIRM_OFFSET) confirms it; the given speed is used exactly, not moved onto the comb."""
    fs, true_hz = 12000.0, 29.95
    t = np.arange(round(1.0 * fs)) / fs
    x = np.random.default_rng(6).standard_normal(t.size) + sum(
        0.3 * np.sin(2 * np.pi * k * true_hz * t + k) for k in range(1, SHAFT_HARMONICS + 1))
    step_hz = fs / t.size / SHAFT_HARMONICS
    given_hz = true_hz + 1.5 * step_hz
    assert given_hz / true_hz - 1 > SPEED_CONFIRM_OFFSET
    assert estimate_shaft_hz(x, fs) == pytest.approx(true_hz, abs=step_hz / 2)  # the comb is clear
    speed = resolve_speed(x, fs, given_hz * 60, geometry=GEOMETRY)
    assert (speed.shaft_hz, speed.source, speed.doubt, speed.given_hz) == (
        given_hz, "given", None, None)


def test_a_60_hz_nameplate_speed_on_a_50_hz_supply_is_doubted():
    """The motor runs at 25 Hz, 1/6 under the 1800 rpm its nameplate gives."""
    doubted = resolve_speed(_tones([25.0 * k for k in range(1, 6)]), FS, 1800.0, geometry=GEOMETRY)
    assert doubted.shaft_hz == 30.0 and "sit at 1500 rpm, -16.7% from the 1800 rpm given" in doubted.doubt


def test_a_healthy_call_at_a_speed_read_off_an_outer_faults_comb_is_uncertain(tmp_path):
    """An outer-race fault's raw-spectrum comb (3.58 orders of 1500 rpm) read as a 5300 rpm shaft:
    the envelope repeats at that rate, so "healthy" there is not trusted; at 1500 rpm it is outer."""
    from ballpass.cli import main
    from ballpass.diagnose.file_diagnosis import diagnose_file
    from ballpass.diagnose.model_store import load_default_model

    out = tmp_path / "outer.csv"
    assert main(["simulate", "--bearing", "6205", "--rpm", "1500", "--fault", "outer", "--size", "0.5",
                 "--realistic", "--model", "impulse", "--fs", "12000", "--duration", "10", "--seed", "13",
                 "--out", str(out)]) == 0
    auto = diagnose_file(out, load_default_model(), geometry=GEOMETRY, rpm="auto")
    assert auto.shaft_hz * 60 > 5000          # the comb misread (the case this guards)
    assert auto.verdict == "uncertain" and any("envelope repeats" in r for r in auto.reasons)
    assert diagnose_file(out, load_default_model(), geometry=GEOMETRY, rpm=1500.0).verdict == "outer"
