"""The batch integrators (numba, NumPy) against each other and against scipy's solve_ivp.

With a defect the rotor's response is chaotic: two accurate integrations part ways after some
50-90 ms, so defect cases are compared by ensemble statistics (band power at the fault
harmonics, rms), never sample by sample, except in the first few tens of milliseconds.
"""

from __future__ import annotations

import pickle
import subprocess
import sys

import numpy as np
import pytest
from scipy.signal import resample_poly

from ballpass.errors import InputError
from ballpass.simulate import BearingCase, Defect, _kernel, bearing_by_name, fault_frequencies, simulate
from ballpass.simulate.integrator import resolve_engine

G6305 = bearing_by_name("6305")
SHAFT_HZ = 20.0
LOAD_N = 100.0
FREQ = fault_frequencies(G6305, SHAFT_HZ)
needs_numba = pytest.mark.skipif(not _kernel.NUMBA_AVAILABLE, reason="numba not installed")


def paper_defect(location: str, length_mm: float = 1.0) -> Defect:
    return Defect(location, length_mm * 1e-3, 1e-4, 0.0, depth_model="paper")


def ensemble(defect: Defect, n: int, load_n: float = LOAD_N, **extra) -> list[BearingCase]:
    """``n`` initial cage phases spread over one ball spacing."""
    phases = np.arange(n) * 2 * np.pi / G6305.n_balls / n
    return [BearingCase(G6305, SHAFT_HZ, load_n, defect, initial_phase_rad=p, **extra)
            for p in phases]


def harmonic_band_power(sim, f0_hz: float, n_harmonics: int = 10, half_width_hz: float = 5.0):
    """Power of the Hann-windowed acceleration within ``k f0 +- half_width`` for k = 1..n,
    shape ``(N, n_harmonics)`` (arbitrary but common units)."""
    x = sim.acceleration_m_s2 - sim.acceleration_m_s2.mean(axis=1, keepdims=True)
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.shape[1]), axis=1)) ** 2
    freqs = np.fft.rfftfreq(x.shape[1], 1 / sim.fs_hz)
    return np.stack([spectrum[:, np.abs(freqs - k * f0_hz) <= half_width_hz].sum(axis=1)
                     for k in range(1, n_harmonics + 1)], axis=1)


def relative_waveform_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())


@needs_numba
def test_numba_and_numpy_agree_on_a_healthy_waveform():
    cases = ensemble(Defect(), 2)
    kw = dict(duration_s=0.05, transient_s=0.05)
    fast, slow = simulate(cases, engine="numba", **kw), simulate(cases, engine="numpy", **kw)
    assert relative_waveform_error(fast.displacement_m, slow.displacement_m) < 1e-10
    assert relative_waveform_error(fast.acceleration_m_s2, slow.acceleration_m_s2) < 1e-9
    assert relative_waveform_error(fast.contact_force_n, slow.contact_force_n) < 1e-9


@needs_numba
def test_numba_and_numpy_integrate_the_same_equations_before_chaos_sets_in():
    """From the same start both engines follow each other step by step for the first 30 ms
    (round-off has not grown yet), for every defect type and with slip, jitter and a
    fluctuating speed switched on: the two implementations encode the same physics.
    """
    extras = dict(cage_slip=0.03, slip_jitter=0.02, speed_fluctuation=0.05,
                  speed_fluctuation_hz=7.0, seed=11)
    cases = [
        BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect("outer")),
        BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect("inner"), initial_phase_rad=0.3),
        BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect("ball"), initial_phase_rad=0.1),
        BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect("outer"), **extras),
        BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect("inner"), **extras),
        BearingCase(bearing_by_name("6205"), 30.0, 500.0, paper_defect("ball", 0.5), **extras),
    ]
    kw = dict(duration_s=0.03, transient_s=0.0)
    fast, slow = simulate(cases, engine="numba", **kw), simulate(cases, engine="numpy", **kw)
    for r in range(len(cases)):
        assert relative_waveform_error(fast.displacement_m[r], slow.displacement_m[r]) < 1e-8
        assert relative_waveform_error(fast.contact_force_n[r], slow.contact_force_n[r]) < 1e-6


