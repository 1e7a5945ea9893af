"""The ``ballpass`` command line: parse, call the library, print. Nothing else lives here.

Every subcommand is a ``_cmd_*`` function taking the parsed arguments and returning an exit
code. Bad input raises :class:`ballpass.errors.InputError`, which :func:`main` turns into one
line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import errno
import functools
import glob
import math
import os
import re
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple

from . import __version__
from .errors import InputError, SeveralSignals, missing_file
from .fileio import check_new_file
from .jsontext import json_text
from .simulate.catalogue import ALIASES, CATALOGUE, GEOMETRY_HELP, bearing_by_name, parse_geometry
from .simulate.geometry import BearingGeometry
from .simulate.kinematics import MAX_RPM, fault_frequencies
from .workers import workers_for

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130   # 128 + SIGINT, as shells report Ctrl-C
EXIT_BROKEN_PIPE = 141   # 128 + SIGPIPE
EXIT_TERMINATED = 143    # 128 + SIGTERM
_TOOL_DESCRIPTION = ("Tell what is wrong with a rolling-element bearing from an accelerometer recording, "
                     "with a classifier trained on simulated faults.")


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as InputError (one line, exit 2)."""

    def error(self, message: str) -> None:
        raise InputError(f"{self.prog}: {message} (see --help)")


# ----------------------------------------------------------------------------- subcommand help

class _Command(NamedTuple):
    summary: str                 # one line, in ``ballpass --help``
    description: str             # what it does, atop ``ballpass NAME --help``
    examples: tuple[str, ...]    # shown under the options


_COMMANDS = {
    "frequencies": _Command(
        "characteristic defect frequencies of a bearing",
        "The cage (FTF), outer-race (BPFO), inner-race (BPFI) and ball (BSF, 2xBSF) frequencies in\n"
        "Hz at a shaft speed, from the bearing's geometry.",
        ("ballpass frequencies --bearing 6205 --rpm 1797",
         "ballpass frequencies --geometry balls=9,d=7.94,D=39.04,angle=0 --rpm 1500 --json")),
    "simulate": _Command(
        "simulate a bearing (Patil 2010 model) to a CSV, NPY or WAV file",
        "Simulate the vibration of a ball bearing, healthy or with a localized defect (size in mm,\n"
        "speed in rpm), to a CSV (time and acceleration), .npy or .wav with its parameters in a JSON\n"
        "beside it.\n"
        "--realistic adds what real recordings hold: a housing resonance, slip, noise, shaft and\n"
        "mains lines.",
        ("ballpass simulate --bearing 6205 --rpm 1797 --fault outer --size 0.5 --realistic "
         "--fs 12000 --duration 4 --out demo.csv",
         "ballpass simulate --fault inner --size 0.3 --model 2dof --out inner.csv --plot inner.png")),
    "diagnose": _Command(
        "diagnose measured recordings (CSV, NPY, MAT, WAV, TDMS)",
        "Tell from an accelerometer recording whether the bearing is healthy or has an outer-race,\n"
        "inner-race or ball defect, with the probability and the envelope-spectrum evidence, or say\n"
        "uncertain. Exit code 0 when diagnosed, 2 on bad input.",
        ("diagnose recording.csv --fs 12000 --bearing 6205 --rpm 1797",
         "diagnose run.mat --bearing 6205 --rpm auto --plot envelope.png",
         "diagnose now.csv --baseline commissioning.csv --bearing 6203 --rpm 1500 --json",
         "diagnose logs/*.csv --fs 25600 --bearing 6205 --rpm 1480 --brief --jobs 2")),
    "generate": _Command(
        "generate a labelled training set of simulated records",
        "Simulate a labelled training set (records in .npy chunks, labels and parameters in CSV)\n"
        "in parallel; a run that was interrupted resumes where it stopped.",
        ("ballpass generate --out train/ --n 2000 --jobs 2",
         "ballpass generate --out grid/ --grid fault=healthy,outer,inner,ball --grid rpm=900,1800 "
         "--set size_mm=loguniform:0.1,2")),
    "train": _Command(
        "train the diagnosis model on a generated training set",
        "Train the fault-type classifier (calibrated) and the size model on a set from\n"
        "`ballpass generate`, reporting their accuracy on held-out simulated conditions.",
        ("ballpass train --data train/ --out model.skops",
         "ballpass train --default --jobs 2 --force")),
    "evaluate": _Command(
        "diagnose every recording of a labelled manifest",
        "Diagnose every file of a labelled manifest and print the per-record table, the confusion\n"
        "matrix and the accuracy. The manifest is a CSV with the columns file (relative to the\n"
        "manifest's folder), fs_hz, rpm, fault (healthy, outer, inner, ball) and the geometry:\n"
        "balls, ball_diameter_mm, pitch_diameter_mm, contact_angle_deg, or instead a bearing column\n"
        "of catalogue names. Optional: size_mm, column, baseline, baseline_fs_hz. An empty fs_hz\n"
        "is the file's own rate, an empty rpm is read from the signal (as --rpm auto), an empty\n"
        "size_mm is not scored.",
        ("ballpass evaluate --manifest ../shared/data/real/manifest.csv --jobs 2",
         "ballpass evaluate --manifest manifest.csv --resample 9000 --json")),
    "benchmark": _Command(
        "benchmark the features against a generated set's truth",
        "Measure how well each feature and the classifier separate the classes of a generated set,\n"
        "cross-validated over held-out conditions; tables and PNG figures go to --out.",
        ("ballpass benchmark --data train/ --out report/ --jobs 2",)),
}


