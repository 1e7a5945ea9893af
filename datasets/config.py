"""What a training set contains: the parameters, their ranges or grid, the class mix, the seed.

A configuration is a small TOML file (stdlib :mod:`tomllib`) over the defaults of
``default.toml`` (wide ranges: domain randomisation)::

    n = 2000                  # random sampling: the number of records
    seed = 0
    chunk_size = 256          # records per stored chunk

    [classes]                 # shares; a class left out gets no records
    healthy = 0.4
    outer = 0.2
    inner = 0.2
    ball = 0.2

    [params]                  # any key of default.toml (see distributions for the forms)
    rpm = {uniform = [600, 3600]}
    bearing = {choice = ["random", "6205"]}

    [grid]                    # a full grid instead: values of each gridded key
    fault = ["healthy", "outer", "inner"]
    size_mm = [0.18, 0.36, 0.53]
    rpm = [1797, 1730]

With a ``[grid]`` the record count is grid points x ``repeats`` (and ``n`` must not be given);
keys not in the grid are drawn from their ranges, record by record.
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..errors import InputError
from ..fault_types import FAULT_TYPES as FAULTS
from ..simulate.catalogue import CATALOGUE, MIN_PITCH_DIAMETER_M
from ..simulate.dynamics import MAX_LOAD_N, MAX_SLIP_JITTER
from ..simulate.kinematics import MAX_RPM
from ..simulate.records import MAX_GAIN, MAX_LEVEL, MAX_SNR_DB, MAX_SPIKE_RATE_HZ, MIN_GAIN
from .distributions import (
    Distribution,
    Kind,
    LogUniform,
    Uniform,
    Value,
    parse,
    parse_text,
    scalar,
    scalar_text,
)
from .grid import Grid

RANDOM_BEARING = "random"


@dataclass(frozen=True)
class Parameter:
    """A sampled parameter: its kind and the interval (or names) its values must lie in."""

    kind: Kind
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    names: tuple[Value, ...] = ()  # the only values allowed, if given
    defect: bool = False          # only faulty records use it
    also: tuple[float, ...] = ()   # allowed besides the interval (inf: no noise)

    def check_distribution(self, key: str, dist: Distribution) -> None:
        """InputError unless every value ``dist`` draws is allowed: a range only between the
        interval's values (not to a value allowed only by itself, nor between listed ones)."""
        ranged = isinstance(dist, Uniform | LogUniform)
        if ranged and self.names:
            raise InputError(f"{key} takes only {self._listed()}: give one of them, or choice:V1,V2")
        for value in dist.support():
            if ranged and value in self.also:
                raise InputError(f"{key}: {value:g} cannot end a range; give it alone, or in a choice")
            self.check(key, value)

    def _listed(self) -> str:
        return ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in self.names)

    def check(self, key: str, value: Value) -> None:
        """InputError unless ``value`` is allowed."""
        if self.names:
            if value not in self.names:
                raise InputError(f"{key}: unknown value {value!r}; use one of {self._listed()}")
            return
        if value in self.also:
            return
        too_low = self.low is not None and (value <= self.low if self.open_low else value < self.low)
        too_high = self.high is not None and value > self.high
        if too_low or too_high:
            left = "(" if self.open_low else "["
            raise InputError(f"{key}: {value:g} is outside {left}{self.low:g}, {self.high:g}]")


