"""The installed package: one `ballpass` namespace, console scripts, README and CI in step."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import ballpass

ROOT = Path(__file__).resolve().parents[1]


def test_subpackages_import_under_ballpass():
    import ballpass.cli
    import ballpass.datasets
    import ballpass.diagnose
    import ballpass.simulate

    for module in (ballpass.simulate, ballpass.datasets, ballpass.diagnose, ballpass.cli):
        assert module.__name__.startswith("ballpass.")
    assert ballpass.__version__ != "0.0.0+unknown"


def test_simulate_names_load_on_first_use():
    import ballpass.simulate as simulate

    for name in simulate.__all__:
        assert getattr(simulate, name) is not None, name
    assert set(simulate.__all__) <= set(dir(simulate))
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = simulate.no_such_name


def test_command_line_help_imports_no_numerics_stack(tmp_path):
    # `ballpass --help` and `ballpass frequencies` must answer at once: the integrator (numba,
    # scipy.signal) and the classifier (sklearn, skops) load only for the commands that use them.
    probe = ("import sys, ballpass.cli; print(sorted(m for m in ('numba', 'scipy.signal', 'sklearn', "
             "'skops', 'pandas') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True,
                         cwd=tmp_path)
    assert out.stdout.strip() == "[]"


def test_no_top_level_card_packages_installed_by_us(tmp_path):
    # Outside the source tree, `datasets` may be Hugging Face's, but never ours.
    probe = ("import importlib.util, json; print(json.dumps({n: getattr(importlib.util.find_spec(n),"
             " 'origin', None) for n in ('datasets', 'simulate', 'diagnose', 'ballpass')}))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True, cwd=tmp_path)
    origins = json.loads(out.stdout)
    assert origins["ballpass"] is not None
    for name in ("datasets", "simulate", "diagnose"):
        if origins[name] is not None:
            assert not Path(origins[name]).resolve().is_relative_to(ROOT), name


def test_console_scripts_run():
    for script in ("ballpass", "diagnose"):
        assert shutil.which(script), f"{script} is not on PATH"
    out = subprocess.run(["ballpass", "--version"], capture_output=True, text=True, check=True)
    assert ballpass.__version__ in out.stdout


def test_ci_runs_the_readme_test_command():
    ci_lines = (ROOT / ".ci" / "run").read_text().splitlines()
    command = ci_lines[-1].strip()
    assert "pytest" in command
    readme = (ROOT / "README.md").read_text()
    assert command in readme, "the README's test command and .ci/run differ"


def test_module_entry_point():
    out = subprocess.run([sys.executable, "-m", "ballpass.cli", "--help"], capture_output=True,
                         text=True, check=True)
    assert re.search(r"frequencies", out.stdout)


def test_the_public_names_of_the_packages_load_and_are_what_they_say():
    """Every name a package exports resolves, to a function or class of that name (not to a
    submodule of the same name, which importing it would bind over a function)."""
    import importlib

    for package in ("ballpass.simulate", "ballpass.diagnose", "ballpass.datasets"):
        module = importlib.import_module(package)
        for name in module.__all__:
            value = getattr(module, name)
            assert getattr(value, "__name__", name) == name, (package, name, value)
