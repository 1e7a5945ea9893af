"""A rule-based diagnosis: the classic envelope-analysis reading, as a baseline for the model.

For each record, the fault family whose clean harmonics stand highest over the envelope
spectrum's background is the candidate (``bpfo`` -> outer race, ``bpfi`` -> inner race,
``two_bsf`` -> ball). Then:

- its clean prominence below ``detect_db``: **healthy** (no fault line stands out);
- else its clean dominance (lead over the next family) below ``margin_db``: **uncertain**;
- else the candidate's fault.

Default thresholds
------------------
:data:`DETECT_DB` = 13 dB lies above the 99th percentile of the best family's clean
prominence on white Gaussian noise (10.6-11.7 dB over 2400 synthetic noise records, four
catalogue bearings, 15-45 Hz shaft, 1 s at 9 kHz). :data:`MARGIN_DB` = 6 dB asks the winner's
lines to be twice as high (in amplitude ratio) as the next family's. Neither is tuned to
measured data.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from ..fault_types import FAULT_OF_FAMILY
from .fault_bands import FAULT_FAMILIES

DETECT_DB = 13.0
"""Clean prominence (dB over background) the best fault family needs to call a fault."""

MARGIN_DB = 6.0
"""Lead (dB) of the best family over the next one needed to name the fault."""

LABELS = ("healthy", "outer", "inner", "ball", "uncertain")


def rule_diagnosis(
    features: pd.DataFrame, detect_db: float = DETECT_DB, margin_db: float = MARGIN_DB
) -> pd.DataFrame:
    """Diagnose records from their envelope features by fixed thresholds.

    Parameters
    ----------
    features : pandas.DataFrame
        Output of :func:`ballpass.diagnose.features.extract_features` (needs the
        ``{family}_clean_prominence_db`` and ``{family}_clean_dominance_db`` columns).
    detect_db : float
        Clean prominence (dB) below which a record is healthy.
    margin_db : float
        Clean dominance (dB) below which a detected fault is uncertain.

    Returns
    -------
    pandas.DataFrame
        Same index; columns ``label`` (one of :data:`LABELS`), ``family`` (the best family),
        ``prominence_db`` (its clean prominence) and ``dominance_db`` (its clean dominance).
    """
    needed = [f"{f}_clean_{what}_db" for f in FAULT_FAMILIES for what in ("prominence", "dominance")]
    missing = [c for c in needed if c not in features.columns]
    if missing:
        raise InputError(f"features lack column(s) {missing}; use extract_features' output")
    prominence = features[[f"{f}_clean_prominence_db" for f in FAULT_FAMILIES]].to_numpy()
    dominance = features[[f"{f}_clean_dominance_db" for f in FAULT_FAMILIES]].to_numpy()
    best = np.argmax(prominence, axis=1)
    rows = np.arange(len(features))
    best_prominence = prominence[rows, best]
    best_dominance = dominance[rows, best]
    fault = np.array([FAULT_OF_FAMILY[f] for f in FAULT_FAMILIES])[best]
    label = np.where(best_prominence < detect_db, "healthy",
                     np.where(best_dominance < margin_db, "uncertain", fault))
    return pd.DataFrame(
        {
            "label": label,
            "family": np.array(FAULT_FAMILIES)[best],
            "prominence_db": best_prominence,
            "dominance_db": best_dominance,
        },
        index=features.index,
    )
