"""Evaluate the diagnosis on labelled recordings listed in a manifest CSV.

The manifest has one row per recording with the columns ``file`` (relative to the manifest's
folder), ``fs_hz``, ``rpm``, ``fault`` (healthy/outer/inner/ball, in any case; the common
synonyms of :data:`FAULT_SYNONYMS` too), ``size_mm`` (optional) and the geometry ``balls``,
``ball_diameter_mm``, ``pitch_diameter_mm``, ``contact_angle_deg``; other columns are ignored
(``bearing`` names the geometry in the report). Optional: ``column``, the signal to read in a
file of several (a name or 0-based index, as ``diagnose --column``; empty: the default);
``baseline``, a recording of the same machine in good condition (relative to the manifest's
folder; empty for none), and ``baseline_fs_hz``, its rate if it differs from ``fs_hz`` and its
file does not say.

The whole manifest is checked before the first recording is diagnosed: every listed file exists,
every number is one, every geometry can exist; a problem is reported with its line. Empty cells
mean "unknown": an empty ``size_mm`` is not scored, an empty ``rpm`` is read from the signal
(as ``--rpm auto``), an empty ``fs_hz`` is taken from the file (a time column, WAV, MAT). A
recording that ``diagnose`` refuses (too low a rate for its fault lines, a flat signal...) is
kept in the evaluation as :data:`REFUSED`, with the reason: it counts as not right.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..fault_types import FAULT_TYPES
from ..simulate.catalogue import bearing_by_name
from ..simulate.geometry import BearingGeometry
from ..workers import workers_for
from .speed_source import SpeedUnreadable
from .verdict import MIN_SIZE_SKILL, UNCERTAIN, Diagnosis

GEOMETRY_COLUMNS = ("balls", "ball_diameter_mm", "pitch_diameter_mm", "contact_angle_deg")
REQUIRED_COLUMNS = ("file", "fs_hz", "rpm", "fault", *GEOMETRY_COLUMNS)
"""Columns of a manifest; without the geometry columns a ``bearing`` column naming catalogue
bearings (or test rigs) stands in for them."""
MANIFEST_SEPARATORS = (",", ";", "\t")
"""Separators a manifest may use, told apart by its header line; with ";" (as spreadsheets save
where the decimal mark is a comma) numbers may take decimal commas."""
POSITIVE_COLUMNS = ("fs_hz", "rpm", "balls", "ball_diameter_mm", "pitch_diameter_mm")
"""Manifest columns that must hold a finite number > 0 (``fs_hz`` and ``rpm`` may be empty)."""
UNKNOWN_ALLOWED = ("fs_hz", "rpm", "size_mm")
"""Manifest columns whose empty cells mean "unknown" (see the module docstring)."""
FAULT_SYNONYMS = {"normal": "healthy", "none": "healthy", "good": "healthy",
                  "outer race": "outer", "or": "outer", "inner race": "inner", "ir": "inner",
                  "rolling element": "ball", "roller": "ball", "b": "ball"}
"""Other names of the fault types that a manifest's ``fault`` column may use (any case)."""
REFUSED = "refused"
"""Verdict of a recording ``diagnose`` refused (the reason is in the ``refused_because`` column)."""

DiagnoseFn = Callable[..., Diagnosis]


@dataclass
class Evaluation:
    """Per-record results and the summary figures."""

    records: pd.DataFrame
    confusion: pd.DataFrame
    per_class: pd.DataFrame
    per_bearing: pd.DataFrame
    overall_accuracy: float
    uncertain_share: float
    confident_wrong: int
    refused: int
    size_mae_mm: float
    size_order_concordance: float

    def summary(self) -> dict:
        return {
            "n_records": len(self.records),
            "overall_accuracy": self.overall_accuracy,
            "uncertain_share": self.uncertain_share,
            "confident_wrong": self.confident_wrong,
            "refused": self.refused,
            "size_mae_mm": self.size_mae_mm,
            "size_order_concordance": self.size_order_concordance,
            "per_class": self.per_class.reset_index().to_dict(orient="records"),
            "per_bearing": self.per_bearing.reset_index().to_dict(orient="records"),
        }

    def to_dict(self) -> dict:
        """The summary and the per-record rows, JSON-ready (NaN and inf as None)."""
        return _json_ready({"summary": self.summary(),
                            "records": self.records.to_dict(orient="records")})


