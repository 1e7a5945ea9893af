"""Which cues in a recording carry the defect size, in the simulation and on real records?

The default model states no size: trained on simulation, its size estimate has no held-out
skill. This bench shows why with two physical cues of every faulty record:

- the **pulse width**: the half-height width (ms) of the autocorrelation of the squared
  envelope in the record's demodulation band, i.e. how long one defect passage rings. A ball
  takes ``L / v`` to cross a defect of length ``L`` at surface speed ``v``, so a longer defect
  should ring longer;
- the **line level**: the clean prominence (dB) of the fault family's envelope lines, which
  grows with the impact on one machine but is set by the noise on another.

For simulated records (the default model's training ranges, faulty ones only) it prints the
Spearman correlation of each cue with the defect size per fault type, and of the pulse width
with the passage time. For the faulty records of a manifest (if it is found) it prints each
cue's mean per type and size, and the share of same-type pairs of different size each cue puts
in the right order (``evaluate``'s size order concordance, for a size that grew with the cue).

    python bench/size_cues.py
    python bench/size_cues.py --n 3000 --manifest ../shared/data/real/manifest.csv
"""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.fft as sfft
from scipy.signal import hilbert
from scipy.stats import spearmanr
from tqdm import tqdm

from ballpass.datasets import load_config
from ballpass.datasets.sampling import record_spec
from ballpass.diagnose.envelope import bandpass
from ballpass.diagnose.evaluate import geometry_of, read_manifest
from ballpass.diagnose.features import extract_features
from ballpass.diagnose.preprocess import prepare
from ballpass.diagnose.readers import read_recording
from ballpass.diagnose.training import default_model_config_path
from ballpass.fault_types import FAMILY_OF_FAULT
from ballpass.simulate.impulse_model import surface_speed_m_s
from ballpass.simulate.kinematics import fault_orders
from ballpass.simulate.records import synthesize

DEFAULT_MANIFEST = Path(__file__).resolve().parents[2] / "shared" / "data" / "real" / "manifest.csv"
CHUNK = 250


