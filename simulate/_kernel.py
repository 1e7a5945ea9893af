"""Compiled (numba) fixed-step RK4 for a batch of rotors: one record per thread.

The physics is that of :func:`ballpass.simulate.dynamics.rotor_derivatives`, written as scalar
loops so numba can compile it; ``tests/test_integrator.py`` checks that both agree. Without
slip jitter the balls keep their spacing, so their directions follow from the first ball's by
rotation (one sine and cosine per evaluation instead of one per ball), and the defect is only
looked up for balls that are in contact. The rotating unbalance force costs two sines and
cosines per step (at the midpoint and the end; the end's serves the next step), nothing when off.
"""

from __future__ import annotations

import math

import numpy as np

try:
    import numba
    from numba import prange

    NUMBA_AVAILABLE = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    numba = None
    prange = range
    NUMBA_AVAILABLE = False

TWO_PI = 2.0 * math.pi
NO_DEFECT, OUTER_DEFECT, INNER_DEFECT, BALL_DEFECT = 0, 1, 2, 3
"""Integer codes of the defect locations in packed parameters."""


def kinematic_time(t, depth, modulation_rad_s):
    """Time a shaft at the nominal speed needs to turn as far as the fluctuating one, s.

    ``tau(t) = t + a (1 - cos(w_m t)) / w_m`` for a shaft speed ``omega (1 + a sin(w_m t))``;
    exactly ``t`` when ``a = 0``. Plain arithmetic, so it serves scalars, arrays and the
    compiled kernel alike.
    """
    return t + depth * (1.0 - np.cos(modulation_rad_s * t)) / modulation_rad_s


def catmull_rom(p0, p1, p2, p3, f):
    """Catmull-Rom cubic through ``p1`` (``f = 0``) and ``p2`` (``f = 1``), with neighbours
    ``p0`` and ``p3`` setting the slopes (plain arithmetic: scalars, arrays, compiled kernel).
    """
    return 0.5 * (2.0 * p1 + f * ((p2 - p0) + f * ((2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3)
                                                  + f * (3.0 * (p1 - p2) + p3 - p0))))


def _relief(code, width, depth, defect_angle, shaft, spin_per_cage, phase, ball_angle, j, tau):
    """Depth (m) ball ``j`` at ``ball_angle`` (rad) sinks into the defect at kinematic time
    ``tau`` (s); a ball defect spins ``spin_per_cage`` radians per radian its ball travels from
    its initial ``phase`` (rad).
    """
    if code == OUTER_DEFECT or code == INNER_DEFECT:
        race = defect_angle + shaft * tau if code == INNER_DEFECT else defect_angle
        psi = (ball_angle - race) % TWO_PI
        if psi < width:
            return depth * math.sin(math.pi * psi / width)
        return 0.0
    if code == BALL_DEFECT and j == 0:
        spin_angle = defect_angle + spin_per_cage * (ball_angle - phase)
        for offset in (0.0, math.pi):
            psi = (spin_angle - offset) % TWO_PI
            if psi < width:
                return depth * math.sin(math.pi * psi / width)
    return 0.0


def _contact_force(t, x, y, rec, knots):
    """Total contact force ``(fx, fy)`` (N) on the rotor of one record at time ``t`` (s).

    ``rec`` holds the record's scalars (see :func:`_record`), ``knots`` its jitter knots
    ``(Zmax, K)``.
    """
    (shaft, cage, spin, stiffness, clearance, z, phase, code, width, depth, defect_angle,
     speed_depth, speed_mod, jitter_dt, cos_step, sin_step) = rec
    tau = t
    if speed_depth != 0.0:
        tau = _kinematic_time(t, speed_depth, speed_mod)
    base = cage * tau + phase
    jitter = jitter_dt > 0.0
    i = 1
    f = 0.0
    if jitter:
        u = t / jitter_dt + 1.0
        i = min(max(int(u), 1), knots.shape[1] - 3)
        f = min(max(u - i, 0.0), 1.0)
    c = math.cos(base)
    s = math.sin(base)
    fx = 0.0
    fy = 0.0
    for j in range(z):
        angle = base + TWO_PI * j / z
        if jitter:
            angle += _catmull_rom(knots[j, i - 1], knots[j, i], knots[j, i + 1], knots[j, i + 2], f)
            c = math.cos(angle)
            s = math.sin(angle)
        delta = x * c + y * s - clearance
        # The defect only ever lowers the deflection: balls out of contact stay out.
        if delta > 0.0 and code != NO_DEFECT:
            delta -= _relief(code, width, depth, defect_angle, shaft, spin / cage, phase, angle, j, tau)
        if delta > 0.0:
            force = stiffness * delta * math.sqrt(delta)      # delta ** BALL_EXPONENT, faster
            fx += force * c
            fy += force * s
        if not jitter:
            c, s = c * cos_step - s * sin_step, s * cos_step + c * sin_step
    return fx, fy


def _applied_force(t, drive):
    """External force ``(px, py)`` (N) at time ``t`` (s): the static load plus the rotating
    unbalance force, ``drive`` as :func:`_record` packs it (exactly ``(W, 0)`` without unbalance).
    """
    load, unbalance, unbalance_phase, shaft, speed_depth, speed_mod = drive
    if unbalance == 0.0:
        return load, 0.0
    tau = t
    if speed_depth != 0.0:
        tau = _kinematic_time(t, speed_depth, speed_mod)
    angle = shaft * tau + unbalance_phase
    return load + unbalance * math.cos(angle), unbalance * math.sin(angle)