def _add_command(sub, name: str) -> argparse.ArgumentParser:
    """The subparser ``name`` with its summary, description and examples."""
    command = _COMMANDS[name]
    examples = "\n".join(f"  {line}" for line in command.examples)
    return sub.add_parser(name, help=command.summary, description=command.description,
                          epilog=f"examples:\n{examples}",
                          formatter_class=argparse.RawDescriptionHelpFormatter)


# ----------------------------------------------------------------------------- shared options

def add_bearing_options(parser: argparse.ArgumentParser, default: str | None = "6205") -> None:
    """``--bearing NAME`` or ``--geometry balls=..,d=..,D=..,angle=..``."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--bearing", type=given_text, default=None,
                       help=f"catalogue bearing ({', '.join(CATALOGUE)}) or test rig ({', '.join(ALIASES)})"
                            + (f"; default {default}" if default else ""))
    group.add_argument("--geometry", type=given_text, default=None, help=f"any geometry: {GEOMETRY_HELP}")
    parser.set_defaults(default_bearing=default)


def bearing_from_args(args: argparse.Namespace) -> BearingGeometry:
    """The geometry the user asked for with ``--bearing`` or ``--geometry``."""
    if args.geometry:
        return parse_geometry(args.geometry)
    name = args.bearing or args.default_bearing
    if name is None:
        raise InputError("give the bearing with --bearing NAME or --geometry " + GEOMETRY_HELP)
    return bearing_by_name(name)


def given_text(text: str) -> str:
    """argparse type: a value that is not empty (an empty one would pass for no option at all)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty; give a value or leave the option out")
    return text


def given_path(text: str) -> Path:
    """argparse type: a path that is not empty (``Path("")`` is the current folder)."""
    return Path(given_text(text))


def _number(text: str) -> float:
    """``text`` as a float, or the argparse error naming it."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = _number(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive number")
    return value


def shaft_rpm(text: str) -> float:
    """argparse type: a shaft speed, rpm, above 0 and up to :data:`MAX_RPM`."""
    value = positive_float(text)
    if value > MAX_RPM:
        raise argparse.ArgumentTypeError(f"{value:g} rpm is faster than any rolling-element bearing is "
                                         f"rated for; give the shaft speed in rpm, up to {MAX_RPM}")
    return value


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    value = _number(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number")
    return value


def non_negative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be 0 or more")
    return value


def _integer(text: str) -> int:
    """``text`` as an integer, or the argparse error naming it."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def seed_value(text: str) -> int:
    """argparse type: a random seed, an integer >= 0."""
    value = _integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: a seed is a whole number 0 or above")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    value = _integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive integer")
    return value


def worker_count(text: str) -> int:
    """argparse type: a joblib ``n_jobs``, an integer other than 0 (-1: all cores)."""
    value = _integer(text)
    if value == 0:
        raise argparse.ArgumentTypeError("0 means no workers; give 1, a number of workers, or -1 "
                                         "for all cores")
    return value


# ----------------------------------------------------------------------------- frequencies

def _cmd_frequencies(args: argparse.Namespace) -> int:
    geometry = bearing_from_args(args)
    shaft_hz = args.rpm / 60.0
    freqs = fault_frequencies(geometry, shaft_hz)
    orders = {k: v / shaft_hz for k, v in freqs.items()}
    if args.json:
        print(json_text({"bearing": geometry.name, "rpm": args.rpm, "hz": freqs, "orders": orders},
                        indent=2))
        return EXIT_OK
    print(f"{geometry.describe()} at {args.rpm:g} rpm")
    labels = {"shaft": "shaft", "ftf": "FTF (cage)", "bpfo": "BPFO", "bpfi": "BPFI",
              "bsf": "BSF", "two_bsf": "2 x BSF"}
    print(f"{'':12s} {'Hz':>10s} {'orders':>9s}")
    for key, label in labels.items():
        print(f"{label:12s} {_hz_text(freqs[key]):>10s} {orders[key]:9.4f}")
    print(f"cage speed {_hz_text(freqs['ftf'] * 2 * math.pi, 2)} rad/s")
    return EXIT_OK


def _hz_text(value: float, decimals: int = 3) -> str:
    """``value`` with ``decimals`` decimals, or under 1 four significant digits (a slow shaft's
    frequencies would show as 0.000)."""
    return f"{value:.{decimals}f}" if abs(value) >= 1.0 else f"{value:.4g}"


