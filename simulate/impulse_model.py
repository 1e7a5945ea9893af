"""A fast phenomenological bearing model: a jittered, load-zone-modulated train of defect passages.

Where the 2-DOF model integrates the rotor, this one writes down what the rotor's contact force
does when a ball meets a localized defect (McFadden & Smith 1984; Antoni & Randall 2003;
Sawalhi & Randall 2011), as an excitation in force per rotor mass (m/s^2) that drives the same
resonance, noise and confounder chain (:mod:`ballpass.simulate.records`).

One *passage* of a ball over a defect of length ``L`` at surface speed ``v`` lasts
``T_p = L / v`` and has two events:

- **entry**: the ball sinks along the leading half of the pit and unloads; the load deficit
  is ``Q min(1, kappa sin(pi t / (2 T_p)))`` with ``kappa = 1.5 h / delta_0`` (the depth ``h``
  the ball drops, :meth:`Defect.effective_depth_m`, over the Hertz deflection
  ``delta_0 = (Q / K)^(2/3)`` it carries), so a shallow pit unloads the ball only partly;
- **exit**: the ball strikes the trailing edge and is re-stressed in ``EXIT_IMPACT_S``; the
  re-stress returns the support impulse the ball failed to give (a half-sine of that area), so
  each passage has zero net impulse.

The exit is the sharper event, and both the entry-exit spacing ``T_p`` and the exit impulse
grow with ``L``. A record's noise and nuisances are set relative to its own bearing signal
(:mod:`ballpass.simulate.records`), which takes the impulse's size out again, and ``T_p`` (well
under a millisecond for most defects) is beyond what 9 kHz envelope lines resolve: the default
model's size estimate has no held-out skill. ``Q`` is the load of the ball at the
passage's angle ``theta`` (``Q_max q(theta)``, :mod:`ballpass.simulate.load_zone`): constant for an
outer-race defect, modulated at the shaft rate for an inner-race one (the defect turns through
the load zone) and at the cage rate for a ball defect (the ball is carried round by the cage).

A rotating unbalance force ``r W`` (``BearingCase.unbalance_ratio``) adds to the static load:
the load vector ``W + F_u(t)`` has magnitude ``W |1 + r e^{i psi}|`` and direction
``beta = atan2(r sin psi, 1 + r cos psi)``, ``psi`` the shaft angle plus the unbalance phase. A
passage at ``theta`` then carries ``Q_max |1 + r e^{i psi}| q(theta - beta)``: the load zone of
the nominal load, rotated with the load vector and scaled with its magnitude. This neglects
that a larger load also widens the zone and raises ``Q_max`` a little less than in proportion
(for a 6205 under 500 N, +10 % load gives +8.6 % at the zone centre where the model says +10 %,
and +17 % at 0.8 of the zone half-width where it says +10 %, though there the rotation term
dominates), and that ``kappa`` changes with the ball load. So even a fixed outer-race defect is
modulated at 1x shaft, with sidebands ``(r / 2) sqrt(1 + (q'/q)^2)`` of its lines.

Kinematics and slip follow :class:`ballpass.simulate.dynamics.BearingCase`: the cage and the ball
spin lag by ``cage_slip``, the shaft angle is ``omega tau(t)`` with the fluctuating-speed time
``tau`` (:func:`ballpass.simulate.dynamics.kinematic_time`), and every passage is displaced in
time by an independent Gaussian offset of rms ``slip_jitter`` impact periods (each impact
comes from another ball, or for a ball defect from a ball whose spin skids).

A healthy bearing (and every other one) also carries the varying-compliance vibration at the
ball-pass rate, quasi-static (:meth:`LoadSharing.compliance_acceleration`), scaled by
``compliance_gain``.

References
----------
P.D. McFadden, J.D. Smith, "Model for the vibration produced by a single point defect in a
rolling element bearing", J. Sound Vib. 96 (1984) 69-82.
J. Antoni, R.B. Randall, "A stochastic model for simulation and diagnostics of rolling element
bearings with localized faults", J. Vib. Acoust. 125 (2003) 282-289.
N. Sawalhi, R.B. Randall, "Vibration response of spalled rolling element bearings:
observations, simulations and signal processing techniques to track the spall size", Mech.
Syst. Signal Process. 25 (2011) 846-870.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .dynamics import BearingCase, kinematic_time
from .hertz import BALL_EXPONENT, load_deflection_constant
from .kinematics import fault_orders
from .load_zone import load_sharing

EXIT_IMPACT_S = 7e-5
"""Duration of the exit re-stress, s: the Hertz impact time of a steel ball striking a race edge
at a few cm/s (tens of microseconds; it varies with the 1/5 power of mass and speed)."""
KERNEL_SUBSTEPS = 16
"""Sub-samples per sample over which the passage shape is averaged (area sampling)."""
JITTER_STREAM = 101
"""Key of the random stream of the passage-time jitter, with the case's seed."""


