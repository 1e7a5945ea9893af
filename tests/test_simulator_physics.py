"""Physics of the simulated vibration against Patil et al. (2010) and the realism extensions.

All cases are the paper's Table 1 (6305, 1200 rpm, 100 N, defect depth 0.1 mm taken literally
with ``depth_model="paper"``). Defect responses are chaotic, so every check compares
statistics of an ensemble over initial cage phases: amplitude spectra averaged over the
records, and rms.

References
----------
M.S. Patil, J. Mathew, P.K. Rajendrakumar, S. Desai, "A theoretical model to predict the
effect of localized defect on vibrations associated with ball bearing", Int. J. Mech. Sci. 52
(2010) 1193-1201, section 4 (Figs. 6-8).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ballpass.errors import InputError
from ballpass.simulate import BearingCase, Defect, bearing_by_name, fault_frequencies, simulate
from ballpass.simulate.dynamics import ball_jitter_rad, defect_relief, jitter_knots, pack_cases

G6305 = bearing_by_name("6305")
SHAFT_HZ = 20.0
LOAD_N = 100.0
FREQ = fault_frequencies(G6305, SHAFT_HZ)
N_PHASES = 8


def ensemble(defect: Defect, **extra) -> list[BearingCase]:
    """The ensemble of initial cage phases over one ball spacing (each its own jitter seed)."""
    phases = np.arange(N_PHASES) * 2 * np.pi / G6305.n_balls / N_PHASES
    return [BearingCase(G6305, SHAFT_HZ, LOAD_N, defect, initial_phase_rad=p, seed=i, **extra)
            for i, p in enumerate(phases)]


def paper_defect(location: str, length_mm: float, angle_deg: float = 0.0) -> Defect:
    return Defect(location, length_mm * 1e-3, 1e-4, math.radians(angle_deg), depth_model="paper")


class Spectra:
    """Ensemble statistics of one group of records: mean amplitude spectrum, rms."""

    def __init__(self, acceleration: np.ndarray, fs_hz: float, zero_pad: int = 1):
        window = np.hanning(acceleration.shape[1])
        n_fft = zero_pad * acceleration.shape[1]
        amplitude = np.abs(np.fft.rfft(acceleration * window, n=n_fft, axis=1)) * 2 / window.sum()
        self.freqs = np.fft.rfftfreq(n_fft, 1 / fs_hz)
        self.amplitude = amplitude.mean(axis=0)
        self.rms = float(np.sqrt(np.mean(acceleration**2)))

    def line(self, f_hz: float, half_width_hz: float = 1.5) -> float:
        """Peak amplitude (m/s^2) within ``f_hz +- half_width_hz``."""
        return float(self.amplitude[np.abs(self.freqs - f_hz) <= half_width_hz].max())

    def lines(self, f0_hz: float, n: int) -> np.ndarray:
        return np.array([self.line(k * f0_hz) for k in range(1, n + 1)])

    def background(self, f_hz: float, half_width_hz: float = 20.0, gap_hz: float = 3.0) -> float:
        """Median amplitude within ``+- half_width_hz`` of ``f_hz``, leaving out ``+- gap_hz``."""
        offset = np.abs(self.freqs - f_hz)
        return float(np.median(self.amplitude[(offset <= half_width_hz) & (offset > gap_hz)]))

    def prominence(self, f_hz: float) -> float:
        return self.line(f_hz) / self.background(f_hz)

    def comb_fundamental(self, f0_hz: float, n: int = 10, search: float = 0.08) -> float:
        """The fundamental (Hz) whose first ``n`` harmonics carry the most amplitude."""
        candidates = f0_hz * np.linspace(1 - search, 1 + search, 3201)
        harmonics = np.arange(1, n + 1)[:, None] * candidates[None, :]
        score = np.interp(harmonics, self.freqs, self.amplitude).sum(axis=0)
        return float(candidates[np.argmax(score)])


def simulate_groups(groups: dict[str, list[BearingCase]], zero_pad: int = 1) -> dict[str, Spectra]:
    """One batch for all groups; the statistics of each."""
    sim = simulate([case for cases in groups.values() for case in cases])
    out, start = {}, 0
    for name, cases in groups.items():
        out[name] = Spectra(sim.acceleration_m_s2[start:start + len(cases)], sim.fs_hz, zero_pad)
        start += len(cases)
    return out


@pytest.fixture(scope="module")
def paper() -> dict[str, Spectra]:
    groups = {"healthy": ensemble(Defect())}
    for length in (0.5, 1.0, 1.5):
        groups[f"outer {length}"] = ensemble(paper_defect("outer", length))
        groups[f"inner {length}"] = ensemble(paper_defect("inner", length))
    for angle in (30, 60, 180):
        groups[f"outer 1.0 at {angle}"] = ensemble(paper_defect("outer", 1.0, angle))
    return simulate_groups(groups)


# --- Patil et al. (2010), Figs. 6-8 -----------------------------------------------------------

def test_outer_defect_gives_lines_at_bpfo_harmonics(paper):
    for length in (0.5, 1.0, 1.5):
        spectra = paper[f"outer {length}"]
        for k in range(1, 7):
            assert spectra.prominence(k * FREQ["bpfo"]) > 3, (length, k)
        # Not at BPFI: the outer defect has no reason to make inner-race lines.
        assert spectra.prominence(FREQ["bpfi"]) < 2


def test_outer_harmonics_and_rms_grow_with_defect_length(paper):
    """Fig. 6: every one of the first five BPFO harmonics and the rms grow 0.5 -> 1 -> 1.5 mm."""
    amplitudes = np.array([paper[f"outer {length}"].lines(FREQ["bpfo"], 5)
                           for length in (0.5, 1.0, 1.5)])
    assert np.all(np.diff(amplitudes, axis=0) > 0)
    rms = [paper[f"outer {length}"].rms for length in (0.5, 1.0, 1.5)]
    assert rms[0] < rms[1] < rms[2]
    assert rms[0] > 5 * paper["healthy"].rms


def test_second_bpfo_harmonic_above_the_first(paper):
    for length in (0.5, 1.0, 1.5):
        first, second = paper[f"outer {length}"].lines(FREQ["bpfo"], 2)
        assert second > first


def test_outer_defect_amplitude_falls_out_of_the_load_zone(paper):
    """Fig. 7: largest under the load (0 deg), smaller at 30, and at 60 deg (outside the load
    zone of about +-47 deg at 100 N) no more than the healthy bearing.
    """
    def level(name: str) -> float:
        return paper[name].lines(FREQ["bpfo"], 10).sum()

    assert level("outer 1.0") > level("outer 1.0 at 30") > level("outer 1.0 at 60")
    assert paper["outer 1.0"].rms > paper["outer 1.0 at 30"].rms > paper["outer 1.0 at 60"].rms
    for angle in (60, 180):
        assert paper[f"outer 1.0 at {angle}"].rms == pytest.approx(paper["healthy"].rms, rel=0.02)


def test_inner_defect_gives_bpfi_lines_with_shaft_sidebands(paper):
    """Fig. 8: lines at k BPFI, flanked by k BPFI +- m fr (the defect enters and leaves the
    load zone once per shaft turn). The outer defect shows none of them.
    """
    for length in (1.0, 1.5):
        spectra = paper[f"inner {length}"]
        for k in range(1, 5):
            assert spectra.prominence(k * FREQ["bpfi"]) > 2, (length, k)
        for k in range(1, 4):
            for m in (-2, -1, 1, 2):
                assert spectra.prominence(k * FREQ["bpfi"] + m * SHAFT_HZ) > 2, (length, k, m)
    outer = paper["outer 1.0"]
    assert max(outer.prominence(FREQ["bpfi"] + m * SHAFT_HZ) for m in (-1, 0, 1)) < 2


def test_inner_defect_is_weaker_than_the_same_outer_defect(paper):
    for length in (0.5, 1.0, 1.5):
        assert paper[f"inner {length}"].rms < paper[f"outer {length}"].rms
    rms = [paper[f"inner {length}"].rms for length in (0.5, 1.0, 1.5)]
    assert rms[0] < rms[1] < rms[2]


def test_healthy_bearing_has_no_defect_lines(paper):
    """A healthy bearing vibrates at BPFO harmonics too (varying compliance), but far below
    a defect, and has no BPFI lines.
    """
    healthy = paper["healthy"]
    assert np.all(healthy.lines(FREQ["bpfo"], 5) < paper["outer 0.5"].lines(FREQ["bpfo"], 5) / 3)
    assert np.all(healthy.lines(FREQ["bpfo"], 5) < paper["outer 1.0"].lines(FREQ["bpfo"], 5) / 10)
    assert np.all(healthy.lines(FREQ["bpfi"], 4) < paper["inner 0.5"].lines(FREQ["bpfi"], 4) / 10)
    assert healthy.rms < paper["inner 0.5"].rms / 5


def test_geometric_depth_cap_is_applied_and_recorded():
    """A ball of diameter d sinks at most L^2 / (4 d) into a pit of length L; the geometric
    model uses that depth (and says so), the paper model the literal 0.1 mm.
    """
    d = G6305.ball_diameter_m
    lengths = (0.5e-3, 1e-3, 1.5e-3)
    capped = [Defect("outer", length, 1e-4) for length in lengths]
    assert all(defect.depth_model == "geometric" for defect in capped)
    sim = simulate([BearingCase(G6305, SHAFT_HZ, LOAD_N, defect) for defect in capped],
                   duration_s=0.1, transient_s=0.05)
    np.testing.assert_allclose(sim.defect_depth_m, [length**2 / (4 * d) for length in lengths])
    np.testing.assert_allclose(sim.defect_depth_m * 1e6, [5.54, 22.17, 49.9], atol=0.05)
    # The cap is what the rotor feels: a literal defect of the capped depth is the same record.
    literal = [Defect("outer", length, length**2 / (4 * d), depth_model="paper") for length in lengths]
    same = simulate([BearingCase(G6305, SHAFT_HZ, LOAD_N, defect) for defect in literal],
                    duration_s=0.1, transient_s=0.05)
    np.testing.assert_array_equal(same.acceleration_m_s2, sim.acceleration_m_s2)
    # A shallow defect is not deepened, and the paper model keeps the literal depth.
    assert Defect("outer", 1.5e-3, 1e-5).effective_depth_m(d) == 1e-5
    paper_sim = simulate([BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect("outer", 1.0))],
                         duration_s=0.1)
    np.testing.assert_array_equal(paper_sim.defect_depth_m, [1e-4])


# --- Realism extensions: slip, jitter, speed fluctuation ----------------------------------------

@pytest.fixture(scope="module")
def extensions() -> dict[str, Spectra]:
    defect = paper_defect("outer", 1.0)
    groups = {
        "rigid": ensemble(defect),
        "slip": ensemble(defect, cage_slip=0.05),
        "jitter": ensemble(defect, slip_jitter=0.03),
        "fluctuation": ensemble(defect, speed_fluctuation=0.02, speed_fluctuation_hz=5.0),
    }
    return simulate_groups(groups, zero_pad=8)


def test_mean_slip_shifts_the_bpfo_comb_down_by_the_slip_fraction(extensions):
    assert extensions["rigid"].comb_fundamental(FREQ["bpfo"]) == pytest.approx(FREQ["bpfo"], rel=1e-3)
    slipped = extensions["slip"].comb_fundamental(FREQ["bpfo"])
    assert slipped == pytest.approx(0.95 * FREQ["bpfo"], rel=1e-3)


def test_jitter_smears_high_harmonics_but_keeps_the_line_position(extensions):
    """Random impact spacing of rms sigma (in periods) scales harmonic k by about
    exp(-(2 pi k sigma)^2 / 2): the high harmonics lose height relative to the first.
    """
    def high_over_first(spectra: Spectra) -> float:
        amplitudes = spectra.lines(FREQ["bpfo"], 9)
        return amplitudes[5:9].mean() / amplitudes[0]

    assert high_over_first(extensions["jitter"]) < 0.75 * high_over_first(extensions["rigid"])
    fundamental = extensions["jitter"].comb_fundamental(FREQ["bpfo"])
    assert fundamental == pytest.approx(FREQ["bpfo"], rel=1e-3)


@pytest.mark.parametrize("location", ["outer", "ball"])
def test_jitter_spaces_the_impacts_of_race_and_ball_defects_irregularly(location):
    """A race defect is struck as the jittering balls pass it; a ball defect as its ball spins,
    which it does as it rolls, so the ball's jitter spaces those impacts irregularly too: about
    sqrt(2) slip_jitter of the mean spacing for a race, the whole (unaveraged) jitter of the
    ball's travel for a ball defect; none at all for a rigid cage."""
    fs_hz, duration_s = 200_000.0, 1.0
    t = np.arange(int(duration_s * fs_hz)) / fs_hz

    def impact_spacing_cv(slip_jitter: float) -> float:
        case = BearingCase(G6305, SHAFT_HZ, LOAD_N, paper_defect(location, 1.0), slip_jitter=slip_jitter,
                           initial_phase_rad=0.3, seed=3)
        p = pack_cases([case], duration_s).repeat_first(t.size)
        angles = (p.cage_rad_s[:, None] * t[:, None] + p.initial_phase_rad[:, None]
                  + 2 * np.pi * np.arange(G6305.n_balls) / G6305.n_balls + ball_jitter_rad(p, t))
        touching = (defect_relief(p, angles, t) > 0).any(axis=1)
        spacing = np.diff(np.flatnonzero(touching[1:] & ~touching[:-1]))
        return spacing.std() / spacing.mean()

    assert impact_spacing_cv(0.0) < 0.005
    assert impact_spacing_cv(0.03) > 0.5 * math.sqrt(2) * 0.03


