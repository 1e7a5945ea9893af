"""Diagnostic features of vibration records: the envelope-analysis chain, one row per record.

The chain (Randall & Antoni 2011): pre-processing (:mod:`~ballpass.diagnose.preprocess`:
validation, mean removal, resampling to the analysis rate), optional cepstral pre-whitening,
band selection by spectral kurtosis with a fault-line guard
(:mod:`~ballpass.diagnose.band_selection`), the squared envelope spectrum
(:mod:`~ballpass.diagnose.envelope`), and the fault lines read in it
(:mod:`~ballpass.diagnose.band_metrics`), in orders of the shaft speed
(:mod:`~ballpass.diagnose.fault_bands`), plus time-domain statistics
(:mod:`~ballpass.diagnose.time_features`).

Columns (``K`` = ``harmonics``, default 5; families ``bpfo``, ``bpfi``, ``two_bsf``, ``ftf``)
-----------------------------------------------------------------------------------------
Features (numeric; every one except :data:`GAIN_DEPENDENT_FEATURES` is a ratio and does not
change with sensor gain or units):

- ``time_{stat}``, ``band_{stat}``: :data:`~ballpass.diagnose.time_features.TIME_FEATURES` of
  the record and of its demodulation band.
- ``{family}_h{k}_peak_db``, ``{family}_h{k}_energy_db``: harmonic ``k`` over the envelope
  spectrum's local background (dB), every family.
- ``{fault}_h{k}_sb_db``: its sidebands (``bpfo``/``bpfi`` +- 1 shaft order, ``two_bsf``
  +- FTF), fault families only; ``{fault}_sb_db`` their mean over ``k``.
- ``{fault}_prominence_db``: mean peak prominence over the ``K`` harmonics;
  ``{fault}_clean_prominence_db``: the same over the *clean* harmonics only, those more than
  ``clean_tolerance`` from every integer shaft order and from every line (harmonic or
  sideband) of a more prominent fault family (the single most separated harmonic if none is
  clean; :func:`~ballpass.diagnose.fault_bands.harmonic_separation`).
- ``{fault}_dominance_db``, ``{fault}_clean_dominance_db``: the family's (clean) prominence
  minus the best other fault family's. Features that compare transfer from simulation to
  real machines; absolute levels do not (a sim-to-real feasibility study in the project's
  reference notes, outside this repository).

Record of the processing (:data:`INFO_COLUMNS`, not features): the demodulation band
``demod_low_hz``, ``demod_high_hz``, its kurtogram level ``demod_level``, spectral kurtosis
``demod_sk``, the highest spectral kurtosis of any allowed cell ``demod_peak_sk`` (both
spike-trimmed) and ``demod_method``; each family's comb offset ``slip_{family}``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from ..errors import InputError
from ..simulate.geometry import BearingGeometry
from ..workers import workers_for
from .band_metrics import background, line_half_width_bins, prominence_at
from .band_selection import BandChoice, Demodulation, select_and_demodulate
from .envelope import bandpass, cepstral_prewhiten
from .fault_bands import (
    FAULT_FAMILIES,
    LINE_FAMILIES,
    family_orders,
    harmonic_separation,
    highest_line_order,
    sideband_orders,
)
from .kurtogram import WINDOW_LENGTHS
from .preprocess import ANALYSIS_FS_HZ, check_duration, check_rate, prepare, required_rate_hz
from .time_features import GAIN_DEPENDENT, TIME_FEATURES, time_features

INFO_COLUMNS = (
    "demod_low_hz", "demod_high_hz", "demod_level", "demod_sk", "demod_peak_sk", "demod_method",
    *(f"slip_{family}" for family in LINE_FAMILIES),
)
"""Columns that record how each row was computed; not features."""

GAIN_DEPENDENT_FEATURES = tuple(
    f"{where}_{stat}" for where in ("time", "band") for stat in TIME_FEATURES if stat in GAIN_DEPENDENT
)
"""Features in signal units (they scale with the sensor gain): leave them out of a model
meant for other sensors."""

CHUNK_SAMPLES = 2**18
"""Samples (records x length) processed together: small enough to stay in cache, and bounds
the kurtogram's memory to some tens of MB."""