@needs_numba
@pytest.mark.slow
def test_numba_and_numpy_defect_statistics_agree():
    """Chaotic paper-depth cases: ensemble rms and harmonic band power agree."""
    kw = dict(duration_s=0.2, transient_s=0.1)
    for location, f0 in (("outer", FREQ["bpfo"]), ("inner", FREQ["bpfi"])):
        cases = ensemble(paper_defect(location), 4)
        fast, slow = simulate(cases, engine="numba", **kw), simulate(cases, engine="numpy", **kw)
        rms_fast = np.sqrt(np.mean(fast.acceleration_m_s2**2))
        rms_slow = np.sqrt(np.mean(slow.acceleration_m_s2**2))
        assert rms_fast == pytest.approx(rms_slow, rel=0.05)
        power_fast = harmonic_band_power(fast, f0).sum()
        power_slow = harmonic_band_power(slow, f0).sum()
        assert power_fast == pytest.approx(power_slow, rel=0.10)


@needs_numba
@pytest.mark.slow
def test_batch_matches_solve_ivp_on_a_healthy_bearing():
    """RK4 at the default 27.8 us step against tight LSODA: displacement waveform and
    acceleration rms to 1e-4 relative; a finer RK4 step gets closer still (convergence).
    """
    case = [BearingCase(G6305, SHAFT_HZ, LOAD_N)]
    kw = dict(duration_s=0.1, transient_s=0.2)
    reference = simulate(case, engine="solve_ivp", rtol=1e-10, atol=1e-15, max_step_s=2e-5, **kw)
    batch = simulate(case, engine="numba", **kw)
    finer = simulate(case, engine="numba", **kw, steps_per_sample=16)
    ref_rms = np.sqrt(np.mean(reference.acceleration_m_s2**2))
    error = relative_waveform_error(batch.displacement_m, reference.displacement_m)
    assert error < 1e-4
    assert np.sqrt(np.mean(batch.acceleration_m_s2**2)) == pytest.approx(ref_rms, rel=1e-4)
    assert relative_waveform_error(finer.displacement_m, reference.displacement_m) < error / 3


@needs_numba
@pytest.mark.slow
def test_batch_matches_solve_ivp_band_power_on_defects():
    """Outer and inner 0.5 mm defects (geometric depth): ensemble band power at the first
    ten BPFO / BPFI harmonics within 10 %, in total and for the strongest harmonics.
    """
    kw = dict(duration_s=0.2, transient_s=0.1)
    for location, f0 in (("outer", FREQ["bpfo"]), ("inner", FREQ["bpfi"])):
        cases = ensemble(Defect(location, 0.5e-3, 1e-4), 3)
        reference = harmonic_band_power(simulate(cases, engine="solve_ivp", **kw), f0).mean(axis=0)
        batch = harmonic_band_power(simulate(cases, engine="numba", **kw), f0).mean(axis=0)
        assert batch.sum() == pytest.approx(reference.sum(), rel=0.10)
        strongest = np.argsort(reference)[-3:]
        np.testing.assert_allclose(batch[strongest], reference[strongest], rtol=0.10)


def test_mean_contact_force_carries_the_load():
    """Over a long record the rotor does not accelerate on average, so the mean x contact
    force equals the radial load and the mean acceleration is zero.
    """
    for load in (100.0, 1000.0):
        sim = simulate([BearingCase(G6305, SHAFT_HZ, load, paper_defect("outer", 0.5))],
                       duration_s=1.0)
        assert sim.contact_force_n.mean() == pytest.approx(load, rel=0.01)
        assert abs(sim.acceleration_m_s2.mean()) < 0.01 * sim.acceleration_m_s2.std()


