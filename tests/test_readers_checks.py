"""check_signal: unusable signals refused with the fix, doubtful ones warned about, clean ones silent."""

from __future__ import annotations

import numpy as np
import pytest

from ballpass.diagnose.signal_checks import check_signal
from ballpass.errors import InputError

FS = 12000.0


def impacts(n: int, seed: int) -> np.ndarray:
    """Bearing-like signal: decaying 3 kHz bursts at 107 Hz plus noise (peaks are single samples)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    phase = (t * 107.0) % 1.0 / 107.0
    return np.exp(-phase * 800.0) * np.sin(2 * np.pi * 3000.0 * t) + 0.3 * rng.standard_normal(n)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("n", [2000, 120_000])
def test_clean_signals_give_no_warning(seed, n):
    rng = np.random.default_rng(seed)
    assert check_signal(rng.standard_normal(n), FS) == []
    assert check_signal(impacts(n, seed), FS, min_duration_s=n / FS) == []
    # 16-bit quantised, unclipped: the tails thin out towards the extremes
    assert check_signal(np.round(rng.standard_normal(n) * 3000.0), FS) == []


@pytest.mark.parametrize("fs", [None, 0, -1.0, float("nan"), float("inf"), "12000"])
def test_missing_or_absurd_fs_is_refused(fs):
    with pytest.raises(InputError, match="--fs"):
        check_signal(np.random.default_rng(0).standard_normal(100), fs)


def test_constant_signal_is_refused():
    with pytest.raises(InputError, match=r"constant .*2\.5"):
        check_signal(np.full(5000, 2.5), FS)


@pytest.mark.parametrize(("ramp", "said"), [
    (np.arange(5000) / FS, "rises at every sample, like a time or index column"),
    (-np.arange(5000.0), "falls at every sample"),
    (np.floor(np.arange(5000) / 7), "never falls, like a step or a ramp"),      # a staircase
    (np.repeat([0.0, 1.0], 2500), "never falls, like a step or a ramp")])      # not a time column
def test_a_time_or_index_column_is_refused(ramp, said):
    """A ramp (rising or falling, or a staircase of repeated values) is no vibration."""
    with pytest.raises(InputError, match=f"{said}.*--column"):
        check_signal(ramp, FS)
    noisy = ramp + 1e-3 * np.ptp(ramp) * np.random.default_rng(0).standard_normal(ramp.size)
    assert check_signal(noisy, FS) == []           # a drift under a vibration is analysed


def test_too_short_says_how_long_is_needed():
    x = np.random.default_rng(0).standard_normal(6000)       # 0.5 s
    with pytest.raises(InputError, match=r"needs at least 12000 \(1 s\)"):
        check_signal(x, FS, min_duration_s=1.0)
    assert check_signal(x, FS, min_duration_s=0.5) == []
    with pytest.raises(InputError, match="too short"):
        check_signal(x[:1], FS)


def test_not_one_finite_channel_is_refused():
    with pytest.raises(InputError, match="1-D"):
        check_signal(np.zeros((2, 100)), FS)
    with pytest.raises(InputError, match="non-finite"):
        check_signal(np.array([0.0, np.nan, 1.0]), FS)


@pytest.mark.parametrize("level", [1.0, 2.0, 3.0])
def test_clipping_is_warned(level):
    x = np.random.default_rng(1).standard_normal(50_000)
    clipped = np.clip(x, -level, level)
    warnings = check_signal(clipped, FS)
    assert any("clipped" in w and "top" in w and "bottom" in w for w in warnings)
    one_sided = check_signal(np.minimum(x, level), FS)
    assert any("clipped" in w and "top" in w and "bottom" not in w for w in one_sided)
    # the same with 12-bit quantisation: the pile-up on the extreme still stands out
    quantised = np.round(np.clip(x * 200, -200 * level, 200 * level))
    assert any("clipped" in w for w in check_signal(quantised, FS))


def test_coarse_quantisation_is_warned_without_clipping():
    x = np.round(np.random.default_rng(2).standard_normal(50_000) * 4)       # ~40 levels, tails thin out
    warnings = check_signal(x, FS)
    assert any("distinct values" in w for w in warnings)
    assert not any("clipped" in w for w in warnings)



def test_stretches_held_at_one_value_are_warned_of_in_a_finely_quantised_signal():
    """20 ms of zeros and 10 ms of a held sample in a 16-bit recording are dropouts, named with
    their share and the longest; 4 ms is not (shorter than HELD_MIN_S); in a signal whose noise
    spans a few codes a quiet stretch on one code is no dropout."""
    x = np.round(impacts(120_000, 5) * 3000.0)
    assert check_signal(x, FS) == []
    held = x.copy()
    held[6000:6240] = 0.0
    held[50_000:50_120] = held[49_999]
    warning = next(w for w in check_signal(held, FS) if "constant value" in w)
    assert "2 stretch(es)" in warning and "0.30% of it" in warning and "longest 20 ms, at 0.50 s" in warning
    short = x.copy()
    short[6000:6048] = 0.0
    assert check_signal(short, FS) == []
    coarse = np.round(impacts(120_000, 5) * 2.0)
    coarse[6000:6240] = 0.0
    assert not any("constant value" in w for w in check_signal(coarse, FS))

def test_dc_offset_is_warned_only_when_large():
    x = np.random.default_rng(3).standard_normal(10_000)
    assert any("DC offset" in w for w in check_signal(x + 50.0, FS))
    assert check_signal(x + 1.0, FS) == []
