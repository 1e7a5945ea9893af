"""Record ``i`` of a configuration: its parameters (a :class:`RecordSpec`) and its label row.

Everything about record ``i`` comes from ``SeedSequence(seed, spawn_key=(i,))``: one child
stream draws its parameters, the other gives the integer seed the synthesiser uses. A record is
therefore the same whatever chunk, process or machine makes it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from ..diagnose.features import max_shaft_hz
from ..simulate.catalogue import CATALOGUE
from ..simulate.geometry import BearingGeometry
from ..simulate.records import RecordSpec, Resonance, Tone
from .config import RANDOM_BEARING, DatasetConfig
from .distributions import Choice, Value

MAX_BALL_FILL = 0.7
"""Largest share of the pitch circle the balls of a random geometry may fill (``Z d <= 0.7 pi D``);
real deep-groove bearings fill about 60 %. Fuller ones put BPFO on 2 x BSF
(``BPFO / 2BSF = pi fill / (2 (1 + r))``), which real bearings rarely do."""

SPEED_MARGIN = 0.97
"""Shaft speeds are kept below this share of the fastest the analysis can show at the record's
rate (:func:`ballpass.diagnose.features.max_shaft_hz`)."""

LABEL_COLUMNS = ("record", "chunk", "condition")
"""Columns the dataset adds in front of :meth:`RecordSpec.to_row`'s."""


def fastest_shaft_hz(geometry: BearingGeometry, fs_hz: float) -> float:
    """The fastest shaft (Hz) a record of ``geometry`` at ``fs_hz`` (Hz) is drawn at: slower
    speeds are kept, faster ones capped to it (:data:`SPEED_MARGIN`)."""
    return SPEED_MARGIN * max_shaft_hz(geometry, fs_hz)


def record_streams(seed: int, index: int) -> tuple[np.random.Generator, int]:
    """The parameter generator and the synthesis seed (0 <= seed < 2**63) of record ``index``."""
    params_seq, synth_seq = np.random.SeedSequence(seed, spawn_key=(index,)).spawn(2)
    synth_seed = int(synth_seq.generate_state(1, np.uint64)[0]) >> 1
    return np.random.default_rng(params_seq), synth_seed


def most_balls(diameter_ratio: float) -> int:
    """Most balls of ``d = diameter_ratio * D`` filling at most :data:`MAX_BALL_FILL` of the pitch circle."""
    return max(3, math.floor(MAX_BALL_FILL * math.pi / diameter_ratio))


def _random_geometry(value: Callable[[str], Value]) -> BearingGeometry:
    ratio = value("diameter_ratio")
    pitch_m = value("pitch_mm") * 1e-3
    return BearingGeometry(
        n_balls=min(value("n_balls"), most_balls(ratio)),
        ball_diameter_m=ratio * pitch_m,
        pitch_diameter_m=pitch_m,
        contact_angle_rad=math.radians(value("contact_angle_deg")),
        radial_clearance_m=value("clearance_um") * 1e-6,
        name=RANDOM_BEARING,
    )


def grid_position(config: DatasetConfig, index: int) -> int | None:
    """The grid point of record ``index`` (None for random sampling)."""
    return index // config.repeats if config.grid else None