def _add_frequencies(sub) -> None:
    p = _add_command(sub, "frequencies")
    add_bearing_options(p)
    p.add_argument("--rpm", type=shaft_rpm, required=True, help="shaft speed, rpm")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_cmd_frequencies)


# ----------------------------------------------------------------------------- simulate

def _cmd_simulate(args: argparse.Namespace) -> int:
    from .diagnose.features import top_line_order
    from .diagnose.preprocess import check_rate
    from .diagnose.readers import MAX_SAMPLES
    from .simulate_command import write_simulation  # heavy imports only when simulating

    geometry = bearing_from_args(args)
    check_rate(args.fs, top_line_order(geometry) * args.rpm / 60.0, what="--fs",
               fix="raise --fs or lower --rpm: diagnose could not read such a record")
    samples = args.fs * args.duration
    if round(samples) < 2:
        raise InputError(f"--duration {args.duration:g} s at --fs {args.fs:g} Hz is less than two samples; "
                         "lengthen --duration")
    if samples > MAX_SAMPLES:
        raise InputError(f"--fs {args.fs:g} Hz for --duration {args.duration:g} s is {samples:.3g} samples, "
                         f"more than diagnose reads ({MAX_SAMPLES:,}); simulate a shorter record")
    if args.fault != "none" and args.size == 0:
        raise InputError("--size 0 mm: a defect needs a length; give --fault none for a sound bearing")
    if args.out.suffix.lower() == ".wav" and args.fs != round(args.fs):
        raise InputError(f"--fs {args.fs:g} Hz: a WAV file holds a whole number of samples per second; "
                         f"give --fs {round(args.fs)} or write .csv or .npy")
    if args.plot is not None and args.plot.suffix.lower() != ".png":   # nor the recording, nor its JSON
        raise InputError(f"--plot writes a PNG; give a name ending in .png (not {args.plot})")
    write_simulation(args, geometry)
    return EXIT_OK


def _add_simulate(sub) -> None:
    p = _add_command(sub, "simulate")
    add_bearing_options(p, default="6305")
    p.add_argument("--rpm", type=shaft_rpm, default=1200.0, help="shaft speed, rpm (default 1200)")
    p.add_argument("--load", type=positive_float, default=100.0, help="radial load, N (default 100)")
    p.add_argument("--fault", choices=["none", "outer", "inner", "ball"], default="outer",
                   help="defect (default outer; none: a sound bearing, --size ignored)")
    p.add_argument("--size", type=non_negative_float, default=1.0, help="defect length, mm (default 1)")
    p.add_argument("--depth", type=positive_float, default=0.1, help="defect depth, mm (default 0.1)")
    p.add_argument("--angle", type=finite_float, default=0.0,
                   help="defect position from the load direction, degrees (default 0)")
    p.add_argument("--depth-model", choices=["geometric", "paper"], default=None,
                   help="'paper': the depth as given (default); 'geometric': capped at L^2/(4d), the "
                        "most the ball can sink (default with --realistic, as in the training sets)")
    real = p.add_argument_group(
        "realism (any of these renders the housing-accelerometer chain; none: the paper's model)")
    real.add_argument("--model", choices=["2dof", "impulse"], default=None,
                      help="2-DOF rotor (default) or the fast phenomenological impulse model")
    real.add_argument("--realistic", action="store_true",
                      help="draw every unset effect at random (seeded) from the training ranges, the unit "
                           "(m/s^2 or g) and sensor gain too: domain-randomised, not typical levels")
    real.add_argument("--resonance", action="append", default=[], metavar="HZ[:ZETA[:GAIN]]",
                      help="housing/sensor mode: centre Hz, damping ratio (default 0.05) and gain over the "
                           "direct path far above the centre (default 1), e.g. 3000:0.05 (repeatable)")
    real.add_argument("--slip-jitter", type=float, default=None,
                      help="rms impact-spacing jitter, fraction of the spacing (0-0.1; 0.005-0.02 typical)")
    real.add_argument("--cage-slip", type=float, default=None, help="mean slip, fraction")
    real.add_argument("--speed-fluctuation", type=float, default=None,
                      help="slow shaft-speed variation, relative amplitude")
    real.add_argument("--shaft-harmonics", default=None, metavar="L1,L2,..",
                      help="1x, 2x, .. shaft line amplitudes relative to the bearing signal rms")
    real.add_argument("--line-frequency", type=float, choices=[0.0, 50.0, 60.0], default=None,
                      help="mains frequency, Hz")
    real.add_argument("--line-level", type=float, default=None,
                      help="mains line amplitude relative to the bearing signal rms")
    real.add_argument("--spikes", type=float, default=None, metavar="RATE",
                      help="isolated sensor spikes per second")
    real.add_argument("--rub", default=None, metavar="LEVEL[:ORDER]",
                      help="impacts of a loose part or a rub, rms relative to the bearing signal's, "
                           "ORDER per shaft turn (default 0.5: every second turn, as looseness)")
    real.add_argument("--snr", type=float, default=None, help="measurement noise SNR, dB")
    real.add_argument("--noise-colour", type=float, default=None,
                      help="noise PSD slope exponent (0 white, 1 pink)")
    real.add_argument("--units", choices=["m/s^2", "g"], default=None, help="output unit (default m/s^2)")
    p.add_argument("--fs", type=positive_float, default=9000.0, help="sampling rate, Hz (default 9000)")
    p.add_argument("--duration", type=positive_float, default=1.0,
                   help="record length after the start-up transient, s (default 1)")
    p.add_argument("--seed", type=seed_value, default=0,
                   help="seed of every random draw: the initial cage phase, and with the realism "
                        "options their noise, slip and (--realistic) every effect drawn")
    p.add_argument("--engine", choices=["auto", "numba", "numpy", "solve_ivp"], default="auto",
                   help="integrator of the 2-DOF model (auto: numba if installed, else numpy)")
    p.add_argument("--out", type=given_path, required=True, help="file to write: .csv/.txt, .npy or .wav")
    p.add_argument("--plot", type=given_path, default=None, help="also write a PNG of the signal")
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.set_defaults(func=_cmd_simulate)