def test_speed_fluctuation_spreads_the_lines_without_moving_them(extensions):
    """A 2 % speed swing at 5 Hz frequency-modulates the harmonics: the 7 x BPFO line loses
    height to its +-5 Hz sidebands, while the comb of harmonics stays at BPFO.
    """
    centre = 7 * FREQ["bpfo"]

    def carrier_and_sidebands(spectra: Spectra) -> tuple[float, float]:
        carrier = spectra.line(centre, 1.0)
        return carrier, (spectra.line(centre - 5.0, 1.0) + spectra.line(centre + 5.0, 1.0)) / carrier

    carrier_rigid, sidebands_rigid = carrier_and_sidebands(extensions["rigid"])
    carrier_fluctuating, sidebands_fluctuating = carrier_and_sidebands(extensions["fluctuation"])
    assert carrier_fluctuating < 0.75 * carrier_rigid
    assert sidebands_fluctuating > 1.5 * sidebands_rigid
    fundamental = extensions["fluctuation"].comb_fundamental(FREQ["bpfo"])
    assert fundamental == pytest.approx(FREQ["bpfo"], rel=1e-3)


def test_same_seed_same_record_and_seeds_differ():
    base = dict(geometry=G6305, shaft_hz=SHAFT_HZ, load_n=LOAD_N, defect=paper_defect("inner", 1.0),
                slip_jitter=0.01, cage_slip=0.02, speed_fluctuation=0.01)
    kw = dict(duration_s=0.2, transient_s=0.05)
    first = simulate([BearingCase(**base, seed=7), BearingCase(**base, seed=8)], **kw)
    again = simulate([BearingCase(**base, seed=7)], **kw)
    np.testing.assert_array_equal(first.acceleration_m_s2[0], again.acceleration_m_s2[0])
    np.testing.assert_array_equal(first.contact_force_n[0], again.contact_force_n[0])
    assert not np.allclose(first.acceleration_m_s2[0], first.acceleration_m_s2[1])


