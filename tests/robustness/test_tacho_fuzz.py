"""Property tests of order tracking: any finite tacho channel gives pulse times and a tracked
signal, or one InputError; never another exception, never a non-finite sample."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from ballpass.diagnose.order_tracking import angular_resample, pulse_times
from ballpass.errors import InputError

FS = 2000.0

tachos = st.one_of(
    hnp.arrays(np.float64, st.integers(2, 3000), elements=st.floats(-1e6, 1e6, allow_nan=False)),
    # pulse trains with random spacing, levels and noise: the realistic case
    st.tuples(st.integers(5, 200), st.floats(0.01, 1.0), st.floats(-1e3, 1e3), st.floats(1e-3, 1e3),
              st.integers(0, 2**32 - 1)).map(lambda t: _pulse_train(*t)),
)


def _pulse_train(n_pulses, duty, offset, height, seed):
    rng = np.random.default_rng(seed)
    period = rng.integers(4, 40, n_pulses)
    train = np.concatenate([np.r_[np.ones(max(1, round(duty * p))), np.zeros(p)] for p in period])
    return offset + height * (train + 0.05 * rng.standard_normal(train.size))


@settings(max_examples=150, deadline=None)
@given(tacho=tachos, pulses_per_rev=st.integers(1, 8))
def test_any_tacho_gives_a_tracked_signal_or_one_input_error(tacho, pulses_per_rev):
    signal = np.sin(np.arange(tacho.size) / 3.0)
    try:
        times = pulse_times(tacho, FS)
        assert np.all(np.diff(times) > 0) and np.all((times >= 0) & (times <= tacho.size / FS))
        tracked = angular_resample(signal, FS, times, pulses_per_rev)
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    assert np.all(np.isfinite(tracked.signal)) and tracked.shaft_hz > 0
    low, high = tracked.speed_range_hz
    per_pulse = 1.0 / (np.diff(times) * pulses_per_rev)       # the mean lies within these
    assert 0 < low <= high
    assert per_pulse.min() * (1 - 1e-9) <= tracked.shaft_hz <= per_pulse.max() * (1 + 1e-9)