def pulse_width_s(band: np.ndarray, fs_hz: float, period_s: np.ndarray) -> np.ndarray:
    """Half-height width (s) of the autocorrelation of each record's squared envelope (rows of
    ``band``, at ``fs_hz``), above its level between a quarter and half an impact period
    ``period_s`` (s, per record)."""
    envelope = np.abs(hilbert(band, axis=-1)) ** 2
    envelope -= envelope.mean(axis=-1, keepdims=True)
    n = envelope.shape[-1]
    acf = sfft.irfft(np.abs(sfft.rfft(envelope, 2 * n, axis=-1)) ** 2, axis=-1)[:, :n]
    widths = np.full(len(acf), np.nan)
    for i, (r, period) in enumerate(zip(acf, period_s, strict=True)):
        half = max(3, round(period * fs_hz / 2))
        floor = np.median(r[max(2, half // 2):half])
        r = (r - floor) / (r[0] - floor)
        below = np.flatnonzero(r[:half] < 0.5)
        if below.size and below[0] > 0:
            j = below[0]
            widths[i] = (j - 1 + (r[j - 1] - 0.5) / (r[j - 1] - r[j])) / fs_hz
    return widths


def cues(signals: np.ndarray, fs_hz: float, shaft_hz: np.ndarray, geometries: list,
         faults: list[str]) -> pd.DataFrame:
    """Pulse width (ms) and line level (dB) of records (N, T) at ``fs_hz`` of the given fault
    types, analysed as ``diagnose`` analyses them."""
    features = extract_features(signals, fs_hz, shaft_hz, geometries)
    x, fs_a = prepare(signals, fs_hz)
    band = bandpass(x, fs_a, features[["demod_low_hz", "demod_high_hz"]].to_numpy())
    impact_orders = np.array([getattr(fault_orders(g), FAMILY_OF_FAULT[f])
                              for g, f in zip(geometries, faults, strict=True)])
    return pd.DataFrame({
        "pulse_width_ms": pulse_width_s(band, fs_a, 1.0 / (impact_orders * shaft_hz)) * 1e3,
        "line_level_db": [features.loc[i, f"{FAMILY_OF_FAULT[f]}_clean_prominence_db"]
                          for i, f in enumerate(faults)],
    })


def simulated(n: int, seed: int) -> pd.DataFrame:
    """Cues, defect size (mm) and passage time (ms) of ``n`` simulated faulty records."""
    config = load_config(default_model_config_path(), n=n, seed=seed, classes="outer=1,inner=1,ball=1")
    frames = []
    for start in tqdm(range(0, n, CHUNK), desc="simulated chunks"):
        specs = [record_spec(config, i) for i in range(start, min(n, start + CHUNK))]
        signals = synthesize(specs, config.fs_hz, config.duration_s)
        frame = cues(signals, config.fs_hz, np.array([s.shaft_hz for s in specs]),
                     [s.geometry for s in specs], [s.fault for s in specs])
        frame["fault"] = [s.fault for s in specs]
        frame["size_mm"] = [s.defect_length_m * 1e3 for s in specs]
        frame["passage_ms"] = [s.defect_length_m / surface_speed_m_s(s.bearing_case()) * 1e3 for s in specs]
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def real(manifest: Path) -> pd.DataFrame:
    """Cues and defect size (mm) of the faulty records of a manifest."""
    table = read_manifest(manifest)
    rows = []
    for _, row in tqdm(list(table[table["fault"] != "healthy"].iterrows()), desc="recordings"):
        rec = read_recording(row["path"], fs_hz=float(row["fs_hz"]))
        frame = cues(rec.signal[None], rec.fs_hz, np.array([row["rpm"] / 60.0]), [geometry_of(row)],
                     [row["fault"]])
        rows.append({"file": row["file"], "fault": row["fault"], "size_mm": row["size_mm"],
                     **frame.iloc[0].to_dict()})
    return pd.DataFrame(rows)


def concordance(group: pd.DataFrame, cue: str) -> float:
    """Share of pairs of different size whose cue is in the same order as their size."""
    pairs = [(a, b) for a, b in itertools.combinations(group.itertuples(), 2) if a.size_mm != b.size_mm]
    agree = [(a.size_mm < b.size_mm) == (getattr(a, cue) < getattr(b, cue)) for a, b in pairs]
    return float(np.mean(agree)) if agree else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1500, help="simulated faulty records")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--manifest", type=Path, default=DEFAULT_MANIFEST)
    args = parser.parse_args()
    sim = simulated(args.n, args.seed)
    print(f"{len(sim)} simulated faulty records (default model's ranges): Spearman correlation")
    table = pd.DataFrame({
        fault: {"pulse width ~ size": spearmanr(g.pulse_width_ms, g.size_mm, nan_policy="omit")[0],
                "pulse width ~ passage time": spearmanr(g.pulse_width_ms, g.passage_ms, nan_policy="omit")[0],
                "line level ~ size": spearmanr(g.line_level_db, g.size_mm, nan_policy="omit")[0]}
        for fault, g in sim.groupby("fault")}).round(2)
    print(table.to_string())
    print(f"passage time: median {sim.passage_ms.median():.2f} ms; pulse width: median "
          f"{sim.pulse_width_ms.median():.2f} ms\n")
    if not args.manifest.exists():
        print(f"{args.manifest} not found: no real records")
        return
    rec = real(args.manifest)
    print(f"{len(rec)} real faulty records: mean per type and size")
    print(rec.groupby(["fault", "size_mm"])[["pulse_width_ms", "line_level_db"]].mean().round(2).to_string())
    print("\nsize order concordance of a size growing with the cue:")
    print(pd.DataFrame({fault: {cue: concordance(g, cue) for cue in ("pulse_width_ms", "line_level_db")}
                        for fault, g in rec.groupby("fault")}).round(2).to_string())


if __name__ == "__main__":
    main()
