"""``ballpass simulate``: its options as a bearing case and a record spec (mm, deg, rpm in;
SI inside), the record simulated and written with its JSON and a summary printed."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from .errors import InputError
from .fileio import atomic_path, check_new_file
from .jsontext import json_text
from .sidecar import check_sidecar_owner
from .simulate.dynamics import BearingCase, Defect
from .simulate.export import RECORD_SUFFIXES, UNIT_COLUMNS, describe_case, plot_signal, write_record
from .simulate.geometry import BearingGeometry
from .simulate.integrator import DEFAULT_TRANSIENT_S, simulate
from .simulate.records import RecordSpec, Resonance, synthesize

REALISM_OPTIONS = ("model", "resonance", "slip_jitter", "cage_slip", "speed_fluctuation",
                   "shaft_harmonics", "line_frequency", "line_level", "spikes", "snr",
                   "noise_colour", "units", "rub")
"""The options that render the housing-accelerometer chain when any of them is given."""
RESONANCE_DAMPING_RATIO = 0.05
"""Damping ratio of a ``--resonance`` given by its centre frequency alone."""


def case_from_args(args: argparse.Namespace, geometry: BearingGeometry) -> BearingCase:
    """The :class:`BearingCase` described by ``ballpass simulate``'s options (mm, deg, rpm)."""
    if args.fault == "none":
        defect = Defect()
    else:
        depth_model = args.depth_model or ("geometric" if args.realistic else "paper")
        defect = Defect(args.fault, args.size * 1e-3, args.depth * 1e-3, math.radians(args.angle),
                        depth_model)
    phase = float(np.random.default_rng(args.seed).uniform(0, 2 * math.pi))
    return BearingCase(geometry, args.rpm / 60.0, args.load, defect, initial_phase_rad=phase)


def check_record_suffix(path: Path) -> None:
    """Refuse an ``--out`` name whose extension is not a format written here."""
    if path.suffix.lower() not in RECORD_SUFFIXES:
        raise InputError(f"{path}: --out must end in {', '.join(RECORD_SUFFIXES)} (the format is "
                         "chosen by the extension)")


def _parse_levels(text: str, what: str) -> tuple[float, ...]:
    try:
        levels = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise InputError(f"{what} must be comma-separated numbers, got {text!r}") from None
    return levels


def _parse_resonance(text: str) -> Resonance:
    parts = text.split(":")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        raise InputError(f"--resonance takes HZ[:ZETA[:GAIN]], got {text!r}") from None
    if not 1 <= len(values) <= 3:
        raise InputError(f"--resonance takes HZ[:ZETA[:GAIN]], got {text!r}")
    return Resonance(*values) if len(values) > 1 else Resonance(values[0], RESONANCE_DAMPING_RATIO)


def _parse_rub(text: str) -> dict[str, float]:
    """``--rub LEVEL[:ORDER]``: the rub impacts' rms over the bearing signal's, and how many fall
    per shaft turn (default 0.5)."""
    try:
        values = [float(v) for v in text.split(":")]
    except ValueError:
        raise InputError(f"--rub takes LEVEL[:ORDER], e.g. 1:0.5, got {text!r}") from None
    if not 1 <= len(values) <= 2:
        raise InputError(f"--rub takes LEVEL[:ORDER], e.g. 1:0.5, got {text!r}")
    return {"rub_level": values[0], **({"rub_order": values[1]} if len(values) == 2 else {})}


def wants_realism(args: argparse.Namespace) -> bool:
    """True when any realism option is given, or the fault needs the extended model."""
    given = any(getattr(args, name) not in (None, [], False) for name in REALISM_OPTIONS)
    return given or args.realistic or args.fault == "ball"


