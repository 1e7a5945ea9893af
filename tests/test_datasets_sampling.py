"""Record parameters: seeded per record, inside the declared ranges, plausible geometry."""

import math

import numpy as np
import pytest

from ballpass.datasets import load_config, record_spec
from ballpass.datasets.sampling import MAX_BALL_FILL, label_columns, label_row, record_streams
from ballpass.simulate.catalogue import CATALOGUE


@pytest.fixture(scope="module")
def default_specs():
    config = load_config(n=2000)
    return [record_spec(config, i) for i in range(config.n_records)]


def test_record_depends_only_on_seed_and_index():
    small = load_config(n=10, chunk_size=3)
    large = load_config(n=5000, chunk_size=256)
    assert [record_spec(small, i) for i in range(10)] == [record_spec(large, i) for i in range(10)]
    other_seed = load_config(n=10, seed=1)
    assert record_spec(other_seed, 4) != record_spec(small, 4)


def test_synthesis_seeds_are_distinct_and_fit_int64():
    seeds = [record_streams(0, i)[1] for i in range(5000)]
    assert len(set(seeds)) == len(seeds)
    assert all(0 <= s < 2**63 for s in seeds)
    assert record_streams(0, 3)[1] == record_streams(0, 3)[1] != record_streams(1, 3)[1]
    # neighbouring seeds share no records: record 1 of seed 7 is not record 0 of seed 8
    (params_a, synth_a), (params_b, synth_b) = record_streams(7, 1), record_streams(8, 0)
    assert synth_a != synth_b and params_a.random() != params_b.random()


def test_class_mix_follows_the_shares():
    config = load_config(n=3000, classes="healthy=0.5,outer=0.3,ball=0.2")
    faults = np.array([record_spec(config, i).fault for i in range(config.n_records)])
    for name, share in [("healthy", 0.5), ("outer", 0.3), ("ball", 0.2), ("inner", 0.0)]:
        assert np.mean(faults == name) == pytest.approx(share, abs=0.03)


def test_parameters_lie_in_the_default_ranges(default_specs):
    specs = default_specs
    rpm = np.array([s.shaft_hz * 60 for s in specs])
    assert rpm.min() >= 600 and rpm.max() <= 3600 and rpm.std() > 500
    faulty = [s for s in specs if s.fault != "healthy"]
    size_mm = np.array([s.defect_length_m * 1e3 for s in faulty])
    assert size_mm.min() >= 0.1 and size_mm.max() <= 2.0
    assert np.median(size_mm) == pytest.approx(math.sqrt(0.2), rel=0.15)  # log-uniform
    for s in specs:
        assert 1 <= len(s.resonances) <= 3
        assert all(800 <= r.centre_hz <= 4000 and 0.02 <= r.damping_ratio <= 0.15
                   for r in s.resonances)
        assert len(s.shaft_harmonic_levels) <= 10
        assert s.line_frequency_hz in (0.0, 50.0, 60.0) and s.units in ("m/s^2", "g")
    spikes = np.array([s.spike_rate_hz for s in specs])
    assert np.mean(spikes == 0) == pytest.approx(0.5, abs=0.05)


def test_healthy_records_carry_no_defect(default_specs):
    specs = default_specs
    healthy = [s for s in specs if s.fault == "healthy"]
    assert healthy and all(s.defect_length_m == s.defect_depth_m == s.defect_angle_rad == 0
                           for s in healthy)
    assert all(s.defect_length_m > 0 and s.defect_depth_m > 0 for s in specs if s.fault != "healthy")


def test_random_geometries_are_plausible_and_varied(default_specs):
    specs = default_specs
    ratios = np.array([s.geometry.ball_diameter_m / s.geometry.pitch_diameter_m for s in specs])
    balls = np.array([s.geometry.n_balls for s in specs])
    angles = np.degrees([s.geometry.contact_angle_rad for s in specs])
    assert ratios.min() >= 0.15 and ratios.max() <= 0.30
    assert balls.min() >= 3 and balls.max() <= 16 and len(set(balls)) >= 8
    assert angles.min() >= 0 and angles.max() <= 20
    fill = balls * ratios / math.pi
    assert fill.max() <= MAX_BALL_FILL


