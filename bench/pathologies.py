"""How does `diagnose` fare on damaged recordings: does it notice, doubt, or stay right?

Realistic simulated records (the training ranges' nuisances, `--model impulse`; a 6205 and a
6203 at 1797 rpm, 12 kHz, 4 s; healthy and a defect of each type, 0.5 mm unless `--size-mm`
says otherwise, with the signal-to-noise ratio drawn unless `--snr-db` gives it) are damaged
the ways field recordings are, each record by each pathology (or those `--only` names):

- dropouts: 20 ms of zeros every 0.5 s; a held sample for 10 ms every 0.3 s;
- clipping: hard at 30 % of the peak; the same followed by an anti-alias low-pass (rounded);
- spikes: five one-sample spikes a second at 50 times the rms; one sample at 200 times; five
  knocks a second ringing 3 kHz at 100 times;
- a gain step x10 halfway; a DC step of 20 rms halfway;
- velocity: the signal integrated once (a velocity channel taken for acceleration);
- aliasing: decimated by 2 without a filter.

Each damaged record is diagnosed at the true speed; the table gives, per pathology, the share
right, *uncertain*, confidently wrong and refused, and the share that carries a warning.

    python bench/pathologies.py                 # 5 seeds x 2 bearings x 4 types x 12 cases
    python bench/pathologies.py --seeds 10 --jobs 2 --out rows.csv
    python bench/pathologies.py --size-mm 0.3 --snr-db -5 -10 -15 --seeds 6 --jobs 2 \
        --only clean "knocks 5/s x100"                     # weak faults under knocks
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from scipy.signal import butter, sosfilt
from tqdm import tqdm
from verdict_outcomes import REFUSED, outcome, report_wrong_and_save

from ballpass.datasets.sampling import realistic_spec
from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.model_store import model_at
from ballpass.diagnose.verdict import UNCERTAIN
from ballpass.errors import InputError
from ballpass.fault_types import FAULT_TYPES
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.records import synthesize

FS_HZ = 12_000.0
RPM = 1797.0
DURATION_S = 4.0
BEARINGS = ("6205", "6203")


def _every(x: np.ndarray, period_s: float, length_s: float,
           fill: Callable[[np.ndarray, int], None]) -> np.ndarray:
    """``x`` with ``fill(y, start)`` applied every ``period_s`` over ``length_s`` stretches."""
    y = x.copy()
    for start in range(round(0.1 * FS_HZ), len(y) - round(length_s * FS_HZ), round(period_s * FS_HZ)):
        fill(y, start)
    return y


def _zeros(y: np.ndarray, start: int, length_s: float = 0.02) -> None:
    y[start:start + round(length_s * FS_HZ)] = 0.0


def _hold(y: np.ndarray, start: int, length_s: float = 0.01) -> None:
    y[start:start + round(length_s * FS_HZ)] = y[start - 1]


def _clip(x: np.ndarray, share: float = 0.3) -> np.ndarray:
    level = share * np.abs(x).max()
    return np.clip(x, -level, level)


def _random_impulses(n: int, rate_hz: float, amplitude: float, seed: int) -> np.ndarray:
    """``n`` samples of zeros but for one-sample impulses of +-``amplitude`` at ``rate_hz``
    random times (at least one)."""
    rng = np.random.default_rng(seed)
    at = rng.choice(n, max(1, round(rate_hz * n / FS_HZ)), replace=False)
    impulses = np.zeros(n)
    impulses[at] = amplitude * rng.choice([-1.0, 1.0], len(at))
    return impulses


def _spikes(x: np.ndarray, rate_hz: float, level: float, seed: int) -> np.ndarray:
    """``x`` with one-sample spikes at random times, ``level`` x its rms."""
    return x + _random_impulses(len(x), rate_hz, level * x.std(), seed)


def _knocks(x: np.ndarray, rate_hz: float, level: float, seed: int, ring_hz: float = 3000.0) -> np.ndarray:
    """``x`` with knocks at random times: a ring at ``ring_hz`` damped 5 %, peak ``level`` x rms."""
    t = np.arange(round(0.01 * FS_HZ)) / FS_HZ
    ring = np.exp(-0.05 * 2 * np.pi * ring_hz * t) * np.sin(2 * np.pi * ring_hz * t)
    impulses = _random_impulses(len(x), rate_hz, level * x.std() / np.abs(ring).max(), seed)
    return x + np.convolve(impulses, ring)[:len(x)]


def _step(x: np.ndarray, gain: float = 1.0, offset_rms: float = 0.0) -> np.ndarray:
    y = x.copy()
    half = len(y) // 2
    y[half:] = y[half:] * gain + offset_rms * x.std()
    return y


PATHOLOGIES: dict[str, tuple[Callable[[np.ndarray, int], np.ndarray], float]] = {
    "clean": (lambda x, s: x, FS_HZ),
    "zeros 20 ms / 0.5 s": (lambda x, s: _every(x, 0.5, 0.02, _zeros), FS_HZ),
    "held 10 ms / 0.3 s": (lambda x, s: _every(x, 0.3, 0.01, _hold), FS_HZ),
    "clipped 30 %": (lambda x, s: _clip(x), FS_HZ),
    "clipped 30 %, low-passed": (lambda x, s: sosfilt(butter(8, 0.4, output="sos"), _clip(x)), FS_HZ),
    "spikes 5/s x50": (lambda x, s: _spikes(x, 5.0, 50.0, s), FS_HZ),
    "one spike x200": (lambda x, s: _spikes(x, 0.0, 200.0, s), FS_HZ),
    "knocks 5/s x100": (lambda x, s: _knocks(x, 5.0, 100.0, s), FS_HZ),
    "gain x10 halfway": (lambda x, s: _step(x, gain=10.0), FS_HZ),
    "DC step 20 rms halfway": (lambda x, s: _step(x, offset_rms=20.0), FS_HZ),
    "integrated (velocity)": (lambda x, s: np.cumsum(x - x.mean()) / FS_HZ, FS_HZ),
    "decimated x2 unfiltered": (lambda x, s: x[::2], FS_HZ / 2),
}
"""Each pathology: the damage done to a record (given its seed), and the rate it is read at."""


def diagnose_case(bearing: str, fault: str, seed: int, size_mm: float = 0.5,
                  snr_db: float | None = None, pathologies: Sequence[str] = tuple(PATHOLOGIES)) -> list[dict]:
    """One realistic record of ``bearing`` and ``fault`` (a defect of ``size_mm``; the fault part
    ``snr_db`` over the noise, or drawn), diagnosed under each of ``pathologies``."""
    geometry = CATALOGUE[bearing]
    fixed = {"fault": fault, "geometry": geometry, "shaft_hz": RPM / 60.0,
             "defect_length_m": 0.0 if fault == "healthy" else size_mm * 1e-3}
    spec = realistic_spec({**fixed, **({} if snr_db is None else {"snr_db": snr_db})}, seed)
    record = synthesize([spec], FS_HZ, DURATION_S)[0]
    model = model_at(None)
    rows = []
    for name in pathologies:
        damage, fs_hz = PATHOLOGIES[name]
        row = {"pathology": name, "bearing": bearing, "truth": fault, "seed": seed, "snr_db": snr_db}
        try:
            d = diagnose_signal(damage(record, seed), fs_hz, geometry, model, rpm=RPM)
            row.update(verdict=d.verdict, most_likely=d.fault_type, probability=d.probability,
                       warned=bool(d.warnings), warnings=" | ".join(d.warnings))
        except InputError as exc:
            row.update(verdict=REFUSED, most_likely="", probability=np.nan, warned=True, warnings=str(exc))
        rows.append(row)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="records per bearing and type (seeds 0..N-1)")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--out", type=Path, help="also write every diagnosis to this CSV")
    parser.add_argument("--size-mm", type=float, default=0.5, help="defect size (mm)")
    parser.add_argument("--snr-db", type=float, nargs="*", default=[],
                        help="every record's signal over its noise (dB), one set of records per value "
                        "(default: drawn)")
    parser.add_argument("--only", nargs="+", choices=list(PATHOLOGIES), default=list(PATHOLOGIES),
                        metavar="PATHOLOGY", help="the pathologies to apply (default: all)")
    args = parser.parse_args()
    cases = [(b, f, s, args.size_mm, snr, args.only) for b in BEARINGS for f in FAULT_TYPES
             for s in range(args.seeds) for snr in args.snr_db or [None]]
    rows = Parallel(n_jobs=args.jobs)(delayed(diagnose_case)(*case) for case in tqdm(cases, unit="record"))
    table = pd.DataFrame([row for case_rows in rows for row in case_rows])
    table["outcome"] = table.apply(outcome, axis=1)
    shares = (pd.crosstab(table["pathology"], table["outcome"], normalize="index") * 100).reindex(
        index=args.only, columns=["right", UNCERTAIN, "wrong", REFUSED], fill_value=0.0)
    shares["warned"] = table.groupby("pathology")["warned"].mean().reindex(args.only) * 100
    shares["n"] = table.groupby("pathology").size().reindex(args.only)
    snr_text = f", fault {', '.join(f'{v:g}' for v in args.snr_db)} dB over the noise" if args.snr_db else ""
    n_damages = sum(name != "clean" for name in args.only)
    print(f"{len(cases)} realistic records ({', '.join(BEARINGS)} at {RPM:g} rpm, {DURATION_S:g} s at "
          f"{FS_HZ:g} Hz, {args.size_mm:g} mm defects{snr_text}), each damaged {n_damages} ways; "
          "% of diagnoses:\n")
    print(shares.round(1).to_string(), "\n")
    report_wrong_and_save(table, ["pathology", "bearing", "truth", "seed", "snr_db", "verdict",
                                  "probability"], args.out)


if __name__ == "__main__":
    main()
