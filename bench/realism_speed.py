"""Records per second of :func:`ballpass.simulate.records.synthesize` with all realism on.

Usage: ``python bench/realism_speed.py [--n 400] [--n-2dof 64] [--fs 9000] [--duration 1]``.
Prints the rate of the impulse and 2-DOF models in one process (wall clock and per CPU
second, the latter unaffected by other jobs on the machine) and, for the impulse model, split
over two worker processes (how the dataset generator runs it on 2 cores).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from joblib import Parallel, delayed

from ballpass.fault_types import FAULT_TYPES as FAULTS
from ballpass.simulate.catalogue import CATALOGUE
from ballpass.simulate.records import RecordSpec, Resonance, Tone, synthesize


def realistic_specs(n: int, model: str, seed: int = 0) -> list[RecordSpec]:
    """``n`` records of mixed bearings, speeds and faults with every effect switched on."""
    rng = np.random.default_rng(seed)
    bearings = [CATALOGUE[name] for name in ("6205", "6203", "6305", "ZA-2115")]
    specs = []
    for i in range(n):
        fault = FAULTS[i % 4]
        specs.append(RecordSpec(
            fault=fault, geometry=bearings[int(rng.integers(len(bearings)))],
            shaft_hz=rng.uniform(10, 60), load_n=rng.uniform(100, 2000), model=model,
            defect_length_m=0.0 if fault == "healthy" else 1e-4 * 20 ** rng.uniform(0, 1),
            defect_angle_rad=rng.uniform(-0.3, 0.3), initial_phase_rad=rng.uniform(0, 2 * math.pi),
            resonances=tuple(Resonance(rng.uniform(1000, 6000), rng.uniform(0.02, 0.1), rng.uniform(0.3, 3))
                             for _ in range(3)),
            slip_jitter=rng.uniform(0.005, 0.02), cage_slip=rng.uniform(0, 0.03),
            speed_fluctuation=rng.uniform(0, 0.03), speed_fluctuation_hz=rng.uniform(0.2, 2),
            shaft_harmonic_levels=tuple(rng.uniform(0, 0.5, 10)),
            line_frequency_hz=float(rng.choice([50.0, 60.0])), line_level=rng.uniform(0, 0.3),
            line_harmonic_levels=tuple(rng.uniform(0, 0.1, 2)),
            tones=(Tone(rng.uniform(10, 40), rng.uniform(0, 0.3), 1.0, 0.5, 2),
                   Tone(rng.uniform(0.3, 5), 0.1)),
            spike_rate_hz=rng.uniform(0, 3), am_noise_level=rng.uniform(0, 0.5),
            snr_db=rng.uniform(-5, 20), noise_colour=rng.uniform(0, 1), seed=i,
        ))
    return specs


def rate(specs: list[RecordSpec], fs: float, duration: float) -> tuple[float, float]:
    """Records per wall-clock second and per CPU second (all threads of this process)."""
    synthesize(specs[:4], fs, duration)
    wall, cpu = time.perf_counter(), time.process_time()
    synthesize(specs, fs, duration)
    return len(specs) / (time.perf_counter() - wall), len(specs) / (time.process_time() - cpu)


def parallel_rate(specs: list[RecordSpec], fs: float, duration: float, workers: int) -> float:
    """Records per wall-clock second split over ``workers`` processes (warmed up first)."""
    with Parallel(n_jobs=workers) as parallel:
        parallel(delayed(synthesize)(specs[i:i + 2], fs, duration) for i in range(0, 2 * workers, 2))
        start = time.perf_counter()
        parallel(delayed(synthesize)(specs[i::workers], fs, duration) for i in range(workers))
        return len(specs) / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=400, help="impulse-model records")
    parser.add_argument("--n-2dof", type=int, default=64, help="2-DOF records")
    parser.add_argument("--fs", type=float, default=9000.0, help="sampling rate, Hz")
    parser.add_argument("--duration", type=float, default=1.0, help="record length, s")
    args = parser.parse_args()
    impulse = realistic_specs(args.n, "impulse")
    two_dof = realistic_specs(args.n_2dof, "2dof")
    print(f"{args.duration:g} s records at {args.fs:g} Hz, all realism on "
          "(per CPU second: independent of other load on the machine)")
    wall, cpu = rate(impulse, args.fs, args.duration)
    print(f"impulse, 1 process   : {wall:7.1f} records/s wall, {cpu:7.1f} per CPU second")
    print(f"impulse, 2 processes : {parallel_rate(impulse, args.fs, args.duration, 2):7.1f} records/s wall")
    wall, cpu = rate(two_dof, args.fs, args.duration)
    print(f"2-DOF (numba threads): {wall:7.1f} records/s wall, {cpu:7.1f} per CPU second")


if __name__ == "__main__":
    main()
