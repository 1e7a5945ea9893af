"""What the bench scripts that diagnose simulated records share: a verdict's outcome against the
truth, and the report of the confidently wrong calls (imported by them as ``verdict_outcomes``:
``python bench/x.py`` puts bench/ on the path)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ballpass.diagnose.verdict import UNCERTAIN
from ballpass.fileio import atomic_path

REFUSED = "refused"
"""The verdict column of a record diagnose refused."""


def outcome(row: pd.Series) -> str:
    """right, wrong (a confident call of another type), uncertain or refused."""
    if row["verdict"] in (UNCERTAIN, REFUSED):
        return row["verdict"]
    return "right" if row["verdict"] == row["truth"] else "wrong"


def report_wrong_and_save(table: pd.DataFrame, columns: list[str], out: Path | None) -> None:
    """Print the confidently wrong rows of ``table`` (its ``columns``), and write the whole table
    to ``out`` (CSV, atomically) when given."""
    wrong = table[table["outcome"] == "wrong"]
    print("confidently wrong:" if len(wrong) else "no confidently wrong call")
    if len(wrong):
        print(wrong[columns].round(2).to_string(index=False))
    if out:
        with atomic_path(out) as tmp:
            table.to_csv(tmp, index=False)