@dataclass(frozen=True)
class FeatureOptions:
    """Parameters of the feature chain.

    Parameters
    ----------
    harmonics : int
        Harmonics ``k = 1..K`` read per family.
    slip_tolerance : float
        Relative search range for each family's line positions (fraction; slip plus speed
        error).
    line_width : float
        Relative half-width of a line's window (fraction of its frequency; at least 2 bins).
    clean_tolerance : float
        Relative distance below which harmonics of different families, or of a family and the
        shaft, are taken to coincide.
    prewhiten : bool
        Cepstral pre-whitening before band selection (removes discrete lines).
    analysis_fs_hz : float
        Rate (Hz) the records are resampled to.
    window_lengths : tuple of int
        Kurtogram window lengths (samples at the analysis rate).
    """

    harmonics: int = 5
    slip_tolerance: float = 0.05
    line_width: float = 0.005
    clean_tolerance: float = 0.02
    prewhiten: bool = False
    analysis_fs_hz: float = ANALYSIS_FS_HZ
    window_lengths: tuple[int, ...] = WINDOW_LENGTHS

    def __post_init__(self) -> None:
        if not (isinstance(self.harmonics, int | np.integer) and 1 <= self.harmonics <= 20):
            raise InputError(f"harmonics must be an integer in 1..20, got {self.harmonics!r}")
        for name in ("slip_tolerance", "line_width", "clean_tolerance"):
            value = getattr(self, name)
            if not (0 <= value < 0.5):
                raise InputError(f"{name} must be a fraction in [0, 0.5), got {value!r}")
        if not (self.analysis_fs_hz > 0):
            raise InputError(f"analysis rate must be positive, got {self.analysis_fs_hz!r}")


def feature_names(harmonics: int = FeatureOptions.harmonics) -> list[str]:
    """Names of the feature columns, in order (see the module docstring)."""
    names = [f"{where}_{stat}" for where in ("time", "band") for stat in TIME_FEATURES]
    for family in LINE_FAMILIES:
        for k in range(1, harmonics + 1):
            names += [f"{family}_h{k}_peak_db", f"{family}_h{k}_energy_db"]
    for fault in FAULT_FAMILIES:
        names += [f"{fault}_h{k}_sb_db" for k in range(1, harmonics + 1)]
    for fault in FAULT_FAMILIES:
        names += [f"{fault}_sb_db", f"{fault}_prominence_db", f"{fault}_clean_prominence_db",
                  f"{fault}_dominance_db", f"{fault}_clean_dominance_db"]
    return names


def max_shaft_hz(geometry: BearingGeometry, fs_hz: float = ANALYSIS_FS_HZ, **options) -> float:
    """The fastest shaft (Hz) whose fault lines records at ``fs_hz`` can show (the rate rule).

    Parameters
    ----------
    geometry : BearingGeometry
        The bearing.
    fs_hz : float
        Sampling rate (Hz); the analysis rate is a limit too.
    **options
        :class:`FeatureOptions` fields (``harmonics``, ``slip_tolerance`` and
        ``analysis_fs_hz`` matter).

    Returns
    -------
    float
        Shaft frequency (Hz) at which :func:`extract_features` still accepts the records; a
        training-set generator should stay below it.
    """
    opts = FeatureOptions(**options)
    return float(min(fs_hz, opts.analysis_fs_hz) / required_rate_hz(top_line_order(geometry, **options)))


def top_line_order(geometry: BearingGeometry, **options) -> float:
    """Highest envelope-spectrum order read for ``geometry`` (harmonic, sideband, slip), with
    :class:`FeatureOptions` ``options``."""
    opts = FeatureOptions(**options)
    return float(highest_line_order(family_orders(geometry, 1), opts.harmonics, opts.slip_tolerance)[0])


@dataclass(frozen=True)
class _Batch:
    """Validated inputs of the chain, at the analysis rate."""

    x: NDArray[np.float64]
    fs_hz: float
    nyquist_hz: float
    shaft_hz: NDArray[np.float64]
    orders: NDArray[np.float64]


