"""Tables and figures of seed 002's SJS experiment from a results store (Figure 5 and Figure 6 shapes).

    python benchmarks/sjs_neat_figures.py runs/seed002-sjs-neat [--out docs] [--prefix results_seed002_sjs]

Writes ``PREFIX_fig5.png`` (mean target generations to each threshold, one
curve per row, ± standard error), ``PREFIX_fig6.png`` (target and total
generations at the main threshold, the last one of the spec) and prints the
Markdown tables: per threshold, mean ± SE of target and total generations,
unreached runs, Student's t-test (the papers' test) and Welch's against
scratch.  Every output names the curve set and says QUICK for a quick run.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from intertask.experiments.report import load  # noqa: E402

NAMES = {  # condition key -> the paper's name for the row
    "scratch": "scratch",
    "transfer-5": "rho_H, 5 source gen.",
    "transfer-10": "rho_H, 10 source gen.",
    "transfer-5-half-links": "rho_H half-links, 5",
    "transfer-10-half-links": "rho_H half-links, 10",
    "transfer-5-rho_i": "rho_I, 5",
    "transfer-5-rho_i-half-links": "rho_I half-links, 5",
    "transfer-5-rho_l": "rho_L, 5",
}


def _p(a, b, equal_var):
    if len(a) < 2 or len(b) < 2 or (np.std(a) == 0 and np.std(b) == 0):
        return math.nan
    return float(stats.ttest_ind(a, b, equal_var=equal_var).pvalue)


def _fmt_p(p):
    return "-" if p != p else (f"{p:.1e}" if p < 1e-3 else f"{p:.3f}")


def tables(spec, rows):
    by = {}
    for r in rows:
        by.setdefault(r["condition"], []).append(r)
    out = {}
    for thr in spec.thresholds:
        k = str(float(thr))
        scratch = np.array([r["target_hours"][k] for r in by.get("scratch", [])])
        tab = []
        for c in spec.conditions:
            rs = by.get(c.key, [])
            if not rs:
                continue
            tgt = np.array([r["target_hours"][k] for r in rs])
            tot = np.array([r["total_hours"][k] for r in rs])
            tab.append({
                "key": c.key, "name": NAMES.get(c.key, c.label), "n": len(rs), "unreached": sum(not r["reached"][k] for r in rs),
                "target": (tgt.mean(), tgt.std(ddof=1) / math.sqrt(len(tgt)) if len(tgt) > 1 else 0.0),
                "total": (tot.mean(), tot.std(ddof=1) / math.sqrt(len(tot)) if len(tot) > 1 else 0.0),
                "p_student": _p(tgt, scratch, True) if c.key != "scratch" else math.nan,
                "p_welch": _p(tgt, scratch, False) if c.key != "scratch" else math.nan,
                "p_total": _p(tot, scratch, True) if c.key != "scratch" else math.nan,
                "target_values": tgt, "total_values": tot,
            })
        out[thr] = tab
    return out


def markdown(spec, tabs) -> str:
    quick = " (QUICK: reduced runs, not the paper's protocol)" if spec.quick else ""
    lines = []
    for thr, tab in tabs.items():
        lines += [f"### Threshold {thr:g} (utility, curves {spec.task_options['utilities']}){quick}", "",
                  "| row | target generations | total generations | runs | unreached | p target (Student) | p target (Welch) | p total (Student) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for e in tab:
            lines.append(f"| {e['name']} | {e['target'][0]:.2f} ± {e['target'][1]:.2f} | {e['total'][0]:.2f} ± {e['total'][1]:.2f} | {e['n']} | {e['unreached']} | "
                         f"{_fmt_p(e['p_student'])} | {_fmt_p(e['p_welch'])} | {_fmt_p(e['p_total'])} |")
        lines.append("")
    return "\n".join(lines)


def figures(spec, tabs, out: Path, prefix: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tag = "  [QUICK]" if spec.quick else ""
    curves = spec.task_options["utilities"]
    thr = list(tabs)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for key in [e["key"] for e in tabs[thr[0]]]:
        m = [next(e for e in tabs[t] if e["key"] == key) for t in thr]
        ax.errorbar(thr, [e["target"][0] for e in m], yerr=[e["target"][1] for e in m], marker="o", ms=3, capsize=2, lw=1.2, label=m[0]["name"])
    ax.set_xlabel("threshold: champion's 100-episode mean utility")
    ax.set_ylabel("target generations (mean ± SE)")
    ax.set_title(f"SJS 2 -> 4 job types: generations to each threshold (cf. seed 002 Fig. 5)\ncurves {curves} (provisional, not the paper's){tag}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"{prefix}_fig5.png", dpi=110)
    plt.close(fig)

    main = thr[-1]
    tab = tabs[main]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    x = np.arange(len(tab))
    ax.bar(x - 0.2, [e["target"][0] for e in tab], 0.4, yerr=[e["target"][1] for e in tab], capsize=2, label="target generations")
    ax.bar(x + 0.2, [e["total"][0] for e in tab], 0.4, yerr=[e["total"][1] for e in tab], capsize=2, label="total (source + target)")
    ax.set_xticks(x, [e["name"] for e in tab], rotation=25, ha="right", fontsize=7)
    ax.set_ylabel("generations (mean ± SE)")
    ax.set_title(f"SJS: generations to a utility of {main:g} (cf. seed 002 Fig. 6)\ncurves {curves} (provisional, not the paper's){tag}", fontsize=9)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"{prefix}_fig6.png", dpi=110)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("--out", default="docs")
    p.add_argument("--prefix", default="results_seed002_sjs")
    a = p.parse_args(argv)
    spec, rows = load(a.run_dir)
    tabs = tables(spec, rows)
    Path(a.out).mkdir(parents=True, exist_ok=True)
    figures(spec, tabs, Path(a.out), a.prefix + ("_quick" if spec.quick else ""))
    print(markdown(spec, tabs))


if __name__ == "__main__":
    main()