# ----------------------------------------------------------------------------- diagnose

def _model_from_args(args: argparse.Namespace):
    from .diagnose.model_store import model_at

    return model_at(args.model)


def _rpm_value(text: str) -> float | str:
    """argparse type for --rpm: a positive number or "auto"."""
    return "auto" if text.strip().lower() == "auto" else shaft_rpm(text)


ALL_COLUMNS = "all"
"""``--column all``: diagnose every signal column or channel of each file."""


def _cmd_diagnose(args: argparse.Namespace) -> int:
    from joblib import Parallel, delayed

    if args.ppr != 1 and args.tacho is None:
        raise InputError("--ppr counts tacho pulses per revolution; give it with --tacho COLUMN")
    if args.baseline is None and (args.baseline_column is not None or args.baseline_fs is not None):
        raise InputError("--baseline-column and --baseline-fs describe the baseline; give it with "
                         "--baseline FILE")
    if str(args.baseline_column).strip().lower() == ALL_COLUMNS:
        raise InputError("--baseline-column names one column of the baseline (every recording's column "
                         "is compared with it); give its name or index")
    every_column = str(args.column).strip().lower() == ALL_COLUMNS
    args.files = _expand_patterns(args.files)
    if args.plot and not args.plot.is_dir() and (len(args.files) > 1 or every_column):
        raise InputError("--plot FILE.png takes one recording; for several, give an existing folder "
                         "(--plot DIR) to get one PNG each")
    if args.plot and not args.plot.is_dir():
        if args.plot.suffix.lower() != ".png":
            raise InputError(f"--plot writes a PNG; give a name ending in .png, or an existing folder "
                             f"(not {args.plot})")
        _refuse_writing_over_inputs(args.plot, [*args.files, *([args.baseline] if args.baseline else [])])
        check_new_file(args.plot, args.force)
    given = bearing_from_args(args) if args.bearing or args.geometry else None
    # a model file the user named is checked first; the shipped one (about 2 s to load) only
    # once a recording passes the cheap checks, and only here if the recordings are diagnosed
    # here (worker processes load it themselves, once each)
    if args.model:
        _model_from_args(args)
    several = len(args.files) > 1 or every_column
    planned: list[DiagnosisTask | tuple[Path, InputError]] = []    # in the order given
    for path in args.files:
        try:
            planned += _diagnosis_tasks(path, args, given, every_column)
        except InputError as exc:
            if not several:
                raise
            planned.append((path, exc))
    tasks = [t for t in planned if isinstance(t, DiagnosisTask)]
    plots = iter(_plot_paths(args.plot, tasks, every_column, args.force) if args.plot else ())
    options = {"fs_hz": args.fs, "baseline_path": args.baseline, "baseline_fs_hz": args.baseline_fs,
               "baseline_column": args.baseline_column, "tacho": args.tacho, "pulses_per_rev": args.ppr,
               "speed_column": args.speed_column}
    results = iter(Parallel(n_jobs=workers_for(args.jobs, len(tasks)), return_as="generator")(
        delayed(_diagnose_task)(args.model, task, options) for task in tasks))
    failed = 0
    for entry in planned:
        if not isinstance(entry, DiagnosisTask):           # (path, refusal)
            failed += _report_failure(entry[1], several, str(entry[0]), args.json)
            continue
        result, plot = next(results), next(plots, None)
        if isinstance(result, InputError):
            column = f" [{entry.column}]" if every_column else ""
            failed += _report_failure(result, several, f"{entry.path}{column}", args.json,
                                      f" (column {entry.column})" if every_column else "")
            continue
        if every_column:
            result.source = f"{entry.path} [{entry.column}]"
        if args.json:                                 # the PNG named, as --plot DIR picks its name
            shown = json_text(result.to_dict() | ({"plot": str(plot)} if plot else {}), sort_keys=True)
        elif args.brief:
            shown = result.to_line() + (f" | plot {plot}" if plot else "")
        else:
            shown = result.to_text() + (f"\n  plot: {plot}" if plot else "")
        print(shown, flush=True)
        if plot:
            from .diagnose.diagnosis_plot import plot_diagnosis

            plot_diagnosis(result, plot)
    return EXIT_BAD_INPUT if failed else EXIT_OK