def _validated(signals, fs_hz, shaft_hz, geometry, opts: FeatureOptions,
               content_top_hz: float | None = None) -> _Batch:
    x, fs_a = prepare(signals, fs_hz, opts.analysis_fs_hz)
    n_rec = x.shape[0]
    shaft = np.asarray(shaft_hz, dtype=float)
    if shaft.ndim > 1 or shaft.size not in (1, n_rec):
        raise InputError(f"give one shaft frequency or one per record ({n_rec}), got shape {shaft.shape}")
    shaft = np.broadcast_to(shaft.reshape(-1), (n_rec,)).copy()
    if not np.all(np.isfinite(shaft) & (shaft > 0)):
        raise InputError("shaft frequency must be a positive number of Hz")
    orders = family_orders(geometry, n_rec)
    highest_hz = highest_line_order(orders, opts.harmonics, opts.slip_tolerance) * shaft
    check_rate(fs_hz, highest_hz, "sampling rate")
    check_rate(opts.analysis_fs_hz, highest_hz, "analysis rate",
               "raise analysis_fs_hz, or read fewer harmonics")
    check_duration(x.shape[1], fs_a, orders[:, LINE_FAMILIES.index("ftf")] * shaft)
    top_hz = min(fs_hz, fs_a) / 2 if content_top_hz is None else min(fs_hz / 2, fs_a / 2, content_top_hz)
    return _Batch(x=x, fs_hz=fs_a, nyquist_hz=top_hz, shaft_hz=shaft, orders=orders)


def _analyse(batch: _Batch, opts: FeatureOptions) -> tuple[dict[str, NDArray], Demodulation]:
    """Feature and info columns of one batch, and its demodulation."""
    x = batch.x
    columns: dict[str, NDArray] = {f"time_{k}": v for k, v in time_features(x).items()}
    if opts.prewhiten:
        x = cepstral_prewhiten(x)
    dem = select_and_demodulate(
        x, batch.fs_hz, batch.shaft_hz, batch.orders, harmonics=opts.harmonics,
        slip_tolerance=opts.slip_tolerance, line_width=opts.line_width,
        nyquist_hz=batch.nyquist_hz, window_lengths=opts.window_lengths,
    )
    band = bandpass(x, batch.fs_hz, dem.choice.band_hz)
    columns.update({f"band_{k}": v for k, v in time_features(band).items()})
    columns.update(_line_columns(dem, batch.orders, opts))
    columns.update(_info_columns(dem))
    return columns, dem


def clean_harmonics(dem: Demodulation, orders: NDArray, opts: FeatureOptions) -> NDArray[np.bool_]:
    """Which harmonics of each fault family (N, 3, K) are *clean*: farther than
    ``opts.clean_tolerance`` from every shaft order and every stronger family's line (where none
    is, the farthest one)."""
    n_fault = len(FAULT_FAMILIES)
    peaks = dem.lines.peak_db[:, :n_fault]
    found = orders[:, :n_fault] * (1.0 + dem.lines.slip[:, :n_fault])
    separation = harmonic_separation(found, sideband_orders(orders), peaks.mean(axis=2), opts.harmonics)
    clean = separation > opts.clean_tolerance
    return clean | (~clean.any(axis=2, keepdims=True)
                    & (separation == separation.max(axis=2, keepdims=True)))


def _line_columns(dem: Demodulation, orders: NDArray, opts: FeatureOptions) -> dict[str, NDArray]:
    lines = dem.lines
    k_max = opts.harmonics
    out: dict[str, NDArray] = {}
    for f, family in enumerate(LINE_FAMILIES):
        for k in range(k_max):
            out[f"{family}_h{k + 1}_peak_db"] = lines.peak_db[:, f, k]
            out[f"{family}_h{k + 1}_energy_db"] = lines.energy_db[:, f, k]
    n_fault = len(FAULT_FAMILIES)
    for f, fault in enumerate(FAULT_FAMILIES):
        for k in range(k_max):
            out[f"{fault}_h{k + 1}_sb_db"] = lines.sideband_db[:, f, k]
    peaks = lines.peak_db[:, :n_fault]                                           # (N, 3, K)
    prominence = peaks.mean(axis=2)
    clean = clean_harmonics(dem, orders, opts)
    clean_prominence = (peaks * clean).sum(axis=2) / clean.sum(axis=2)
    for f, fault in enumerate(FAULT_FAMILIES):
        others = [g for g in range(n_fault) if g != f]
        out[f"{fault}_sb_db"] = lines.sideband_db[:, f].mean(axis=1)
        out[f"{fault}_prominence_db"] = prominence[:, f]
        out[f"{fault}_clean_prominence_db"] = clean_prominence[:, f]
        out[f"{fault}_dominance_db"] = prominence[:, f] - prominence[:, others].max(axis=1)
        out[f"{fault}_clean_dominance_db"] = clean_prominence[:, f] - clean_prominence[:, others].max(axis=1)
    return out


