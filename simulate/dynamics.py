"""The 2-DOF nonlinear rotor of Patil et al. (2010): cases, packed parameters, equations.

The rotor (inner race and shaft) moves in ``x`` (along the radial load ``W``) and ``y``. Ball
``j`` sits at ``theta_j = omega_c t + 2 pi j / Z + theta_0`` and pushes back with
``F_j = K delta_j^1.5`` only while its deflection

    delta_j = x cos(theta_j) + y sin(theta_j) - Cr - h_j(t)

is positive; ``h_j`` is the half-sine depression of a defect under the ball. Then

    M x'' + c x' + sum_j F_j cos(theta_j) = W
    M y'' + c y' + sum_j F_j sin(theta_j) = 0

Three optional departures from the paper's rigid kinematics (all off by default, and then the
equations are exactly the paper's): a mean cage slip, a random time-varying jitter of each
ball's position (the slip that makes real impact trains non-periodic), and a slow sinusoidal
fluctuation of the shaft speed. With them the ball angle is

    theta_j(t) = (1 - s) omega_c tau(t) + 2 pi j / Z + theta_0 + e_j(t)

where ``tau(t) = t + a (1 - cos(w_m t)) / w_m`` is the time a shaft turning at the nominal speed
needs for the angle the fluctuating shaft (speed ``omega (1 + a sin(w_m t))``) has turned, and
``e_j`` is ball ``j``'s jitter. A ball rolls on the outer race, so a ball defect's spin angle is
its orientation plus ``(spin / cage) (theta_j(t) - theta_0)`` for its ball, ``j = 0`` (``theta_0``
the initial phase): its jitter spaces the defect's impacts irregularly too (and turns it by
``(spin / cage) e_0(0)`` at the start, a random part of its orientation).

A fourth (also off by default) is a rotating unbalance force of amplitude ``r W`` turning with
the shaft, which joins the static load on the right-hand sides:

    M x'' + c x' + sum_j F_j cos(theta_j) = W + r W cos(omega tau(t) + phi_u)
    M y'' + c y' + sum_j F_j sin(theta_j) = r W sin(omega tau(t) + phi_u)

The load vector then wobbles in magnitude and direction once per shaft turn, so the load a
fixed outer-race defect carries is modulated at 1x shaft (shaft-order sidebands around the BPFO
harmonics) and the load zone an inner-race or ball defect runs through is shifted. The
amplitude is that of the nominal speed (``m e omega^2`` with the mean ``omega``; a speed
fluctuation of a few % changes it by twice that, which is neglected).

As in the paper, the contact angle enters the kinematics and the Hertz curvatures only: the
radial deflection is taken as the contact's normal approach, where an angled contact would give
``K cos^2.5(alpha)`` radially (0.92 K for the ZA-2115's 15.17 deg, 1 for the deep-groove
bearings at 0 deg).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.signal import lfilter

from ..errors import InputError
from ._kernel import BALL_DEFECT, INNER_DEFECT, NO_DEFECT, OUTER_DEFECT, catmull_rom, kinematic_time
from .geometry import BearingGeometry
from .hertz import BALL_EXPONENT, load_deflection_constant
from .kinematics import fault_orders

DefectLocation = Literal["none", "outer", "inner", "ball"]
DepthModel = Literal["paper", "geometric"]
DEFECT_CODES: dict[str, int] = {"none": NO_DEFECT, "outer": OUTER_DEFECT, "inner": INNER_DEFECT,
                                "ball": BALL_DEFECT}

PAPER_ROTOR_MASS_KG = 3.0
PAPER_DAMPING_N_S_PER_M = 200.0
MAX_LOAD_N = 1e7
"""Largest radial load accepted, N (10 MN: beyond any rolling-element bearing's rating)."""
PAPER_INITIAL_DISPLACEMENT_M = 1e-6
MAX_SLIP_JITTER = 0.1
"""Largest slip jitter accepted (fraction of the ball spacing); beyond it balls would collide."""
JITTER_KNOTS_PER_CORRELATION = 4
"""Knots of the jitter process per correlation time (one ball-pass period)."""


@dataclass(frozen=True)
class Defect:
    """A localized defect: a circumferential half-sine depression.

    Parameters
    ----------
    location : {"none", "outer", "inner", "ball"}
        Which surface carries it. An outer-race defect is fixed; an inner-race one turns with
        the shaft; a ball defect spins with the ball and strikes both races.
    length_m : float
        Length along the rolling direction, m.
    depth_m : float
        Depth of the depression, m (the paper uses 0.1 mm).
    angle_rad : float
        Outer: fixed position from the load direction, rad (0 = under the load, the middle of
        the load zone). Inner: position at t = 0. Ball: orientation of the spall at t = 0, turned
        further by its ball's initial slip jitter (``(spin / cage) e_0(0)``) when it jitters.
    depth_model : {"geometric", "paper"}
        ``"paper"`` uses ``depth_m`` literally; ``"geometric"`` caps it at ``L^2 / (4 d)``,
        the most a ball of diameter ``d`` can sink into a pit of length ``L`` in a flat
        surface. The curvature of the races is left out: it deepens the cap by a factor
        ``1 + d / D_i`` on the convex inner race and makes it ``1 - d / D_o`` on the concave outer
        one (6305: +35 % and -21 %).
    """

    location: DefectLocation = "none"
    length_m: float = 0.0
    depth_m: float = 0.0
    angle_rad: float = 0.0
    depth_model: DepthModel = "geometric"

    def __post_init__(self) -> None:
        if self.location not in DEFECT_CODES:
            raise InputError(
                f"unknown defect location {self.location!r}; use one of {', '.join(DEFECT_CODES)}"
            )
        if self.depth_model not in ("paper", "geometric"):
            raise InputError(f"depth model must be 'paper' or 'geometric', got {self.depth_model!r}")
        if self.location != "none" and not (self.length_m > 0 and self.depth_m > 0):
            raise InputError("a defect needs a positive length and depth")
        if not all(map(math.isfinite, (self.length_m, self.depth_m, self.angle_rad))):
            raise InputError("a defect's length, depth and angle must be finite numbers")

    def effective_depth_m(self, ball_diameter_m: float) -> float:
        """The depth the ball actually drops, m, under the chosen depth model."""
        if self.location == "none":
            return 0.0
        if self.depth_model == "paper":
            return self.depth_m
        return min(self.depth_m, self.length_m**2 / (4 * ball_diameter_m))

    def angular_width_rad(self, geometry: BearingGeometry) -> float:
        """Angular extent ``phi = L / R`` of the defect on its surface, rad."""
        radius = {
            "none": math.inf,
            "outer": geometry.outer_race_diameter_m / 2,
            "inner": geometry.inner_race_diameter_m / 2,
            "ball": geometry.ball_diameter_m / 2,
        }[self.location]
        return self.length_m / radius


HEALTHY = Defect()


@dataclass(frozen=True)
class BearingCase:
    """One simulation: a bearing running at a speed under a load, with or without a defect.

    Parameters
    ----------
    geometry : BearingGeometry
    shaft_hz : float
        Shaft (inner-race) rotation frequency, Hz (rpm / 60).
    load_n : float
        Radial load ``W`` along x, N.
    defect : Defect
    initial_phase_rad : float
        Cage position ``theta_0`` at t = 0, rad: the ensemble seed of the chaotic response.
    mass_kg, damping_n_s_per_m : float
        Rotor mass ``M`` (kg) and viscous damping ``c`` (N s/m); the paper's 3 kg and 200 N s/m.
    cage_slip : float
        Mean slip fraction ``s`` in [0, 1): the cage turns at ``(1 - s)`` times its kinematic
        speed, so the outer-race defect lines sit a fraction ``s`` low (the inner-race ones
        rise slightly, to ``Z (fr - (1 - s) FTF)``). The balls roll without sliding on the
        outer race, so their spin slows by the same fraction.
    slip_jitter : float
        Rms of each ball's random angular position error, as a fraction of the ball spacing
        ``2 pi / Z`` (0.005-0.02 is realistic; 0 = rigid cage). Each ball follows its own
        stationary AR(1) process with a correlation time of one ball-pass period
        (:func:`jitter_knots`), so successive impacts are spaced irregularly, by about
        ``sqrt(2) slip_jitter`` of the mean spacing (rms), and the signal is not periodic.
    speed_fluctuation : float
        Relative amplitude ``a`` in [0, 1) of a sinusoidal shaft-speed variation: the shaft
        turns at ``omega (1 + a sin(2 pi f_m t))``.
    speed_fluctuation_hz : float
        Frequency ``f_m`` of that variation, Hz.
    seed : int
        Seed of the jitter process (non-negative); equal seeds give identical records.
    unbalance_ratio : float
        Amplitude ``r`` in [0, 1) of a rotating (mass-unbalance) force over the static load
        ``W`` (dimensionless; 0-0.5 is typical, 0 = none). The force ``r W`` turns with the
        shaft, at the shaft angle that also carries an inner-race defect.
    unbalance_phase_rad : float
        Direction of the unbalance force at t = 0 from the load direction (x), rad.
    """

    geometry: BearingGeometry
    shaft_hz: float
    load_n: float
    defect: Defect = field(default=HEALTHY)
    initial_phase_rad: float = 0.0
    mass_kg: float = PAPER_ROTOR_MASS_KG
    damping_n_s_per_m: float = PAPER_DAMPING_N_S_PER_M
    cage_slip: float = 0.0
    slip_jitter: float = 0.0
    speed_fluctuation: float = 0.0
    speed_fluctuation_hz: float = 0.5
    seed: int = 0
    unbalance_ratio: float = 0.0
    unbalance_phase_rad: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.shaft_hz) and self.shaft_hz > 0):
            raise InputError(f"shaft speed must be positive, got {self.shaft_hz * 60:g} rpm")
        if not 0 < self.load_n <= MAX_LOAD_N:
            raise InputError(f"radial load must lie between 0 and {MAX_LOAD_N:g} N, got {self.load_n:g} N")
        if not (0 < self.mass_kg < math.inf and 0 <= self.damping_n_s_per_m < math.inf):
            raise InputError("rotor mass must be a positive number and damping a non-negative one")
        if not math.isfinite(self.initial_phase_rad):
            raise InputError(f"initial phase must be a finite angle, got {self.initial_phase_rad!r} rad")
        self._check_defect_fits()
        if not (0.0 <= self.cage_slip < 1.0):
            raise InputError(f"cage slip is a fraction in [0, 1), got {self.cage_slip!r}")
        if not (0.0 <= self.slip_jitter <= MAX_SLIP_JITTER):
            raise InputError(
                f"slip jitter is a fraction of the ball spacing in [0, {MAX_SLIP_JITTER}], "
                f"got {self.slip_jitter!r}"
            )
        if not (0.0 <= self.speed_fluctuation < 1.0):
            raise InputError(
                f"speed fluctuation is a relative amplitude in [0, 1), got {self.speed_fluctuation!r}"
            )
        if not (math.isfinite(self.speed_fluctuation_hz) and self.speed_fluctuation_hz > 0):
            raise InputError(
                f"speed fluctuation frequency must be positive, got {self.speed_fluctuation_hz!r} Hz"
            )
        if not (isinstance(self.seed, int | np.integer) and self.seed >= 0):
            raise InputError(f"seed must be a non-negative integer, got {self.seed!r}")
        if not (0.0 <= self.unbalance_ratio < 1.0):
            raise InputError(
                f"unbalance ratio is the rotating force over the static load, in [0, 1), "
                f"got {self.unbalance_ratio!r}"
            )
        if not math.isfinite(self.unbalance_phase_rad):
            raise InputError(f"unbalance phase must be a finite angle, got {self.unbalance_phase_rad!r} rad")

    def _check_defect_fits(self) -> None:
        """InputError for a defect the model cannot describe: as long as the ball (a ball
        defect) or as the spacing of the balls on its race, or deeper than the ball's radius."""
        g, d = self.geometry, self.defect
        if d.location == "none":
            return
        ball_mm = g.ball_diameter_m * 1e3
        limit_mm, what = (ball_mm, "the ball's diameter") if d.location == "ball" else (
            np.pi * (g.outer_race_diameter_m if d.location == "outer" else g.inner_race_diameter_m)
            * 1e3 / g.n_balls, "the spacing of the balls on that race")
        if d.length_m * 1e3 >= limit_mm:
            part = "a ball" if d.location == "ball" else f"an {d.location}-race"
            raise InputError(f"{part} defect of {d.length_m * 1e3:g} mm is not shorter than {what}, "
                             f"{limit_mm:.4g} mm; the model describes one ball in a localized defect")
        if d.effective_depth_m(g.ball_diameter_m) >= g.ball_diameter_m / 2:
            raise InputError(f"a defect {d.depth_m * 1e3:g} mm deep is as deep as the ball's radius "
                             f"({ball_mm / 2:.4g} mm); give a shallower --depth")