def passage_kernel(passage_s: float, kappa: float, fs_hz: float) -> np.ndarray:
    """Load deficit of one passage per unit ball load, sampled at ``fs_hz`` (Hz) from its entry.

    Positive while the ball is unloaded, a negative half-sine of equal area at the exit; each
    sample is the mean over its interval, so passages shorter than a sample keep their area.
    """
    n_bins = math.ceil((passage_s + EXIT_IMPACT_S) * fs_hz) + 1
    step = 1.0 / (KERNEL_SUBSTEPS * fs_hz)
    t = (np.arange(n_bins * KERNEL_SUBSTEPS) + 0.5) * step
    s = t / passage_s
    dip = np.where(s < 1.0, np.minimum(1.0, kappa * np.sin(0.5 * np.pi * np.minimum(s, 1.0))), 0.0)
    u = (t - passage_s) / EXIT_IMPACT_S
    restress = np.where((u >= 0) & (u < 1), np.sin(np.pi * np.clip(u, 0.0, 1.0)), 0.0)
    restress *= dip.sum() / restress.sum()
    return (dip - restress).reshape(n_bins, KERNEL_SUBSTEPS).mean(axis=1)


def _passages(case: BearingCase, t: np.ndarray, shaft_angle: np.ndarray, rng: np.random.Generator):
    """Entry times (s) of the defect passages within ``t``, and the ball load of each over the
    nominal ``Q_max`` (above 1 where the unbalance adds to the load)."""
    g, defect = case.geometry, case.defect
    orders = fault_orders(g)
    cage = orders.ftf * (1 - case.cage_slip)
    spin = orders.bsf * (1 - case.cage_slip)
    z, two_pi = g.n_balls, 2 * math.pi
    if defect.location == "outer":
        count = z * (cage * shaft_angle + case.initial_phase_rad - defect.angle_rad) / two_pi
        rate = z * cage
    elif defect.location == "inner":
        count = z * ((1 - cage) * shaft_angle - case.initial_phase_rad + defect.angle_rad) / two_pi
        rate = z * (1 - cage)
    else:  # ball: the spall faces the outer race at spin angle 0 and the inner one at pi
        count = (spin * shaft_angle + defect.angle_rad) / math.pi
        rate = 2 * spin
    rate_hz = rate * case.shaft_hz
    k = np.arange(math.ceil(count[0]), math.floor(count[-1]) + 1)
    times = np.interp(k, count, t)
    if case.slip_jitter > 0:
        times = times + rng.standard_normal(len(times)) * case.slip_jitter / rate_hz
    angle_now = np.interp(times, t, shaft_angle)
    if defect.location == "outer":
        position = np.full(len(times), defect.angle_rad)
    elif defect.location == "inner":
        position = defect.angle_rad + angle_now
    else:
        position = cage * angle_now + case.initial_phase_rad
    magnitude, direction = load_vector(case.unbalance_ratio, angle_now + case.unbalance_phase_rad)
    return times, magnitude * load_sharing(g, case.load_n).relative_ball_load(position - direction)