def _refuse_writing_over_inputs(target: Path, inputs: Sequence[Path]) -> None:
    """InputError if ``target`` is one of the ``inputs`` (which ``--force`` must not replace)."""
    for source in inputs:
        if target.exists() and source.exists() and target.samefile(source):
            raise InputError(f"{target} is one of the recordings read; choose another name for the output")


def _plot_paths(plot: Path, tasks: list[DiagnosisTask], every_column: bool, force: bool) -> list[Path]:
    """Where each of ``tasks``' ``--plot`` PNG goes: ``plot`` itself, or in a folder ``plot`` one
    per recording named after its file (and column), ``-2``, ``-3``, ... where names repeat;
    each checked up front, so that nothing is overwritten without ``force``."""
    if not plot.is_dir():
        return [plot] * len(tasks)
    paths: list[Path] = []
    for task in tasks:
        column = f"_{re.sub(r'[^A-Za-z0-9.-]+', '_', str(task.column))}" if every_column else ""
        name, n = f"{task.path.stem}{column}.png", 1
        while plot / name in paths:
            n += 1
            name = f"{task.path.stem}{column}-{n}.png"
        check_new_file(plot / name, force)
        paths.append(plot / name)
    return paths


def _expand_patterns(paths: Sequence[Path]) -> list[Path]:
    """``paths`` with each that names no file but holds a wildcard (``*``, ``?``, ``[``) replaced
    by the files it matches, sorted, for shells that do not expand them (Windows ``cmd``);
    InputError if such a pattern matches nothing."""
    out: list[Path] = []
    for path in paths:
        if path.exists() or not any(c in str(path) for c in "*?["):
            out.append(path)
            continue
        matches = sorted(Path(p) for p in glob.glob(str(path), recursive=True) if Path(p).is_file())
        if not matches:
            raise InputError(f"{path} matches no file; check the pattern and folder")
        out += matches
    return out


class DiagnosisTask(NamedTuple):
    """One recording for ``diagnose``: a file's column, its bearing, its speed (rpm, or None
    / ``"auto"`` as given) and notes on where the bearing came from."""

    path: Path
    column: str | int | None
    geometry: BearingGeometry
    rpm: float | str | None
    notes: tuple[str, ...] = ()


def _diagnosis_tasks(path: Path, args: argparse.Namespace, given: BearingGeometry | None,
                     every_column: bool) -> list[DiagnosisTask]:
    """The recordings of ``path`` to diagnose (one per signal column with ``--column all``), of
    bearing ``given`` or else the one its sidecar JSON names; InputError for what can be refused
    without reading the file."""
    if not path.exists():          # before the diagnosis's imports (seconds) for a mistyped name
        raise missing_file(path)
    from .sidecar import geometry_from_metadata, sidecar_metadata

    geometry = given or geometry_from_metadata(sidecar_metadata(path))
    if geometry is None:
        raise InputError(f"{path}: give the bearing with --bearing NAME or --geometry {GEOMETRY_HELP}")
    notes = () if given else (f"bearing {geometry.name} from {path.with_suffix('.json').name}",)
    columns = _signal_columns(path, args) if every_column else [args.column]
    return [DiagnosisTask(path, column, geometry, args.rpm, notes) for column in columns]


def _diagnose_task(model_path: Path | None, task: DiagnosisTask, options: dict):
    """The diagnosis of ``task`` with the model at ``model_path`` (None: the shipped one), or the
    InputError refusing it (returned, so that one bad recording among several does not stop a
    pool of workers)."""
    from .diagnose.file_diagnosis import diagnose_file
    from .diagnose.model_store import model_at

    try:
        return diagnose_file(task.path, model_at(model_path), geometry=task.geometry, rpm=task.rpm,
                             column=task.column, notes=task.notes, **options)
    except InputError as exc:
        return exc


def _report_failure(exc: InputError, several: bool, source: str, as_json: bool, where: str = "") -> int:
    """One bad recording among several is reported and skipped (1 counted), with ``--json`` also
    as an object ``{"source", "error"}`` in the output; a lone one raises."""
    if not several:
        raise exc
    print(f"error: {exc}{where}", file=sys.stderr)   # one bad file does not stop the others
    if as_json:
        print(json_text({"source": source, "error": str(exc)}, sort_keys=True), flush=True)
    return 1


