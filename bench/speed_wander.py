"""How a shaft speed that wanders during a recording affects the diagnosis, with and without
order tracking on the recording's own shaft line (no tacho).

Simulated records (every catalogue bearing, healthy and each defect type, 10 s at 12 kHz and
1800 rpm, every other effect drawn from the training ranges) whose speed swings slowly
(``speed_fluctuation`` amplitude, a ``--swing-hz`` sine). Each is diagnosed twice: as
``diagnose`` does (tracked when its shaft comb shows the wander and sharpens on a shaft
line), and with that tracking off. Per amplitude: the share right, uncertain and confidently
wrong either way, and the share order-tracked.

    python bench/speed_wander.py
    python bench/speed_wander.py --amplitudes 0 0.05 0.1 --swing-hz 0.05 --seeds 4
"""

from __future__ import annotations

import argparse
import itertools

import pandas as pd
from joblib import Parallel, delayed
from tqdm import tqdm

from ballpass.datasets.sampling import realistic_spec
from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.model_store import load_default_model
from ballpass.diagnose.verdict import UNCERTAIN
from ballpass.fault_types import FAULT_TYPES as FAULTS
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.records import synthesize

AMPLITUDES = (0.0, 0.01, 0.02, 0.04, 0.06)
FS_HZ, RPM, DURATION_S = 12_000.0, 1800.0, 10.0


def diagnose_case(bearing: str, fault: str, amplitude: float, swing_hz: float, seed: int) -> dict:
    """One wandering record diagnosed with and without order tracking on its shaft line."""
    fixed = {"fault": fault, "geometry": CATALOGUE[bearing], "shaft_hz": RPM / 60.0,
             "defect_length_m": 0.0 if fault == "healthy" else 0.5e-3,
             "speed_fluctuation": amplitude, "speed_fluctuation_hz": swing_hz}
    spec = realistic_spec(fixed, seed)
    signal = synthesize([spec], FS_HZ, DURATION_S)[0]
    row = {"bearing": bearing, "truth": fault, "amplitude": amplitude, "seed": seed}
    for follow in (True, False):
        result = diagnose_signal(signal, FS_HZ, spec.geometry, load_default_model(), rpm=RPM,
                                 follow_speed=follow)
        key = "tracked" if follow else "untracked"
        row[key] = result.verdict
        if follow:
            row["order_tracked"] = "order-tracked" in result.shaft_source
    return row


def shares(results: pd.DataFrame, column: str) -> pd.DataFrame:
    """Per amplitude: % right, uncertain and confidently wrong of the verdicts in ``column``."""
    right = results[column] == results["truth"]
    uncertain = results[column] == UNCERTAIN
    frame = results.assign(right=right, uncertain=uncertain, wrong=~right & ~uncertain)
    return frame.groupby("amplitude")[["right", "uncertain", "wrong"]].mean().mul(100).round(1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--amplitudes", type=float, nargs="+", default=AMPLITUDES,
                        help="relative speed swing amplitudes")
    parser.add_argument("--swing-hz", type=float, default=0.2, help="rate of the speed swing, Hz")
    parser.add_argument("--seeds", type=int, default=2, help="records per case")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    # the same draws (seed) at every amplitude, so that only the wander differs between them
    records = list(enumerate(itertools.product(CATALOGUE, FAULTS, range(args.seeds))))
    cases = [(bearing, fault, amplitude, seed) for amplitude in args.amplitudes
             for seed, (bearing, fault, _) in records]
    rows = Parallel(n_jobs=args.jobs)(
        delayed(diagnose_case)(bearing, fault, amplitude, args.swing_hz, seed)
        for bearing, fault, amplitude, seed in tqdm(cases, desc="records"))
    results = pd.DataFrame(rows)
    table = pd.concat({"with tracking": shares(results, "tracked"),
                       "without": shares(results, "untracked")}, axis=1)
    table["", "order-tracked %"] = results.groupby("amplitude")["order_tracked"].mean().mul(100).round(1)
    table["", "n"] = results.groupby("amplitude").size()
    print(f"{len(results)} records, {DURATION_S:g} s at {FS_HZ:g} Hz and {RPM:g} rpm, "
          f"speed swinging at {args.swing_hz:g} Hz:\n")
    print(table.to_string())


if __name__ == "__main__":
    main()
