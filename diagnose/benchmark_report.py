"""The benchmark report folder: CSV tables, PNG figures, ``summary.json`` and ``report.md``.

:func:`run_benchmark` is ``ballpass benchmark --data train/ --out report/``: it opens a
generated dataset, measures it with :func:`ballpass.diagnose.benchmark.compute_benchmark` and
writes the folder with :func:`write_report` (every file atomically). ``report.md`` holds the
top-feature tables, the confusion matrices, accuracy against SNR, links to the figures
(:mod:`ballpass.diagnose.report_plots`) and a reading generated from the numbers.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..datasets import load_dataset
from ..errors import InputError
from ..fault_types import FAULT_OF_FAMILY
from ..fileio import atomic_path
from ..jsontext import json_text
from . import report_plots
from .benchmark import (
    CONDITION_VARIABLES,
    DISTRIBUTION_PANELS,
    KEY_FEATURES,
    LOG_VARIABLES,
    TOP_FEATURES,
    Benchmark,
    compute_benchmark,
    gain_free,
)
from .fault_bands import FAULT_FAMILIES


def weakest_class_sentence(confusion: pd.DataFrame, weakest: str) -> str:
    """What the ``weakest`` class (a row of the ``confusion`` counts, truth by prediction) is most
    often taken for, or that no class is taken for another."""
    off = confusion.loc[weakest].drop(weakest)
    if off.max() <= 0:
        return "No class is taken for another."
    return (f"The weakest class, {weakest}, is most often taken for {off.idxmax()} ({int(off.max())} of "
            f"{int(confusion.loc[weakest].sum())} records).")


def _percent(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{100 * value:.0f} %"


def _number(value) -> str:
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return str(value)
    if isinstance(value, float | np.floating):
        if not math.isfinite(value):
            return "inf" if value > 0 else "n/a"
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def markdown_table(table: pd.DataFrame, index: bool = True) -> str:
    """A DataFrame as a GitHub Markdown table (numbers to three significant digits)."""
    frame = table.reset_index() if index else table
    header = "| " + " | ".join(str(c) for c in frame.columns) + " |"
    rule = "|" + "|".join("---" for _ in frame.columns) + "|"
    body = ["| " + " | ".join(_number(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([header, rule, *body])


def _value(x: float) -> str:
    """A condition value for prose: whole numbers from 100 up, else three significant digits."""
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


def _direction(auc: float, name: str) -> str:
    return f"higher for {name}" if auc >= 0.5 else f"lower for {name}"


def _trend_sentence(bench: Benchmark, variable: str) -> str | None:
    rows = bench.accuracy[bench.accuracy["variable"] == variable].sort_values("x")
    if len(rows) < 2:
        return None
    worst, best = rows.loc[rows["model_accuracy"].idxmin()], rows.loc[rows["model_accuracy"].idxmax()]
    spread = best["model_accuracy"] - worst["model_accuracy"]
    slope = np.corrcoef(rows["x"].rank(), rows["model_accuracy"].rank())[0, 1] if spread > 0 else 0.0
    shape = ("rises with" if slope > 0.6 else "falls with" if slope < -0.6 else "varies with") \
        if spread >= 0.05 else "hardly changes with"
    recall = [c for c in rows.columns if c.startswith("recall_")]
    lowest = rows.iloc[0][recall].astype(float)
    weakest = lowest.idxmin().removeprefix("recall_") if lowest.notna().any() else None
    text = (f"- **{variable}**: held-out accuracy {shape} it: lowest {_percent(worst['model_accuracy'])} "
            f"at {_value(worst['low'])} to {_value(worst['high'])}, "
            f"highest {_percent(best['model_accuracy'])} at {_value(best['low'])} to {_value(best['high'])}.")
    if weakest is not None:
        text += (f" In the lowest bin ({_value(rows.iloc[0]['low'])} to {_value(rows.iloc[0]['high'])}) the "
                 f"weakest class is {weakest} (recall {_percent(lowest.min())}).")
    rules = rows["rule_accuracy"]
    text += (f" The rules get {_percent(rules.iloc[0])} in the lowest bin and {_percent(rules.iloc[-1])} in "
             f"the highest (range {_percent(rules.min())} to {_percent(rules.max())})")
    rule_recall = rows[[f"rule_recall_{c}" for c in bench.classes]].astype(float)
    change = rule_recall.iloc[-1] - rule_recall.iloc[0]
    if change.notna().any():
        moved = change.abs().idxmax()
        text += (f"; their {moved.removeprefix('rule_recall_')} recall goes from "
                 f"{_percent(rows.iloc[0][moved])} to {_percent(rows.iloc[-1][moved])}")
    return text + "."


def _reading(bench: Benchmark) -> list[str]:
    """Sentences generated from the numbers."""
    sep = gain_free(bench.separability)
    lines = ["## Reading", ""]
    for c in bench.classes:
        best = sep[f"auc_{c}"].sub(0.5).abs().idxmax()
        auc = sep.loc[best, f"auc_{c}"]
        lines.append(f"- **{c} vs rest** is best told by `{best}` (AUC {auc:.2f}, {_direction(auc, c)}).")
    top_mi = sep.sort_values("mutual_info_nats", ascending=False).head(TOP_FEATURES).index
    comparative = [n for n in top_mi if "dominance" in n or "prominence" in n]
    lines.append(f"- {len(comparative)} of the {len(top_mi)} features with the highest mutual information "
                 f"are fault-line prominences or dominances; the top one is `{top_mi[0]}`.")
    recall = bench.per_class["model_recall"]
    weakest = recall.idxmin()
    lines.append(f"- Grouped {bench.n_splits}-fold cross-validation of the reference model: accuracy "
                 f"{_percent(bench.model_accuracy)}; recall " +
                 ", ".join(f"{c} {_percent(v)}" for c, v in recall.items()) +
                 f". {weakest_class_sentence(bench.confusion_model, weakest)}")
    gap = bench.model_accuracy - bench.rule_accuracy
    uncertain = float(np.mean(bench.predictions["rules"] == "uncertain"))
    rule_recall = ", ".join(f"{c} {_percent(v)}" for c, v in bench.per_class["rule_recall"].items())
    lines.append(f"- The fixed-threshold rules get {_percent(bench.rule_accuracy)} of the same records right "
                 f"(uncertain counted wrong; {_percent(uncertain)} uncertain), {100 * abs(gap):.0f} points "
                 f"{'below' if gap >= 0 else 'above'} the model; rule recall {rule_recall}.")
    lines += [s for s in (_trend_sentence(bench, v) for v in CONDITION_VARIABLES) if s]
    for c, ev in bench.evidence.items():
        family = max(FAULT_FAMILIES, key=lambda f: ev.clean_prominence_db[f])
        lines.append(f"- The typical {c} record's strongest family is {family} ({FAULT_OF_FAMILY[family]}): "
                     f"clean harmonics {ev.clean_prominence_db[family]:.1f} dB over the background; over "
                     f"all harmonics it leads the next family by {ev.dominance_db[family]:.1f} dB.")
    return lines


FIGURES = {
    "distributions": "distributions.png",
    "confusion": "confusion.png",
    "accuracy": "accuracy_by_condition.png",
    "envelope": "envelope_spectra.png",
    **{f"trend_{v}": f"trend_{v}.png" for v in CONDITION_VARIABLES},
}
"""Figure files of the report folder."""

TABLES = ("separability.csv", "class_statistics.csv", "trends.csv", "accuracy_by_condition.csv",
          "predictions.csv", "confusion_model.csv", "confusion_rules.csv", "per_class.csv")
"""CSV files of the report folder."""


def report_markdown(bench: Benchmark, data: str = "") -> str:
    """The text of ``report.md``."""
    summary = bench.summary()
    sep = gain_free(bench.separability)
    shown = ["fisher_ratio", "mutual_info_nats", *(f"auc_{c}" for c in bench.classes)]
    counts = ", ".join(f"{c} {n}" for c, n in summary["class_counts"].items())
    conditions = (f"{summary['n_conditions']} simulated conditions (grid points)"
                  if summary["n_conditions"] < summary["n_records"]
                  else "every record is its own simulated condition (random sampling)")
    lines = [
        "# Feature benchmark against simulated truth", "",
        f"Dataset `{data}` (seed {bench.dataset_seed}, {bench.fs_hz:g} Hz, {bench.duration_s:g} s records): "
        f"{summary['n_dataset']} records; {summary['n_records']} analysed ({counts}), "
        f"{summary['n_skipped']} left out (fault lines beyond what the sampling rate shows). "
        f"{conditions.capitalize()}; cross-validation folds are grouped by condition.",
        "", *_reading(bench), "",
        "## Top features", "",
        "Gain-independent features only (the reference classifier's inputs; the diagnosis model reads "
        "those of them that are not absolute impulsiveness levels). AUC: one class against the rest "
        "(above 0.5: higher for that class). Fisher: between- over within-class sum of squares. "
        "MI: mutual information with the class (nats). All features: `separability.csv`; "
        "per-class statistics: `class_statistics.csv`.", "",
    ]
    for title, column in (("By one-vs-rest AUC (furthest from 0.5)", "best_separation"),
                          ("By mutual information", "mutual_info_nats"), ("By Fisher ratio", "fisher_ratio")):
        top = sep.sort_values(column, ascending=False).head(TOP_FEATURES)
        columns = shown if column != "best_separation" else ["best_class", "best_auc", *shown]
        lines += [f"### {title}", "", markdown_table(top[columns]), ""]
    lines += [f"![distributions]({FIGURES['distributions']})", "",
              "## Reference classifier and rules", "",
              f"Reference model `{bench.model_name}` on {len(sep)} gain-independent features, "
              f"{bench.n_splits} folds grouped by condition (GroupKFold); rules: "
              "`ballpass.diagnose.rules.rule_diagnosis` with its default thresholds.", "",
              markdown_table(bench.per_class), "",
              "Held-out confusion (rows truth, columns predicted):", "",
              markdown_table(bench.confusion_model), "", "Rules:", "",
              markdown_table(bench.confusion_rules), "",
              f"![confusion matrices]({FIGURES['confusion']})", "",
              "## Against the simulated conditions", "",
              "Bins of about equal counts; `accuracy_by_condition.csv`, `trends.csv`. `family_gap`: "
              "relative distance between the nearest two of the BPFO, BPFI and 2xBSF fundamentals "
              f"(below the {bench.options.slip_tolerance:g} slip tolerance their search bands overlap). "
              "Held out by SNR (dB):", "",
              markdown_table(bench.accuracy[bench.accuracy["variable"] == "snr_db"]
                             [["low", "high", "n", "model_accuracy", "rule_accuracy",
                               *(f"recall_{c}" for c in bench.classes),
                              *(f"rule_recall_{c}" for c in bench.classes)]], index=False), "",
              f"![accuracy against conditions]({FIGURES['accuracy']})", ""]
    lines += [f"![{v}]({FIGURES[f'trend_{v}']})" for v in CONDITION_VARIABLES
              if (bench.trends["variable"] == v).any()]
    lines += ["", "## Envelope spectra of typical records", "",
              "Per class, the record nearest the class median of the three clean dominances; shaded: "
              f"the +-{100 * bench.options.slip_tolerance:.0f} % search band around each kinematic harmonic.",
              "", f"![envelope spectra]({FIGURES['envelope']})", ""]
    return "\n".join(lines)


def _write_csv(table: pd.DataFrame, path: Path, index: bool = False) -> None:
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=index, float_format="%.6g")


def _write_text(text: str, path: Path) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_report(bench: Benchmark, out: str | Path, data: str = "") -> list[Path]:
    """Write the report folder's CSV, PNG, JSON and Markdown files (atomically); their paths.

    ``out`` is created if needed; files of the same names in it are replaced.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tables = {
        "separability.csv": (bench.separability, True),
        "class_statistics.csv": (bench.class_statistics, False),
        "trends.csv": (bench.trends, False),
        "accuracy_by_condition.csv": (bench.accuracy, False),
        "predictions.csv": (bench.predictions, False),
        "confusion_model.csv": (bench.confusion_model, True),
        "confusion_rules.csv": (bench.confusion_rules, True),
        "per_class.csv": (bench.per_class, True),
    }
    written = []
    for name in TABLES:
        table, index = tables[name]
        _write_csv(table, out / name, index)
        written.append(out / name)
    sep = gain_free(bench.separability)
    top = list(sep.sort_values("mutual_info_nats", ascending=False).head(DISTRIBUTION_PANELS).index)
    figures = {
        "distributions": report_plots.plot_class_distributions(bench.features, bench.truth, top,
                                                               bench.classes),
        "confusion": report_plots.plot_confusions({
            f"reference model, held out ({_percent(bench.model_accuracy)})": bench.confusion_model,
            f"rules ({_percent(bench.rule_accuracy)})": bench.confusion_rules}),
        "accuracy": report_plots.plot_accuracy_by_condition(
            bench.accuracy, [v for v in CONDITION_VARIABLES if (bench.accuracy["variable"] == v).any()],
            LOG_VARIABLES),
        "envelope": report_plots.plot_envelope_spectra(bench.evidence, bench.options.harmonics,
                                                       bench.options.slip_tolerance),
    }
    for v in CONDITION_VARIABLES:
        rows = bench.trends[bench.trends["variable"] == v]
        if not rows.empty:
            figures[f"trend_{v}"] = report_plots.plot_trends(rows, v, KEY_FEATURES, bench.classes,
                                                            log_x=v in LOG_VARIABLES)
    for key, fig in figures.items():
        report_plots.save_figure(fig, out / FIGURES[key])
        written.append(out / FIGURES[key])
    _write_text(json_text(bench.summary(), indent=2) + "\n",
                out / "summary.json")
    _write_text(report_markdown(bench, data), out / "report.md")
    return [*written, out / "summary.json", out / "report.md"]