def _signal_columns(path: Path, args: argparse.Namespace) -> list[str]:
    """Every signal column or channel of ``path`` (``--column all``), the speed channel's left out."""
    from .diagnose.readers import read_recording

    try:
        rec = read_recording(path, fs_hz=args.fs)
        channels = rec.channels or (rec.column,)
    except SeveralSignals as several:     # a .mat or .tdms file: nothing is read by default
        channels = several.channels
    speed = args.tacho if args.tacho is not None else args.speed_column
    if speed is not None:                 # named as the file names it, if given by its index
        speed = read_recording(path, fs_hz=args.fs, column=speed).column
    columns = [c for c in channels if c != speed]
    if not columns:
        raise InputError(f"{path} holds no signal column besides the speed channel {speed!r}")
    return columns


def _add_diagnose(sub) -> None:
    p = _add_command(sub, "diagnose")
    p.add_argument("files", nargs="+", type=Path, help="recordings to diagnose")
    p.add_argument("--fs", type=positive_float, default=None,
                   help="sampling rate, Hz: needed when the file holds none (no time column or "
                        "header rate); given, it overrides the file's, and a warning says so")
    speed = p.add_mutually_exclusive_group()
    speed.add_argument("--rpm", type=_rpm_value, default=None,
                       help="shaft speed in rpm, or 'auto' to estimate it from the signal; a speed "
                            "that wanders is followed on a shaft line where the lines show it")
    speed.add_argument("--tacho", default=None, metavar="COLUMN",
                       help="a tachometer pulse channel of the same file (name or index): the speed "
                            "is read from it and a varying-speed record is order-tracked")
    speed.add_argument("--speed-column", default=None, metavar="COLUMN",
                       help="an analog speed channel of the same file, in rpm (name or index): a "
                            "varying-speed record is order-tracked with it")
    p.add_argument("--ppr", type=positive_int, default=1, help="tacho pulses per revolution (1)")
    add_bearing_options(p, default=None)
    p.add_argument("--column", default=None,
                   help="column name or 0-based index to read; 'all': every signal column or channel")
    p.add_argument("--model", type=given_path, default=None,
                   help="a .skops model from `ballpass train` (default: the shipped model)")
    p.add_argument("--baseline", type=given_path, default=None,
                   help="a recording of the same machine in good condition")
    p.add_argument("--baseline-fs", type=positive_float, default=None, metavar="HZ",
                   help="the baseline's sampling rate, if it differs from --fs and the file "
                        "does not say")
    p.add_argument("--baseline-column", default=None, metavar="COLUMN",
                   help="the baseline's column (name or 0-based index), if not the one --column "
                        "reads")
    output = p.add_mutually_exclusive_group()
    output.add_argument("--json", action="store_true", help="one JSON object per file")
    output.add_argument("--brief", action="store_true",
                        help="one line per file: verdict, line levels, window agreement, warnings")
    p.add_argument("--jobs", type=worker_count, default=1,
                   help="recordings diagnosed at once, their output in the order given (-1: all cores)")
    p.add_argument("--plot", type=given_path, default=None,
                   help="PNG of the envelope spectrum with the fault harmonics marked; an existing "
                        "folder: one PNG per recording in it, named after the file")
    p.add_argument("--force", action="store_true", help="overwrite the --plot file(s)")
    p.set_defaults(func=_cmd_diagnose)


# ----------------------------------------------------------------------------- train

def _cmd_train(args: argparse.Namespace) -> int:
    from .diagnose.model_store import MODEL_SUFFIX, default_model_path, save_model
    from .diagnose.training import build_default_model, format_report, train_from_dataset

    out = args.out or (default_model_path() if args.default else None)
    if out is None:
        raise InputError("give --out model.skops (or --default to rebuild the shipped model)")
    if out.suffix != MODEL_SUFFIX:   # checked before training, not after
        raise InputError(f"{out}: model files are written as {MODEL_SUFFIX}; name it e.g. "
                         f"{out.with_suffix(MODEL_SUFFIX).name}")
    if args.default == bool(args.data):
        raise InputError("give either --data DIR (a generated set) or --default")
    check_new_file(out, args.force)   # the shipped model too: a rebuild replaces it knowingly
    if args.default:
        model, report = build_default_model(n_jobs=args.jobs, progress=not args.quiet)
    else:
        model, report = train_from_dataset(args.data, n_jobs=args.jobs, progress=not args.quiet)
    save_model(model, out)
    print(format_report(report))
    print(f"model written to {out}")
    return EXIT_OK


def _add_train(sub) -> None:
    p = _add_command(sub, "train")
    p.add_argument("--data", type=given_path, default=None, help="a folder from `ballpass generate`")
    p.add_argument("--default", action="store_true",
                   help="regenerate the default training set and rebuild the shipped model")
    p.add_argument("--out", type=given_path, default=None, help="model file to write (.skops)")
    p.add_argument("--jobs", type=worker_count, default=1,
                   help="parallel workers for the features (-1: all cores)")
    p.add_argument("--force", action="store_true", help="overwrite an existing model file")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_cmd_train)


# ----------------------------------------------------------------------------- evaluate