def _json_ready(value):
    """``value`` with NumPy scalars made plain and non-finite numbers made None, recursively."""
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def read_manifest(path: Path) -> pd.DataFrame:
    """The manifest as a DataFrame, with ``path`` resolved; InputError if it is unusable."""
    if path.is_dir():
        raise InputError(f"manifest {path} is a folder; give the path of a manifest CSV in it")
    if not path.is_file():
        raise InputError(f"manifest {path} not found; give the path of a manifest CSV")
    try:
        with path.open("rb") as handle:
            header = handle.readline().decode("utf-8", errors="replace")
        separator = max(MANIFEST_SEPARATORS, key=header.count)    # the one its header line uses
        table = pd.read_csv(path, sep=separator, decimal="," if separator == ";" else ".")
    except (ValueError, OSError) as exc:   # parser, encoding and empty-file errors
        reason = " ".join(str(exc).split())
        raise InputError(f"manifest {path} is not a readable CSV ({reason}); save it as UTF-8 "
                         "CSV with a header line") from None
    by_name = "bearing" in table.columns and not any(c in table.columns for c in GEOMETRY_COLUMNS)
    needed = [c for c in REQUIRED_COLUMNS if not (by_name and c in GEOMETRY_COLUMNS)]
    missing = [c for c in needed if c not in table.columns]
    if missing:
        raise InputError(f"manifest {path} lacks the columns {', '.join(missing)}; it needs "
                         f"{', '.join(REQUIRED_COLUMNS)} (or, for the geometry, a bearing column "
                         "naming catalogue bearings)")
    if table.empty:
        raise InputError(f"manifest {path} lists no recordings; add one line per file")
    table = table.copy()
    if "size_mm" not in table:      # no sizes known: nothing to score them against
        table["size_mm"] = np.nan
    _check_cells(path, table)
    table["path"] = [path.parent / str(f).strip() for f in table["file"]]
    baselines = table["baseline"] if "baseline" in table else pd.Series([None] * len(table))
    table["baseline_path"] = [None if _blank(b) else path.parent / str(b).strip() for b in baselines]
    for column, paths in (("file", table["path"]), ("baseline", table["baseline_path"])):
        absent = [i for i, p in enumerate(paths) if p is not None and not p.is_file()]
        if absent:
            first = paths.iloc[absent[0]]
            more = f" (and {len(absent) - 1} more)" if len(absent) > 1 else ""
            raise InputError(f"manifest {path} line {_line(absent[0])}: {first} is not a file"
                             f"{more}; fix the {column} column (paths are relative to the "
                             "manifest's folder)")
    return table


def fault_type(label: object) -> str | None:
    """The fault type a manifest's ``fault`` cell names (:data:`FAULT_TYPES`, any case, or one of
    :data:`FAULT_SYNONYMS`), or None."""
    name = " ".join(str(label).strip().lower().replace("_", " ").replace("-", " ").split())
    return name if name in FAULT_TYPES else FAULT_SYNONYMS.get(name)


def _blank(cell) -> bool:
    return _missing(cell) or not str(cell).strip()


def _line(index: int) -> int:
    """Line of the manifest file holding table row ``index`` (line 1 is the header)."""
    return index + 2


