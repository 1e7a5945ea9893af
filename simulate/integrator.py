"""Integrate batches of bearing cases and sample the housing acceleration.

Three engines solve the same equations (:mod:`ballpass.simulate.dynamics`):

- ``"numba"``: compiled fixed-step RK4, one record per thread (the fast default);
- ``"numpy"``: the same RK4 advancing the whole batch as arrays (fallback without numba);
- ``"solve_ivp"``: scipy's adaptive LSODA, record by record (the reference for checking).

Every engine runs at ``steps_per_sample * fs_hz`` internally and the acceleration is brought to
``fs_hz`` with an anti-alias polyphase filter (``scipy.signal.resample_poly``). By default the
step is at most :data:`MAX_STEP_S` whatever the output rate, so that a record does not depend on
the rate it is written at.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.integrate import solve_ivp
from scipy.signal import resample_poly

from ..errors import InputError
from . import _kernel
from .dynamics import BearingCase, PackedCases, initial_state, pack_cases, rotor_derivatives

Engine = Literal["auto", "numba", "numpy", "solve_ivp"]
DEFAULT_FS_HZ = 9000.0
DEFAULT_TRANSIENT_S = 0.2
DEFAULT_STEPS_PER_SAMPLE = 4
MAX_STEP_S = 1.0 / (DEFAULT_STEPS_PER_SAMPLE * DEFAULT_FS_HZ)
"""Largest default integration step, s (27.8 us: the step checked against LSODA at 9 kHz)."""
_MARGIN_SAMPLES = 32  # output samples simulated on each side so the decimator has no edge


@dataclass(frozen=True)
class Simulation:
    """Simulated records, after the start-up transient.

    Attributes
    ----------
    time_s : ndarray, shape (T,)
        Sample times from the start of the simulation, s.
    acceleration_m_s2 : ndarray, shape (N, T)
        Rotor acceleration along the load (x), m/s^2, anti-alias decimated to ``fs_hz``.
    displacement_m : ndarray, shape (N, T)
        Rotor displacement along x, m.
    fs_hz : float
        Output sampling rate, Hz.
    contact_force_n : ndarray, shape (N, T * steps_per_sample)
        Total x contact force on the outer race, N, at the internal rate (drives the housing
        resonance of the realism chain).
    internal_fs_hz : float
        Integration rate, Hz.
    engine : str
    defect_depth_m : ndarray, shape (N,) or None
        Depth each record's defect actually had, m (after the geometric cap of
        ``depth_model="geometric"``; 0 for a healthy bearing), for the labels.
    """

    time_s: np.ndarray
    acceleration_m_s2: np.ndarray
    displacement_m: np.ndarray
    fs_hz: float
    contact_force_n: np.ndarray
    internal_fs_hz: float
    engine: str
    defect_depth_m: np.ndarray | None = None


def _rk4_numpy(p: PackedCases, dt: float, n_skip: int, n_keep: int):
    """Fixed-step RK4 over the whole batch at once; outputs at every kept step."""
    n = len(p)
    state = initial_state(n)
    acc = np.empty((n, n_keep))
    disp = np.empty((n, n_keep))
    force = np.empty((n, n_keep))
    for step in range(n_skip + n_keep):
        t = step * dt
        k1, f = rotor_derivatives(t, state, p)
        if step >= n_skip:
            acc[:, step - n_skip] = k1[:, 1]
            disp[:, step - n_skip] = state[:, 0]
            force[:, step - n_skip] = f
        k2, _ = rotor_derivatives(t + dt / 2, state + dt / 2 * k1, p)
        k3, _ = rotor_derivatives(t + dt / 2, state + dt / 2 * k2, p)
        k4, _ = rotor_derivatives(t + dt, state + dt * k3, p)
        state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return acc, disp, force


def _solve_ivp_reference(p: PackedCases, dt: float, n_skip: int, n_keep: int,
                         rtol: float, atol: float, max_step: float):
    """scipy LSODA record by record, evaluated at the internal sample times."""
    t_eval = (n_skip + np.arange(n_keep)) * dt
    acc = np.empty((len(p), n_keep))
    disp = np.empty_like(acc)
    force = np.empty_like(acc)
    for r in range(len(p)):
        one = p.select(slice(r, r + 1))

        def rhs(t, z, one=one):
            return rotor_derivatives(t, z[None, :], one)[0][0]

        sol = solve_ivp(rhs, (0.0, t_eval[-1]), initial_state(1)[0], method="LSODA",
                        t_eval=t_eval, rtol=rtol, atol=atol, max_step=max_step)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on record {r}: {sol.message}")
        states = sol.y.T
        # Evaluate the equations at every sample time at once (times as the batch axis).
        deriv, fx = rotor_derivatives(t_eval, states, one.repeat_first(n_keep))
        acc[r], disp[r], force[r] = deriv[:, 1], states[:, 0], fx
    return acc, disp, force


def _kernel_parameters(p: PackedCases) -> tuple:
    """The per-record arrays in the order the compiled kernel unpacks them."""
    return (p.shaft_rad_s, p.cage_rad_s, p.spin_rad_s, p.stiffness, p.clearance_m, p.load_n,
            p.mass_kg, p.damping, p.n_balls, p.initial_phase_rad, p.defect_code,
            p.defect_width_rad, p.defect_depth_m, p.defect_angle_rad, p.speed_fluctuation,
            p.speed_fluctuation_rad_s, p.unbalance_n, p.unbalance_phase_rad, p.jitter_dt_s)


def resolve_engine(engine: Engine) -> str:
    """The engine ``"auto"`` stands for here: numba when installed, else numpy."""
    if engine == "auto":
        return "numba" if _kernel.NUMBA_AVAILABLE else "numpy"
    if engine not in ("numba", "numpy", "solve_ivp"):
        raise InputError(f"unknown engine {engine!r}; use auto, numba, numpy or solve_ivp")
    return engine


def steps_per_sample_for(fs_hz: float, at_least: int = DEFAULT_STEPS_PER_SAMPLE) -> int:
    """Fewest integration steps per output sample (at least ``at_least``) that keep the step at
    or under :data:`MAX_STEP_S` (to rounding) at an output rate of ``fs_hz`` (Hz)."""
    return max(at_least, math.ceil(1.0 / (fs_hz * MAX_STEP_S) - 1e-9))


def simulate(
    cases: Sequence[BearingCase] | BearingCase,
    fs_hz: float = DEFAULT_FS_HZ,
    duration_s: float = 1.0,
    transient_s: float = DEFAULT_TRANSIENT_S,
    steps_per_sample: int | None = None,
    engine: Engine = "auto",
    rtol: float = 1e-6,
    atol: float = 1e-12,
    max_step_s: float = 1e-4,
) -> Simulation:
    """Simulate a batch of bearing cases and return the housing acceleration.

    Parameters
    ----------
    cases : BearingCase or sequence of BearingCase
        Each record has its own geometry, speed, load, defect and initial phase.
    fs_hz : float
        Output sampling rate, Hz.
    duration_s : float
        Length of each record after the transient, s.
    transient_s : float
        Start-up time discarded, s (the rotor settles from the paper's initial state).
    steps_per_sample : int, optional
        Integration steps per output sample; by default ``steps_per_sample_for(fs_hz)`` (4 at
        9 kHz and above, more below so that the step stays at most 27.8 us).
    engine : {"auto", "numba", "numpy", "solve_ivp"}
    rtol, atol, max_step_s : float
        Tolerances (relative; absolute in m and m/s) and largest step (s) of ``solve_ivp``.

    Returns
    -------
    Simulation
        Records in the order of ``cases``. Each record depends only on its own case (slip,
        jitter seed and speed fluctuation included), not on the batch it was simulated in.
    """
    if isinstance(cases, BearingCase):
        cases = [cases]
    if not (0 < fs_hz < math.inf and 0 < duration_s < math.inf and 0 <= transient_s < math.inf):
        raise InputError("sampling rate and duration must be positive numbers, the transient a "
                         "non-negative one")
    if round(duration_s * fs_hz) < 2:
        raise InputError(f"{duration_s:g} s at {fs_hz:g} Hz is less than two samples")
    if steps_per_sample is None:
        steps_per_sample = steps_per_sample_for(fs_hz)
    if steps_per_sample < 1:
        raise InputError(f"steps per sample must be at least 1, not {steps_per_sample}")
    engine = resolve_engine(engine)
    internal_fs = fs_hz * steps_per_sample
    dt = 1.0 / internal_fs
    n_out = round(duration_s * fs_hz)
    margin = min(_MARGIN_SAMPLES, int(transient_s * fs_hz))
    n_skip = (round(transient_s * fs_hz) - margin) * steps_per_sample
    n_keep = (n_out + 2 * margin) * steps_per_sample
    packed = pack_cases(cases, horizon_s=(n_skip + n_keep) * dt)
    if engine == "numba":
        acc, disp, force = _kernel.integrate_compiled(
            _kernel_parameters(packed), packed.jitter_knots_rad, initial_state(len(packed)), dt,
            n_skip, n_keep)
    elif engine == "numpy":
        acc, disp, force = _rk4_numpy(packed, dt, n_skip, n_keep)
    else:
        acc, disp, force = _solve_ivp_reference(packed, dt, n_skip, n_keep, rtol, atol,
                                                max_step_s)
    window = slice(margin, margin + n_out)
    fine_window = slice(margin * steps_per_sample, (margin + n_out) * steps_per_sample)
    acc_out = resample_poly(acc, 1, steps_per_sample, axis=1)[:, window]
    disp_out = disp[:, ::steps_per_sample][:, window]
    time_s = transient_s + np.arange(n_out) / fs_hz
    return Simulation(time_s, acc_out, disp_out, float(fs_hz), force[:, fine_window],
                      float(internal_fs), engine, packed.defect_depth_m)
