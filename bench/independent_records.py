"""How does `diagnose` fare on records that ballpass's own simulator did not make?

An independent generator (its own kinematics, impacts and noise; nothing from
``ballpass.simulate`` but the catalogue's geometries): impacts at the fault rate with 1-2 %
spacing jitter and 0-3 % cage slip, ringing one or two structural modes (1 kHz up to 8 kHz or
0.45 fs, damping ratio 2-10 %); inner-race impacts weighted by a load zone turning with the
shaft, ball impacts at 2xBSF modulated at the cage rate and alternating in strength; over
pink or brown background noise, white sensor noise and noise ringing the same modes, with
shaft harmonics 1x-5x (2x the strongest in 30 %), a sound bearing's weak BPFO lines, gear-mesh
or blade-pass tones or a tone within 4 % of BPFO (40 %), mains harmonics (40 %), and a sensor
gain of 1e-3 to 1e3. Bearings: a catalogue one (60 %) or a random geometry; 300-6000 rpm
(log-uniform); 12, 20, 25.6, 48 or 51.2 kHz; 2-10 s; the fault part -10 to +20 dB over the
background; the four types in turn. Each record is diagnosed with the true speed and geometry
(``--rpm-error 0.02``: a speed 2 % off, its sign alternating).

    python bench/independent_records.py                  # 240 records, true speed
    python bench/independent_records.py --rpm-error 0.02 --jobs 2
    python bench/independent_records.py --seeds 1000 --out rows.csv
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from scipy.signal import fftconvolve
from tqdm import tqdm
from verdict_outcomes import REFUSED, outcome, report_wrong_and_save

from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.model_store import model_at
from ballpass.diagnose.verdict import UNCERTAIN
from ballpass.errors import InputError
from ballpass.fault_types import FAULT_TYPES
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.geometry import BearingGeometry

RATES_HZ = (12_000.0, 20_000.0, 25_600.0, 48_000.0, 51_200.0)


def fault_rates_hz(geometry: BearingGeometry, shaft_hz: float) -> dict[str, float]:
    """FTF, BPFO, BPFI and BSF (Hz), written out here rather than taken from ballpass."""
    c = geometry.ball_diameter_m / geometry.pitch_diameter_m * math.cos(geometry.contact_angle_rad)
    ftf = shaft_hz / 2 * (1 - c)
    return {"ftf": ftf, "bpfo": geometry.n_balls * ftf, "bpfi": geometry.n_balls * shaft_hz / 2 * (1 + c),
            "bsf": geometry.pitch_diameter_m / (2 * geometry.ball_diameter_m) * shaft_hz * (1 - c * c)}


def coloured_noise(rng: np.random.Generator, n: int, fs_hz: float, exponent: float) -> np.ndarray:
    """Unit-rms noise whose power falls as 1/f^exponent above 5 Hz (1 pink, 2 brown)."""
    spectrum = rng.standard_normal(n // 2 + 1) + 1j * rng.standard_normal(n // 2 + 1)
    spectrum *= np.maximum(np.fft.rfftfreq(n, 1 / fs_hz), 5.0) ** (-exponent / 2)
    y = np.fft.irfft(spectrum, n)
    return y / y.std()


def ring(fs_hz: float, modes: list[tuple[float, float, float]]) -> np.ndarray:
    """Impulse response: damped sinusoids of (centre Hz, damping ratio, amplitude), peak 1."""
    t = np.arange(int(max(6.0 / (2 * math.pi * f * z) for f, z, _ in modes) * fs_hz) + 1) / fs_hz
    h = sum(a * np.exp(-z * 2 * math.pi * f * t) * np.sin(2 * math.pi * f * math.sqrt(1 - z * z) * t)
            for f, z, a in modes)
    return h / np.abs(h).max()


def impact_times_s(rng: np.random.Generator, rate_hz: float, duration_s: float, jitter: float) -> np.ndarray:
    """Impact instants (s) at ``rate_hz``, each spacing off by ``jitter`` (rms, relative)."""
    gaps = (1.0 / rate_hz) * (1 + jitter * rng.standard_normal(int(duration_s * rate_hz * 1.1) + 10))
    t = rng.uniform(0, 1 / rate_hz) + np.cumsum(gaps)
    return t[t < duration_s]


def random_geometry(rng: np.random.Generator) -> BearingGeometry:
    """7-20 balls, d/D 0.15-0.3 (as many as fit), pitch 25-120 mm, contact angle 0-20 deg."""
    pitch_mm, ratio = rng.uniform(25, 120), rng.uniform(0.15, 0.30)
    balls = int(rng.integers(7, min(20, int(math.pi / math.asin(ratio)) - 1) + 1))
    return BearingGeometry(n_balls=balls, ball_diameter_m=ratio * pitch_mm * 1e-3,
                           pitch_diameter_m=pitch_mm * 1e-3,
                           contact_angle_rad=math.radians(rng.uniform(0, 20)), name="random")


def tone(amplitude: float, frequency_hz: float, t: np.ndarray, phase_rad: float = 0.0) -> np.ndarray:
    return amplitude * np.sin(2 * math.pi * frequency_hz * t + phase_rad)


def make_record(seed: int) -> tuple[np.ndarray, dict]:
    """Record ``seed`` (its signal, any unit) and what it was drawn with."""
    rng = np.random.default_rng(seed)
    truth = FAULT_TYPES[seed % 4]
    geometry = (CATALOGUE[list(CATALOGUE)[rng.integers(len(CATALOGUE))]] if rng.random() < 0.6
                else random_geometry(rng))
    rpm = float(np.exp(rng.uniform(np.log(300), np.log(6000))))
    fs = float(RATES_HZ[rng.integers(len(RATES_HZ))])
    duration_s = float(rng.uniform(2.0, max(2.5, min(10.0, 2.6e5 / fs + 2.0))))
    n = int(duration_s * fs)
    t = np.arange(n) / fs
    shaft_hz = rpm / 60
    rates = fault_rates_hz(geometry, shaft_hz)
    modes = [(rng.uniform(1000, min(8000.0, 0.45 * fs)), rng.uniform(0.02, 0.10), rng.uniform(0.4, 1.0))
             for _ in range(int(rng.integers(1, 3)))]
    background = (coloured_noise(rng, n, fs, float(rng.choice([1.0, 2.0])))
                  + 10 ** (rng.uniform(-20, 0) / 20) * rng.standard_normal(n))
    ringing = fftconvolve(rng.standard_normal(n), ring(fs, modes))[:n]
    background += 10 ** (rng.uniform(-10, 0) / 20) * ringing / ringing.std()
    level = background.std()
    x = background.copy()
    snr_db = float(rng.uniform(-10, 20))
    jitter, slip = rng.uniform(0.01, 0.02), rng.uniform(0.0, 0.03)
    if truth != "healthy":
        phase = rng.uniform(0, 2 * math.pi)
        rate = {"outer": rates["bpfo"], "inner": rates["bpfi"], "ball": 2 * rates["bsf"]}[truth] * (1 - slip)
        at_s = impact_times_s(rng, rate, duration_s, jitter)
        if truth == "outer":
            weight = 1 + 0.1 * rng.standard_normal(at_s.size)
        elif truth == "inner":                      # a load zone of half-width eps, turning
            eps, floor = rng.uniform(0.3, 0.6), rng.uniform(0.0, 0.3)
            turned = 1 - np.cos(2 * math.pi * shaft_hz * at_s + phase)
            load = np.clip(1 - turned / (2 * eps), 0, None) ** 1.5
            weight = (floor + (1 - floor) * load) * (1 + 0.25 * rng.standard_normal(at_s.size))
        else:                                       # carried round by the cage, striking both races
            depth = rng.uniform(0.5, 1.0)
            cage = np.cos(2 * math.pi * rates["ftf"] * (1 - slip) * at_s + phase)
            weight = (1 - depth + depth * 0.5 * (1 + cage)) * (1 + 0.3 * rng.standard_normal(at_s.size))
            weight[1::2] *= rng.uniform(0.5, 1.0)
        impulses = np.zeros(n)
        index = at_s * fs
        whole = np.floor(index).astype(int)
        inside = whole + 1 < n
        part = index[inside] - whole[inside]
        np.add.at(impulses, whole[inside], weight[inside] * (1 - part))
        np.add.at(impulses, whole[inside] + 1, weight[inside] * part)
        fault = fftconvolve(impulses, ring(fs, [(f, z, a * rng.uniform(0.3, 1.0)) for f, z, a in modes]))[:n]
        x += fault * level * 10 ** (snr_db / 20) / fault.std()
    own = level * 10 ** (rng.uniform(-30, -10) / 20) * math.sqrt(2)      # a sound bearing's BPFO lines
    x += sum(tone(own / h, h * rates["bpfo"], t, rng.uniform(0, 6.3)) for h in (1, 2, 3))
    shaft = level * 10 ** (rng.uniform(-10, 20) / 20) * math.sqrt(2)
    relative = np.array([1.0, 0.5, 0.25, 0.15, 0.1]) * rng.uniform(0.5, 1.5, 5)
    if rng.random() < 0.3:                          # misalignment: 2x the strongest
        relative[:2] = 0.4, 1.0
    x += sum(tone(shaft * relative[m], (m + 1) * shaft_hz, t, rng.uniform(0, 6.3)) for m in range(5))
    if rng.random() < 0.4:                          # gear mesh, blade pass, or a tone near BPFO
        kind = str(rng.choice(["mesh", "blade", "near_bpfo"]))
        if kind == "near_bpfo":
            tone_hz = rates["bpfo"] * rng.uniform(0.96, 1.04)
        else:
            teeth = int(rng.integers(15, 90) if kind == "mesh" else rng.integers(3, 13))
            while teeth * shaft_hz > 0.4 * fs:
                teeth //= 2
            tone_hz = teeth * shaft_hz
        amplitude, side = level * 10 ** (rng.uniform(-5, 15) / 20) * math.sqrt(2), rng.uniform(0.05, 0.4)
        x += tone(amplitude, tone_hz, t)
        x += sum(tone(amplitude * side / s, tone_hz + sign * s * shaft_hz, t, rng.uniform(0, 6.3))
                 for s in (1, 2) for sign in (-1, 1))
        if kind != "near_bpfo":
            x += tone(0.3 * amplitude, 2 * tone_hz, t)
    if rng.random() < 0.4:                          # mains harmonics
        line_hz = float(rng.choice([50.0, 60.0]))
        amplitude = level * 10 ** (rng.uniform(-10, 15) / 20) * math.sqrt(2)
        x += sum(tone(amplitude * (1.0 if h == 2 else 1.0 / h) * rng.uniform(0.3, 1.0), h * line_hz, t,
                      rng.uniform(0, 6.3)) for h in (1, 2, 3, 5, 7, 9, 11) if h * line_hz < 0.45 * fs)
    x *= 10 ** rng.uniform(-3, 3)                   # the sensor's gain
    case = {"seed": seed, "truth": truth, "bearing": geometry.name, "geometry": geometry, "rpm": rpm,
            "fs_hz": fs, "duration_s": duration_s, "snr_db": snr_db}
    return x, case


def diagnose_seed(seed: int, rpm_error: float) -> dict:
    """Record ``seed`` diagnosed at its speed off by ``rpm_error`` (sign alternating by seed)."""
    x, case = make_record(seed)
    rpm = case["rpm"] * (1 + (rpm_error if seed % 2 else -rpm_error))
    try:
        result = diagnose_signal(x, case["fs_hz"], case["geometry"], model_at(None), rpm=rpm)
        verdict, likely, p = result.verdict, result.fault_type, result.probability
    except InputError:
        verdict, likely, p = REFUSED, "", float("nan")
    g = case.pop("geometry")
    described = (f"balls={g.n_balls},d={g.ball_diameter_m * 1e3:.3f},D={g.pitch_diameter_m * 1e3:.3f},"
                 f"angle={math.degrees(g.contact_angle_rad):.2f}")
    return {**case, "geometry": described,
            "verdict": verdict, "most_likely": likely, "probability": p}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=240, help="records (seeds 0..N-1)")
    parser.add_argument("--rpm-error", type=float, default=0.0, help="relative speed error given")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--out", type=Path, help="also write every record's case and verdict to this CSV")
    args = parser.parse_args()
    rows = Parallel(n_jobs=args.jobs)(delayed(diagnose_seed)(seed, args.rpm_error)
                                      for seed in tqdm(range(args.seeds), unit="record"))
    table = pd.DataFrame(rows)
    table["outcome"] = table.apply(outcome, axis=1)
    counts = pd.crosstab(table["truth"], table["outcome"]).reindex(list(FAULT_TYPES))
    print(f"{len(table)} independent records, speed {args.rpm_error:+.0%} off: right "
          f"{(table['outcome'] == 'right').mean():.1%}, uncertain "
          f"{(table['outcome'] == UNCERTAIN).mean():.1%}, confidently wrong "
          f"{(table['outcome'] == 'wrong').mean():.1%}\n")
    print(counts.to_string(), "\n")
    report_wrong_and_save(table, ["seed", "truth", "verdict", "probability", "bearing", "rpm", "fs_hz",
                                  "snr_db"], args.out)


if __name__ == "__main__":
    main()