@pytest.mark.parametrize("load_n", [250.0, 2000.0])
def test_a_slow_shaft_sits_where_the_hertz_contacts_carry_the_load(load_n):
    """Turning slowly, the rotor is at static equilibrium at every cage angle: the 2-D position
    where sum_j K (x cos theta_j + y sin theta_j - Cr)_+^1.5 (cos, sin theta_j) = (W, 0),
    solved here on its own (scipy fsolve) from the packed K, Cr and cage speed."""
    from scipy.optimize import fsolve

    from ballpass.simulate.dynamics import pack_cases

    geometry = bearing_by_name("6205")
    case = BearingCase(geometry, 0.5, load_n, Defect(), initial_phase_rad=0.2)
    sim = simulate([case], fs_hz=2000.0, duration_s=1.0, transient_s=1.0)
    p = pack_cases([case], horizon_s=2.0)
    stiffness, clearance = float(p.stiffness[0]), float(p.clearance_m[0])
    ball = 2 * np.pi * np.arange(geometry.n_balls) / geometry.n_balls

    def excess_force(position_um, cage_angle):
        x, y = np.asarray(position_um) * 1e-6
        theta = cage_angle + ball
        force = stiffness * np.clip(x * np.cos(theta) + y * np.sin(theta) - clearance, 0, None) ** 1.5
        return [(force * np.cos(theta)).sum() - load_n, (force * np.sin(theta)).sum()]

    for i in range(0, sim.time_s.size, 200):
        cage_angle = float(p.cage_rad_s[0] * sim.time_s[i] + p.initial_phase_rad[0])
        x_um, _ = fsolve(excess_force, [clearance * 1e6 + 5.0, 0.0], args=(cage_angle,))
        assert sim.displacement_m[0, i] * 1e6 == pytest.approx(x_um, rel=1e-3)


def test_simulation_layout_and_sampling():
    cases = ensemble(Defect(), 3)
    sim = simulate(cases, fs_hz=12000.0, duration_s=0.1, transient_s=0.05, steps_per_sample=3)
    assert sim.acceleration_m_s2.shape == sim.displacement_m.shape == (3, 1200)
    assert sim.contact_force_n.shape == (3, 3600)
    assert sim.fs_hz == 12000.0 and sim.internal_fs_hz == 36000.0
    np.testing.assert_allclose(sim.time_s, 0.05 + np.arange(1200) / 12000.0)
    np.testing.assert_array_equal(sim.defect_depth_m, np.zeros(3))
    assert sim.engine == resolve_engine("auto")
    # One case or a list of one: the same record.
    single = simulate(cases[0], fs_hz=12000.0, duration_s=0.1, transient_s=0.05, steps_per_sample=3)
    np.testing.assert_array_equal(single.acceleration_m_s2[0], sim.acceleration_m_s2[0])


def test_a_record_does_not_depend_on_the_rate_it_is_written_at():
    """A sound bearing written at 2 kHz against the same record at 18 kHz taken down to 2 kHz:
    the default step stays at most 27.8 us at any output rate, so the vibration agrees to 2 %
    of its swing and the acceleration rms to 1 % (four steps a sample at 2 kHz, a 125 us step,
    were 6.4 % and 4.6 % off; 1.0 % and 0.35 % now)."""
    cases = [BearingCase(bearing_by_name("6205"), 30.0, 500.0)]
    kw = dict(duration_s=0.5, transient_s=0.2)
    slow = simulate(cases, fs_hz=2000.0, **kw)
    fast = simulate(cases, fs_hz=18000.0, **kw)
    assert slow.internal_fs_hz >= 36000.0
    vibration = slow.displacement_m - slow.displacement_m.mean()
    reference = fast.displacement_m[:, ::9] - fast.displacement_m.mean()
    assert np.abs(vibration - reference).max() < 0.02 * np.ptp(reference)
    acc_rms = np.sqrt(np.mean(slow.acceleration_m_s2**2))
    reference_rms = np.sqrt(np.mean(resample_poly(fast.acceleration_m_s2, 1, 9, axis=1)**2))
    assert acc_rms == pytest.approx(reference_rms, rel=0.01)


