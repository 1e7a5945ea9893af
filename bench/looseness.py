"""Looseness and rubs: impacts once every second shaft turn (or every turn), and what they fake.

A loose part or a rub knocks at a sub-multiple of the shaft rate; knocking every second turn it
fills the envelope with half orders (0.5 x, 1 x, 1.5 x, ...), a comb that REAL-SIGNALS lists
among what a healthy machine may hold and the training sets do not (their shaft lines are
sinusoids, their spikes random). Here every catalogue bearing, healthy and with a 0.5 mm defect
of each type, at a random speed of 900-2400 rpm, with every other effect drawn from the training
ranges, gets rub impacts (``RecordSpec.rub_level``, ringing the record's own resonances) at
``ORDER`` impacts per turn and rms ``LEVEL`` times the bearing signal's. Each record is
diagnosed as ``diagnose`` does; the table gives per rub and fault type the share called right,
*uncertain* and confidently wrong, the share whose half orders a warning names
(:mod:`~ballpass.diagnose.looseness`), and the share of fault calls warned that a once-a-turn
knock would give their lines (:func:`~ballpass.diagnose.verdict_checks.shaft_comb_warning`).

    python bench/looseness.py
    python bench/looseness.py --seeds 4 --levels 1 3 --orders 0.5 1
    python bench/looseness.py --model model.skops
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from tqdm import tqdm

from ballpass.datasets.sampling import realistic_spec
from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.model_store import load_default_model, load_model
from ballpass.diagnose.verdict import UNCERTAIN
from ballpass.fault_types import FAULT_TYPES as FAULTS
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.records import synthesize

FS_HZ, DURATION_S = 12_000.0, 8.0
CHUNK = 12
"""Records diagnosed per task (each task loads the model once)."""


def diagnose_cases(cases: list[tuple], model_path: str | None) -> list[dict]:
    """:func:`diagnose_case` on each of ``cases``, with the model at ``model_path`` (default:
    shipped) loaded once."""
    model = load_model(Path(model_path)) if model_path else load_default_model()
    return [diagnose_case(*case, model) for case in cases]


def diagnose_case(bearing: str, fault: str, seed: int, order: float, level: float, model) -> dict:
    """One record with rub impacts at ``order`` per turn, ``level`` x the bearing signal's rms."""
    rpm = float(np.random.default_rng([seed, 7]).uniform(900.0, 2400.0))
    spec = realistic_spec({"fault": fault, "geometry": CATALOGUE[bearing], "shaft_hz": rpm / 60.0,
                           "defect_length_m": 0.0 if fault == "healthy" else 0.5e-3}, seed)
    spec = replace(spec, rub_level=level, rub_order=order)
    x = synthesize([spec], FS_HZ, DURATION_S)[0]
    d = diagnose_signal(x, FS_HZ, spec.geometry, model, rpm=rpm)
    return {"rub": f"{level:g} x rms at {order:g}/turn" if level else "none", "fault": fault,
            "right": d.verdict == fault, "uncertain": d.verdict == UNCERTAIN,
            "wrong": d.verdict not in (fault, UNCERTAIN),
            "named": any("half orders" in warning for warning in d.warnings),
            "once a turn": any("once a turn" in warning for warning in d.warnings)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="records per bearing, type and rub")
    parser.add_argument("--levels", type=float, nargs="+", default=[1.0, 3.0],
                        help="rub rms over the bearing signal's")
    parser.add_argument("--orders", type=float, nargs="+", default=[0.5, 1.0], help="impacts per turn")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--model", default=None, help="a .skops model (default: shipped)")
    args = parser.parse_args()
    rubs = [(1.0, 0.0), *itertools.product(args.orders, args.levels)]
    cases = [(bearing, fault, seed, order, level) for bearing, fault, seed, (order, level)
             in itertools.product(CATALOGUE, FAULTS, range(args.seeds), rubs)]
    chunks = [cases[i:i + CHUNK] for i in range(0, len(cases), CHUNK)]
    rows = [row for part in Parallel(n_jobs=args.jobs)(
        delayed(diagnose_cases)(chunk, args.model) for chunk in tqdm(chunks, desc=f"{CHUNK} records"))
        for row in part]
    table = pd.DataFrame(rows).groupby(["rub", "fault"])[
        ["right", "uncertain", "wrong", "named", "once a turn"]].mean()
    print(f"{len(rows)} records ({len(CATALOGUE)} bearings x {args.seeds} seeds per row), "
          f"{DURATION_S:g} s at {FS_HZ:g} Hz; shares in %:\n")
    print(table.mul(100).round(1).to_string())


if __name__ == "__main__":
    main()
