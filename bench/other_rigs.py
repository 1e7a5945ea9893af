"""Does the default model carry over to bearings, rates and speeds the real data do not cover?

Simulated "other rigs": every catalogue bearing, recorded at several acquisition rates and
shaft speeds, healthy and with a defect of each type, every other effect (resonances, noise,
slip, shaft and mains lines, tones, spikes, modulated noise) drawn at random from the
training ranges, 4 s per record. Each record is diagnosed at its own rate (resampled to the
model's 9 kHz inside `diagnose`, as a user's file would be). The tables give, per bearing, per
rate and per fault type, the share called right, *uncertain*, and confidently wrong.

This measures transfer across geometry, rate and speed within the simulation, not realism:
the real recordings are what ``ballpass evaluate`` is for.

    python bench/other_rigs.py                 # 7 bearings x 3 rates x 3 speeds x 4 types x 3
    python bench/other_rigs.py --seeds 4 --defect-mm 1.0 --jobs 2
    python bench/other_rigs.py --rpm 300 5400 --duration 8 --seeds 2   # outside the model's speeds
    python bench/other_rigs.py --rates 25600 48000 --resonance-factor 2.5  # rings at 2-10 kHz
    python bench/other_rigs.py --out rows.csv     # also every record's verdict, to compare two versions
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace
from pathlib import Path

import pandas as pd
from joblib import Parallel, delayed
from tqdm import tqdm

from ballpass.datasets.sampling import realistic_spec
from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.model_store import load_default_model
from ballpass.diagnose.verdict import UNCERTAIN
from ballpass.errors import InputError
from ballpass.fault_types import FAULT_TYPES as FAULTS
from ballpass.fileio import atomic_path
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.records import synthesize

RATES_HZ = (12_000.0, 25_600.0, 48_000.0)
RPMS = (900.0, 1800.0, 2700.0)
DURATION_S = 4.0
REFUSED = "refused"
"""Verdict column of a record ``diagnose`` refuses (one-line input error)."""


def diagnose_case(bearing: str, fs_hz: float, rpm: float, fault: str, seed: int, defect_mm: float,
                  duration_s: float = DURATION_S, resonance_factor: float = 1.0) -> dict:
    """One simulated record of ``bearing`` diagnosed: its verdict and the model's call."""
    fixed = {"fault": fault, "geometry": CATALOGUE[bearing], "shaft_hz": rpm / 60.0,
             "defect_length_m": 0.0 if fault == "healthy" else defect_mm * 1e-3}
    spec = realistic_spec(fixed, seed)
    if resonance_factor != 1.0:
        spec = replace(spec, resonances=tuple(replace(r, centre_hz=r.centre_hz * resonance_factor)
                                              for r in spec.resonances))
    signal = synthesize([spec], fs_hz, duration_s)[0]
    try:
        result = diagnose_signal(signal, fs_hz, spec.geometry, load_default_model(), rpm=rpm)
        verdict, model = result.verdict, result.fault_type
    except InputError:          # e.g. a rate too low for a fast shaft's lines
        verdict = model = REFUSED
    return {"bearing": bearing, "fs_hz": fs_hz, "rpm": rpm, "truth": fault, "seed": seed,
            "verdict": verdict, "model": model}


def outcome_table(results: pd.DataFrame, by: str) -> pd.DataFrame:
    """Per value of ``by``: records, share right, uncertain and confidently wrong (%)."""
    right = results["verdict"] == results["truth"]
    uncertain = results["verdict"] == UNCERTAIN
    refused = results["verdict"] == REFUSED
    frame = results.assign(right=right, uncertain=uncertain, wrong=~right & ~uncertain & ~refused,
                           refused=refused)
    table = frame.groupby(by)[["right", "uncertain", "wrong", "refused"]].mean().mul(100).round(1)
    return table.assign(n=frame.groupby(by).size())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="records per case")
    parser.add_argument("--defect-mm", type=float, default=0.5, help="defect length, mm")
    parser.add_argument("--rpm", type=float, nargs="+", default=RPMS, help="shaft speeds, rpm")
    parser.add_argument("--duration", type=float, default=DURATION_S, help="record length, s")
    parser.add_argument("--rates", type=float, nargs="+", default=RATES_HZ, help="sampling rates, Hz")
    parser.add_argument("--resonance-factor", type=float, default=1.0,
                        help="multiply every drawn housing resonance frequency by this")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, help="also write every record's case and verdict to this CSV "
                        "(not over an existing file)")
    args = parser.parse_args()
    if args.out is not None and args.out.exists():
        parser.error(f"{args.out} exists; name another file")
    cases = list(itertools.product(CATALOGUE, args.rates, args.rpm, FAULTS, range(args.seeds)))
    # every case its own seed, so that each draws its own nuisances (slip, resonances, noise...)
    rows = Parallel(n_jobs=args.jobs)(
        delayed(diagnose_case)(*case[:4], seed, args.defect_mm, args.duration, args.resonance_factor)
        for seed, case in enumerate(tqdm(cases, desc="records")))
    results = pd.DataFrame(rows)
    if args.out is not None:
        with atomic_path(args.out) as tmp:
            results.to_csv(tmp, index=False)
    right = (results["verdict"] == results["truth"]).mean()
    wrong = ((results["verdict"] != results["truth"])
             & ~results["verdict"].isin([UNCERTAIN, REFUSED])).mean()
    print(f"{len(results)} simulated records, {args.defect_mm:g} mm defects: right {right:.1%}, "
          f"uncertain {(results['verdict'] == UNCERTAIN).mean():.1%}, confidently wrong {wrong:.1%}, "
          f"refused {(results['verdict'] == REFUSED).mean():.1%}\n")
    for by in ("bearing", "fs_hz", "rpm", "truth"):
        print(outcome_table(results, by).to_string(), end="\n\n")
    print("confusion (rows: truth, columns: verdict):")
    print(pd.crosstab(results["truth"], results["verdict"]).to_string())


if __name__ == "__main__":
    main()
