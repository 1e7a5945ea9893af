"""A set too small to hold conditions out is refused by name, before any feature is computed."""

import numpy as np
import pytest

from ballpass.cli import main
from ballpass.datasets import generate_dataset, load_config
from ballpass.diagnose.held_out import check_held_out_conditions
from ballpass.errors import InputError


@pytest.mark.parametrize("fault, groups, fragment", [
    (["outer"] * 30, range(30), "only outer records; it needs at least two fault types (generate"),
    (["outer"] * 30 + ["inner"] * 5, range(35), "only 5 inner record(s)"),
    # a grid of one speed: each fault type one condition, never both learnt and tested
    (["outer"] * 25 + ["inner"] * 25, [0] * 25 + [1] * 25, "inner records span 1 condition(s), of 2"),
    (["outer"] * 25 + ["inner"] * 25, [0, 1] * 12 + [0] + [2, 3] * 12 + [2], "and 5 in all"),
])
def test_too_few_records_or_conditions_are_refused(fault, groups, fragment):
    with pytest.raises(InputError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        check_held_out_conditions(fault, list(groups), n_folds=5)


def test_enough_conditions_pass():
    fault = np.repeat(["outer", "inner"], 25)
    check_held_out_conditions(fault, np.arange(50) % 10, n_folds=5)


def test_train_on_a_one_speed_grid_says_why_before_the_features(tmp_path, capsys):
    data = tmp_path / "grid"
    config = tmp_path / "grid.toml"
    config.write_text('repeats = 20\n[grid]\nfault = ["healthy", "outer"]\nrpm = [1800]\n')
    generate_dataset(load_config(config, duration_s=0.6), data)
    assert main(["train", "--data", str(data), "--out", str(tmp_path / "m.skops"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "span 1 condition(s)" in err and err.count("\n") == 1
    assert not (tmp_path / "m.skops").exists()
