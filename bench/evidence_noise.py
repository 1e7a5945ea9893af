"""Where does pure noise stand in the evidence check? The 99th percentile of each call's own-line level.

The evidence check (:func:`ballpass.diagnose.verdict_checks.weigh_evidence`) asks a fault call's
own lines, off the shaft orders, to stand :data:`~ballpass.diagnose.verdict_checks.EVIDENCE_DB`
over the envelope background, a level pure noise should stay under. This draws white Gaussian
noise records (catalogue bearings, shafts 15-45 Hz, 9 kHz) of several lengths, reads them as
:func:`~ballpass.diagnose.diagnosis.diagnose_signal` does, and prints, per length and per
fault call, the 99th percentile and the maximum of the level the check would compare (for a
ball call, each 2 x BSF harmonic or its FTF sidebands, whichever stands higher).

    python bench/evidence_noise.py
    python bench/evidence_noise.py --records 400 --durations 1 10 30
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from tqdm import tqdm

from ballpass.diagnose.features import envelope_evidence
from ballpass.diagnose.verdict_checks import EVIDENCE_DB, own_line_levels
from ballpass.fault_types import FAMILY_OF_FAULT
from ballpass.simulate.catalogue import bearing_by_name

BEARINGS = ("6205", "6305", "ZA-2115", "UER204")
FS_HZ = 9000.0


def noise_levels(seed: int, duration_s: float) -> dict:
    """One white-noise record's own-line level (dB) for each fault call."""
    rng = np.random.default_rng(seed)
    geometry = bearing_by_name(BEARINGS[seed % len(BEARINGS)])
    shaft_hz = rng.uniform(15.0, 45.0)
    ev = envelope_evidence(rng.standard_normal(round(FS_HZ * duration_s)), FS_HZ, shaft_hz, geometry)
    levels = {fault: own_line_levels(fault, ev)[fault] for fault in FAMILY_OF_FAULT}
    return {"duration_s": duration_s, **{k: np.nan if v is None else v for k, v in levels.items()}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=300, help="noise records per length")
    parser.add_argument("--durations", type=float, nargs="+", default=(1.0, 4.0, 10.0), help="s")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    cases = [(seed, d) for d in args.durations for seed in range(args.records)]
    rows = Parallel(n_jobs=args.jobs)(delayed(noise_levels)(*c) for c in tqdm(cases, desc="records"))
    table = pd.DataFrame(rows).groupby("duration_s")
    print(f"own-line level of white noise (dB over the envelope background; evidence needs "
          f"{EVIDENCE_DB:.0f} dB), {args.records} records per length")
    print("99th percentile:")
    print(table.quantile(0.99).round(1).to_string())
    print("maximum:")
    print(table.max().round(1).to_string())


if __name__ == "__main__":
    main()
