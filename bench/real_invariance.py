"""Do the verdicts on the real recordings survive a change of sensor gain, sampling rate or speed?

Every recording of a manifest is diagnosed as given, then after each transform a recording
from another rig or channel could have undergone: a sensor gain (x0.01, x100, which also
covers unit changes), resampling to other acquisition rates (anti-aliased; rates below the
file's own cannot add what was never recorded, so rates above 9 kHz only), a nameplate speed
3 % off the true one, the speed read from the signal (``--rpm auto``), and a speed that swings
(the record time-warped so that its machine runs ``1 + a sin(2 pi 0.2 t)`` times as fast;
this moves the record's resonances by as much, which a real speed change would not), diagnosed
as ``diagnose`` does (order-tracked on a shaft line where the lines allow) and without that
tracking. The table shows, per transform, how many verdicts equal the untransformed ones and
which changed.

    python bench/real_invariance.py
    python bench/real_invariance.py --manifest ../shared/data/real/manifest.csv
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline
from tqdm import tqdm

from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.evaluate import geometry_of, read_manifest
from ballpass.diagnose.file_diagnosis import resample_to
from ballpass.diagnose.model_store import load_default_model
from ballpass.diagnose.readers import read_recording
from ballpass.diagnose.speed_source import SpeedUnreadable
from ballpass.diagnose.verdict import UNCERTAIN

DEFAULT_MANIFEST = Path(__file__).resolve().parents[2] / "shared" / "data" / "real" / "manifest.csv"
GAINS = (0.01, 100.0)
RATES_HZ = (10_000.0, 25_600.0, 51_200.0)
RPM_ERROR = 0.03
SWINGS = (0.01, 0.03)
"""Relative amplitudes of the speed swing."""
SWING_HZ = 0.2
"""Its rate, Hz."""


def transforms(signal: np.ndarray, fs_hz: float, rpm: float):
    """(name, signal, fs_hz, rpm, follow_speed) for every transform of one recording."""
    yield "as given", signal, fs_hz, rpm, True
    for gain in GAINS:
        yield f"gain x{gain:g}", signal * gain, fs_hz, rpm, True
    for rate in RATES_HZ:
        yield f"resampled to {rate / 1000:g} kHz", resample_to(signal, fs_hz, rate), rate, rpm, True
    yield f"rpm +{RPM_ERROR:.0%}", signal, fs_hz, rpm * (1 + RPM_ERROR), True
    yield f"rpm -{RPM_ERROR:.0%}", signal, fs_hz, rpm * (1 - RPM_ERROR), True
    yield "rpm auto", signal, fs_hz, "auto", True
    for swing in SWINGS:
        swung = swinging(signal, fs_hz, swing)
        yield f"speed swing +-{swing:.0%}", swung, fs_hz, rpm, True
        yield f"speed swing +-{swing:.0%}, untracked", swung, fs_hz, rpm, False


def swinging(signal: np.ndarray, fs_hz: float, amplitude: float) -> np.ndarray:
    """``signal`` replayed at ``1 + amplitude sin(2 pi SWING_HZ t)`` times its speed (cut where
    the replay runs out of record)."""
    t = np.arange(signal.size) / fs_hz
    replayed = t - amplitude / (2 * np.pi * SWING_HZ) * (np.cos(2 * np.pi * SWING_HZ * t) - 1.0)
    return CubicSpline(t, signal)(replayed[replayed <= t[-1]])


def verdicts(manifest: Path) -> pd.DataFrame:
    """One row per recording, one column per transform: the verdict."""
    model = load_default_model()
    table = read_manifest(manifest)
    rows = []
    for _, row in tqdm(list(table.iterrows()), desc="recordings"):
        rec = read_recording(row["path"], fs_hz=float(row["fs_hz"]))
        out = {"file": row["file"], "truth": row["fault"]}
        for name, signal, fs, rpm, follow in transforms(rec.signal, rec.fs_hz, float(row["rpm"])):
            try:
                out[name] = diagnose_signal(signal, fs, geometry_of(row), model, rpm=rpm,
                                            follow_speed=follow).verdict
            except SpeedUnreadable:
                out[name] = f"{UNCERTAIN} (speed)"
        rows.append(out)
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--manifest", type=Path, default=DEFAULT_MANIFEST)
    args = parser.parse_args()
    table = verdicts(args.manifest)
    base = table["as given"]
    print(f"{len(table)} recordings; verdicts equal to the untransformed ones:")
    for name in table.columns[3:]:
        same = table[name] == base
        changed = ", ".join(f"{f} {b}->{v}" for f, b, v in
                            zip(table["file"][~same], base[~same], table[name][~same], strict=True))
        print(f"  {name:24s} {same.sum():3d}/{len(table)}" + (f"   changed: {changed}" if changed else ""))


if __name__ == "__main__":
    main()