@dataclass(frozen=True)
class PackedCases:
    """A batch of cases as flat arrays (one entry per record), ready for the integrators.

    Angular speeds are in rad/s, lengths in m, forces in N, ``stiffness`` in N/m^1.5 (the
    load-deflection constant K), ``damping`` in N s/m; ``defect_code`` follows
    :data:`DEFECT_CODES`. Records may have different ball counts (``n_balls``). ``cage_rad_s``
    and ``spin_rad_s`` include the cage slip. ``unbalance_n`` is the amplitude ``r W`` of the
    rotating force (N). ``jitter_knots_rad`` has shape ``(N, Zmax, K)``
    (``K = 0`` when no record jitters): each ball's position error (rad) at the knot times
    ``(k - 1) jitter_dt_s``, see :func:`jitter_knots`.
    """

    shaft_rad_s: np.ndarray
    cage_rad_s: np.ndarray
    spin_rad_s: np.ndarray
    stiffness: np.ndarray
    clearance_m: np.ndarray
    load_n: np.ndarray
    mass_kg: np.ndarray
    damping: np.ndarray
    n_balls: np.ndarray
    initial_phase_rad: np.ndarray
    defect_code: np.ndarray
    defect_width_rad: np.ndarray
    defect_depth_m: np.ndarray
    defect_angle_rad: np.ndarray
    speed_fluctuation: np.ndarray
    speed_fluctuation_rad_s: np.ndarray
    unbalance_n: np.ndarray
    unbalance_phase_rad: np.ndarray
    jitter_dt_s: np.ndarray
    jitter_knots_rad: np.ndarray

    def __len__(self) -> int:
        return len(self.shaft_rad_s)

    def select(self, index: np.ndarray | slice) -> PackedCases:
        """The records at ``index``."""
        return PackedCases(**{k: v[index] for k, v in self.__dict__.items()})

    def repeat_first(self, n: int) -> PackedCases:
        """The first record ``n`` times, as read-only views (no copy of the jitter knots)."""
        return PackedCases(**{k: np.broadcast_to(v[:1], (n, *v.shape[1:]))
                              for k, v in self.__dict__.items()})