def test_extensions_switched_off_change_nothing():
    """With zero jitter the seed is irrelevant, with zero amplitude the fluctuation frequency
    is: the records are bit-identical to the paper's pure model.
    """
    defect = paper_defect("outer", 1.0)
    pure = BearingCase(G6305, SHAFT_HZ, LOAD_N, defect)
    inert = BearingCase(G6305, SHAFT_HZ, LOAD_N, defect, seed=123, speed_fluctuation_hz=3.0,
                        cage_slip=0.0, slip_jitter=0.0, speed_fluctuation=0.0)
    for engine in ("numba", "numpy"):
        kw = dict(duration_s=0.02, transient_s=0.01, engine=engine)
        a, b = simulate([pure], **kw), simulate([inert], **kw)
        np.testing.assert_array_equal(a.acceleration_m_s2, b.acceleration_m_s2)
    assert pack_cases([pure], horizon_s=1.0).jitter_knots_rad.shape[2] == 0


def test_jitter_process_statistics():
    """Each ball's jitter: zero mean, rms slip_jitter * 2 pi / Z, correlation time one
    ball-pass period (e^-1 there), gone by the time the same ball returns (Z periods),
    independent between balls; a longer horizon extends the same process.
    """
    case = BearingCase(G6305, SHAFT_HZ, LOAD_N, slip_jitter=0.01, seed=5)
    horizon, step = 100.0, 1e-3
    p = pack_cases([case], horizon_s=horizon)
    t = np.arange(0.0, horizon, step)
    jitter = ball_jitter_rad(p.repeat_first(len(t)), t)  # (T, Z)
    nominal = 0.01 * 2 * np.pi / G6305.n_balls
    assert np.all(np.abs(jitter.std(axis=0) / nominal - 1) < 0.12)
    assert np.all(np.abs(jitter.mean(axis=0)) < 0.15 * nominal)

    def correlation(lag_s: float) -> float:
        n = round(lag_s / step)
        return float(np.mean([np.corrcoef(jitter[:-n, j], jitter[n:, j])[0, 1]
                              for j in range(G6305.n_balls)]))

    period = 1 / FREQ["bpfo"]
    assert correlation(period) == pytest.approx(math.exp(-1), abs=0.1)
    assert abs(correlation(G6305.n_balls * period)) < 0.05
    cross = np.corrcoef(jitter.T)[np.triu_indices(G6305.n_balls, 1)]
    assert np.all(np.abs(cross) < 0.1)
    short, _ = jitter_knots(case, 1.0)
    long, _ = jitter_knots(case, 2.0)
    np.testing.assert_array_equal(short, long[:, :short.shape[1]])


@pytest.mark.parametrize(
    "kwargs",
    [dict(cage_slip=-0.01), dict(cage_slip=1.0), dict(slip_jitter=-0.001), dict(slip_jitter=0.5),
     dict(speed_fluctuation=1.0), dict(speed_fluctuation_hz=0.0), dict(seed=-1), dict(seed=1.5),
     dict(shaft_hz=0.0), dict(load_n=-5.0)],
)
def test_bad_case_parameters_raise_input_error(kwargs):
    base = dict(geometry=G6305, shaft_hz=SHAFT_HZ, load_n=LOAD_N)
    with pytest.raises(InputError):
        BearingCase(**{**base, **kwargs})


def test_bad_defects_raise_input_error():
    with pytest.raises(InputError):
        Defect("cage", 1e-3, 1e-4)
    with pytest.raises(InputError):
        Defect("outer", 0.0, 1e-4)
    with pytest.raises(InputError):
        Defect("outer", 1e-3, 1e-4, depth_model="deep")
