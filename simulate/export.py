"""A simulated record as a file: CSV, .npy or WAV, the JSON of its parameters, a PNG of it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.io import wavfile

from .. import __version__
from ..fault_types import FAMILY_OF_FAULT
from ..fileio import atomic_path
from .dynamics import BearingCase
from .kinematics import fault_frequencies

UNIT_COLUMNS = {"m/s^2": "acceleration_m_s2", "g": "acceleration_g"}
"""The CSV column of the signal, by its unit."""
RECORD_SUFFIXES = (".csv", ".txt", ".npy", ".wav")
"""Formats ``ballpass simulate --out`` writes, by extension (the ones ``diagnose`` reads)."""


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