def spec_from_args(args: argparse.Namespace, case: BearingCase) -> RecordSpec:
    """The :class:`RecordSpec` of ``ballpass simulate``'s realism options (unset: off)."""
    fault = {"none": "healthy"}.get(args.fault, args.fault)
    d = case.defect
    explicit = {
        "slip_jitter": args.slip_jitter, "cage_slip": args.cage_slip,
        "speed_fluctuation": args.speed_fluctuation, "line_frequency_hz": args.line_frequency,
        "line_level": args.line_level, "spike_rate_hz": args.spikes, "snr_db": args.snr,
        "noise_colour": args.noise_colour, "units": args.units, "model": args.model,
    }
    if args.shaft_harmonics is not None:
        explicit["shaft_harmonic_levels"] = _parse_levels(args.shaft_harmonics, "--shaft-harmonics")
    if args.resonance:
        explicit["resonances"] = tuple(_parse_resonance(r) for r in args.resonance)
    if args.rub is not None:
        explicit.update(_parse_rub(args.rub))
    explicit = {k: v for k, v in explicit.items() if v is not None}
    base = dict(
        fault=fault, geometry=case.geometry, shaft_hz=case.shaft_hz, load_n=case.load_n,
        model="2dof", defect_length_m=d.length_m, defect_depth_m=d.depth_m,
        defect_angle_rad=d.angle_rad, depth_model=d.depth_model,
        initial_phase_rad=case.initial_phase_rad, seed=args.seed,
    )
    if args.realistic:
        from .datasets.sampling import realistic_spec  # draws the training-set nuisances

        return realistic_spec({**base, **explicit}, seed=args.seed)
    return RecordSpec(**{**base, **explicit})


def write_simulation(args: argparse.Namespace, geometry: BearingGeometry) -> None:
    """Run ``ballpass simulate``: simulate, write CSV + JSON (+ PNG), print a summary."""
    out: Path = args.out
    check_record_suffix(out)
    sidecar = out.with_suffix(".json")
    check_sidecar_owner(sidecar, out, args.force)
    for path in [out, sidecar] + ([args.plot] if args.plot else []):
        check_new_file(path, args.force)
    case = case_from_args(args, geometry)
    if wants_realism(args):
        spec = spec_from_args(args, case)
        signal = synthesize([spec], args.fs, args.duration, engine=args.engine)[0]
        unit, model, snr_db = spec.units, spec.model, spec.snr_db
        extra = {"model": spec.model, "record": spec.to_row()}
    else:
        sim = simulate(case, fs_hz=args.fs, duration_s=args.duration, engine=args.engine)
        signal, unit, model = sim.acceleration_m_s2[0], "m/s^2", f"2dof ({sim.engine} engine)"
        snr_db = math.inf
        extra = {"model": "2dof", "engine": sim.engine}
    time_s = DEFAULT_TRANSIENT_S + np.arange(len(signal)) / args.fs
    write_record(out, time_s, signal, UNIT_COLUMNS[unit], args.fs)
    meta = {"data_file": out.name, **describe_case(case, args.fs, len(signal)), **extra, "units": unit}
    with atomic_path(sidecar) as tmp:
        tmp.write_text(json_text(meta, indent=2, default=str) + "\n")
    if args.plot:
        plot_signal(args.plot, time_s, signal, unit, case)
    freqs = meta["fault_frequencies_hz"]
    print(f"wrote {out} ({len(signal)} samples at {args.fs:g} Hz, {model} model) and {sidecar}")
    defect = case.defect
    print(f"{geometry.describe()}; {args.rpm:g} rpm, {args.load:g} N; defect {defect.location}"
          + (f" {args.size:g} mm x {meta['defect']['effective_depth_m'] * 1e3:.4g} mm deep "
             f"({defect.depth_model} depth) at {args.angle:g} deg"
             if defect.location != "none" else ""))
    print(f"rms {np.sqrt(np.mean((signal - signal.mean()) ** 2)):.3g} {unit}; "
          f"BPFO {freqs['bpfo']:.2f} Hz, BPFI {freqs['bpfi']:.2f} Hz, "
          f"2xBSF {freqs['two_bsf']:.2f} Hz, FTF {freqs['ftf']:.2f} Hz")
    if args.plot:
        print(f"plot: {args.plot}")
    if not math.isfinite(snr_db):
        print("note: no measurement noise (give --snr DB, or --realistic for every nuisance): not a "
              "recording to diagnose (a sound bearing's ball-pass vibration reads as an outer-race comb)")