def load_vector(unbalance_ratio: float, unbalance_angle_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude (over the static load) and direction (rad from it) of ``W + F_u``.

    ``F_u`` has amplitude ``unbalance_ratio W`` and points at ``unbalance_angle_rad`` from the
    load direction; exactly ``(1, 0)`` without unbalance.
    """
    along = 1.0 + unbalance_ratio * np.cos(unbalance_angle_rad)
    across = unbalance_ratio * np.sin(unbalance_angle_rad)
    return np.hypot(along, across), np.arctan2(across, along)


def surface_speed_m_s(case: BearingCase) -> float:
    """Speed at which the defect passes under the ball (outer, inner) or the races (ball), m/s."""
    g = case.geometry
    orders = fault_orders(g)
    omega = 2 * math.pi * case.shaft_hz
    cage = orders.ftf * (1 - case.cage_slip)
    if case.defect.location == "outer":
        return cage * omega * g.outer_race_diameter_m / 2
    if case.defect.location == "inner":
        return (1 - cage) * omega * g.inner_race_diameter_m / 2
    return orders.bsf * (1 - case.cage_slip) * omega * g.ball_diameter_m / 2


def place_kernel(times: np.ndarray, weights: np.ndarray, kernel: np.ndarray, start_s: float,
                 fs_hz: float, n_samples: int) -> np.ndarray:
    """``sum_k weights[k] kernel(t - times[k])`` on the grid ``start_s + i / fs_hz``.

    Each copy of ``kernel`` starts at its exact (fractional-sample) time, by linear
    interpolation between the two neighbouring samples; copies reaching past either end are cut.
    Only the ``len(times) * (len(kernel) + 1)`` samples touched are computed.
    """
    position = (times - start_s) * fs_hz
    first = np.floor(position).astype(np.int64)
    frac = (position - first)[:, None]
    padded = np.concatenate([[0.0], kernel, [0.0]])
    # Sample first + j receives (1 - frac) kernel[j] + frac kernel[j - 1], j = 0..len(kernel).
    shifted = (1 - frac) * padded[1:] + frac * padded[:-1]
    index = first[:, None] + np.arange(len(kernel) + 1)
    inside = (index >= 0) & (index < n_samples)
    return np.bincount(index[inside], (weights[:, None] * shifted)[inside], minlength=n_samples)


def record_excitation(case: BearingCase, start_s: float, n_samples: int, fs_hz: float,
                      compliance_gain: float = 1.0) -> np.ndarray:
    """Excitation (force per rotor mass, m/s^2) of one case on a uniform grid.

    Parameters
    ----------
    case : BearingCase
        Geometry, speed, load, defect, slip, speed fluctuation and seed.
    start_s : float
        Time of the first sample from the start of rotation, s.
    n_samples : int
    fs_hz : float
        Sampling rate, Hz (several times the highest resonance of the chain).
    compliance_gain : float
        Scale of the varying-compliance vibration (0 removes it, 1 is the quasi-static value).

    Returns
    -------
    ndarray, shape (n_samples,)
    """
    g = case.geometry
    t = start_s + np.arange(n_samples) / fs_hz
    modulation = 2 * math.pi * case.speed_fluctuation_hz
    if case.speed_fluctuation:
        shaft_angle = 2 * math.pi * case.shaft_hz * kinematic_time(t, case.speed_fluctuation, modulation)
        speed_ratio = 1.0 + case.speed_fluctuation * np.sin(modulation * t)
    else:
        shaft_angle, speed_ratio = 2 * math.pi * case.shaft_hz * t, 1.0
    sharing = load_sharing(g, case.load_n)
    cage = fault_orders(g).ftf * (1 - case.cage_slip)
    out = np.zeros(n_samples)
    if compliance_gain:
        passes = g.n_balls * (cage * shaft_angle + case.initial_phase_rad) / (2 * math.pi)
        pass_rate = g.n_balls * cage * case.shaft_hz * speed_ratio
        out += compliance_gain * sharing.compliance_acceleration(passes, pass_rate)
    if case.defect.location == "none":
        return out
    rng = np.random.default_rng([case.seed, JITTER_STREAM])
    times, loads = _passages(case, t, shaft_angle, rng)
    q_max = sharing.max_ball_load_n
    rest_deflection = (q_max / load_deflection_constant(g)) ** (1 / BALL_EXPONENT)
    kappa = 1.5 * case.defect.effective_depth_m(g.ball_diameter_m) / rest_deflection
    kernel = passage_kernel(case.defect.length_m / surface_speed_m_s(case), kappa, fs_hz)
    out += place_kernel(times, loads * q_max / case.mass_kg, kernel, start_s, fs_hz, n_samples)
    return out


def impulse_excitation(cases: Sequence[BearingCase], start_s: float, n_samples: int, fs_hz: float,
                       compliance_gain: Sequence[float] | None = None) -> np.ndarray:
    """:func:`record_excitation` of every case, shape ``(N, n_samples)`` (m/s^2)."""
    gains = [1.0] * len(cases) if compliance_gain is None else compliance_gain
    return np.stack([record_excitation(case, start_s, n_samples, fs_hz, gain)
                     for case, gain in zip(cases, gains, strict=True)])
