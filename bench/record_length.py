"""Does the length of a recording change the verdict? The same machines recorded 4, 15 and 60 s.

Every catalogue bearing, healthy and with a 0.5 mm defect of each type, at a random speed of
900-2400 rpm, with every other effect drawn from the training ranges, recorded at 12 kHz for each
length and diagnosed as ``diagnose`` does (the model reads 1 s windows; the evidence is read
from the whole recording's envelope spectrum, whose lines stand higher the longer it is: about
10 dB per decade of length over a noise background that does not change). The table gives per
length and type the share called right, *uncertain* and confidently wrong.

    python bench/record_length.py
    python bench/record_length.py --seeds 4 --durations 2 10 60
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np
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

FS_HZ = 12_000.0


def diagnose_case(bearing: str, fault: str, seed: int, duration_s: float) -> dict:
    """One machine (bearing, fault, seed), recorded ``duration_s`` long."""
    rpm = float(np.random.default_rng([seed, 3]).uniform(900.0, 2400.0))
    spec = realistic_spec({"fault": fault, "geometry": CATALOGUE[bearing], "shaft_hz": rpm / 60.0,
                           "defect_length_m": 0.0 if fault == "healthy" else 0.5e-3}, seed)
    x = synthesize([spec], FS_HZ, duration_s)[0]
    verdict = diagnose_signal(x, FS_HZ, spec.geometry, load_default_model(), rpm=rpm).verdict
    return {"duration_s": duration_s, "fault": fault, "right": verdict == fault,
            "uncertain": verdict == UNCERTAIN, "wrong": verdict not in (fault, UNCERTAIN)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="machines per bearing and type")
    parser.add_argument("--durations", type=float, nargs="+", default=[4.0, 15.0, 60.0],
                        help="recording lengths, s")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    cases = list(itertools.product(CATALOGUE, FAULTS, range(args.seeds), args.durations))
    rows = Parallel(n_jobs=args.jobs)(delayed(diagnose_case)(*case) for case in tqdm(cases, desc="records"))
    table = pd.DataFrame(rows).groupby(["duration_s", "fault"]).mean()
    print(f"{len(rows)} records ({len(CATALOGUE)} bearings x {args.seeds} machines per row), "
          f"{FS_HZ:g} Hz; shares in %:\n")
    print(table.mul(100).round(1).to_string())


if __name__ == "__main__":
    main()