def test_records_are_independent_of_their_batch():
    """A record comes out the same alone or among others (no cross-talk between records)."""
    cases = [BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect("inner"), slip_jitter=0.01, seed=3),
             BearingCase(bearing_by_name("6205"), 29.95, 300.0),
             BearingCase(G6305, 30.0, 50.0, paper_defect("outer"), cage_slip=0.02)]
    kw = dict(duration_s=0.1, transient_s=0.05)
    together = simulate(cases, **kw)
    for r, case in enumerate(cases):
        alone = simulate([case], **kw)
        np.testing.assert_array_equal(alone.acceleration_m_s2[0], together.acceleration_m_s2[r])


_JITTER_PROBE = """
import hashlib, pickle, sys
import numpy as np
from ballpass.simulate import _kernel, simulate
from ballpass.simulate.dynamics import pack_cases
from ballpass.simulate.integrator import _kernel_parameters
mode, case = sys.argv[1], pickle.loads(bytes.fromhex(sys.argv[2]))
if mode == "contact-force-first":
    # Compile (or load) _contact_force on its own before the kernel, as compiling the kernel does.
    p = pack_cases([case], horizon_s=0.01)
    rec = _kernel._record(_kernel_parameters(p), 0)[0]
    _kernel._contact_force(0.0, 0.0, 0.0, rec, np.ascontiguousarray(p.jitter_knots_rad[0]))
acc = simulate(case, fs_hz=12000.0, duration_s=0.05, transient_s=0.05).acceleration_m_s2
print(sum(_kernel._integrate.stats.cache_hits.values()), hashlib.md5(acc.tobytes()).hexdigest())
"""


@needs_numba
def test_jittered_records_do_not_depend_on_how_the_kernel_was_loaded():
    """Same jittered case, same bytes, whether the kernel was compiled (or loaded from numba's
    cache) after _contact_force's own compilation, as when it is compiled, or loaded alone from
    the cache (with fast-math's "reassoc" the two runs called differently grouped copies of the
    jitter sum)."""
    case = pickle.dumps(BearingCase(bearing_by_name("6205"), 29.95, LOAD_N, paper_defect("ball", 0.5),
                                    initial_phase_rad=0.3, slip_jitter=0.02, seed=3)).hex()
    # The first run compiles and caches the kernel if need be; the second then loads it.
    first, cached = (subprocess.run([sys.executable, "-c", _JITTER_PROBE, mode, case], capture_output=True,
                                    text=True, check=True).stdout.split()
                     for mode in ("contact-force-first", "cached"))
    if cached[0] == "0":
        pytest.skip("numba could not cache the kernel")
    assert cached[1] == first[1]


@needs_numba
def test_the_cached_kernel_embeds_only_code_from_its_own_file():
    """Numba renews its cached kernel only when _kernel.py changes, so every compiled function
    the kernel calls must be written there: one taken from another module would be served stale
    after an edit of that module alone."""
    compiled = {name: value for name, value in vars(_kernel).items() if hasattr(value, "py_func")}
    assert {"_integrate", "_contact_force", "_kinematic_time", "_catmull_rom"} <= set(compiled)
    assert {name: f.py_func.__module__ for name, f in compiled.items()} == dict.fromkeys(
        compiled, _kernel.__name__)


@pytest.mark.parametrize(
    "kwargs",
    [dict(fs_hz=0.0), dict(duration_s=-1.0), dict(transient_s=-0.1), dict(steps_per_sample=0),
     dict(engine="euler")],
)
def test_bad_integrator_arguments_raise_input_error(kwargs):
    with pytest.raises(InputError):
        simulate([BearingCase(G6305, SHAFT_HZ, LOAD_N)], **kwargs)


def test_no_cases_is_an_input_error():
    with pytest.raises(InputError, match="no cases"):
        simulate([])
