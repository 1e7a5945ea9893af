"""Labelled, realistic records: one specification per record, synthesised in batches.

CONTRACT (shared by simulate/ and datasets/; fields may be added with defaults, never renamed):
``RecordSpec`` holds every parameter of one record in SI units (m, N, Hz, rad) plus its own
integer ``seed``, so a record is reproducible whatever batch or process it is made in.
``synthesize(specs, fs_hz, duration_s) -> ndarray (N, T) float64`` renders them.
``RecordSpec.to_row() -> dict`` flattens a spec (geometry included) for the labels table, and
``RecordSpec.from_row(row)`` reads it back.

A record is rendered as the chain a housing accelerometer sees:

1. the bearing model, ``"2dof"`` (:func:`ballpass.simulate.integrator.simulate`, the start-up
   transient discarded) or ``"impulse"`` (:mod:`ballpass.simulate.impulse_model`), gives the
   direct path and the excitation (force per rotor mass) at a high rate;
2. the excitation rings the housing resonances (:mod:`ballpass.simulate.resonance`) and the
   sum is anti-alias decimated: this is the *bearing signal*, whose rms ``A`` is the reference
   of every level below;
3. confounders (:mod:`ballpass.simulate.confounders`): shaft harmonics, tones, electrical lines,
   spikes, rub or looseness impacts (through the resonances) and modulated broadband noise
   (itself through the resonances); a mass unbalance acts in the bearing model itself;
4. measurement noise at ``snr_db`` over the bearing signal (:mod:`ballpass.simulate.noise`);
5. units (m/s^2 or g) and the overall sensor ``gain``.

With every effect at its default (off) the output is the pure model: for ``"2dof"`` the paper's
rotor acceleration, with ``depth_model="paper"`` exactly (the default ``"geometric"`` caps the
depth at what a ball of that size can sink into the defect).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np

from ..errors import InputError
from ..fault_types import FaultType
from .confounders import (
    SPIKE_MIN_GAP_S,
    Tone,
    electrical_lines,
    modulated_noise,
    rub_impacts,
    shaft_harmonics,
    spikes,
    tones,
)
from .dynamics import (
    PAPER_DAMPING_N_S_PER_M,
    PAPER_ROTOR_MASS_KG,
    BearingCase,
    Defect,
    kinematic_time,
)
from .geometry import BearingGeometry
from .impulse_model import record_excitation
from .integrator import DEFAULT_TRANSIENT_S, Engine, simulate, steps_per_sample_for
from .kinematics import fault_frequencies
from .noise import noise_at_snr
from .resonance import Resonance, decimate, oversampling_factor, structural_ringing

__all__ = ["STANDARD_GRAVITY", "FaultType", "RecordSpec", "Resonance", "SignalModel", "Tone",
           "synthesize"]

SignalModel = Literal["2dof", "impulse"]
Units = Literal["m/s^2", "g"]

STANDARD_GRAVITY = 9.80665
"""m/s^2 per g."""
RECORD_START_S = DEFAULT_TRANSIENT_S
"""A record starts this long after the shaft starts turning, s (the 2-DOF start-up transient)."""
SETTLE_S = 0.1
"""The excitation is rendered this long before the record, s, so the resonances have settled."""
TAIL_SAMPLES = 64
"""Output samples rendered after the record so that the decimator has no edge inside it."""
ANTI_ALIAS_FRACTION = 0.45
"""Lines above this fraction of the sampling rate are left out, as a recorder's filter would."""
CHUNK_RECORDS = 64
"""Records integrated together by the 2-DOF model (bounds the memory of its high-rate force)."""
MAX_LEVEL = 1e6
"""Largest level relative to the bearing signal (120 dB over it; far more overflows)."""
MIN_GAIN, MAX_GAIN = 1e-9, 1e9
"""Range of the overall sensor gain."""
MAX_SNR_DB = 300.0
"""Largest finite SNR, dB: noise further down is lost in float64 rounding anyway."""
MAX_SPIKE_RATE_HZ = 1.0 / SPIKE_MIN_GAP_S
"""Spikes fall at least ``SPIKE_MIN_GAP_S`` apart."""
MAX_RESONANCE_RATIO = 10.0
"""Highest resonance centre over the sampling rate: above it the mode is far out of band, and
the excitation's oversampling would grow without bound."""

