"""Dataset configuration: the TOML forms, the defaults, the grid, and one-line errors."""

import math

import numpy as np
import pytest

from ballpass.datasets import PARAMETERS, DatasetConfig, load_config
from ballpass.datasets.config import default_config_data
from ballpass.datasets.distributions import Choice, Fixed, LogUniform, Uniform, parse, parse_text
from ballpass.errors import InputError


def write(tmp_path, text, name="c.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_defaults_cover_every_parameter_and_are_wide():
    data = default_config_data()
    assert set(data["params"]) == set(PARAMETERS)
    config = load_config(n=10)
    assert config.params["rpm"].support() == (600.0, 3600.0)
    assert isinstance(config.params["size_mm"], LogUniform)
    assert config.params["bearing"] == Fixed("random")
    assert sum(config.classes.values()) == pytest.approx(1.0)
    assert config.n_records == 10 and config.n_samples == 9000


@pytest.mark.parametrize("spec, kind, expected", [
    (1797, "float", Fixed(1797.0)),
    ({"uniform": [600, 3600]}, "float", Uniform(600.0, 3600.0)),
    ({"uniform": [7, 16]}, "int", Uniform(7, 16, integer=True)),
    ({"loguniform": [0.1, 2], "p_zero": 0.25}, "float", LogUniform(0.1, 2.0, 0.25)),
    ({"choice": [50, 60], "weights": [1, 3]}, "float", Choice((50.0, 60.0), (1.0, 3.0))),
    ("2dof", "str", Fixed("2dof")),
])
def test_toml_forms(spec, kind, expected):
    dist = parse("key", spec, kind)
    assert dist == expected
    assert parse("key", dist.to_config(), kind) == dist  # the manifest form reads back


@pytest.mark.parametrize("text, expected", [
    ("1797", Fixed(1797.0)),
    ("uniform:600,3600", Uniform(600.0, 3600.0)),
    ("loguniform:0.1,2", LogUniform(0.1, 2.0)),
    ("choice:0,50,60", Choice((0.0, 50.0, 60.0))),
])
def test_command_line_forms(text, expected):
    assert parse_text("key", text, "float") == expected


def test_draws_stay_in_range_and_follow_the_law():
    rng = np.random.default_rng(1)
    log = LogUniform(0.1, 10.0)
    x = np.array([log.draw(rng) for _ in range(4000)])
    assert x.min() >= 0.1 and x.max() <= 10.0
    assert np.median(x) == pytest.approx(1.0, rel=0.1)  # geometric mid-point
    ints = {Uniform(7, 9, integer=True).draw(rng) for _ in range(200)}
    assert ints == {7, 8, 9}
    zeros = np.mean([Uniform(1.0, 2.0, p_zero=0.3).draw(rng) == 0.0 for _ in range(4000)])
    assert zeros == pytest.approx(0.3, abs=0.03)
    picks = np.mean([Choice(("a", "b"), (1.0, 3.0)).draw(rng) == "b" for _ in range(4000)])
    assert picks == pytest.approx(0.75, abs=0.03)


def test_file_overrides_defaults_and_command_line_overrides_file(tmp_path):
    path = write(tmp_path, """
n = 50
seed = 7
[classes]
healthy = 1
outer = 3
[params]
rpm = {uniform = [1000, 1200]}
model = "2dof"
""")
    config = load_config(path)
    assert (config.n, config.seed) == (50, 7)
    assert config.classes == {"healthy": 1, "outer": 3}
    assert config.params["rpm"] == Uniform(1000.0, 1200.0)
    assert config.params["load_n"] == load_config(n=1).params["load_n"]  # untouched default
    config = load_config(path, n=5, params=["rpm=1500"], classes="ball=1")
    assert config.n == 5 and config.params["rpm"] == Fixed(1500.0) and config.classes == {"ball": 1.0}


def test_grid_counts_points_and_collapses_healthy_defects(tmp_path):
    path = write(tmp_path, """
repeats = 2
[grid]
fault = ["healthy", "outer", "inner"]
size_mm = [0.18, 0.36, 0.53]
rpm = [1797, 1730]
""")
    config = load_config(path)
    # healthy: 2 speeds; outer and inner: 3 sizes x 2 speeds
    assert len(config.grid_points) == 2 + 6 + 6
    assert config.n_records == 2 * 14
    points = [config.grid_points.point(i) for i in range(14)]
    assert len({tuple(sorted(p.items())) for p in points}) == 14
    assert all("size_mm" not in p for p in points if p["fault"] == "healthy")
    assert points[-1] == {"fault": "inner", "size_mm": 0.53, "rpm": 1730.0}
    with pytest.raises(IndexError):
        config.grid_points.point(14)


def test_grid_from_command_line():
    config = load_config(grid=["fault=outer,inner", "rpm=600,1200,1800"])
    assert config.n_records == 6
    assert config.grid_points.point(5) == {"fault": "inner", "rpm": 1800.0}


def test_command_line_grid_keys_replace_only_those_of_the_file(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text('[grid]\nfault = ["healthy", "outer"]\nsize_mm = [0.18, 0.53]\nrpm = [1730, 1797]\n')
    config = load_config(path, grid=["rpm=900"])
    assert dict(config.grid) == {"fault": ("healthy", "outer"), "size_mm": (0.18, 0.53), "rpm": (900.0,)}
    assert config.n_records == 3          # healthy, and outer at two sizes
    with pytest.raises(InputError, match=r"--classes sets the class shares .* the grid fixes the faults"):
        load_config(path, classes="outer=1")


@pytest.mark.parametrize("text, kwargs, fragment", [
    ("n = 5\n[params]\nrmp = 1000\n", {}, "did you mean 'rpm'"),
    ("n = 5\nsed = 1\n", {}, "unknown key 'sed'"),
    ("n = 5\n[params]\nrpm = {uniform = [3600, 600]}\n", {}, "must not exceed"),
    ("n = 5\n[params]\nrpm = {uniform = [0, 600]}\n", {}, "rpm: 0 is outside"),
    ("n = 5\n[params]\nrpm = [600, 3600]\n", {}, "choice"),
    ("n = 5\n[params]\nsize_mm = {loguniform = [0, 2]}\n", {}, "0 < low"),
    ("n = 5\n[params]\nresonance_hz = 5000\n", {}, "Nyquist"),
    ("n = 5\n[params]\npitch_mm = 0.039\n", {}, "pitch_mm: 0.039 is outside [1,"),   # metres for mm
    ("n = 5\n[params]\nmodel = \"fem\"\n", {}, "unknown value 'fem'"),
    ("n = 5\n[params]\nbearing = \"9999\"\n", {}, "unknown value '9999'"),
    ("n = 5\n[params]\nn_balls = {uniform = [7.5, 9]}\n", {}, "integer"),
    ("n = 5\n[classes]\nhealthy = 0\n", {}, "add up to 0"),
    ("n = 5\n[classes]\ncracked = 1\n", {}, "unknown class"),
    ("n = 0\n", {}, "n must be an integer >= 1"),
    ("n = 5\nfs_hz = -1\n", {}, "fs_hz must be a positive"),
    ("[grid]\nrpm = [600]\n", {"n": 10}, "both given"),
    ("[grid]\nfault = [\"cracked\"]\n", {}, "unknown fault"),
    ("seed = 1\n", {}, "--n"),
    ("n = 5\n[params\n", {}, "not valid TOML"),
    ("n = 5\n", {"params": ["nope=1"]}, "unknown parameter 'nope'"),
    ("n = 5\n", {"params": ["rpm"]}, "KEY=VALUE"),
    ("n = 5\n", {"params": ["rpm=uniform:1,x"]}, "not a number"),
    ("n = 5\nduration_s = 1e6\n", {}, "9e+09 samples, more than one chunk holds"),
    ("n = 5\nduration_s = 0.0001\n", {}, "0.0001 s at 9000 Hz is less than two samples"),
    ("n = 500\nduration_s = 10\nfs_hz = 25600\n", {}, "give chunk_size (--chunk-size) 78 or less"),
    ("n = 5\n", {"params": ["gain=1e308"]}, "gain: 1e+308 is outside"),
    ("n = 5\n", {"params": ["rub_level=1e308"]}, "rub_level: 1e+308 is outside"),
    ("n = 5\n", {"params": ["snr_db=1e6"]}, "snr_db: 1e+06 is outside"),
    ("n = 5\n", {"params": ["spike_rate_hz=1e9"]}, "spike_rate_hz"),
    ("n = 5\n", {"params": ["line_frequency_hz=55"]}, "use one of 0, 50, 60"),
    ("n = 5\n", {"params": ["line_frequency_hz=uniform:50,60"]}, "takes only 0, 50, 60"),   # 55.3 Hz drawn
    ("n = 5\n", {"params": ["snr_db=uniform:0,inf"]}, "inf cannot end a range"),          # overflowed
    ("n = 5\n", {"params": ["rpm=1000", "rpm = 2000"]}, "--set gives rpm twice"),
    ("n = 5\n", {"grid": ["rpm=1000", "rpm=2000,3000"]}, "--grid gives rpm twice"),
    ("n = 5\n", {"classes": "outer=1,inner=1,outer=2"}, "--classes gives outer twice"),
])
def test_config_errors_are_one_line(tmp_path, text, kwargs, fragment):
    with pytest.raises(InputError) as info:
        load_config(write(tmp_path, text), **kwargs)
    message = str(info.value)
    assert fragment in message and "\n" not in message


def test_a_binary_file_is_not_taken_for_toml(tmp_path):
    path = tmp_path / "config.toml"
    path.write_bytes(b"\xff\xfe\x00n = 5\x80")
    with pytest.raises(InputError, match="not a TOML text file"):
        load_config(path)


def test_a_few_long_records_fit_in_one_chunk():
    """The bound is on the records a chunk holds: 5 of 256 000 samples are 1.3 M, not 256 x."""
    assert load_config(n=5, fs_hz=25600, duration_s=10).n_chunks == 1


def test_numpy_numbers_and_a_single_override_are_taken():
    config = load_config(n=np.int64(20), fs_hz=np.float32(12000), params="rpm=1797", grid=())
    assert (config.n, config.fs_hz) == (20, 12000.0) and type(config.n) is int
    assert config.params["rpm"].support() == (1797.0,)
    assert config.canonical_json() == load_config(n=20, fs_hz=12000, params=["rpm=1797"]).canonical_json()


def test_no_noise_at_all_is_allowed():
    assert load_config(n=3, params=["snr_db=inf"]).params["snr_db"].support() == (math.inf,)


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_config(tmp_path / "absent.toml")


def test_to_dict_round_trips():
    config = load_config(n=3, params=["spike_rate_hz=uniform:1,2"], grid=[])
    again = DatasetConfig.from_dict(config.to_dict())
    assert again == config and again.canonical_json() == config.canonical_json()
