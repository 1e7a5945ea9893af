"""Write a simulated record as CSV, .npy or WAV (plus a JSON of its parameters and an optional PNG)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy.io import wavfile

from .. import __version__
from ..errors import InputError
from ..fault_types import FAMILY_OF_FAULT
from ..fileio import atomic_path, check_new_file
from ..jsontext import json_text
from .dynamics import BearingCase, Defect
from .geometry import BearingGeometry
from .integrator import DEFAULT_TRANSIENT_S, simulate
from .kinematics import fault_frequencies
from .records import RecordSpec, Resonance, synthesize

UNIT_COLUMNS = {"m/s^2": "acceleration_m_s2", "g": "acceleration_g"}
REALISM_OPTIONS = ("model", "resonance", "slip_jitter", "cage_slip", "speed_fluctuation",
                   "shaft_harmonics", "line_frequency", "line_level", "spikes", "snr",
                   "noise_colour", "units", "rub")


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


RECORD_SUFFIXES = (".csv", ".txt", ".npy", ".wav")
"""Formats ``ballpass simulate --out`` writes, by extension (the ones ``diagnose`` reads)."""


def check_record_suffix(path: Path) -> None:
    """Refuse an ``--out`` name whose extension is not a format written here."""
    if path.suffix.lower() not in RECORD_SUFFIXES:
        raise InputError(f"{path}: --out must end in {', '.join(RECORD_SUFFIXES)} (the format is "
                         "chosen by the extension)")


def write_record(path: Path, time_s: np.ndarray, signal: np.ndarray, column: str, fs_hz: float) -> None:
    """One record, written atomically: CSV/TXT ``time_s,<column>`` rows, a float64 ``.npy`` of
    the signal, or a 32-bit float WAV at ``fs_hz`` (the JSON beside either gives the rate too)."""
    suffix = path.suffix.lower()
    with atomic_path(path) as tmp:
        if suffix == ".npy":
            with open(tmp, "wb") as handle:
                np.save(handle, np.asarray(signal, dtype=np.float64))
        elif suffix == ".wav":
            wavfile.write(tmp, round(fs_hz), np.asarray(signal, dtype=np.float32))
        else:
            np.savetxt(tmp, np.column_stack([time_s, signal]), delimiter=",",
                       header=f"time_s,{column}", comments="", fmt="%.9g")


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
    return Resonance(*values) if len(values) > 1 else Resonance(values[0], 0.05)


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
        from ..datasets.sampling import realistic_spec  # draws the training-set nuisances

        return realistic_spec({**base, **explicit}, seed=args.seed)
    return RecordSpec(**{**base, **explicit})


def describe_case(case: BearingCase, fs_hz: float, n_samples: int) -> dict:
    """Everything needed to regenerate the record, in SI units (a JSON beside the CSV)."""
    g, d = case.geometry, case.defect
    return {
        "ballpass_version": __version__,
        "fs_hz": fs_hz,
        "duration_s": n_samples / fs_hz,
        "bearing": g.name,
        "geometry": {k: getattr(g, k) for k in g.__dataclass_fields__},
        "shaft_hz": case.shaft_hz,
        "load_n": case.load_n,
        "defect": {"location": d.location, "length_m": d.length_m, "depth_m": d.depth_m,
                   "effective_depth_m": d.effective_depth_m(g.ball_diameter_m),
                   "angle_rad": d.angle_rad, "depth_model": d.depth_model},
        "initial_phase_rad": case.initial_phase_rad,
        "fault_frequencies_hz": fault_frequencies(g, case.shaft_hz),
    }


def plot_signal(path: Path, time_s: np.ndarray, signal: np.ndarray, unit: str,
                case: BearingCase) -> None:
    """PNG: the time signal and its amplitude spectrum with the fault lines marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fs_hz = 1.0 / (time_s[1] - time_s[0])
    spectrum = np.abs(np.fft.rfft(signal - signal.mean())) * 2 / len(signal)
    freqs = np.fft.rfftfreq(len(signal), 1 / fs_hz)
    lines = fault_frequencies(case.geometry, case.shaft_hz)
    fig, (ax_t, ax_f) = plt.subplots(2, 1, figsize=(9, 6), constrained_layout=True)
    ax_t.plot(time_s, signal, lw=0.6)
    ax_t.set(xlabel="time (s)", ylabel=f"acceleration ({unit})",
             title=f"{case.geometry.name}, {case.shaft_hz * 60:g} rpm, {case.load_n:g} N, "
                   f"defect: {case.defect.location}")
    ax_f.plot(freqs, spectrum, lw=0.7)
    key = FAMILY_OF_FAULT.get(case.defect.location, "bpfo")
    for k in range(1, 11):
        ax_f.axvline(k * lines[key], color="tab:red", lw=0.5, alpha=0.5)
    ax_f.set(xlim=(0, min(fs_hz / 2, 12 * lines[key])), xlabel="frequency (Hz)",
             ylabel=f"amplitude ({unit})",
             title=f"spectrum; red: k x {key.upper()} = {lines[key]:.2f} Hz")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def read_sidecar(sidecar: Path) -> dict:
    """The parameters in a JSON that ``ballpass simulate`` wrote; {} for any other file."""
    try:
        meta = json.loads(sidecar.read_text())
    except (OSError, ValueError):
        return {}
    return meta if isinstance(meta, dict) and "ballpass_version" in meta else {}


def check_sidecar_owner(sidecar: Path, out: Path, force: bool) -> None:
    """Refuse, unless ``force``, to replace a JSON that describes another file than ``out``
    (``x.json`` of ``x.csv`` when writing ``x.npy``)."""
    if force or not sidecar.is_file():
        return
    owner = read_sidecar(sidecar).get("data_file")
    if isinstance(owner, str) and owner != out.name:
        raise InputError(f"{sidecar} holds the parameters of {owner}; choose another --out name, "
                         f"or add --force to replace them (then {owner} loses them)")


def write_simulation(args: argparse.Namespace, geometry: BearingGeometry) -> int:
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
        unit, model = spec.units, spec.model
        extra = {"model": spec.model, "record": spec.to_row()}
    else:
        sim = simulate(case, fs_hz=args.fs, duration_s=args.duration, engine=args.engine)
        signal, unit, model = sim.acceleration_m_s2[0], "m/s^2", f"2dof ({sim.engine} engine)"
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
    return 0