_TEXT_FIELDS = {"fault", "model", "depth_model", "units"}
_LOCATIONS = {"healthy": "none", "outer": "outer", "inner": "inner", "ball": "ball"}
# Keys of the independent random streams drawn with each record's seed.
_SHAFT, _LINE, _TONE, _SPIKE, _AM, _NOISE, _RUB = range(1, 8)


@dataclass(frozen=True)
class RecordSpec:
    """Every parameter of one simulated record (SI units); defaults switch every effect off.

    Parameters
    ----------
    fault : {"healthy", "outer", "inner", "ball"}
    geometry : BearingGeometry
    shaft_hz : float
        Nominal shaft speed, Hz.
    load_n : float
        Radial load, N.
    model : {"impulse", "2dof"}
        Phenomenological impulse model (fast) or the 2-DOF rotor of Patil et al. (2010).
    defect_length_m, defect_depth_m : float
        Defect length along the rolling direction and depth, m (0 for healthy). With
        ``depth_model="geometric"`` a depth of 0 means as deep as the ball can sink,
        ``L^2 / (4 d)``.
    defect_angle_rad : float
        Outer: position from the load direction; inner: position at t = 0; ball: spall
        orientation at t = 0, rad.
    depth_model : {"geometric", "paper"}
        ``"paper"``: the depth literally; ``"geometric"``: capped at ``L^2 / (4 d)``.
    initial_phase_rad : float
        Cage position at the start of rotation, rad.
    resonances : tuple of Resonance
        Housing and sensor modes (centre 1-6 kHz, damping ratio 0.02-0.1 are typical).
    slip_jitter : float
        Rms random ball-position error as a fraction of the ball spacing (0.005-0.02), which
        spaces the impacts irregularly (fraction of the impact period, for the impulse model).
    cage_slip : float
        Mean slip fraction: cage and ball spin turn ``(1 - cage_slip)`` times their kinematic
        speed, so BPFO, FTF and 2xBSF sit that much low (BPFI slightly high). 0.005-0.05.
    speed_fluctuation, speed_fluctuation_hz : float
        Shaft speed ``shaft_hz (1 + a sin(2 pi f_m t))``: relative amplitude ``a`` (a few %) and
        ``f_m`` (Hz).
    shaft_harmonic_levels : tuple of float
        Peak amplitudes of the lines at 1x, 2x, ... shaft, relative to the bearing signal rms
        ``A`` (unbalance, misalignment, looseness), random phases.
    line_frequency_hz, line_level : float
        Mains frequency (50 or 60 Hz; 0 none) and its line's peak amplitude over ``A``.
    line_harmonic_levels : tuple of float
        Peak amplitudes of the mains harmonics 2x, 3x, ... over ``A``.
    tones : tuple of Tone
        Gear-mesh, coupling and other lines at any (non-integer) order, with sidebands.
    spike_rate_hz, spike_level : float
        Mean rate of isolated sensor or cable spikes (1/s) and their largest peak over ``A``.
    am_noise_level, am_noise_depth, am_noise_order : float
        Broadband noise that excites the structure (through the resonances) with rms
        ``am_noise_level A``, amplitude modulated to depth ``am_noise_depth`` (0-1) at
        ``am_noise_order`` shaft orders.
    cage_noise_depth : float
        A second modulation of that noise, at the cage rate, to depth ``cage_noise_depth`` (0-1):
        a ball of slightly different diameter, or an irregular cage, loads the contacts
        unevenly once per cage revolution in every bearing, healthy ones too (Tandon &
        Choudhury 1999), so real envelope spectra often hold a cage-rate line.
    snr_db : float
        Bearing signal power over measurement-noise power in the SNR band, dB (inf: no noise).
    noise_colour : float
        Noise spectral slope: power spectral density as ``f^-noise_colour`` (0 white, 1 pink).
    snr_band_low_hz, snr_band_high_hz : float
        Band over which the SNR is defined, Hz (default: everything above DC).
    units : {"m/s^2", "g"}
        Output unit (g = 9.80665 m/s^2).
    gain : float
        Overall sensor gain applied last (dimensionless, > 0).
    compliance_gain : float
        Impulse model only: scale of the varying-compliance vibration (1 quasi-static, 0 none).
    mass_kg, damping_n_s_per_m : float
        Rotor mass (kg) and damping (N s/m); the paper's 3 kg and 200 N s/m.
    seed : int
        Seed (>= 0) of every random element of the record.
    unbalance_ratio : float
        Rotating (mass-unbalance) force over the static load, in [0, 1) (0-0.5 typical; 0 none):
        the load vector wobbles at 1x shaft, so every defect's impacts are modulated by it (an
        outer-race one too: shaft sidebands around the BPFO lines), in both signal models.
    unbalance_phase_rad : float
        Direction of the unbalance force at the start of rotation, from the load direction, rad.
    rub_level, rub_order, rub_jitter : float
        Impacts of a loose part or a rub, ringing the same resonances as the bearing: their rms
        over ``A`` (0: none), how many fall per shaft turn (0.5: every second turn, which
        fills the envelope with half orders) and their timing jitter (rms, impact periods).
    """

    fault: FaultType
    geometry: BearingGeometry
    shaft_hz: float
    load_n: float = 100.0
    model: SignalModel = "impulse"
    defect_length_m: float = 0.0
    defect_depth_m: float = 0.0
    defect_angle_rad: float = 0.0
    depth_model: Literal["paper", "geometric"] = "geometric"
    initial_phase_rad: float = 0.0
    resonances: tuple[Resonance, ...] = ()
    slip_jitter: float = 0.0
    cage_slip: float = 0.0
    speed_fluctuation: float = 0.0
    shaft_harmonic_levels: tuple[float, ...] = ()
    line_frequency_hz: float = 0.0
    line_level: float = 0.0
    spike_rate_hz: float = 0.0
    snr_db: float = math.inf
    noise_colour: float = 0.0
    units: Units = "m/s^2"
    seed: int = 0
    speed_fluctuation_hz: float = 0.5
    line_harmonic_levels: tuple[float, ...] = ()
    tones: tuple[Tone, ...] = ()
    spike_level: float = 10.0
    am_noise_level: float = 0.0
    am_noise_depth: float = 0.5
    am_noise_order: float = 1.0
    cage_noise_depth: float = 0.0
    snr_band_low_hz: float = 0.0
    snr_band_high_hz: float = math.inf
    gain: float = 1.0
    compliance_gain: float = 1.0
    mass_kg: float = PAPER_ROTOR_MASS_KG
    damping_n_s_per_m: float = PAPER_DAMPING_N_S_PER_M
    unbalance_ratio: float = 0.0
    unbalance_phase_rad: float = 0.0
    rub_level: float = 0.0
    rub_order: float = 0.5
    rub_jitter: float = 0.01

    def __post_init__(self) -> None:
        for name in ("resonances", "tones", "shaft_harmonic_levels", "line_harmonic_levels"):
            value = getattr(self, name)      # a list or an array too: stored as a tuple (hashable)
            if isinstance(value, np.ndarray):
                value = value.tolist()
            if not isinstance(value, tuple | str) and np.iterable(value):
                object.__setattr__(self, name, tuple(value))
        if self.fault not in _LOCATIONS:
            raise InputError(f"unknown fault {self.fault!r}; use one of {', '.join(_LOCATIONS)}")
        if self.model not in ("2dof", "impulse"):
            raise InputError(f"unknown signal model {self.model!r}; use '2dof' or 'impulse'")
        if self.units not in ("m/s^2", "g"):
            raise InputError(f"unknown units {self.units!r}; use 'm/s^2' or 'g'")
        if not isinstance(self.geometry, BearingGeometry):
            raise InputError(f"geometry must be a BearingGeometry, got {type(self.geometry).__name__}")
        if not (all(isinstance(r, Resonance) for r in self.resonances)
                and all(isinstance(t, Tone) for t in self.tones)):
            raise InputError("resonances must be a tuple of Resonance and tones a tuple of Tone")
        if (self.fault == "healthy") != (self.defect_length_m == 0):
            raise InputError("a healthy record has no defect length; a faulty one needs a positive one")
        for name in ("spike_rate_hz", "noise_colour", "line_frequency_hz", "am_noise_order", "rub_jitter"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise InputError(f"{name} must be a non-negative number, got {value!r}")
        if self.spike_rate_hz > MAX_SPIKE_RATE_HZ:
            raise InputError(f"spike_rate_hz {self.spike_rate_hz:.3g} /s: spikes fall at least "
                             f"{SPIKE_MIN_GAP_S:g} s apart, so at most {MAX_SPIKE_RATE_HZ:g} per second")
        self._check_levels()
        if (self.line_level or self.line_harmonic_levels) and not self.line_frequency_hz:
            raise InputError("electrical lines need line_frequency_hz (50 or 60)")
        for name in ("am_noise_depth", "cage_noise_depth"):
            if not 0 <= getattr(self, name) <= 1:
                raise InputError(f"{name} is a modulation depth in [0, 1], got {getattr(self, name)!r}")
        if not (math.isfinite(self.rub_order) and self.rub_order > 0):
            raise InputError(f"rub_order (impacts per shaft turn) must be positive, got {self.rub_order!r}")
        if math.isnan(self.snr_db) or self.snr_db == -math.inf or MAX_SNR_DB < self.snr_db < math.inf:
            raise InputError(f"snr_db must be a number up to {MAX_SNR_DB:g} dB, or inf for no noise "
                             f"(got {self.snr_db!r}); noise further down is below float precision")
        if not 0 <= self.snr_band_low_hz < self.snr_band_high_hz:
            raise InputError("the SNR band needs 0 <= snr_band_low_hz < snr_band_high_hz")
        if not MIN_GAIN <= self.gain <= MAX_GAIN:
            raise InputError(f"gain must be a number from {MIN_GAIN:g} to {MAX_GAIN:g}, got {self.gain!r}")
        self.bearing_case()  # validates the mechanical parameters

    def _check_levels(self) -> None:
        """InputError unless every level relative to the bearing signal lies in [0, MAX_LEVEL]."""
        levels = {name: (getattr(self, name),) for name in
                  ("line_level", "spike_level", "am_noise_level", "rub_level", "compliance_gain")}
        levels["shaft and line harmonic levels"] = self.shaft_harmonic_levels + self.line_harmonic_levels
        levels["tone levels"] = tuple(t.level for t in self.tones)
        levels["resonance gains"] = tuple(r.gain for r in self.resonances)
        for name, values in levels.items():
            if not all(0 <= v <= MAX_LEVEL for v in values):
                raise InputError(f"{name} must lie between 0 and {MAX_LEVEL:g} (relative to the bearing "
                                 f"signal), got {', '.join(f'{v:g}' for v in values)}")

    def defect(self) -> Defect:
        """The :class:`Defect` of this record."""
        location = _LOCATIONS[self.fault]
        if location == "none":
            return Defect()
        depth = self.defect_depth_m
        if depth == 0 and self.depth_model == "geometric":
            depth = self.defect_length_m**2 / (4 * self.geometry.ball_diameter_m)
        return Defect(location, self.defect_length_m, depth, self.defect_angle_rad, self.depth_model)

    def bearing_case(self) -> BearingCase:
        """The mechanical case both signal models run."""
        return BearingCase(
            self.geometry, self.shaft_hz, self.load_n, self.defect(),
            initial_phase_rad=self.initial_phase_rad, mass_kg=self.mass_kg,
            damping_n_s_per_m=self.damping_n_s_per_m, cage_slip=self.cage_slip,
            slip_jitter=self.slip_jitter, speed_fluctuation=self.speed_fluctuation,
            speed_fluctuation_hz=self.speed_fluctuation_hz, seed=self.seed,
            unbalance_ratio=self.unbalance_ratio, unbalance_phase_rad=self.unbalance_phase_rad,
        )

    def to_row(self) -> dict[str, Any]:
        """Flat dict of scalars for a labels table: geometry fields under their own SI names
        (``bearing`` for its name), ``resonance_<i>_hz|damping_ratio|gain``,
        ``shaft_harmonic_<k>_level``, ``line_harmonic_<h>_level`` (h >= 2) and
        ``tone_<i>_order|level|sideband_order|sideband_ratio|n_sidebands``, numbered from 1.
        """
        row: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "geometry":
                row["bearing"] = value.name
                row.update({g.name: _nan_if_none(getattr(value, g.name))
                            for g in fields(value) if g.name != "name"})
            elif f.name == "resonances":
                for i, r in enumerate(value, 1):
                    row.update({f"resonance_{i}_hz": r.centre_hz,
                                f"resonance_{i}_damping_ratio": r.damping_ratio,
                                f"resonance_{i}_gain": r.gain})
            elif f.name == "tones":
                for i, tone in enumerate(value, 1):
                    row.update({f"tone_{i}_{g.name}": getattr(tone, g.name) for g in fields(tone)})
            elif f.name in ("shaft_harmonic_levels", "line_harmonic_levels"):
                first = 1 if f.name == "shaft_harmonic_levels" else 2
                prefix = f.name.removesuffix("_levels")
                row.update({f"{prefix}_{k}_level": level for k, level in enumerate(value, first)})
            else:
                row[f.name] = value
        return row

    @classmethod
    def from_row(cls, row: Mapping[str, Any]) -> RecordSpec:
        """The spec :meth:`to_row` flattened; missing or NaN numbered columns end a list, and
        unknown columns are ignored."""
        geometry_fields = {g.name for g in fields(BearingGeometry)} - {"name"}
        geometry = BearingGeometry(
            name=str(row["bearing"]),
            **{k: _geometry_value(k, row[k]) for k in geometry_fields if k in row},
        )
        kwargs: dict[str, Any] = {"geometry": geometry}
        kwargs["resonances"] = tuple(
            Resonance(float(row[f"resonance_{i}_hz"]), float(row[f"resonance_{i}_damping_ratio"]),
                      float(row[f"resonance_{i}_gain"]))
            for i in _numbered(row, "resonance_{}_hz"))
        kwargs["tones"] = tuple(
            Tone(**{g.name: (int if g.name == "n_sidebands" else float)(row[f"tone_{i}_{g.name}"])
                    for g in fields(Tone)})
            for i in _numbered(row, "tone_{}_order"))
        kwargs["shaft_harmonic_levels"] = tuple(
            float(row[f"shaft_harmonic_{k}_level"]) for k in _numbered(row, "shaft_harmonic_{}_level"))
        kwargs["line_harmonic_levels"] = tuple(
            float(row[f"line_harmonic_{h}_level"]) for h in _numbered(row, "line_harmonic_{}_level", 2))
        for f in fields(cls):
            if f.name in kwargs or f.name not in row:
                continue
            value = row[f.name]
            kwargs[f.name] = (int(value) if f.name == "seed"
                              else str(value) if f.name in _TEXT_FIELDS else float(value))
        return cls(**kwargs)


def _nan_if_none(value: Any) -> Any:
    return math.nan if value is None else value


def _geometry_value(name: str, value: Any) -> Any:
    """A geometry field read back from a row: NaN is None (not given), ``n_balls`` an int."""
    if not _present(value):
        return None
    return int(value) if name == "n_balls" else float(value)


def _present(value: Any) -> bool:
    return value is not None and not (isinstance(value, float | np.floating) and math.isnan(value))


def _numbered(row: Mapping[str, Any], pattern: str, first: int = 1) -> range:
    """Indices ``first, first + 1, ...`` for which ``pattern.format(i)`` is a present value."""
    last = first
    while _present(row.get(pattern.format(last))):
        last += 1
    return range(first, last)


# ----------------------------------------------------------------------------- synthesis

def synthesize(specs: RecordSpec | Sequence[RecordSpec], fs_hz: float, duration_s: float,
               engine: Engine = "auto") -> np.ndarray:
    """Render records.

    Parameters
    ----------
    specs : RecordSpec or sequence of RecordSpec
        One per record; each is reproducible from its own ``seed`` whatever the batch.
    fs_hz : float
        Output sampling rate, Hz.
    duration_s : float
        Record length, s.
    engine : {"auto", "numba", "numpy", "solve_ivp"}
        Integrator of the 2-DOF records.

    Returns
    -------
    ndarray, shape (N, round(duration_s * fs_hz)), float64
        Housing acceleration in each record's ``units``, times its ``gain``.
    """
    if isinstance(specs, RecordSpec):
        specs = [specs]
    if len(specs) == 0:
        raise InputError("no records to synthesise")
    if not (math.isfinite(fs_hz) and fs_hz > 0 and math.isfinite(duration_s) and duration_s > 0):
        raise InputError("sampling rate and duration must be positive numbers")
    n = round(duration_s * fs_hz)
    if n < 2:
        raise InputError(f"{duration_s:g} s at {fs_hz:g} Hz is less than two samples")
    if any(spec.snr_band_low_hz >= fs_hz / 2 for spec in specs if math.isfinite(spec.snr_db)):
        raise InputError(f"an SNR band starts above the Nyquist frequency ({fs_hz / 2:g} Hz); lower "
                         "snr_band_low_hz or raise the sampling rate")
    top_hz = max((r.centre_hz for spec in specs for r in spec.resonances), default=0.0)
    if top_hz > MAX_RESONANCE_RATIO * fs_hz:
        raise InputError(f"a {top_hz:.3g} Hz resonance is over {MAX_RESONANCE_RATIO:g} times the sampling "
                         f"rate ({fs_hz:g} Hz), far outside what it records; give one below "
                         f"{MAX_RESONANCE_RATIO * fs_hz:g} Hz")
    groups: dict[tuple[str, int], list[int]] = defaultdict(list)
    for i, spec in enumerate(specs):
        factor = oversampling_factor(spec.resonances, fs_hz)
        if spec.model == "2dof":
            factor = steps_per_sample_for(fs_hz, at_least=factor)
        groups[(spec.model, factor)].append(i)
    out = np.empty((len(specs), n))
    for (model, factor), members in groups.items():
        for start in range(0, len(members), CHUNK_RECORDS):
            index = members[start:start + CHUNK_RECORDS]
            chunk = [specs[i] for i in index]
            bearing, noise, rub = _structural_response(chunk, model, factor, fs_hz, n, engine)
            out[index] = [_finish(spec, b, am, r, fs_hz)
                          for spec, b, am, r in zip(chunk, bearing, noise, rub, strict=True)]
    return out


def _rng(spec: RecordSpec, stream: int) -> np.random.Generator:
    return np.random.default_rng([spec.seed, stream])


def _shaft_angle(spec: RecordSpec, time_s: np.ndarray) -> np.ndarray:
    """Shaft angle (rad) at ``time_s`` from the start of rotation, with the speed fluctuation."""
    if spec.speed_fluctuation:
        time_s = kinematic_time(time_s, spec.speed_fluctuation, 2 * math.pi * spec.speed_fluctuation_hz)
    return 2 * math.pi * spec.shaft_hz * time_s


def _cage_order(spec: RecordSpec) -> float:
    """The cage rate in shaft orders, with the cage slip."""
    return fault_frequencies(spec.geometry, 1.0)["ftf"] * (1.0 - spec.cage_slip)


def _structural_response(specs: Sequence[RecordSpec], model: str, factor: int, fs_hz: float, n: int,
                         engine: Engine) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What the housing passes on, each shape (N, n).

    Returns the bearing signal (model plus resonances, m/s^2), and the amplitude-modulated
    broadband noise and the rub impacts through the same structure (each unit rms; zeros where
    the spec has none).
    """
    settle = round(SETTLE_S * fs_hz)
    total = settle + n + TAIL_SAMPLES
    start_s = RECORD_START_S - settle / fs_hz
    fine_fs = fs_hz * factor
    fine_time = start_s + np.arange(total * factor) / fine_fs
    cases = [spec.bearing_case() for spec in specs]
    bearing = np.zeros((len(specs), n))
    noise = np.zeros((len(specs), n))
    rub = np.zeros((len(specs), n))
    if model == "2dof":
        sim = simulate(cases, fs_hz, total / fs_hz, transient_s=start_s, steps_per_sample=factor,
                       engine=engine)
        bearing[:] = sim.acceleration_m_s2[:, settle:settle + n]
    # Record by record from here, so that the high-rate arrays stay in cache.
    for row, (spec, case) in enumerate(zip(specs, cases, strict=True)):
        if model == "2dof":
            force = sim.contact_force_n[row]
            sources = [-(force - force.mean()) / spec.mass_kg]
        else:
            sources = [record_excitation(case, start_s, len(fine_time), fine_fs, spec.compliance_gain)]
        if spec.am_noise_level:
            sources.append(modulated_noise(_shaft_angle(spec, fine_time), spec.am_noise_order,
                                           spec.am_noise_depth, _rng(spec, _AM),
                                           cage_order=_cage_order(spec),
                                           cage_depth=spec.cage_noise_depth))
        if spec.rub_level:
            sources.append(rub_impacts(_shaft_angle(spec, fine_time), spec.rub_order, spec.rub_jitter,
                                       _rng(spec, _RUB)))
        if len(sources) == 1 and model == "2dof" and not spec.resonances:
            continue
        sources = np.stack(sources)
        response = structural_ringing(sources, spec.resonances, fine_fs)
        # The 2-DOF direct path is its rotor acceleration, already in ``bearing``.
        first_direct = 1 if model == "2dof" else 0
        response[first_direct:] += sources[first_direct:]
        response = decimate(response, factor)[:, settle:settle + n]
        bearing[row] += response[0]
        extra = iter(response[1:])
        if spec.am_noise_level:
            noise[row] = _unit_rms(next(extra))
        if spec.rub_level:
            rub[row] = _unit_rms(next(extra))
    return bearing, noise, rub


def _unit_rms(x: np.ndarray) -> np.ndarray:
    return x / (x.std() or 1.0)


def _finish(spec: RecordSpec, bearing: np.ndarray, am_noise: np.ndarray, rub: np.ndarray,
            fs_hz: float) -> np.ndarray:
    """Confounders, noise, units and gain on one record's bearing signal (n,)."""
    n = len(bearing)
    time_s = RECORD_START_S + np.arange(n) / fs_hz
    level = float(bearing.std()) or 1.0  # an all-zero bearing signal: levels in m/s^2
    out = bearing + level * spec.am_noise_level * am_noise
    if spec.rub_level:
        out += level * spec.rub_level * rub
    top_hz = ANTI_ALIAS_FRACTION * fs_hz
    if spec.shaft_harmonic_levels or spec.tones:
        angle = _shaft_angle(spec, time_s)
        top_order = top_hz / spec.shaft_hz
        out += level * shaft_harmonics(angle, spec.shaft_harmonic_levels, _rng(spec, _SHAFT), top_order)
        out += level * tones(angle, spec.tones, _rng(spec, _TONE), top_order)
    if spec.line_frequency_hz:
        out += level * electrical_lines(time_s, spec.line_frequency_hz,
                                        (spec.line_level, *spec.line_harmonic_levels), _rng(spec, _LINE),
                                        top_hz)
    if spec.spike_rate_hz:
        out += level * spikes(n, fs_hz, spec.spike_rate_hz, spec.spike_level, _rng(spec, _SPIKE))
    out += noise_at_snr(bearing, fs_hz, spec.snr_db, spec.noise_colour, _rng(spec, _NOISE),
                        spec.snr_band_low_hz, spec.snr_band_high_hz)
    scale = spec.gain / (STANDARD_GRAVITY if spec.units == "g" else 1.0)
    return out * scale