def _check_cells(path: Path, table: pd.DataFrame) -> None:
    """InputError naming the first manifest cell that is unusable; converts the number columns."""
    def refuse(index: int, what: str) -> None:
        raise InputError(f"manifest {path} line {_line(index)}: {what}")

    names = table["file"]
    blank = names.isna() | (names.astype(str).str.strip() == "")
    if blank.any():
        refuse(int(np.argmax(blank.to_numpy())), "the file column is empty; name the recording")
    labels = table["fault"].map(fault_type)
    bad = labels.isna()
    if bad.any():
        index = int(np.argmax(bad.to_numpy()))
        refuse(index, f"fault {table['fault'].iloc[index]!r} is not one of {', '.join(FAULT_TYPES)}")
    table["fault"] = labels
    optional = [c for c in ("baseline_fs_hz",) if c in table]
    present = [c for c in (*POSITIVE_COLUMNS, "size_mm", "contact_angle_deg") if c in table]
    for column in (*present, *optional):
        raw = table[column]
        values = pd.to_numeric(raw, errors="coerce").astype(float)
        empty = raw.isna() | (raw.astype(str).str.strip() == "")
        may_be_empty = column in UNKNOWN_ALLOWED or column == "baseline_fs_hz"
        if column in POSITIVE_COLUMNS or column == "baseline_fs_hz":
            bad = ~(np.isfinite(values) & (values > 0))
            need = "a positive number"
        else:   # a size or an angle may be 0
            bad = ~(np.isfinite(values) & (values >= 0))
            need = "a number >= 0"
        if may_be_empty:    # baseline_fs_hz empty: the baseline file's own rate, or fs_hz
            bad &= ~empty
            need += " (or empty: unknown)" if column in UNKNOWN_ALLOWED else " (or empty)"
        if bad.any():
            index = int(np.argmax(bad.to_numpy()))
            cell = raw.iloc[index]
            shown = "(empty)" if pd.isna(cell) else repr(cell) if isinstance(cell, str) else str(cell)
            refuse(index, f"{column} {shown} is not {need}")
        table[column] = values
    for index, (_, row) in enumerate(table.iterrows()):
        try:
            geometry_of(row)
        except InputError as exc:
            columns = ", ".join(GEOMETRY_COLUMNS) if "balls" in row else "bearing"
            refuse(index, f"{exc} ({columns})")


def geometry_of(row: pd.Series) -> BearingGeometry:
    """The bearing geometry of a manifest row (mm, degrees in the manifest), or the catalogue
    bearing its ``bearing`` column names when the manifest has no geometry columns."""
    if "balls" not in row:
        return bearing_by_name(str(row["bearing"]), otherwise="or give the geometry columns "
                               + ", ".join(GEOMETRY_COLUMNS) + " instead")
    balls = float(row["balls"])
    return BearingGeometry(
        n_balls=int(balls) if balls.is_integer() else balls,
        ball_diameter_m=float(row["ball_diameter_mm"]) * 1e-3,
        pitch_diameter_m=float(row["pitch_diameter_mm"]) * 1e-3,
        contact_angle_rad=math.radians(float(row["contact_angle_deg"])),
        name=str(row["bearing"]) if isinstance(row.get("bearing"), str) else "manifest",
    )


def evaluate_manifest(manifest: str | Path, diagnose: DiagnoseFn | None = None,
                      resample_hz: float | None = None, progress: bool = False,
                      n_jobs: int = 1) -> Evaluation:
    """Diagnose every recording of ``manifest`` and compare with its label.

    ``diagnose(path, fs_hz=..., rpm=..., geometry=..., column=..., resample_hz=...,
    baseline_path=..., baseline_fs_hz=..., rate_option=..., column_option=...) -> Diagnosis``
    (``fs_hz`` None where the manifest leaves it empty, ``rpm`` ``"auto"``, ``column`` None;
    the baseline arguments None where the row has none; ``rate_option`` and ``column_option``
    name the manifest's cells in :func:`~ballpass.diagnose.file_diagnosis.diagnose_file`'s
    messages), run in ``n_jobs``
    joblib workers (-1: all cores); None: :func:`~ballpass.diagnose.file_diagnosis.diagnose_file`
    with the shipped model (another model: ``functools.partial(diagnose_file, model=...)``).
    ``progress``: a tqdm bar on stderr when it is a terminal. InputError if no recording could
    be diagnosed.
    """
    from joblib import Parallel, delayed
    from tqdm import tqdm

    manifest, diagnose = Path(manifest), diagnose or diagnose_with_model
    table = read_manifest(manifest)
    tasks = (delayed(_evaluate_row)(diagnose, row, index, resample_hz)
             for index, (_, row) in enumerate(table.iterrows()))
    done = Parallel(n_jobs=workers_for(n_jobs, len(table)), return_as="generator")(tasks)
    rows = list(tqdm(done, total=len(table), unit="file", desc="evaluate",
                     disable=None if progress else True))
    records = pd.DataFrame(rows)
    if (records["verdict"] == REFUSED).all():
        raise InputError(f"manifest {manifest}: no recording could be diagnosed; the first, "
                         f"{records['refused_because'].iloc[0]}")
    return summarise(records)