_INF = math.inf
PARAMETERS: dict[str, Parameter] = {
    "bearing": Parameter("str", names=(RANDOM_BEARING, *CATALOGUE)),
    "n_balls": Parameter("int", 3, 100),
    "diameter_ratio": Parameter("float", 0.0, 0.5, open_low=True),
    "pitch_mm": Parameter("float", MIN_PITCH_DIAMETER_M * 1e3, 5000.0),     # no bearing is smaller
    "contact_angle_deg": Parameter("float", 0.0, 45.0),
    "clearance_um": Parameter("float", 0.0, 1000.0),
    "rpm": Parameter("float", 0.0, MAX_RPM, open_low=True),
    "load_n": Parameter("float", 0.0, MAX_LOAD_N, open_low=True),
    "model": Parameter("str", names=("impulse", "2dof")),
    "depth_model": Parameter("str", names=("geometric", "paper")),
    "mass_kg": Parameter("float", 0.0, 1e4, open_low=True),
    "damping_n_s_per_m": Parameter("float", 0.0, 1e6),
    "compliance_gain": Parameter("float", 0.0, MAX_LEVEL),
    "size_mm": Parameter("float", 0.0, 100.0, open_low=True, defect=True),
    "depth_mm": Parameter("float", 0.0, 10.0, defect=True),
    "angle_deg": Parameter("float", -360.0, 360.0, defect=True),
    "phase_deg": Parameter("float", -360.0, 360.0),
    "n_resonances": Parameter("int", 1, 10),
    "resonance_hz": Parameter("float", 0.0, _INF, open_low=True),
    "damping_ratio": Parameter("float", 0.0, 0.99, open_low=True),
    "resonance_gain": Parameter("float", 0.0, MAX_LEVEL),
    "slip_jitter": Parameter("float", 0.0, MAX_SLIP_JITTER),
    "cage_slip": Parameter("float", 0.0, 0.5),
    "speed_fluctuation": Parameter("float", 0.0, 0.5),
    "speed_fluctuation_hz": Parameter("float", 0.0, 100.0, open_low=True),
    "unbalance_ratio": Parameter("float", 0.0, 0.99),
    "unbalance_phase_deg": Parameter("float", -360.0, 360.0),
    "n_shaft_harmonics": Parameter("int", 0, 50),
    "shaft_harmonic_level": Parameter("float", 0.0, MAX_LEVEL),
    "n_tones": Parameter("int", 0, 20),
    "tone_order": Parameter("float", 0.0, 1000.0, open_low=True),
    "tone_level": Parameter("float", 0.0, MAX_LEVEL),
    "tone_sideband_order": Parameter("float", 0.0, 100.0, open_low=True),
    "tone_sideband_ratio": Parameter("float", 0.0, 1.0),
    "tone_n_sidebands": Parameter("int", 0, 20),
    "line_frequency_hz": Parameter("float", names=(0.0, 50.0, 60.0)),
    "line_level": Parameter("float", 0.0, MAX_LEVEL),
    "n_line_harmonics": Parameter("int", 0, 20),
    "line_harmonic_level": Parameter("float", 0.0, MAX_LEVEL),
    "spike_rate_hz": Parameter("float", 0.0, MAX_SPIKE_RATE_HZ),
    "spike_level": Parameter("float", 0.0, MAX_LEVEL),
    "am_noise_level": Parameter("float", 0.0, MAX_LEVEL),
    "am_noise_depth": Parameter("float", 0.0, 1.0),
    "am_noise_order": Parameter("float", 0.0, 1000.0),
    "cage_noise_depth": Parameter("float", 0.0, 1.0),
    "rub_level": Parameter("float", 0.0, MAX_LEVEL),
    "rub_order": Parameter("float", 0.0, 100.0, open_low=True),
    "snr_db": Parameter("float", -60.0, MAX_SNR_DB, also=(_INF,)),
    "noise_colour": Parameter("float", 0.0, 3.0),
    "units": Parameter("str", names=("m/s^2", "g")),
    "gain": Parameter("float", MIN_GAIN, MAX_GAIN),
}
DEFECT_KEYS = tuple(k for k, p in PARAMETERS.items() if p.defect)
RENDER_BYTES_PER_SAMPLE = 45
"""Memory a chunk takes to render, bytes per sample (measured: impulse model, default ranges)."""
MAX_CHUNK_SAMPLES = 2e7
"""Most samples in one chunk (under 1 GB of memory per worker)."""
_BELOW_NYQUIST = ("resonance_hz", "line_frequency_hz")
_SETTINGS = ("n", "seed", "fs_hz", "duration_s", "chunk_size", "repeats")
_TABLES = ("classes", "params", "grid")