def jitter_knots(case: BearingCase, horizon_s: float) -> tuple[np.ndarray, float]:
    """Knots of each ball's slip jitter, from ``case.seed``: shape ``(Z, K)`` (rad) and spacing (s).

    Every ball follows a stationary AR(1) process of rms ``slip_jitter 2 pi / Z`` with a
    correlation time of one ball-pass period ``T = 2 pi / (Z omega_c)``; it is sampled every
    ``T / JITTER_KNOTS_PER_CORRELATION`` and the integrators interpolate it with a Catmull-Rom
    cubic (:func:`catmull_rom`), so the ball angle stays smooth in time. Knot ``k`` sits at
    ``t = (k - 1) dt``; the knots cover ``[0, horizon_s]`` plus the interpolation's neighbours.
    The random numbers are drawn knot by knot, so a longer horizon extends the same process.
    """
    z = case.geometry.n_balls
    cage = fault_orders(case.geometry).ftf * 2 * math.pi * case.shaft_hz * (1 - case.cage_slip)
    dt = 2 * math.pi / (z * cage) / JITTER_KNOTS_PER_CORRELATION
    n_knots = math.ceil(horizon_s / dt) + 4
    white = np.random.default_rng(case.seed).standard_normal((n_knots, z))
    a = math.exp(-1.0 / JITTER_KNOTS_PER_CORRELATION)
    # e[0] = w[0]; e[k] = a e[k-1] + sqrt(1 - a^2) w[k]: unit variance at every knot.
    process, _ = lfilter([math.sqrt(1 - a * a)], [1.0, -a], white, axis=0,
                         zi=(1 - math.sqrt(1 - a * a)) * white[:1])
    return case.slip_jitter * 2 * math.pi / z * process.T, dt