def _record(p, r):
    """The scalars of record ``r`` of the packed parameter tuple ``p``, in the order
    :func:`_contact_force` unpacks them, its external-force scalars for :func:`_applied_force`,
    and its ``(mass, damping)``.
    """
    (shaft, cage, spin, stiffness, clearance, load, mass, damping, n_balls, phase, code, width,
     depth, defect_angle, speed_depth, speed_mod, unbalance, unbalance_phase, jitter_dt) = p
    z = n_balls[r]
    rec = (shaft[r], cage[r], spin[r], stiffness[r], clearance[r], z, phase[r], code[r], width[r],
           depth[r], defect_angle[r], speed_depth[r], speed_mod[r], jitter_dt[r],
           math.cos(TWO_PI / z), math.sin(TWO_PI / z))
    drive = (load[r], unbalance[r], unbalance_phase[r], shaft[r], speed_depth[r], speed_mod[r])
    return rec, drive, mass[r], damping[r]


def _integrate(p, knots, state0, dt, n_skip, n_keep, acc_out, disp_out, force_out):
    """RK4 for every record (parallel over records); fills the outputs from step ``n_skip``."""
    n_records = state0.shape[0]
    for r in prange(n_records):
        rec, drive, mass, damping = _record(p, r)
        knots_r = knots[r]
        x, vx, y, vy = state0[r, 0], state0[r, 1], state0[r, 2], state0[r, 3]
        h2 = 0.5 * dt
        px, py = _applied_force(0.0, drive)
        for step in range(n_skip + n_keep):
            t = step * dt
            fx, fy = _contact_force(t, x, y, rec, knots_r)
            a1x = (px - damping * vx - fx) / mass
            a1y = (py - damping * vy - fy) / mass
            if step >= n_skip:
                k = step - n_skip
                acc_out[r, k] = a1x
                disp_out[r, k] = x
                force_out[r, k] = fx
            v2x, v2y = vx + h2 * a1x, vy + h2 * a1y
            px, py = _applied_force(t + h2, drive)
            fx, fy = _contact_force(t + h2, x + h2 * vx, y + h2 * vy, rec, knots_r)
            a2x = (px - damping * v2x - fx) / mass
            a2y = (py - damping * v2y - fy) / mass
            v3x, v3y = vx + h2 * a2x, vy + h2 * a2y
            fx, fy = _contact_force(t + h2, x + h2 * v2x, y + h2 * v2y, rec, knots_r)
            a3x = (px - damping * v3x - fx) / mass
            a3y = (py - damping * v3y - fy) / mass
            v4x, v4y = vx + dt * a3x, vy + dt * a3y
            # The end of this step is the start of the next: its external force carries over.
            px, py = _applied_force(t + dt, drive)
            fx, fy = _contact_force(t + dt, x + dt * v3x, y + dt * v3y, rec, knots_r)
            a4x = (px - damping * v4x - fx) / mass
            a4y = (py - damping * v4y - fy) / mass
            x += dt / 6.0 * (vx + 2.0 * v2x + 2.0 * v3x + v4x)
            y += dt / 6.0 * (vy + 2.0 * v2y + 2.0 * v3y + v4y)
            vx += dt / 6.0 * (a1x + 2.0 * a2x + 2.0 * a3x + a4x)
            vy += dt / 6.0 * (a1y + 2.0 * a2y + 2.0 * a3y + a4y)


# No fast-math: with "reassoc" LLVM grouped the slip-jitter sum ``angle + catmull_rom(..)``
# differently in the copy of _contact_force linked into _integrate than in _contact_force's own
# compilation, and which copy ran depended on whether the process compiled the kernel or loaded
# it from numba's cache, so a jittered record's bytes changed after the first run. Strict IEEE
# arithmetic gives every copy the same result (about 10 % slower). Only the kernel is cached:
# numba's cache key leaves compile flags out, and a helper's entry is filed under the module that
# defines it, which would serve a stale compilation when only this file changes. Numba renews
# the cached kernel only when this file changes, so everything it embeds is defined here (the
# defect codes and the plain-arithmetic helpers too, which dynamics.py takes from here).
_kinematic_time, _catmull_rom = kinematic_time, catmull_rom     # the kernel's names, plain without numba
if NUMBA_AVAILABLE:
    _kinematic_time = numba.njit(kinematic_time)
    _catmull_rom = numba.njit(catmull_rom)
    _relief = numba.njit(_relief)
    _contact_force = numba.njit(_contact_force)
    _applied_force = numba.njit(_applied_force)
    _record = numba.njit(_record)
    _integrate = numba.njit(cache=True, parallel=True)(_integrate)


def integrate_compiled(p_tuple, knots, state0, dt, n_skip, n_keep):
    """Run the compiled kernel; returns ``(acceleration, displacement, force)`` at the
    internal rate, each of shape ``(N, n_keep)``.

    ``p_tuple`` holds the per-record parameter arrays in :func:`_record`'s order, ``knots`` the
    jitter knots ``(N, Zmax, K)``.
    """
    if not NUMBA_AVAILABLE:
        raise RuntimeError("the compiled engine needs numba; use engine='numpy'")
    n = state0.shape[0]
    acc = np.empty((n, n_keep))
    disp = np.empty((n, n_keep))
    force = np.empty((n, n_keep))
    _integrate(p_tuple, np.ascontiguousarray(knots, dtype=np.float64),
               np.ascontiguousarray(state0, dtype=np.float64), float(dt), int(n_skip),
               int(n_keep), acc, disp, force)
    return acc, disp, force
