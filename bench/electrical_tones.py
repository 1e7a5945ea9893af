"""Line-frequency tones in the demodulation band: the fault calls their beats fake, and the check.

Harmonics of the 50 Hz line frequency in the band (a six-pulse rectifier's 6k +- 1, the 29th to
49th, 1.45-2.45 kHz) beat at multiples of 100 Hz, so the squared envelope holds that comb. For
every catalogue bearing and fault family, the shaft speed near 1800 rpm at which the family's
frequency is a multiple of 100 Hz is simulated healthy and with that defect, with and without
the tones (every other effect drawn from the training ranges). Each record is diagnosed as
``diagnose`` does, and the verdict it would give without the line-frequency check
(:func:`~ballpass.diagnose.verdict_checks.weigh_electrical`) is read off the same run. Per case:
the share right, uncertain and confidently wrong, with and without the check.

    python bench/electrical_tones.py
    python bench/electrical_tones.py --seeds 4 --level 1.0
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
from ballpass.fault_types import FAMILY_OF_FAULT
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.confounders import rectifier_harmonics, rectifier_orders
from ballpass.simulate.kinematics import fault_orders
from ballpass.simulate.records import synthesize

FS_HZ, DURATION_S, LINE_HZ = 12_000.0, 4.0, 50.0
RECTIFIER_HARMONICS = rectifier_orders(LINE_HZ, 1400.0, 2500.0)   # 29th-49th


def coincident_rpm(bearing: str, fault: str) -> float:
    """The speed near 1800 rpm at which ``fault``'s frequency is a multiple of twice the line
    frequency (rpm)."""
    order = getattr(fault_orders(CATALOGUE[bearing]), FAMILY_OF_FAULT[fault])
    line_hz = max(1, round(order * 30.0 / (2 * LINE_HZ))) * 2 * LINE_HZ
    return 60.0 * line_hz / order


def diagnose_case(bearing: str, family_of: str, truth: str, with_tones: bool, level: float,
                  seed: int) -> dict:
    """One record at the speed where ``family_of``'s lines sit on the beat comb."""
    rpm = coincident_rpm(bearing, family_of)
    spec = realistic_spec({"fault": truth, "geometry": CATALOGUE[bearing], "shaft_hz": rpm / 60.0,
                           "defect_length_m": 0.0 if truth == "healthy" else 0.5e-3}, seed)
    x = synthesize([spec], FS_HZ, DURATION_S)[0]
    if with_tones:
        tones = rectifier_harmonics(np.arange(x.size) / FS_HZ, LINE_HZ, RECTIFIER_HARMONICS,
                                    np.random.default_rng(seed))
        x = x + level * x.std() * tones
    d = diagnose_signal(x, FS_HZ, spec.geometry, load_default_model(), rpm=rpm)
    flagged = any("line frequency" in reason for reason in d.reasons)
    return {"bearing": bearing, "family_of": family_of, "truth": truth, "tones": with_tones,
            "with check": d.verdict, "without": d.fault_type if flagged else d.verdict}


def shares(frame: pd.DataFrame, column: str) -> pd.DataFrame:
    right = frame[column] == frame["truth"]
    uncertain = frame[column] == UNCERTAIN
    out = frame.assign(right=right, uncertain=uncertain, wrong=~right & ~uncertain)
    return out.groupby(["tones", "case"])[["right", "uncertain", "wrong"]].mean().mul(100).round(1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=2, help="records per case")
    parser.add_argument("--level", type=float, default=0.5, help="tones' rms over the record's")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    cases = list(itertools.product(CATALOGUE, FAMILY_OF_FAULT, (True, False), range(args.seeds)))
    rows = Parallel(n_jobs=args.jobs)(
        delayed(diagnose_case)(bearing, fault, truth, tones, args.level, seed)
        for seed, (bearing, fault, tones, _) in enumerate(tqdm(cases, desc="records"))
        for truth in ("healthy", fault))
    results = pd.DataFrame(rows)
    results["case"] = np.where(results["truth"] == "healthy", "healthy", "fault on the comb")
    table = pd.concat({"with check": shares(results, "with check"),
                       "without": shares(results, "without")}, axis=1)
    print(f"{len(results)} records, {DURATION_S:g} s at {FS_HZ:g} Hz, each at the speed where a "
          f"fault family sits on the {2 * LINE_HZ:g} Hz beat comb:\n")
    print(table.to_string())


if __name__ == "__main__":
    main()
