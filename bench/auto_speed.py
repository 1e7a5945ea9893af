"""How often does ``--rpm auto`` read the shaft speed right, and when it is wrong, does it say so?

Every catalogue bearing, healthy and with a 0.5 mm defect of each type, at 900, 1800 and 2700
rpm (``--rpm``), with every other effect drawn from the training ranges, recorded at 12 kHz
(``--fs``) for 1 s and 4 s. The speed is read as ``diagnose --rpm auto`` reads it
(:func:`~ballpass.diagnose.speed_source.resolve_speed`, knowing the bearing unless
``--without-bearing``). The table gives per length and type the share read within 1 % and
trusted, read wrong but trusted (the harm), and read right but doubted (4 of 5 shaft harmonics
did not stand out).

    python bench/auto_speed.py
    python bench/auto_speed.py --seeds 3 --without-bearing     # the comb search alone
    python bench/auto_speed.py --rpm 300 600 1200 2400 4800 6000 --fs 25600 --durations 4
"""

from __future__ import annotations

import argparse
import itertools

import pandas as pd
from joblib import Parallel, delayed
from tqdm import tqdm

from ballpass.datasets.sampling import realistic_spec
from ballpass.diagnose.speed_source import resolve_speed
from ballpass.fault_types import FAULT_TYPES as FAULTS
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.records import synthesize

RIGHT_WITHIN = 0.01
"""Relative error of a speed read right."""


def read_case(bearing: str, fault: str, rpm: float, seed: int, duration_s: float,
              with_bearing: bool, fs_hz: float) -> dict:
    """One record's speed read from its signal (recorded at ``fs_hz``, Hz)."""
    spec = realistic_spec({"fault": fault, "geometry": CATALOGUE[bearing], "shaft_hz": rpm / 60.0,
                           "defect_length_m": 0.0 if fault == "healthy" else 0.5e-3}, seed)
    x = synthesize([spec], fs_hz, duration_s)[0]
    speed = resolve_speed(x, fs_hz, "auto", geometry=spec.geometry if with_bearing else None)
    right = abs(speed.shaft_hz * 60.0 / rpm - 1.0) < RIGHT_WITHIN
    trusted = speed.doubt is None
    return {"duration_s": duration_s, "fault": fault, "right, trusted": right and trusted,
            "wrong, trusted": trusted and not right, "right, doubted": right and not trusted}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=6, help="records per bearing, type and speed")
    parser.add_argument("--durations", type=float, nargs="+", default=[1.0, 4.0], help="record lengths, s")
    parser.add_argument("--rpm", type=float, nargs="+", default=[900.0, 1800.0, 2700.0],
                        help="shaft speeds, rpm")
    parser.add_argument("--fs", type=float, default=12_000.0, help="sampling rate, Hz")
    parser.add_argument("--without-bearing", action="store_true",
                        help="do not look behind the bearing's own combs")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    cases = list(itertools.product(CATALOGUE, FAULTS, args.rpm, range(args.seeds), args.durations))
    rows = Parallel(n_jobs=args.jobs)(delayed(read_case)(*case, not args.without_bearing, args.fs)
                                      for case in tqdm(cases, desc="records"))
    table = pd.DataFrame(rows).groupby(["duration_s", "fault"]).mean()
    print(f"{len(rows)} records ({len(CATALOGUE)} bearings x {len(args.rpm)} speeds x {args.seeds} seeds per "
          f"row), {args.fs:g} Hz, bearing {'not ' if args.without_bearing else ''}given; shares in %:\n")
    print(table.mul(100).round(1).to_string())


if __name__ == "__main__":
    main()
