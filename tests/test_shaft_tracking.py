"""Order tracking without a tacho: the shaft angle from the phase of one of its harmonics."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import periodogram

from ballpass.diagnose.shaft_tracking import track_shaft_harmonic
from ballpass.diagnose.speed_source import Speed, follow_speed_changes

FS = 3000.0
SHAFT_HZ = 25.0
FAULT_ORDER = 18.3
"""An outer-race line's fifth harmonic, in shaft orders: what a wandering speed smears first."""


def wandering(fluctuation: float, shaft_levels=(1.0, 0.6, 0.5, 0.4, 0.3), duration_s=12.0,
              seed=0, swing_hz=0.3) -> tuple[np.ndarray, np.ndarray]:
    """A record whose shaft comb and fault-order line follow a speed ``SHAFT_HZ (1 + fluctuation
    sin(2 pi swing_hz t))``, in unit white noise, and its speed (Hz) at every sample."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s, 1.0 / FS)
    speed = SHAFT_HZ * (1 + fluctuation * np.sin(2 * np.pi * swing_hz * t))
    angle = 2 * np.pi * np.cumsum(speed) / FS
    x = rng.standard_normal(t.size)
    for order, level in enumerate(shaft_levels, start=1):
        x += level * np.sin(order * angle + rng.uniform(0, 2 * np.pi))
    x += 0.3 * np.sin(FAULT_ORDER * angle)
    return x, speed


def line_peak_db(x: np.ndarray, shaft_hz: float, order: float) -> float:
    """Peak of the periodogram within 1 % of ``order`` x ``shaft_hz`` over its median, dB."""
    f, p = periodogram(x, FS, window="hann")
    near = np.abs(f - order * shaft_hz) < 0.01 * order * shaft_hz
    return float(10 * np.log10(p[near].max() / np.median(p)))


@pytest.mark.parametrize("fluctuation", [0.01, 0.04])
def test_a_wandering_speed_is_tracked_and_its_fault_line_sharpened(fluctuation):
    x, speed = wandering(fluctuation)
    result = track_shaft_harmonic(x, FS, SHAFT_HZ * 1.02)      # a nameplate speed 2 % off
    assert result is not None
    low, high = result.tracked.speed_range_hz
    assert low == pytest.approx(speed.min(), rel=0.003)
    assert high == pytest.approx(speed.max(), rel=0.003)
    assert result.tracked.shaft_hz == pytest.approx(speed.mean(), rel=0.001)
    assert result.comb_gain_db >= 3.0
    before = line_peak_db(x, SHAFT_HZ, FAULT_ORDER)
    after = line_peak_db(result.tracked.signal, result.tracked.shaft_hz, FAULT_ORDER)
    assert after > before + 6.0, (before, after)


def test_a_machine_showing_only_1x_and_2x_is_tracked_on_one_and_vouched_for_by_the_other():
    """Unbalance and misalignment give 1x and 2x; the higher harmonics need not show at all."""
    x, speed = wandering(0.03, shaft_levels=(1.0, 0.6))
    result = track_shaft_harmonic(x, FS, SHAFT_HZ)
    assert result is not None and result.clear_lines == 2
    assert result.tracked.shaft_hz == pytest.approx(speed.mean(), rel=0.001)
    before = line_peak_db(x, SHAFT_HZ, FAULT_ORDER)
    after = line_peak_db(result.tracked.signal, result.tracked.shaft_hz, FAULT_ORDER)
    assert after > before + 6.0, (before, after)


@pytest.mark.parametrize("levels", [(1.0, 0.6, 0.5, 0.4, 0.3), (1.0, 0.15)])
def test_a_steady_speed_is_left_as_it_is(levels):
    x, _ = wandering(0.0, shaft_levels=levels)
    assert track_shaft_harmonic(x, FS, SHAFT_HZ) is None


@pytest.mark.parametrize("levels", [(0.3, 0.0, 0.1), (0.2, 0.1)])
def test_one_weak_line_of_a_short_steady_record_does_not_vouch_by_chance(levels):
    """In a record of 30 turns a weak line's prominence wanders by several dB from one reading to
    the next. Judged on the harmonics that show alone, following the noise phase of a harmonic
    the machine does not show was kept for 3 of these 80 records; judged on all four others,
    for none."""
    tracked = [track_shaft_harmonic(wandering(0.0, shaft_levels=levels, duration_s=1.2, seed=seed)[0],
                                    FS, SHAFT_HZ) for seed in range(40)]
    assert all(t is None for t in tracked)


def test_a_lone_shaft_line_cannot_vouch_for_its_own_tracking():
    """With only 1x standing out, no other harmonic can show that its phase is the shaft's."""
    x, _ = wandering(0.04, shaft_levels=(1.0,))
    assert track_shaft_harmonic(x, FS, SHAFT_HZ) is None


def test_noise_alone_is_not_tracked():
    x = np.random.default_rng(3).standard_normal(round(12 * FS))
    assert track_shaft_harmonic(x, FS, SHAFT_HZ) is None


def test_a_shaft_comb_beyond_the_rate_or_a_record_of_few_turns_is_not_tracked():
    x, _ = wandering(0.04)
    assert track_shaft_harmonic(x, FS, FS / 10) is None
    assert track_shaft_harmonic(x[: round(2 * FS)], FS, 0.3) is None     # 18 rpm: under a turn


@pytest.mark.parametrize("given_hz", [44.0, 46.5, 48.5])
def test_a_steady_mains_comb_beside_the_shaft_speed_is_not_tracked(given_hz):
    """Mains harmonics (50 Hz and multiples) within the band searched near a weakly showing shaft:
    following them sharpens nothing that was not sharp already."""
    t = np.arange(0.0, 8.0, 1.0 / FS)
    x = np.random.default_rng(4).standard_normal(t.size)
    x += sum(0.5 * np.sin(2 * np.pi * 50.0 * k * t + k) for k in range(1, 6))
    x += 0.05 * np.sin(2 * np.pi * given_hz * t)
    assert track_shaft_harmonic(x, FS, given_hz) is None


def test_a_doubted_speed_is_trusted_once_tracked_to_a_clear_comb_and_kept_doubted_otherwise():
    doubted = Speed(SHAFT_HZ * 0.97, "estimated from the signal", doubt="too few shaft lines")
    x, speed = wandering(0.04)
    signal, tracked, note = follow_speed_changes(x, FS, doubted)
    assert tracked.doubt is None and "order-tracked" in tracked.source and "1x shaft line" in note
    assert tracked.shaft_hz == pytest.approx(speed.mean(), rel=0.001) and signal.size < x.size
    two_lines, _ = wandering(0.04, shaft_levels=(1.0, 0.6))
    signal, still, note = follow_speed_changes(two_lines, FS, doubted)
    assert "order-tracked" in still.source and still.doubt == doubted.doubt     # 2 of 5 lines
    steady, _ = wandering(0.0)
    signal, kept, note = follow_speed_changes(steady, FS, doubted)
    assert signal is steady and kept == doubted and note is None