def record_spec(config: DatasetConfig, index: int) -> RecordSpec:
    """The parameters of record ``index`` (0 <= index < ``config.n_records``)."""
    if not 0 <= index < config.n_records:
        raise IndexError(f"record {index} out of range 0..{config.n_records - 1}")
    rng, synth_seed = record_streams(config.seed, index)
    position = grid_position(config, index)
    fixed = {} if position is None else config.grid_points.point(position)

    def value(key: str) -> Value:
        return fixed[key] if key in fixed else config.params[key].draw(rng)

    if "fault" in fixed:
        fault = fixed["fault"]
    else:
        names = tuple(config.classes)
        fault = Choice(names, tuple(config.classes[k] for k in names)).draw(rng)
    bearing = value("bearing")
    geometry = _random_geometry(value) if bearing == RANDOM_BEARING else CATALOGUE[bearing]
    defect = {}
    if fault != "healthy":
        defect = {"defect_length_m": value("size_mm") * 1e-3,
                  "defect_depth_m": value("depth_mm") * 1e-3,
                  "defect_angle_rad": math.radians(value("angle_deg"))}
    resonances = tuple(Resonance(value("resonance_hz"), value("damping_ratio"), value("resonance_gain"))
                       for _ in range(value("n_resonances")))
    harmonics = tuple(value("shaft_harmonic_level") for _ in range(value("n_shaft_harmonics")))
    tones = tuple(_tone(value) for _ in range(value("n_tones")))
    line_hz = value("line_frequency_hz")
    lines = {}
    if line_hz:
        lines = {"line_level": value("line_level"),
                 "line_harmonic_levels": tuple(value("line_harmonic_level")
                                               for _ in range(value("n_line_harmonics")))}
    return RecordSpec(
        fault=fault,
        geometry=geometry,
        shaft_hz=min(value("rpm") / 60.0, fastest_shaft_hz(geometry, config.fs_hz)),
        load_n=value("load_n"),
        model=value("model"),
        depth_model=value("depth_model"),
        mass_kg=value("mass_kg"),
        damping_n_s_per_m=value("damping_n_s_per_m"),
        compliance_gain=value("compliance_gain"),
        initial_phase_rad=math.radians(value("phase_deg")),
        resonances=resonances,
        slip_jitter=value("slip_jitter"),
        cage_slip=value("cage_slip"),
        speed_fluctuation=value("speed_fluctuation"),
        speed_fluctuation_hz=value("speed_fluctuation_hz"),
        shaft_harmonic_levels=harmonics,
        tones=tones,
        line_frequency_hz=line_hz,
        spike_rate_hz=value("spike_rate_hz"),
        spike_level=value("spike_level"),
        am_noise_level=value("am_noise_level"),
        am_noise_depth=value("am_noise_depth"),
        am_noise_order=value("am_noise_order"),
        snr_db=value("snr_db"),
        noise_colour=value("noise_colour"),
        units=value("units"),
        gain=value("gain"),
        # Drawn last, so that adding them left every other draw of a configuration unchanged.
        unbalance_ratio=value("unbalance_ratio"),
        unbalance_phase_rad=math.radians(value("unbalance_phase_deg")),
        cage_noise_depth=value("cage_noise_depth"),
        rub_level=value("rub_level"),
        rub_order=value("rub_order"),
        seed=synth_seed,
        **defect,
        **lines,
    )


def _tone(value: Callable[[str], Value]) -> Tone:
    """A shaft-locked line with sidebands; as many sideband pairs as stay above 0 Hz."""
    order, level = value("tone_order"), value("tone_level")
    spacing, ratio = value("tone_sideband_order"), value("tone_sideband_ratio")
    fitting = math.ceil(order / spacing) - 1
    return Tone(order, level, spacing, ratio, max(0, min(value("tone_n_sidebands"), fitting)))


def _most(config: DatasetConfig, key: str) -> int:
    return int(max((*config.params[key].support(), *config.grid.get(key, ()))))


def label_columns(config: DatasetConfig) -> tuple[str, ...]:
    """Columns of the labels table: :data:`LABEL_COLUMNS`, then :meth:`RecordSpec.to_row`'s for
    the longest lists ``config`` can draw (records with fewer leave the rest empty)."""
    template = RecordSpec(
        fault="healthy", geometry=CATALOGUE["6205"], shaft_hz=10.0, line_frequency_hz=50.0,
        resonances=(Resonance(1000.0, 0.05),) * _most(config, "n_resonances"),
        shaft_harmonic_levels=(0.0,) * _most(config, "n_shaft_harmonics"),
        line_harmonic_levels=(0.0,) * _most(config, "n_line_harmonics"),
        tones=(Tone(1.0, 0.0),) * _most(config, "n_tones"),
    )
    return (*LABEL_COLUMNS, *template.to_row())


def label_row(config: DatasetConfig, index: int, spec: RecordSpec) -> dict:
    """The labels-table row of record ``index``: its place in the set, then ``spec.to_row()``.

    ``condition`` groups records that share their gridded parameters (the grid point; each
    record is its own condition under random sampling), for grouped cross-validation.
    """
    position = grid_position(config, index)
    return {"record": index, "chunk": index // config.chunk_size,
            "condition": index if position is None else position, **spec.to_row()}


def realistic_spec(fixed: dict, seed: int) -> RecordSpec:
    """A record with ``fixed``'s :class:`RecordSpec` fields (fault, geometry, speed, defect...)
    and every other effect drawn, seeded by ``seed``, from the default training ranges."""
    from .config import load_config

    config = load_config(n=1, seed=seed, classes={fixed["fault"]: 1.0})
    return dataclasses.replace(record_spec(config, 0), **fixed)