def _cmd_evaluate(args: argparse.Namespace) -> int:
    from .diagnose.evaluate import diagnose_with_model, evaluate_manifest, format_evaluation

    _model_from_args(args)                   # a bad model file is refused before any work
    diagnose = functools.partial(diagnose_with_model, model_path=args.model, rpm_auto=args.rpm_auto)
    result = evaluate_manifest(args.manifest, diagnose, resample_hz=args.resample,
                               progress=not args.quiet, n_jobs=args.jobs)
    if args.json:
        print(json_text(result.to_dict(), sort_keys=True))
    else:
        print(format_evaluation(result))
    return EXIT_OK


def _add_evaluate(sub) -> None:
    p = _add_command(sub, "evaluate")
    p.add_argument("--manifest", type=given_path, required=True,
                   help="the manifest CSV (its columns: see above)")
    p.add_argument("--resample", type=positive_float, default=None, metavar="HZ",
                   help="bring every file to this rate first (e.g. 9000)")
    p.add_argument("--rpm-auto", action="store_true",
                   help="read every shaft speed from the signal (as diagnose --rpm auto), not "
                        "from the manifest")
    p.add_argument("--model", type=given_path, default=None, help="a .skops model (default: shipped)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--jobs", type=worker_count, default=1,
                   help="recordings diagnosed at once (-1: all cores)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_evaluate)


# ----------------------------------------------------------------------------- generate

def _cmd_generate(args: argparse.Namespace) -> int:
    from .datasets import generate_dataset, load_config  # heavy imports only when generating

    config = load_config(args.config, n=args.n, seed=args.seed, fs_hz=args.fs,
                         duration_s=args.duration, chunk_size=args.chunk_size,
                         classes=args.classes, params=args.set, grid=args.grid)
    try:
        summary = generate_dataset(config, args.out, jobs=args.jobs, force=args.force,
                                   progress=not args.quiet, backend=args.backend,
                                   scheduler=args.scheduler)
    except KeyboardInterrupt:     # SIGTERM too (_Terminated)
        print(f"{args.out}: stopped; the same command again resumes it, keeping the chunks written",
              file=sys.stderr)
        raise
    classes = ", ".join(f"{k} {v}" for k, v in summary.class_counts.items())
    print(f"{summary.path}: {summary.n_records} records ({classes}); generated "
          f"{summary.n_generated} in {summary.seconds:.1f} s ({summary.records_per_s:.1f} records/s)")
    _note_records_too_short(summary.path, config.duration_s)
    _note_speeds_capped(summary.path, config.fs_hz, summary.n_records)
    return EXIT_OK


def _note_records_too_short(path: Path, duration_s: float) -> None:
    """Say when the records of the set in ``path`` are too short for ``train`` and ``benchmark``."""
    from .datasets.load import slowest_cage_hz
    from .diagnose.preprocess import shortest_record_s

    cage_hz = slowest_cage_hz(path)
    need_s = shortest_record_s(cage_hz)
    if duration_s < need_s:
        print(f"note: records of {duration_s:g} s are too short for train and benchmark: the slowest "
              f"cage rate in the set, {cage_hz:.3g} Hz, needs {need_s:.3g} s to part the fault lines "
              "from their sidebands; lengthen --duration if the set is for them", file=sys.stderr)


def _note_speeds_capped(path: Path, fs_hz: float, n_records: int) -> None:
    """Say how many records of the set in ``path`` turn slower than drawn, capped by the rate."""
    from .datasets.load import capped_speed_count
    from .diagnose.features import ANALYSIS_FS_HZ

    capped = capped_speed_count(path)
    if not capped:
        return
    fix = ("raise --fs (fs_hz) to keep them" if fs_hz < ANALYSIS_FS_HZ else
           f"the {ANALYSIS_FS_HZ:g} Hz rate diagnose analyses at sets the limit: lower the rpm range to "
           "keep them")
    print(f"note: {capped} of {n_records} records turn slower than the speed drawn for them: at "
          f"{min(fs_hz, ANALYSIS_FS_HZ):g} Hz their fault lines allow no faster shaft (labels.csv holds the "
          f"speeds used); {fix}", file=sys.stderr)


def _add_generate(sub) -> None:
    p = _add_command(sub, "generate")
    p.add_argument("--config", type=given_path, default=None,
                   help="TOML file of ranges/grid/classes over the defaults (datasets/default.toml)")
    p.add_argument("--out", type=given_path, required=True,
                   help="output folder (resumed if it holds the same configuration)")
    p.add_argument("--n", type=int, default=None, help="number of records (random sampling)")
    p.add_argument("--seed", type=seed_value, default=None, help="global seed (default 0)")
    p.add_argument("--fs", type=positive_float, default=None, help="sampling rate, Hz (9000)")
    p.add_argument("--duration", type=positive_float, default=None, help="record length, s (1)")
    p.add_argument("--chunk-size", type=int, default=None, help="records per chunk file (256)")
    p.add_argument("--classes", default=None,
                   help="class shares, e.g. healthy=0.4,outer=0.2,inner=0.2,ball=0.2")
    p.add_argument("--set", action="append", default=[], metavar="KEY=SPEC",
                   help="a parameter (any key of datasets/default.toml): rpm=1797, "
                        "rpm=uniform:600,3600, size_mm=loguniform:0.1,2, model=choice:impulse,2dof "
                        "(repeatable)")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2",
                   help="grid the parameter over these values (repeatable; replaces that key of a "
                        "--config grid; the records are then the grid points x repeats, so --n is not given)")
    p.add_argument("--jobs", type=worker_count, default=None, help="parallel workers (-1: all cores)")
    p.add_argument("--backend", choices=["loky", "threading", "dask"],   # datasets.generate.BACKENDS
                   default=None, help="joblib backend (dask: see --scheduler)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address, e.g. tcp://host:8786")
    p.add_argument("--force", action="store_true",
                   help="replace a different dataset in --out, or write into a non-empty folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_generate)


# ----------------------------------------------------------------------------- benchmark

def _cmd_benchmark(args: argparse.Namespace) -> int:
    from .diagnose.benchmark_report import run_benchmark  # heavy imports only when benchmarking

    bench = run_benchmark(args.data, args.out, jobs=args.jobs, force=args.force, progress=not args.quiet,
                          n_splits=args.folds, n_bins=args.bins, seed=args.seed)
    summary = bench.summary()
    print(f"{args.out}: {summary['n_records']} records ({summary['n_skipped']} left out); held-out accuracy "
          f"{100 * summary['model_accuracy']:.1f} %, rules {100 * summary['rule_accuracy']:.1f} %; "
          f"see {Path(args.out) / 'report.md'}")
    if summary["n_folds"] < args.folds:
        print(f"note: {summary['n_folds']} folds, not {args.folds}: the set holds {summary['n_folds']} "
              "conditions, and each fold holds one out at least")
    return EXIT_OK


def _add_benchmark(sub) -> None:
    p = _add_command(sub, "benchmark")
    p.add_argument("--data", type=given_path, required=True, help="dataset folder (from ballpass generate)")
    p.add_argument("--out", type=given_path, required=True, help="report folder (new or empty)")
    p.add_argument("--jobs", type=worker_count, default=1, help="processes for the features (-1: all cores)")
    p.add_argument("--folds", type=positive_int, default=5,
                   help="cross-validation folds, grouped by condition (at most one per condition)")
    p.add_argument("--bins", type=positive_int, default=6,
                   help="bins per condition variable (SNR, size, ...)")
    p.add_argument("--seed", type=seed_value, default=0, help="seed of the model and the MI estimator")
    p.add_argument("--force", action="store_true", help="write into a non-empty --out folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_benchmark)


# ----------------------------------------------------------------------------- registry
# Each subcommand registers here with an _add_* function (helpers: add yours below).

_SUBCOMMANDS: list[Callable] = [_add_frequencies, _add_simulate, _add_diagnose, _add_generate,
                                 _add_train, _add_evaluate, _add_benchmark]


def build_parser() -> argparse.ArgumentParser:
    """The ``ballpass`` parser with every subcommand."""
    parser = _Parser(prog="ballpass", description=_TOOL_DESCRIPTION,
                     epilog="Run `ballpass COMMAND --help` for a command's options and examples.")
    parser.add_argument("--version", action="version", version=f"ballpass {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in _SUBCOMMANDS:
        add(sub)
    return parser


class _Terminated(KeyboardInterrupt):
    """SIGTERM (a ``kill``, a job scheduler's stop), raised as an interrupt so that a parallel run
    stops its workers as it does on Ctrl-C (left alone, loky's workers outlive the process). A
    compiled loop (the 2-DOF kernel) finishes its call first."""


PATH_ERRNOS = frozenset({errno.ENAMETOOLONG, errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.EACCES,
                         errno.EPERM, errno.EROFS, errno.ELOOP, errno.ENOSPC})
"""Errors of a path the user gave (reported in one line); any other OSError is a fault of ours."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise _Terminated


def _run(argv: Sequence[str]) -> int:
    # only over the default action: a SIGTERM the caller ignores or handles stays theirs
    take_sigterm = (threading.current_thread() is threading.main_thread()
                    and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL)
    if take_sigterm:
        signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        args, unknown = build_parser().parse_known_args(argv)
        if unknown:   # named for the subcommand they were given to, as its other usage errors are
            raise InputError(f"ballpass {args.command}: unrecognized arguments: {' '.join(unknown)} "
                             "(see --help)")
        return args.func(args)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except _Terminated:
        print("terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:     # the reader left (``| head``): stop quietly, as Unix tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())   # no error at exit's flush
        return EXIT_BROKEN_PIPE
    except OSError as exc:      # a path the user gave that the system refuses (e.g. too long a name)
        if exc.filename is None or exc.errno not in PATH_ERRNOS:
            raise
        print(f"error: {exc.filename}: {exc.strerror or exc}; check the path", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        if take_sigterm:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ballpass`` console script."""
    return _run(sys.argv[1:] if argv is None else argv)


def diagnose_main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``diagnose`` console script (= ``ballpass diagnose``)."""
    return _run(["diagnose", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    raise SystemExit(main())