def pack_cases(cases: Sequence[BearingCase], horizon_s: float) -> PackedCases:
    """Flatten ``cases`` into :class:`PackedCases`; ``horizon_s`` (s) is how long the
    integrators will run, which the jitter knots must cover.
    """
    if len(cases) == 0:
        raise InputError("no cases to simulate")
    rows = [_packed_row(case) for case in cases]
    arrays = {
        name: np.asarray([row[name] for row in rows],
                         dtype=np.int64 if name in ("n_balls", "defect_code") else float)
        for name in rows[0]
    }
    arrays["jitter_dt_s"], arrays["jitter_knots_rad"] = _stack_jitter(cases, horizon_s)
    return PackedCases(**arrays)


def _packed_row(case: BearingCase) -> dict[str, float | int]:
    """One case's :class:`PackedCases` fields, jitter aside, by name."""
    g, defect = case.geometry, case.defect
    orders = fault_orders(g)
    omega = 2 * math.pi * case.shaft_hz
    rolling = 1.0 - case.cage_slip
    return {
        "shaft_rad_s": omega, "cage_rad_s": orders.ftf * omega * rolling,
        "spin_rad_s": orders.bsf * omega * rolling, "stiffness": load_deflection_constant(g),
        "clearance_m": g.radial_clearance_m, "load_n": case.load_n, "mass_kg": case.mass_kg,
        "damping": case.damping_n_s_per_m, "n_balls": g.n_balls,
        "initial_phase_rad": case.initial_phase_rad, "defect_code": DEFECT_CODES[defect.location],
        "defect_width_rad": defect.angular_width_rad(g) if defect.location != "none" else 0.0,
        "defect_depth_m": defect.effective_depth_m(g.ball_diameter_m),
        "defect_angle_rad": defect.angle_rad, "speed_fluctuation": case.speed_fluctuation,
        "speed_fluctuation_rad_s": 2 * math.pi * case.speed_fluctuation_hz,
        "unbalance_n": case.unbalance_ratio * case.load_n,
        "unbalance_phase_rad": case.unbalance_phase_rad,
    }