def diagnose_with_model(path: Path, *, rpm: float | str | None, model_path: Path | None = None,
                        rpm_auto: bool = False, **options) -> Diagnosis:
    """:func:`~ballpass.diagnose.file_diagnosis.diagnose_file` with the model at ``model_path`` (None:
    the shipped one), loaded once per worker process (a module-level function: joblib workers
    import it rather than unpickle a model with every task); ``rpm_auto`` reads every speed
    from the signal instead of ``rpm``. The CLI passes it to :func:`evaluate_manifest` as a
    ``functools.partial``."""
    from .file_diagnosis import diagnose_file
    from .model_store import model_at

    return diagnose_file(path, model_at(model_path), rpm="auto" if rpm_auto else rpm, **options)


def _evaluate_row(diagnose: DiagnoseFn, row: pd.Series, index: int, resample_hz: float | None) -> dict:
    """The evaluation row of manifest row ``index``: its label and what ``diagnose`` made of it."""
    geometry = geometry_of(row)
    entry = {"file": row["file"], "truth": row["fault"], "size_mm": float(row["size_mm"]),
             "bearing": geometry.name}
    try:
        result = diagnose(row["path"], fs_hz=_known(row["fs_hz"]),
                          rpm=_known(row["rpm"]) or "auto", geometry=geometry,
                          column=_column_of(row), resample_hz=resample_hz,
                          baseline_path=row["baseline_path"],
                          baseline_fs_hz=_known(row.get("baseline_fs_hz")),
                          rate_option="the manifest's fs_hz column",
                          column_option="the manifest's column cell")
    except SpeedUnreadable:     # a speed read from the signal that cannot be used: no call
        result = None
    except InputError as exc:   # this recording cannot be diagnosed: kept, as refused
        result = f"line {_line(index)}: {exc}"
    return {**entry, **_outcome(result)}


def _column_of(row: pd.Series) -> str | None:
    """The manifest row's ``column`` cell as ``diagnose --column`` takes it (None: empty or no
    such column; an index read as 2.0 by pandas is "2")."""
    cell = row.get("column")
    if _blank(cell):
        return None
    if isinstance(cell, float) and cell.is_integer():
        return str(int(cell))
    return str(cell).strip()


def _known(cell) -> float | None:
    """A manifest number cell as a float, None where it is empty (unknown)."""
    return None if _missing(cell) else float(cell)


def _outcome(result: Diagnosis | str | None) -> dict:
    """The evaluation columns of one diagnosis (None: the speed could not be read, no call; a
    string: why ``diagnose`` refused the recording)."""
    if not isinstance(result, Diagnosis):
        return {"rpm": math.nan, "rpm_source": None, "verdict": UNCERTAIN if result is None else REFUSED,
                "most_likely": "", "probability": math.nan, "predicted_size_mm": None,
                "size_stated": False, "agreement": math.nan, "novelty": math.nan,
                "refused_because": result}
    return {"rpm": result.shaft_hz * 60.0, "rpm_source": result.shaft_source,
            "verdict": result.verdict, "most_likely": result.fault_type,
            "probability": result.probability, "predicted_size_mm": result.size_mm,
            "size_stated": result.size_informative,
            "agreement": result.window_agreement,
            "novelty": math.nan if not result.baseline or result.baseline["novelty"] is None
            else result.baseline["novelty"],                       # None: too short to measure
            "refused_because": None}


def summarise(records: pd.DataFrame) -> Evaluation:
    """Confusion matrix, per-class accuracy, uncertain share and size figures."""
    if "refused_because" not in records:
        records = records.assign(refused_because=None)
    if "bearing" not in records:
        records = records.assign(bearing="")
    refused = records["verdict"] == REFUSED
    labels = [*FAULT_TYPES, UNCERTAIN, *([REFUSED] if refused.any() else [])]
    confusion = pd.crosstab(pd.Categorical(records["truth"], categories=FAULT_TYPES),
                            pd.Categorical(records["verdict"], categories=labels),
                            rownames=["truth"], colnames=["verdict"], dropna=False)
    right = records["verdict"] == records["truth"]
    uncertain = records["verdict"] == UNCERTAIN
    outcomes = records.assign(right=right, uncertain=uncertain, refused=refused,
                              wrong=~right & ~uncertain & ~refused)

    def shares(by: str) -> pd.DataFrame:
        return outcomes.groupby(by).agg(
            n=("right", "size"), accuracy=("right", "mean"), uncertain=("uncertain", "mean"),
            confident_wrong=("wrong", "sum"), refused=("refused", "sum"))

    sized = records[right & (records["size_mm"] > 0) & records["predicted_size_mm"].notna()]
    size_mae = float((sized["predicted_size_mm"] - sized["size_mm"]).abs().mean()) \
        if len(sized) else float("nan")
    return Evaluation(
        records=records, confusion=confusion, per_class=shares("truth"), per_bearing=shares("bearing"),
        overall_accuracy=float(right.mean()), uncertain_share=float(uncertain.mean()),
        confident_wrong=int(outcomes["wrong"].sum()), refused=int(refused.sum()),
        size_mae_mm=size_mae,
        size_order_concordance=_size_concordance(sized),
    )