def test_catalogue_bearing_is_used_as_is():
    config = load_config(n=20, params=["bearing=choice:6205,ZA-2115"])
    names = {record_spec(config, i).geometry for i in range(20)}
    assert names == {CATALOGUE["6205"], CATALOGUE["ZA-2115"]}


def test_grid_values_reach_the_specs():
    config = load_config(grid=["fault=healthy,outer", "size_mm=0.5,1.5", "rpm=600,1800"])
    config = type(config).from_dict({**config.to_dict(), "repeats": 3})
    specs = [record_spec(config, i) for i in range(config.n_records)]
    assert config.n_records == (2 + 4) * 3
    conditions = {(s.fault, round(s.defect_length_m * 1e3, 6), round(s.shaft_hz * 60, 6))
                  for s in specs}
    assert conditions == {("healthy", 0.0, 600.0), ("healthy", 0.0, 1800.0)} | {
        ("outer", size, rpm) for size in (0.5, 1.5) for rpm in (600.0, 1800.0)}
    # repeats of one grid point share it but differ in their nuisances and seeds
    first = specs[:3]
    assert len({s.seed for s in first}) == 3 and len({s.snr_db for s in first}) == 3


def test_confounders_are_consistent(default_specs):
    specs = default_specs
    no_mains = [s for s in specs if s.line_frequency_hz == 0]
    assert no_mains and all(s.line_level == 0 and not s.line_harmonic_levels for s in no_mains)
    tones = [t for s in specs for t in s.tones]
    assert len(tones) > 500
    assert all(t.order - t.n_sidebands * t.sideband_order > 0 for t in tones)
    assert any(t.n_sidebands == 3 for t in tones)
    gains = np.array([s.gain for s in specs])
    assert gains.min() >= 0.01 and gains.max() <= 100 and gains.max() / gains.min() > 1000


def test_label_columns_cover_the_longest_lists():
    config = load_config(n=300, params=["n_resonances=uniform:1,4", "n_tones=choice:0,2"])
    columns = label_columns(config)
    assert columns[:3] == ("record", "chunk", "condition")
    assert "resonance_4_hz" in columns and "resonance_5_hz" not in columns
    assert "tone_2_order" in columns and "tone_3_order" not in columns
    for i in range(config.n_records):
        assert set(label_row(config, i, record_spec(config, i))) <= set(columns)


def test_cage_rate_noise_is_drawn_last_within_its_range():
    import dataclasses

    config = load_config(n=300)
    specs = [record_spec(config, i) for i in range(config.n_records)]
    depth = np.array([s.cage_noise_depth for s in specs])
    assert depth.min() == 0.0 and depth.max() <= 0.3
    assert np.mean(depth == 0) == pytest.approx(0.5, abs=0.1)
    other = load_config(n=300, params=["cage_noise_depth=uniform:0.5,0.6"])
    for i, spec in enumerate(specs):
        changed = record_spec(other, i)
        assert 0.5 <= changed.cage_noise_depth <= 0.6
        assert dataclasses.replace(changed, cage_noise_depth=spec.cage_noise_depth) == spec


def test_rub_impacts_are_off_by_default_and_drawn_last():
    import dataclasses

    config = load_config(n=200)
    specs = [record_spec(config, i) for i in range(config.n_records)]
    assert all(s.rub_level == 0.0 for s in specs)
    knocking = load_config(n=200, params=["rub_level=uniform:0.5,2", "rub_order=choice:0.5,1"])
    orders = set()
    for i, spec in enumerate(specs):
        changed = record_spec(knocking, i)
        assert 0.5 <= changed.rub_level <= 2.0
        orders.add(changed.rub_order)
        assert dataclasses.replace(changed, rub_level=0.0, rub_order=spec.rub_order) == spec
    assert orders == {0.5, 1.0}