def _info_columns(dem: Demodulation) -> dict[str, NDArray]:
    c = dem.choice
    out: dict[str, NDArray] = {
        "demod_low_hz": c.band_hz[:, 0], "demod_high_hz": c.band_hz[:, 1],
        "demod_level": c.level, "demod_sk": c.sk, "demod_peak_sk": c.peak_sk,
        "demod_method": c.method,
    }
    out.update({f"slip_{family}": dem.lines.slip[:, f] for f, family in enumerate(LINE_FAMILIES)})
    return out


def extract_features(
    signals: ArrayLike,
    fs_hz: float,
    shaft_hz: float | ArrayLike,
    geometry: BearingGeometry | Sequence[BearingGeometry],
    *,
    n_jobs: int = 1,
    content_top_hz: float | None = None,
    **options,
) -> pd.DataFrame:
    """Diagnostic features of a batch of records, one row per record.

    Parameters
    ----------
    signals : array_like, shape (N, T) or (T,)
        Acceleration records, any unit, all of one length.
    fs_hz : float
        Their sampling rate (Hz); resampled to ``analysis_fs_hz``.
    shaft_hz : float or array_like, shape (N,)
        Shaft frequency (Hz), one or one per record.
    geometry : BearingGeometry or sequence of N
        The bearing, one or one per record.
    n_jobs : int
        Processes for :class:`joblib.Parallel` over chunks of :data:`CHUNK_SAMPLES` samples.
    content_top_hz : float, optional
        The records hold nothing above this frequency (Hz; a band moved down in them leaves
        nothing above it): no demodulation band is taken there. None: their Nyquist frequency.
    **options
        :class:`FeatureOptions` fields.

    Returns
    -------
    pandas.DataFrame
        :func:`feature_names` columns, then :data:`INFO_COLUMNS`; index ``0..N-1``.

    Raises
    ------
    InputError
        Non-finite or constant records, a rate too low for the fault lines (the message
        gives the rate needed), records too short, bad speed or geometry.
    """
    opts = FeatureOptions(**options)
    batch = _validated(signals, fs_hz, shaft_hz, geometry, opts, content_top_hz)
    n_rec, n_samples = batch.x.shape
    # records with similar line frequencies share kurtogram window lengths: chunk them together
    order = np.argsort(highest_line_order(batch.orders, opts.harmonics, opts.slip_tolerance) * batch.shaft_hz)
    size = max(1, CHUNK_SAMPLES // n_samples)
    chunks = [
        _Batch(x=batch.x[rows], fs_hz=batch.fs_hz, nyquist_hz=batch.nyquist_hz,
               shaft_hz=batch.shaft_hz[rows], orders=batch.orders[rows])
        for rows in (order[s : s + size] for s in range(0, n_rec, size))
    ]
    if n_jobs == 1 or len(chunks) == 1:
        parts = [_columns_only(chunk, opts) for chunk in chunks]
    else:
        parts = Parallel(n_jobs=workers_for(n_jobs, len(chunks)))(
            delayed(_columns_only)(chunk, opts) for chunk in chunks)
    restore = np.argsort(order)
    names = [*feature_names(opts.harmonics), *INFO_COLUMNS]
    return pd.DataFrame({name: np.concatenate([p[name] for p in parts])[restore] for name in names})


def _columns_only(batch: _Batch, opts: FeatureOptions) -> dict[str, NDArray]:
    return _analyse(batch, opts)[0]


@dataclass(frozen=True)
class EnvelopeEvidence:
    """What the envelope spectrum of one record shows, for the diagnosis report and plots.

    Attributes
    ----------
    shaft_hz : float
        Shaft frequency used (Hz).
    fault_hz : dict of str to float
        Kinematic fault frequencies (Hz) of ``bpfo``, ``bpfi``, ``two_bsf``, ``ftf``.
    found_hz : dict of str to float
        Where the first harmonic was read, slip included (Hz).
    prominence_db, clean_prominence_db, dominance_db : dict of str to float
        Per fault family: how far its lines stand over the envelope-spectrum background (dB),
        over clean harmonics only, and over the best other family.
    harmonics_db : dict of str to ndarray, shape (K,)
        Peak prominence of each harmonic (dB), every family.
    clean_mask : dict of str to ndarray of bool, shape (K,)
        Per fault family, which harmonics are clean (:func:`clean_harmonics`): those
        ``clean_prominence_db`` averages.
    sidebands_db : dict of str to ndarray, shape (K,)
        Mean peak prominence (dB) of each harmonic's two modulation sidebands (1 order for
        ``bpfo`` and ``bpfi``, FTF for ``two_bsf``; 0 for ``ftf``).
    band : BandChoice
        The demodulation band (arrays of length 1).
    freqs_hz, ses, background : ndarray, shape (M,)
        The squared envelope spectrum (squared signal units) and its local background, for
        plotting.
    analysis_fs_hz : float
        Rate the record was analysed at (Hz).
    """

    shaft_hz: float
    fault_hz: dict[str, float]
    found_hz: dict[str, float]
    prominence_db: dict[str, float]
    clean_prominence_db: dict[str, float]
    dominance_db: dict[str, float]
    harmonics_db: dict[str, NDArray[np.float64]]
    clean_mask: dict[str, NDArray[np.bool_]]
    sidebands_db: dict[str, NDArray[np.float64]]
    band: BandChoice
    freqs_hz: NDArray[np.float64]
    ses: NDArray[np.float64]
    background: NDArray[np.float64]
    analysis_fs_hz: float

    @property
    def bin_hz(self) -> float:
        """Resolution of the envelope spectrum (Hz)."""
        return float(self.freqs_hz[1] - self.freqs_hz[0])

    def read_window_hz(self, freqs_hz: ArrayLike) -> NDArray[np.float64]:
        """Half-width (Hz) of the window a line at ``freqs_hz`` (Hz) is read in, as the fault
        lines are (:func:`~ballpass.diagnose.band_metrics.line_half_width_bins`)."""
        return line_half_width_bins(np.asarray(freqs_hz, dtype=float) / self.bin_hz,
                                    FeatureOptions().line_width) * self.bin_hz

    def mean_sideband_db(self, family: str) -> float:
        """Mean prominence (dB) of ``family``'s modulation sidebands over its harmonics."""
        return float(np.mean(self.sidebands_db[family]))

    def prominence_db_at(self, freqs_hz: ArrayLike) -> NDArray[np.float64]:
        """Peak over background (dB) of the lines at ``freqs_hz`` (Hz, 1-D), read as the fault
        lines are (:func:`~ballpass.diagnose.band_metrics.prominence_at`)."""
        bins = np.asarray(freqs_hz, dtype=float)[np.newaxis] / self.bin_hz
        return prominence_at(self.ses[np.newaxis], self.background[np.newaxis], bins,
                             FeatureOptions().line_width)[0]


def envelope_evidence(
    signal: ArrayLike, fs_hz: float, shaft_hz: float, geometry: BearingGeometry, *,
    content_top_hz: float | None = None, **options
) -> EnvelopeEvidence:
    """Fault frequencies and the strength of each family's lines in one record's envelope.

    Parameters
    ----------
    signal : array_like, shape (T,)
        One record, any unit.
    fs_hz : float
        Its sampling rate (Hz).
    shaft_hz : float
        Shaft frequency (Hz).
    geometry : BearingGeometry
        The bearing.
    content_top_hz : float, optional
        As for :func:`extract_features`.
    **options
        :class:`FeatureOptions` fields.

    Returns
    -------
    EnvelopeEvidence
    """
    if np.ndim(signal) != 1:
        raise InputError(f"envelope_evidence takes one record (T,), got shape {np.shape(signal)}")
    opts = FeatureOptions(**options)
    batch = _validated(signal, fs_hz, shaft_hz, geometry, opts, content_top_hz)
    columns, dem = _analyse(batch, opts)
    clean = clean_harmonics(dem, batch.orders, opts)[0]
    shaft = float(batch.shaft_hz[0])
    orders = batch.orders[0]
    first = dem.lines.line_orders[0, :, 0] * shaft
    per_fault = {
        key: {fault: float(columns[f"{fault}_{key}_db"][0]) for fault in FAULT_FAMILIES}
        for key in ("prominence", "clean_prominence", "dominance")
    }
    return EnvelopeEvidence(
        shaft_hz=shaft,
        fault_hz={family: float(orders[f] * shaft) for f, family in enumerate(LINE_FAMILIES)},
        found_hz={family: float(first[f]) for f, family in enumerate(LINE_FAMILIES)},
        prominence_db=per_fault["prominence"],
        clean_prominence_db=per_fault["clean_prominence"],
        dominance_db=per_fault["dominance"],
        harmonics_db={family: dem.lines.peak_db[0, f].copy() for f, family in enumerate(LINE_FAMILIES)},
        clean_mask={family: clean[f] for f, family in enumerate(FAULT_FAMILIES)},
        sidebands_db={family: dem.lines.sideband_db[0, f].copy() for f, family in enumerate(LINE_FAMILIES)},
        band=dem.choice,
        freqs_hz=np.arange(dem.ses.shape[1]) * dem.df_hz,
        ses=dem.ses[0],
        background=background(dem.ses)[0],
        analysis_fs_hz=batch.fs_hz,
    )


class FeatureExtractor(TransformerMixin, BaseEstimator):
    """scikit-learn transformer: records (N, T) in, diagnostic features (N, F) out.

    Parameters
    ----------
    fs_hz : float
        Sampling rate of the records (Hz).
    shaft_hz : float or array_like of shape (N,)
        Shaft frequency (Hz); per record only if every ``transform`` gets that many records.
        To use a fitted pipeline on another machine, ``set_params(shaft_hz=..., geometry=...)``.
    geometry : BearingGeometry or sequence of BearingGeometry
        The bearing (or one per record, as for ``shaft_hz``).
    harmonics, slip_tolerance, line_width, clean_tolerance, prewhiten, analysis_fs_hz
        :class:`FeatureOptions`.
    columns : sequence of str, optional
        Feature columns to output; default every feature except
        :data:`GAIN_DEPENDENT_FEATURES`.
    n_jobs : int
        Processes for the extraction.

    Attributes
    ----------
    feature_names_out_ : ndarray of str
        Output column names.
    """

    def __init__(
        self,
        fs_hz: float = ANALYSIS_FS_HZ,
        shaft_hz: float | ArrayLike | None = None,
        geometry: BearingGeometry | Sequence[BearingGeometry] | None = None,
        harmonics: int = FeatureOptions.harmonics,
        slip_tolerance: float = FeatureOptions.slip_tolerance,
        line_width: float = FeatureOptions.line_width,
        clean_tolerance: float = FeatureOptions.clean_tolerance,
        prewhiten: bool = FeatureOptions.prewhiten,
        analysis_fs_hz: float = FeatureOptions.analysis_fs_hz,
        columns: Sequence[str] | None = None,
        n_jobs: int = 1,
    ) -> None:
        self.fs_hz = fs_hz
        self.shaft_hz = shaft_hz
        self.geometry = geometry
        self.harmonics = harmonics
        self.slip_tolerance = slip_tolerance
        self.line_width = line_width
        self.clean_tolerance = clean_tolerance
        self.prewhiten = prewhiten
        self.analysis_fs_hz = analysis_fs_hz
        self.columns = columns
        self.n_jobs = n_jobs

    def _options(self) -> dict:
        return asdict(FeatureOptions(
            harmonics=self.harmonics, slip_tolerance=self.slip_tolerance, line_width=self.line_width,
            clean_tolerance=self.clean_tolerance, prewhiten=self.prewhiten,
            analysis_fs_hz=self.analysis_fs_hz,
        ))

    def fit(self, X: ArrayLike, y: ArrayLike | None = None) -> FeatureExtractor:
        """Check the parameters and fix the output columns; learns nothing from ``X``."""
        if self.shaft_hz is None or self.geometry is None:
            raise InputError("FeatureExtractor needs shaft_hz and geometry")
        if isinstance(self.columns, str):
            raise InputError(f"columns takes a list of feature names; give [{self.columns!r}] for one")
        available = feature_names(self._options()["harmonics"])
        if self.columns is None:
            chosen = [c for c in available if c not in GAIN_DEPENDENT_FEATURES]
        else:
            unknown = sorted(set(self.columns) - set(available))
            if unknown:
                raise InputError(f"unknown feature column(s) {unknown}; see feature_names()")
            chosen = list(self.columns)
        self.feature_names_out_ = np.asarray(chosen, dtype=object)
        shape = () if X is None else np.shape(X)      # a SignalSet's shape, without reading it
        if shape:
            self.n_features_in_ = int(shape[-1])        # samples per record
        return self

    def transform(self, X: ArrayLike) -> NDArray[np.float64]:
        """Features of records ``X`` (N, T), shape (N, len(feature_names_out_))."""
        check_is_fitted(self, "feature_names_out_")
        table = extract_features(X, self.fs_hz, self.shaft_hz, self.geometry, n_jobs=self.n_jobs,
                                 **self._options())
        return table[list(self.feature_names_out_)].to_numpy(dtype=float)

    def get_feature_names_out(self, input_features: ArrayLike | None = None) -> NDArray[np.object_]:
        """Output column names."""
        check_is_fitted(self, "feature_names_out_")
        return self.feature_names_out_.copy()