def _size_concordance(sized: pd.DataFrame) -> float:
    """Share of same-type pairs of different true size whose predicted sizes are in order."""
    agree = total = 0
    for _, group in sized.groupby("truth"):
        for (_, a), (_, b) in itertools.combinations(group.iterrows(), 2):
            if a["size_mm"] == b["size_mm"]:
                continue
            total += 1
            agree += (a["size_mm"] < b["size_mm"]) == (a["predicted_size_mm"] < b["predicted_size_mm"])
    return agree / total if total else float("nan")


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _size_caveat(ev: Evaluation) -> str:
    """A warning when the sizes scored are estimates ``diagnose`` does not state (no skill)."""
    sized = ev.records["predicted_size_mm"].notna()
    if not sized.any() or ev.records.loc[sized, "size_stated"].any():
        return ""
    return (" (of size estimates diagnose does not state: their held-out skill on simulation is "
            f"under {MIN_SIZE_SKILL:.0%})")


def format_evaluation(ev: Evaluation) -> str:
    """The per-record table, confusion matrix and summary as text (the reasons for refused
    recordings listed below the table)."""
    said_below = ["size_stated", "refused_because", "bearing", "rpm_source"]
    table = ev.records.drop(columns=[c for c in said_below if c in ev.records])
    if table["novelty"].isna().all():    # no baselines in this manifest
        table = table.drop(columns="novelty")
    sources = ev.records.get("rpm_source", pd.Series([None] * len(table)))
    read = sources.map(lambda source: isinstance(source, str) and source != "given")
    refused = ev.records[ev.records["verdict"] == REFUSED]
    per_class, per_bearing = ((t if ev.refused else t.drop(columns="refused"))
                              for t in (ev.per_class, ev.per_bearing))
    for column, fmt in [("rpm", "{:.0f}"), ("probability", "{:.2f}"), ("predicted_size_mm", "{:.2f}"),
                        ("agreement", "{:.0%}"), ("novelty", "{:.0%}")]:
        if column not in table:
            continue
        table[column] = table[column].map(lambda v, fmt=fmt: "" if _missing(v) else fmt.format(v))
    table["rpm"] = [f"{rpm}*" if star else rpm for rpm, star in zip(table["rpm"], read, strict=True)]
    parts = [
        table.to_string(index=False),
        *(["* the speed diagnose used is not the manifest's: read from the signal (an empty rpm cell or "
           "--rpm-auto), or corrected on the shaft lines; --json gives each record's rpm_source"]
          if read.any() else []),
        *[f"refused: {reason}" for reason in refused["refused_because"]],
        "",
        "confusion matrix (rows: truth, columns: verdict):",
        ev.confusion.to_string(),
        "",
        "per class:",
        per_class.to_string(float_format=lambda v: f"{v:.2f}"),
        "",
        *(["per bearing:", per_bearing.to_string(float_format=lambda v: f"{v:.2f}"), ""]
          if len(per_bearing) > 1 else []),
        f"overall accuracy {ev.overall_accuracy:.1%}; uncertain {ev.uncertain_share:.1%}; "
        f"confident wrong calls {ev.confident_wrong}; "
        + (f"refused {ev.refused}; " if ev.refused else "")
        + (f"size MAE {ev.size_mae_mm:.3f} mm; "
           + (f"size order concordance {ev.size_order_concordance:.2f}{_size_caveat(ev)}"
              if math.isfinite(ev.size_order_concordance)
              else "size order concordance n/a (no two sizes of one type called right)")
           if math.isfinite(ev.size_mae_mm) else "no size scored (no fault called right of a known size)"),
    ]
    return "\n".join(parts)
