"""Does a right fault call's report show another family's lines above its own?

Every catalogue bearing with a 0.5 mm defect of each type, at a random speed of 900-2400 rpm,
with every other effect drawn from the training ranges, 4 s at 12 kHz, diagnosed as
``diagnose`` does. For the calls that name the right type it prints the share whose evidence
shows another family above the called one, read two ways: each family against the shaft orders
and the stronger families' lines (the features' clean prominence, as the report read a fault
call before), and as the call reads them (the report now: the other families count only the
harmonics the call's lines and sidebands do not explain,
:func:`~ballpass.diagnose.verdict_checks.lines_read_from`).

    python bench/evidence_view.py
    python bench/evidence_view.py --seeds 10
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
from ballpass.fault_types import FAMILY_OF_FAULT
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.records import synthesize

FS_HZ, DURATION_S = 12_000.0, 4.0
FAULTS = tuple(FAMILY_OF_FAULT)


def _another_above(levels: dict[str, float | None], fault: str) -> bool:
    own = levels[fault]
    return any(db is not None and (own is None or db > own) for f, db in levels.items() if f != fault)


def diagnose_case(bearing: str, fault: str, seed: int) -> dict:
    """One faulty record: is the call right, and does either reading show another family above?"""
    rpm = float(np.random.default_rng([seed, 5]).uniform(900.0, 2400.0))
    spec = realistic_spec({"fault": fault, "geometry": CATALOGUE[bearing], "shaft_hz": rpm / 60.0,
                           "defect_length_m": 0.5e-3}, seed)
    x = synthesize([spec], FS_HZ, DURATION_S)[0]
    d = diagnose_signal(x, FS_HZ, spec.geometry, load_default_model(), rpm=rpm)
    right = d.verdict == fault
    neutral = {f: float(d.envelope.clean_prominence_db[family]) for f, family in FAMILY_OF_FAULT.items()}
    shown = {line.family: line.prominence_db for line in d.evidence}
    return {"fault": fault, "right": right,
            "another above, each against the stronger": right and _another_above(neutral, fault),
            "another above, as the call reads them": right and _another_above(shown, fault)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=6, help="records per bearing and type")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    cases = list(itertools.product(CATALOGUE, FAULTS, range(args.seeds)))
    rows = pd.DataFrame(Parallel(n_jobs=args.jobs)(delayed(diagnose_case)(*case)
                                                   for case in tqdm(cases, desc="records")))
    right = rows[rows["right"]]
    table = right.groupby("fault").mean(numeric_only=True).drop(columns="right")
    table.insert(0, "right calls", right.groupby("fault").size())
    print(f"{len(rows)} faulty records ({len(CATALOGUE)} bearings x {args.seeds} per type), "
          f"{DURATION_S:g} s at {FS_HZ:g} Hz; shares of the right calls in %:\n")
    print(table.assign(**{c: table[c] * 100 for c in table.columns[1:]}).round(1).to_string())


if __name__ == "__main__":
    main()
