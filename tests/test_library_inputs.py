"""The library's entry points take what a researcher passes without thinking (a str path, a
list, a numpy scalar, "AUTO"), and refuse what cannot be simulated with InputError."""

import math
from pathlib import Path

import numpy as np
import pytest

from ballpass.diagnose.diagnosis import diagnose_signal
from ballpass.diagnose.envelope import bandpass, squared_envelope_spectrum
from ballpass.diagnose.evaluate import evaluate_manifest
from ballpass.diagnose.file_diagnosis import diagnose_file
from ballpass.diagnose.kurtogram import kurtogram, spectral_kurtosis
from ballpass.diagnose.model_store import load_model, model_at, save_model
from ballpass.errors import InputError
from ballpass.simulate import BearingCase, simulate
from ballpass.simulate.catalogue import bearing_by_name
from ballpass.simulate.dynamics import Defect
from ballpass.simulate.kinematics import fault_frequencies
from ballpass.simulate.records import RecordSpec, Resonance, synthesize

pytestmark = pytest.mark.xdist_group("model")
GEOMETRY = bearing_by_name("6205")
FS = 12000.0


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A simulated outer-race record: its signal and a CSV of it (str path)."""
    spec = RecordSpec("outer", GEOMETRY, 1797 / 60, defect_length_m=5e-4, seed=3,
                      resonances=(Resonance(3000.0, 0.05),), snr_db=10.0)
    signal = synthesize([spec], FS, 4.0)[0]
    path = tmp_path_factory.mktemp("lib") / "rec.csv"
    np.savetxt(path, signal)
    return signal, str(path)


def test_diagnose_signal_takes_lists_numpy_rates_and_any_case_of_auto(recording, small_model):
    signal, _ = recording
    model = small_model[0]
    reference = diagnose_signal(signal, FS, GEOMETRY, model, rpm=1797).to_dict()
    as_passed = diagnose_signal(signal.tolist(), np.float32(FS), GEOMETRY, model, rpm="1797")
    assert as_passed.to_dict() == reference
    assert diagnose_signal(signal, FS, GEOMETRY, model, rpm="AUTO").shaft_source.startswith("estimated")
    with pytest.raises(InputError, match="neither a speed in rpm nor 'auto'"):
        diagnose_signal(signal, FS, GEOMETRY, model, rpm="fast")
    with pytest.raises(InputError, match="baseline's rate 0 Hz"):     # not taken as "the same rate"
        diagnose_signal(signal, FS, GEOMETRY, model, rpm=1797, baseline=signal, baseline_fs_hz=0)


def test_diagnose_file_takes_str_paths(recording, small_model):
    _, path = recording
    result = diagnose_file(path, small_model[0], geometry=GEOMETRY, rpm=1797, fs_hz=FS, baseline_path=path)
    assert result.source == path and result.baseline is not None


def test_model_at_reads_a_file_written_again(tmp_path, small_model):
    """Cached per process, but by the file's state: a model retrained in a notebook and saved
    over the old one is the one used."""
    path = str(tmp_path / "m.skops")
    save_model(small_model[0], path)
    first = model_at(path)
    assert model_at(Path(path)) is first                     # cached, str or Path alike
    retrained = load_model(path)
    retrained.metadata_ = {**retrained.metadata_, "note": "retrained"}
    save_model(retrained, path)
    assert model_at(path).metadata_.get("note") == "retrained"


@pytest.mark.parametrize("make", [
    lambda: BearingCase(GEOMETRY, 30.0, 100.0, initial_phase_rad=math.nan),
    lambda: BearingCase(GEOMETRY, 30.0, 100.0, damping_n_s_per_m=math.inf),
    lambda: BearingCase(GEOMETRY, 30.0, 100.0, mass_kg=math.inf),
    lambda: Defect("outer", 1e-3, 1e-4, math.nan),
    lambda: fault_frequencies(GEOMETRY, -30.0),
    lambda: fault_frequencies(GEOMETRY, math.nan),
    lambda: simulate(BearingCase(GEOMETRY, 30.0, 100.0), fs_hz=math.inf),
    lambda: simulate(BearingCase(GEOMETRY, 30.0, 100.0), 9000.0, 1e-6),
    lambda: RecordSpec("healthy", GEOMETRY, 30.0, snr_db=-math.inf),
])
def test_what_would_give_nan_zeros_or_an_overflow_is_refused(make):
    """Each of these gave a record of NaN or zeros, a frequency of no meaning, or an overflow."""
    with pytest.raises(InputError):
        make()


def test_record_lists_are_taken_as_tuples_and_a_lone_spec_is_synthesised():
    listed = RecordSpec("healthy", GEOMETRY, 30.0, shaft_harmonic_levels=[1.0, 0.5],
                        resonances=[Resonance(3000.0, 0.05)])
    as_array = RecordSpec("healthy", GEOMETRY, 30.0, shaft_harmonic_levels=np.array([1.0, 0.5]),
                          resonances=(Resonance(3000.0, 0.05),))
    assert listed == as_array and hash(listed) == hash(as_array)
    np.testing.assert_array_equal(synthesize(listed, FS, 0.2), synthesize([as_array], FS, 0.2))


@pytest.mark.parametrize("call, fragment", [
    (lambda x: kurtogram(np.r_[x[:100], np.nan, x[101:]], FS), "NaN or infinite"),   # all SK 0 before
    (lambda x: bandpass(x, FS, (7000.0, 9000.0)), r"within \(0, 6000\] Hz"),          # NaN everywhere
    (lambda x: squared_envelope_spectrum(x, FS, (2000.0, 4000.0), max_freq_hz=50000.0), "max_freq_hz"),
    (lambda x: squared_envelope_spectrum(x, 0.0, (2000.0, 4000.0)), "not a positive number"),
    (lambda x: squared_envelope_spectrum(x, FS, (math.nan, 4000.0)), "low < high"),
    (lambda x: spectral_kurtosis(x, FS, x.size), "shorter than the records"),
])
def test_the_envelope_helpers_refuse_what_gave_nan_zeros_or_index_errors(recording, call, fragment):
    with pytest.raises(InputError, match=fragment):
        call(recording[0][:12000])


def test_spectral_kurtosis_takes_one_record_as_the_kurtogram_does(recording):
    x = recording[0][:12000]
    _, sk = spectral_kurtosis(x, FS, 64)
    np.testing.assert_array_equal(sk, spectral_kurtosis(x[None, :], FS, 64)[1])


def test_evaluate_manifest_defaults_to_the_shipped_model(recording, tmp_path):
    """No callback needed for the usual case; a str manifest path is taken."""
    _, path = recording
    manifest = tmp_path / "manifest.csv"
    manifest.write_text("file,fs_hz,rpm,fault,size_mm,bearing\n"
                        f"{path},{FS:g},1797,outer,0.5,6205\n")
    evaluation = evaluate_manifest(str(manifest))
    assert list(evaluation.records["file"]) == [path]
    assert evaluation.records["verdict"].iloc[0] == "outer" and evaluation.overall_accuracy == 1.0
