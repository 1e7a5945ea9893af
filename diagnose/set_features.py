"""Features of every record of a stored training set, read and analysed block by block.

:func:`features_of_set` leaves out the records whose fault lines lie beyond what the set's
sampling rate shows (:func:`~ballpass.diagnose.features.max_shaft_hz`) and says which it kept;
``ballpass benchmark`` and ``ballpass train`` both read a set through it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from ..datasets import SignalSet
from ..errors import InputError
from ..simulate.geometry import BearingGeometry
from .features import extract_features, max_shaft_hz

BLOCK_RECORDS = 512
"""Records read and analysed together (bounds memory: 512 one-second 9 kHz records ~ 37 MB)."""


def features_of_set(signals: SignalSet, shaft_hz: ArrayLike, geometries: list[BearingGeometry], *,
                    n_jobs: int = 1, block_records: int = BLOCK_RECORDS, progress: bool = False,
                    **options) -> tuple[pd.DataFrame, NDArray[np.int64]]:
    """Features of every record of a dataset that its sampling rate can analyse.

    Parameters
    ----------
    signals : SignalSet, shape (N, T)
    shaft_hz : array_like, shape (N,)
        Shaft frequency of every record (Hz).
    geometries : list of BearingGeometry, length N
        Bearing of every record.
    n_jobs : int
        Processes of :func:`~ballpass.diagnose.features.extract_features`.
    block_records : int
        Records read from disk and analysed per call.
    progress : bool
        tqdm progress bar on stderr.
    **options
        :class:`~ballpass.diagnose.features.FeatureOptions` fields.

    Returns
    -------
    features : pandas.DataFrame, shape (M, ...)
        :func:`extract_features` columns, index ``0..M-1``.
    kept : ndarray of int, shape (M,)
        Positions of the analysed records in ``signals``; the others have fault lines beyond
        what the sampling rate shows.
    """
    from tqdm import tqdm

    shaft_hz = np.asarray(shaft_hz, dtype=float)
    if not len(shaft_hz) == len(geometries) == len(signals):
        raise InputError(f"give one shaft speed and one geometry per record ({len(signals)}), got "
                         f"{len(shaft_hz)} and {len(geometries)}")
    fastest: dict[BearingGeometry, float] = {}
    for g in geometries:
        if g not in fastest:
            fastest[g] = max_shaft_hz(g, signals.fs_hz, **options)
    kept = np.flatnonzero(shaft_hz <= np.array([fastest[g] for g in geometries]))
    parts = []
    with tqdm(total=len(kept), unit="rec", desc="features", disable=not progress) as bar:
        for start in range(0, len(kept), block_records):
            rows = kept[start:start + block_records]
            parts.append(extract_features(signals[rows], signals.fs_hz, shaft_hz[rows],
                                          [geometries[i] for i in rows], n_jobs=n_jobs, **options))
            bar.update(len(rows))
    if not parts:
        raise InputError("no record of the dataset can be analysed at its sampling rate "
                         f"({signals.fs_hz:g} Hz): generate it at a higher --fs or lower --set rpm")
    return pd.concat(parts, ignore_index=True), kept