def _stack_jitter(cases: Sequence[BearingCase], horizon_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Knot spacings ``(N,)`` (0 where a case does not jitter) and knots ``(N, Zmax, K)``,
    each record's knots padded with its last value.
    """
    z_max = max(case.geometry.n_balls for case in cases)
    per_case = [jitter_knots(case, horizon_s) if case.slip_jitter > 0 else None for case in cases]
    n_knots = max((knots.shape[1] for knots, _ in filter(None, per_case)), default=0)
    spacing = np.zeros(len(cases))
    stacked = np.zeros((len(cases), z_max, n_knots))
    for r, item in enumerate(per_case):
        if item is not None:
            knots, spacing[r] = item
            stacked[r, :knots.shape[0]] = np.pad(knots, ((0, 0), (0, n_knots - knots.shape[1])),
                                                 mode="edge")
    return spacing, stacked


def ball_jitter_rad(p: PackedCases, t: float | np.ndarray) -> np.ndarray:
    """Each ball's slip jitter ``e_j(t)`` (rad), shape ``(N, Zmax)``, interpolated from the
    knots; held at the last knot beyond the horizon. ``t`` is a scalar or shape ``(N,)``.
    """
    n_knots = p.jitter_knots_rad.shape[2]
    if n_knots == 0:
        return np.zeros(p.jitter_knots_rad.shape[:2])
    spacing = np.where(p.jitter_dt_s > 0, p.jitter_dt_s, 1.0)
    u = np.asarray(t, dtype=float) / spacing + 1.0
    i = np.clip(np.floor(u).astype(np.int64), 1, n_knots - 3)
    f = np.clip(u - i, 0.0, 1.0)[:, None]
    p0, p1, p2, p3 = (np.take_along_axis(p.jitter_knots_rad, (i + m)[:, None, None], axis=2)[..., 0]
                      for m in (-1, 0, 1, 2))
    return catmull_rom(p0, p1, p2, p3, f)


def defect_relief(p: PackedCases, ball_angle: np.ndarray, tau: float | np.ndarray) -> np.ndarray:
    """Depth ``h_j`` (m) by which each ball sinks into the defect.

    ``ball_angle`` has shape ``(N, Zmax)``; returns the same shape. ``tau`` is the kinematic
    time (s, :func:`kinematic_time`; the time itself without speed fluctuation), a scalar or
    one per record, shape ``(N,)``: it turns the inner race and spins the balls.
    """
    two_pi = 2 * math.pi
    relief = np.zeros_like(ball_angle)
    code = p.defect_code
    safe_width = np.where(p.defect_width_rad > 0, p.defect_width_rad, 1.0)
    races = (code == OUTER_DEFECT) | (code == INNER_DEFECT)
    if np.any(races):
        race_position = np.where(code == INNER_DEFECT, p.defect_angle_rad + p.shaft_rad_s * tau,
                                 p.defect_angle_rad)
        psi = np.mod(ball_angle - race_position[:, None], two_pi)
        on_race = races[:, None] & (psi < p.defect_width_rad[:, None])
        relief = np.where(on_race,
                          p.defect_depth_m[:, None] * np.sin(np.pi * psi / safe_width[:, None]),
                          relief)
    if np.any(code == BALL_DEFECT):
        # A spall on ball 0, facing the outer race at spin angle 0 and the inner at pi. Rolling
        # on the outer race, the ball spins Do / d = spin / cage radians per radian it travels,
        # its jitter included, so a skidding ball's impacts are as irregular as its travel.
        travel = ball_angle[:, 0] - p.initial_phase_rad
        spin = p.defect_angle_rad + p.spin_rad_s / p.cage_rad_s * travel
        for offset in (0.0, math.pi):
            psi_b = np.mod(spin - offset, two_pi)
            hit = (code == BALL_DEFECT) & (psi_b < p.defect_width_rad)
            relief[:, 0] = np.where(hit, p.defect_depth_m * np.sin(np.pi * psi_b / safe_width),
                                    relief[:, 0])
    return relief


def applied_force(p: PackedCases, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """External force on the rotor, N: the static load plus the rotating unbalance force.

    ``tau`` is the kinematic time (s, :func:`kinematic_time`), shape ``(N,)``; returns the x and
    y components, each shape ``(N,)``: ``W + r W cos(omega tau + phi_u)`` and
    ``r W sin(omega tau + phi_u)`` (exactly ``W`` and 0 without unbalance).
    """
    angle = p.shaft_rad_s * tau + p.unbalance_phase_rad
    return p.load_n + p.unbalance_n * np.cos(angle), p.unbalance_n * np.sin(angle)


def rotor_derivatives(
    t: float | np.ndarray, state: np.ndarray, p: PackedCases
) -> tuple[np.ndarray, np.ndarray]:
    """Time derivative of the state ``(x, x', y, y')`` for a batch, and the x contact force.

    Parameters
    ----------
    t : float or ndarray, shape (N,)
        Time, s (one for the batch, or one per record).
    state : ndarray, shape (N, 4)
        Displacements (m) and velocities (m/s).
    p : PackedCases

    Returns
    -------
    derivative : ndarray, shape (N, 4)
    force_x_n : ndarray, shape (N,)
        ``sum_j F_j cos(theta_j)``: the contact force the outer race (housing) receives, N.
    """
    z_max = int(p.n_balls.max())
    j = np.arange(z_max)
    present = j[None, :] < p.n_balls[:, None]
    tau = kinematic_time(np.asarray(t, dtype=float), p.speed_fluctuation, p.speed_fluctuation_rad_s)
    ball_angle = (p.cage_rad_s[:, None] * tau[:, None]
                  + p.initial_phase_rad[:, None]
                  + 2 * np.pi * j[None, :] / p.n_balls[:, None]
                  + ball_jitter_rad(p, t))
    cos_a, sin_a = np.cos(ball_angle), np.sin(ball_angle)
    x, vx, y, vy = state.T
    deflection = (x[:, None] * cos_a + y[:, None] * sin_a - p.clearance_m[:, None]
                  - defect_relief(p, ball_angle, tau))
    compressed = present & (deflection > 0)
    force = np.where(compressed, p.stiffness[:, None] * np.abs(deflection) ** BALL_EXPONENT, 0.0)
    fx = (force * cos_a).sum(axis=1)
    fy = (force * sin_a).sum(axis=1)
    px, py = applied_force(p, tau)
    ax = (px - p.damping * vx - fx) / p.mass_kg
    ay = (py - p.damping * vy - fy) / p.mass_kg
    return np.stack([vx, ax, vy, ay], axis=1), fx


def initial_state(n_records: int) -> np.ndarray:
    """The paper's start: ``x0 = y0 = 1e-6`` m at rest, shape ``(N, 4)``."""
    state = np.zeros((n_records, 4))
    state[:, 0] = state[:, 2] = PAPER_INITIAL_DISPLACEMENT_M
    return state
