"""Reports of a transfer experiment: a Markdown table shaped like the paper's, a CSV, plots.

``make_report(DIR)`` reads the results store of an experiment directory and
writes ``report.md``, ``results.csv``, ``times.png`` (time-to-threshold bars
with standard-error bars: target time and total time per row) and
``curves.png`` (mean learning curves in the target task), and returns the
table as text.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from intertask.experiments.spec import validate
from intertask.experiments.stats import condition_table, finite_or_none
from intertask.experiments.store import ResultsStore, StoreError
from intertask.learners.registry import get_learner


def _fmt_p(p: float) -> str:
    if p != p:
        return "-"
    return f"{p:.1e}" if p < 1e-3 else f"{p:.3f}"


def _fmt_h(s) -> str:
    if s.n == 0 or s.mean != s.mean:
        return "-"
    return f"{s.mean:.2f} ± {s.sem:.2f}"


def load(out_dir):
    """(spec, rows) of an experiment directory; nothing is written to its store."""
    with ResultsStore(out_dir, readonly=True) as store:
        spec_json = store.spec_json()
        rows = store.rows()
        path = store.path
    if spec_json is None:
        raise StoreError(f"{path} has no experiment spec recorded (was the run stopped before its first trial?)")
    try:
        d = json.loads(spec_json)
        raw, quick = d["spec"], d["quick"]
    except (ValueError, KeyError, TypeError) as exc:
        raise StoreError(f"{path} is damaged: its recorded spec cannot be read ({exc})") from None
    try:
        return validate(raw, quick), rows
    except ValueError as exc:
        raise StoreError(f"the spec recorded in {path} is not valid: {exc}") from None


def make_report(out_dir, write: bool = True) -> str:
    spec, rows = load(out_dir)
    out = Path(out_dir)
    quick = " **[QUICK run: reduced trials; not the paper's protocol]**" if spec.quick else ""
    task, learner = spec.task_family, get_learner(spec.learner_family)
    unit, time_unit = task.metric.unit, task.time_unit
    lines = [
        f"# {spec.name}{quick}",
        "",
        f"{spec.paper}" if spec.paper else "",
        "",
        f"Source {task.description(spec.source, spec.task_options)}; target {task.description(spec.target, spec.task_options)}; "
        f"{learner.title} ({learner.name}); "
        f"{spec.window}-point moving average of the {task.metric.name}; at most {spec.max_target_hours:g} target {time_unit}; {spec.trials} trials per row (base seed {spec.base_seed}).",
        f"Times are {time_unit} (mean ± standard error); p: Welch's t-test against scratch.",
        "",
    ]
    tables = {}
    for thr in spec.thresholds:
        tab = condition_table(rows, spec.conditions, thr, spec.max_target_hours)
        tables[thr] = tab
        lines += [
            f"## Threshold {thr:g} {unit}",
            "",
            f"| source episodes | target time ({task.time_symbol}) | total time ({task.time_symbol}) | trials | unreached | p (target) | p (total) |",
            "| --- | --- | --- | --- | --- | --- | --- |",
        ]
        for e in tab:
            lines.append(
                f"| {e['label']} | {_fmt_h(e['target'])} | {_fmt_h(e['total'])} | {e['trials']} | {e['unreached']} | {_fmt_p(e['p_target'])} | {_fmt_p(e['p_total'])} |"
            )
        lines.append("")
        if any(e["unreached"] for e in tab):
            lines.append(f"Unreached trials count as {spec.max_target_hours:g} {time_unit}.")
            lines.append("")
    text = "\n".join(lines)
    if write:
        try:
            (out / "report.md").write_text(text + "\n")
            _write_csv(out / "results.csv", rows, spec)
            _plot_times(out / "times.png", tables, spec)
            _plot_curves(out / "curves.png", rows, spec)
        except OSError as exc:  # the results stay in the store: say which file could not be written
            raise ValueError(f"cannot write the report: {exc.filename or out}: {exc.strerror or exc}") from None
    return text


def _write_csv(path, rows, spec):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["condition", "trial", "seed", "source_episodes", "source_hours", "threshold_s", "reached", "target_hours", "total_hours", "target_episodes", "final_moving_average_s", "wall_s", "quick", "reused_from", "commit"])
        for r in rows:
            for thr in spec.thresholds:
                k = str(float(thr))
                w.writerow([r["condition"], r["trial"], r["seed"], r["source_episodes"], r["source_hours"], thr, int(r["reached"][k]), r["target_hours"][k], r["total_hours"][k], r["target_episodes"], r["final_moving_average_s"], r["wall_s"], int(spec.quick),
                            r.get("reused_from", {}).get("experiment", ""), (r.get("code") or {}).get("commit") or ""])


def _plot_times(path, tables, spec):
    from intertask.experiments.plots import bars_png

    thr = spec.thresholds[0]
    data = [(e["label"], {"target time": (e["target"].mean, e["target"].sem), "total time": (e["total"].mean, e["total"].sem)}) for e in tables[thr] if e["trials"]]
    if data:
        task = spec.task_family
        bars_png(data, path, title=f"{spec.name}: time to a {thr:g} {task.metric.unit} average (mean ± SE)", ylabel=task.time_unit, quick=spec.quick)


def _plot_curves(path, rows, spec):
    from intertask.experiments.plots import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.2))
    step = 0.25
    by = {}
    for r in rows:
        by.setdefault(r["condition"], []).append(r)
    for c in spec.conditions:
        rs = by.get(c.key, [])
        curves = [np.array(r["curve"]) for r in rs if r["curve"]]
        if not curves:
            continue
        n = max(len(x) for x in curves)
        grid = step * np.arange(1, n + 1)
        mat = np.full((len(curves), n), np.nan)
        for i, x in enumerate(curves):
            mat[i, : len(x)] = x[:, 1]
            mat[i, len(x):] = x[-1, 1]  # a trial stopped at the threshold: hold its last value
        ax.plot(grid, np.nanmean(mat, axis=0), lw=1.2, label=c.label)
    for thr in spec.thresholds:
        ax.axhline(thr, color="k", ls="--", lw=0.8)
    task = spec.task_family
    ax.set_xlabel(f"target-task training time ({task.time_unit})")
    ax.set_ylabel(f"{task.metric.name} ({task.metric.unit}), {spec.window}-point average")
    ax.set_title(f"{spec.name}: mean learning curves (trials stop at the threshold)" + ("  [QUICK]" if spec.quick else ""), fontsize=9)
    ax.grid(alpha=0.3)
    if ax.get_lines()[len(spec.thresholds):]:
        ax.legend(fontsize=7, title="source episodes", title_fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table_rows(out_dir) -> list[dict]:
    """The first threshold's table as plain dicts (for --json)."""
    spec, rows = load(out_dir)
    out = []
    for thr in spec.thresholds:
        for e in condition_table(rows, spec.conditions, thr, spec.max_target_hours):
            out.append({
                "threshold_s": finite_or_none(thr),
                "condition": e["condition"],
                "source_episodes": e["source_episodes"],
                "trials": e["trials"],
                "unreached": e["unreached"],
                # a row with no trials has no mean, and JSON has no NaN: null
                "target_hours_mean": finite_or_none(e["target"].mean),
                "target_hours_sem": finite_or_none(e["target"].sem),
                "total_hours_mean": finite_or_none(e["total"].mean),
                "total_hours_sem": finite_or_none(e["total"].sem),
                "p_target": finite_or_none(e["p_target"]),
                "p_total": finite_or_none(e["p_total"]),
                "quick": spec.quick,
            })
    return out