def _unknown(what: str, key: str, known: Sequence[str], source: str) -> InputError:
    close = difflib.get_close_matches(key, known, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else f"; known: {', '.join(known)}"
    return InputError(f"unknown {what} {key!r} in {source}{hint}")


@dataclass(frozen=True)
class DatasetConfig:
    """A validated dataset configuration (build it with :func:`load_config`).

    Parameters
    ----------
    params : mapping of str to Distribution
        Every key of :data:`PARAMETERS`.
    classes : mapping of str to float
        Share of each fault type (normalised when drawing).
    grid : mapping of str to tuple
        Gridded keys and their values; empty for random sampling.
    n : int or None
        Number of records (random sampling; None with a grid).
    seed : int
        Global seed; record ``i`` draws from ``SeedSequence(seed, spawn_key=(i,))``.
    fs_hz : float
        Sampling rate, Hz.
    duration_s : float
        Record length, s.
    chunk_size : int
        Records per stored chunk.
    repeats : int
        Records per grid point.
    """

    params: Mapping[str, Distribution]
    classes: Mapping[str, float]
    grid: Mapping[str, tuple[Value, ...]] = field(default_factory=dict)
    n: int | None = None
    seed: int = 0
    fs_hz: float = 9000.0
    duration_s: float = 1.0
    chunk_size: int = 256
    repeats: int = 1

    def __post_init__(self) -> None:
        self._check_settings()
        missing = [k for k in PARAMETERS if k not in self.params]
        if missing:
            raise InputError(f"parameters missing: {', '.join(missing)}")
        for key, dist in self.params.items():
            PARAMETERS[key].check_distribution(key, dist)
        for key in _BELOW_NYQUIST:
            self._check_below_nyquist(key, self.params[key].support())
        for key, values in self.grid.items():
            self._check_grid_values(key, values)
        self._check_classes()
        self._check_chunk_memory()

    def _check_chunk_memory(self) -> None:
        """InputError if the largest chunk would take over MAX_CHUNK_SAMPLES samples to render."""
        records = min(self.chunk_size, self.n_records)
        gigabytes = records * self.n_samples * RENDER_BYTES_PER_SAMPLE / 1e9
        if records * self.n_samples > MAX_CHUNK_SAMPLES:
            raise InputError(f"chunks of {records} records of {self.n_samples} samples would each take "
                             f"{gigabytes:.2g} GB of memory to render, over "
                             f"{MAX_CHUNK_SAMPLES * RENDER_BYTES_PER_SAMPLE / 1e9:.2g} GB; give "
                             f"chunk_size (--chunk-size) {int(MAX_CHUNK_SAMPLES // self.n_samples)} or less")

    def _check_settings(self) -> None:
        positive_ints = {"seed": (self.seed, 0), "chunk_size": (self.chunk_size, 1),
                         "repeats": (self.repeats, 1)}
        if self.n is not None:
            positive_ints["n"] = (self.n, 1)
        for key, (value, least) in positive_ints.items():   # numpy integers too, stored as int
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
                raise InputError(f"{key} must be an integer >= {least}, got {value!r}")
            object.__setattr__(self, key, int(value))
        for key in ("fs_hz", "duration_s"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                    or not (math.isfinite(value) and value > 0):
                raise InputError(f"{key} must be a positive number, got {value!r}")
            object.__setattr__(self, key, float(value))
        if self.grid and self.n is not None:
            raise InputError("n and a [grid] are both given: a grid makes points x repeats "
                             "records; drop n (or --n) or the grid")
        if not self.grid and self.n is None:
            raise InputError("give the number of records: --n N, or n = N in the config file")
        samples = self.fs_hz * self.duration_s
        if round(samples) < 2:
            raise InputError(f"a record of {self.duration_s:g} s at {self.fs_hz:g} Hz is less than two "
                             "samples; lengthen duration_s (--duration)")
        if samples > MAX_CHUNK_SAMPLES:
            raise InputError(f"a record of {self.duration_s:g} s at {self.fs_hz:g} Hz is {samples:.3g} "
                             f"samples, more than one chunk holds ({MAX_CHUNK_SAMPLES:.0e}); shorten "
                             "duration_s (--duration)")

    def _check_below_nyquist(self, key: str, values: Sequence[Value]) -> None:
        top = max(values)
        if top >= self.fs_hz / 2:
            raise InputError(f"{key}: {top} Hz is not below the Nyquist frequency "
                             f"{self.fs_hz / 2:g} Hz; lower it or raise fs_hz")

    def _check_grid_values(self, key: str, values: tuple[Value, ...]) -> None:
        if not values:
            raise InputError(f"grid.{key} has no values")
        if key == "fault":
            for value in values:
                if value not in FAULTS:
                    raise InputError(f"grid.fault: unknown fault {value!r}; use {', '.join(FAULTS)}")
            return
        for value in values:
            PARAMETERS[key].check(f"grid.{key}", value)
        if key in _BELOW_NYQUIST:
            self._check_below_nyquist(f"grid.{key}", values)

    def _check_classes(self) -> None:
        for name, share in self.classes.items():
            if name not in FAULTS:
                raise InputError(f"unknown class {name!r}; use {', '.join(FAULTS)}")
            if isinstance(share, bool) or not isinstance(share, int | float) \
                    or not (math.isfinite(share) and share >= 0):
                raise InputError(f"classes.{name} must be a non-negative share, got {share!r}")
        if "fault" not in self.grid and not sum(self.classes.values()) > 0:
            raise InputError("the class shares add up to 0; give at least one class a share")

    # ------------------------------------------------------------------ derived quantities

    @property
    def grid_points(self) -> Grid:
        return Grid(self.grid, DEFECT_KEYS)

    @property
    def n_records(self) -> int:
        return self.n if self.n is not None else len(self.grid_points) * self.repeats

    @property
    def n_samples(self) -> int:
        """Samples per record."""
        return round(self.fs_hz * self.duration_s)

    @property
    def n_chunks(self) -> int:
        return -(-self.n_records // self.chunk_size)

    def chunk_records(self, chunk: int) -> range:
        """Indices of the records stored in chunk ``chunk``."""
        start = chunk * self.chunk_size
        return range(start, min(start + self.chunk_size, self.n_records))

    # ------------------------------------------------------------------ plain data

    def to_dict(self) -> dict:
        """The configuration as plain data (TOML/JSON types): what the manifest stores."""
        settings = {k: getattr(self, k) for k in _SETTINGS if getattr(self, k) is not None}
        return {
            **settings,
            "classes": dict(self.classes),
            "params": {k: d.to_config() for k, d in self.params.items()},
            "grid": {k: list(v) for k, v in self.grid.items()},
        }

    def canonical_json(self) -> str:
        """:meth:`to_dict` as a JSON string with sorted keys (equal configs, equal strings)."""
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_dict(cls, data: Mapping, source: str = "the configuration") -> DatasetConfig:
        """Validate plain data (every parameter present) into a configuration."""
        for key in data:
            if key not in _SETTINGS + _TABLES:
                raise _unknown("key", key, _SETTINGS + _TABLES, source)
        params = {}
        for key, spec in data.get("params", {}).items():
            if key not in PARAMETERS:
                raise _unknown("parameter", key, list(PARAMETERS), source)
            params[key] = parse(key, spec, PARAMETERS[key].kind)
        grid = {}
        for key, values in data.get("grid", {}).items():
            if key != "fault" and key not in PARAMETERS:
                raise _unknown("grid key", key, ["fault", *PARAMETERS], source)
            if not isinstance(values, list | tuple):
                raise InputError(f"grid.{key} must be a list of values, got {values!r}")
            kind = "str" if key == "fault" else PARAMETERS[key].kind
            grid[key] = tuple(scalar(f"grid.{key}", v, kind) for v in values)
        settings = {k: data[k] for k in _SETTINGS if k in data}
        return cls(params=params, classes=dict(data.get("classes", {})), grid=grid, **settings)


# ---------------------------------------------------------------------- reading and merging

def _read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise InputError(f"config file {path} not found") from None
    except OSError as exc:
        raise InputError(f"cannot read config file {path}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path} is not a TOML text file (not UTF-8 text); give the "
                         "configuration file") from None


def default_config_data() -> dict:
    """The defaults of ``default.toml`` as plain data."""
    with resources.files(__package__).joinpath("default.toml").open("rb") as handle:
        return tomllib.load(handle)


def _merge(base: dict, user: Mapping, source: str) -> dict:
    """``user`` over ``base``: settings and params key by key, classes and grid replaced."""
    merged = {**base, "params": dict(base["params"])}
    for key, value in user.items():
        if key == "params":
            if not isinstance(value, dict):
                raise InputError(f"[params] in {source} must be a table")
            unknown = [k for k in value if k not in PARAMETERS]
            if unknown:
                raise _unknown("parameter", unknown[0], list(PARAMETERS), source)
            merged["params"].update(value)
        elif key in ("classes", "grid"):
            if not isinstance(value, dict):
                raise InputError(f"[{key}] in {source} must be a table")
            merged[key] = value
        elif key in _SETTINGS:
            merged[key] = value
        else:
            raise _unknown("key", key, _SETTINGS + _TABLES, source)
    return merged


def _parse_pairs(option: str, items: Sequence[str]) -> list[tuple[str, str]]:
    """``KEY=VALUE`` items as pairs; InputError on a malformed item or a key given twice."""
    pairs: dict[str, str] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key or not text.strip():
            raise InputError(f"{option} expects KEY=VALUE, got {item!r}")
        if key in pairs:
            raise InputError(f"{option} gives {key} twice ({key}={pairs[key]}, {item.strip()}); "
                             "give each key once")
        pairs[key] = text.strip()
    return list(pairs.items())


def _classes_from_text(text: str) -> dict[str, float]:
    shares = {}
    for key, value in _parse_pairs("--classes", [p for p in text.split(",") if p.strip()]):
        try:
            shares[key] = float(value)
        except ValueError:
            raise InputError(f"--classes: share {value!r} of {key} is not a number") from None
    return shares


def load_config(
    path: str | Path | None = None,
    *,
    n: int | None = None,
    seed: int | None = None,
    fs_hz: float | None = None,
    duration_s: float | None = None,
    chunk_size: int | None = None,
    classes: str | Mapping[str, float] | None = None,
    params: Sequence[str] = (),
    grid: Sequence[str] = (),
) -> DatasetConfig:
    """The configuration of a TOML file (or the defaults) with command-line overrides on top.

    Parameters
    ----------
    path : path or None
        TOML file; None uses ``default.toml`` alone.
    n, seed, fs_hz, duration_s, chunk_size
        Override the file's settings when given.
    classes : str or mapping, optional
        Class shares, e.g. ``"healthy=0.4,outer=0.2,inner=0.2,ball=0.2"`` (replaces the table).
    params : sequence of str
        ``KEY=SPEC`` items such as ``rpm=uniform:600,3600`` (see
        :func:`ballpass.datasets.distributions.parse_text`).
    grid : sequence of str
        ``KEY=V1,V2,...`` items; each replaces that key of the file's grid (or adds it).

    Raises
    ------
    InputError
        Unknown key, bad value or bad range, with a one-line message.
    """
    params, grid = ([items] if isinstance(items, str) else items for items in (params, grid))   # one item
    source = "the defaults" if path is None else str(path)
    data = _merge(default_config_data(), {} if path is None else _read_toml(Path(path)), source)
    overrides = {"n": n, "seed": seed, "fs_hz": fs_hz, "duration_s": duration_s,
                 "chunk_size": chunk_size}
    data.update({k: v for k, v in overrides.items() if v is not None})
    if classes is not None:
        data["classes"] = _classes_from_text(classes) if isinstance(classes, str) else dict(classes)
    for key, text in _parse_pairs("--set", params):
        if key not in PARAMETERS:
            raise _unknown("parameter", key, list(PARAMETERS), "--set")
        data["params"][key] = parse_text(key, text, PARAMETERS[key].kind).to_config()
    data["grid"] = dict(data.get("grid", {}))
    for key, text in _parse_pairs("--grid", grid):
        if key != "fault" and key not in PARAMETERS:
            raise _unknown("grid key", key, ["fault", *PARAMETERS], "--grid")
        kind = "str" if key == "fault" else PARAMETERS[key].kind
        data["grid"][key] = [scalar_text(f"grid.{key}", item.strip(), kind)
                             for item in text.split(",") if item.strip()]
    if classes is not None and "fault" in data["grid"]:
        raise InputError("--classes sets the class shares of random records, but the grid fixes the "
                         f"faults (grid.fault = {data['grid']['fault']}); drop --classes, or fault from "
                         "the grid")
    return DatasetConfig.from_dict(data, source)