def check_report_folder(out: str | Path, force: bool) -> Path:
    """``out`` as a Path; InputError if it is a file, or a non-empty folder without ``force``."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} is a file; give a folder for the report")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise InputError(f"{out} is not empty; choose another folder or add --force to write into it")
    return out


def run_benchmark(data: str | Path, out: str | Path, *, jobs: int = 1, force: bool = False,
                  progress: bool = False, n_splits: int = 5, n_bins: int = 6, seed: int = 0,
                  **options) -> Benchmark:
    """Benchmark the features on the dataset in ``data`` and write the report folder ``out``.

    Parameters
    ----------
    data : path
        Folder written by ``ballpass generate``.
    out : path
        Report folder; must be new or empty unless ``force``.
    jobs : int
        Processes for the feature extraction.
    force : bool
        Write into a non-empty ``out`` (files of the same names are replaced).
    progress : bool
        Progress bar on stderr.
    n_splits, n_bins, seed, **options
        As :func:`compute_benchmark`.

    Returns
    -------
    Benchmark

    Raises
    ------
    InputError
        ``data`` is not a complete dataset, ``out`` is not usable, or the dataset cannot be
        benchmarked (one class, too few conditions, a rate too low for every record).
    """
    signals, labels = load_dataset(data)
    out = check_report_folder(out, force)
    bench = compute_benchmark(signals, labels, n_jobs=jobs, n_splits=n_splits, n_bins=n_bins, seed=seed,
                              progress=progress, **options)
    write_report(bench, out, data=str(data))
    return bench
