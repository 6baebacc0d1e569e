"""Seed 001 Table 2 / seed 002 Figures 2-3 from a run's results, beside the papers' values, Student's and Welch's t.

The experiment report (``intertask report``) gives Welch's t-test; seeds 001
and 002 used Student's (equal variances).  This prints both, per row and
threshold, with seed 001 Table 2's values where the thresholds match::

    python benchmarks/neat_keepaway_tables.py RUN_DIR [--paper {001,002,none}] [--summary] [--png FIG.png]

``--paper 002`` is seed 002's layout (Taylor, Whiteson & Stone, AAMAS 2007):
``--summary`` gives Figure 2 as a table (target hours at 7.0-8.5 s, every
row) and Figure 3 (target and total at 8.5 s), then the paper's claims
counted (at how many thresholds each transfer row beats scratch at 95 %,
rho_L against rho_I); ``--png`` draws Figure 2 and Figure 3 side by side.
Seed 002 prints its figures without values; the dashed lines are seed 001
Table 2's scratch, rho5 and rho10 (the same authors, protocol and rows).

It reads the run's ``results.sqlite`` (so it works on a run still in
progress) or, failing that, its ``results.csv``.  ``--summary`` prints seed
001 Table 2 in one table (hours, mean ± SE, Student's p against scratch, the
paper's five values per threshold); ``--png`` draws target and total hours
against the threshold, ours with their standard errors and seed 001's as
open markers on dashed lines.
"""

from __future__ import annotations

import argparse
import csv
import math
import re
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy import stats

# seed 001 Table 2: threshold -> (scratch, rho5, rho10, total rho5, total rho10), hours
PAPER_001 = {
    7.0: (87.3, 30.2, 50.1, 96.3, 199.3),
    7.5: (152.1, 40.2, 80.9, 106.4, 230.2),
    8.0: (286.7, 64.8, 116.7, 130.9, 250.9),
    8.5: (416.6, 124.3, 168.4, 183.0, 302.6),
    9.0: (474.4, 229.0, 229.5, 281.2, 363.8),
}


def _p(a, b, equal_var):
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 2 or len(b) < 2 or (np.std(a) == 0 and np.std(b) == 0):
        return float("nan")
    return float(stats.ttest_ind(a, b, equal_var=equal_var).pvalue)


LABEL = {"scratch": "scratch", "transfer-5": "rho5", "transfer-10": "rho10", "transfer-5-rho_i": "rho_I", "transfer-5-rho_l": "rho_L"}
COLORS = {"scratch": "black", "transfer-5": "tab:blue", "transfer-10": "tab:orange", "transfer-5-rho_i": "tab:green", "transfer-5-rho_l": "tab:red"}
PAPER_COL = {"scratch": (0, 0), "transfer-5": (1, 3), "transfer-10": (2, 4)}  # (target, total) in PAPER_001


def load(run) -> tuple[dict, list]:
    """threshold -> condition -> [(target h, total h, reached)], and the conditions in table order."""
    run = Path(run)
    data = defaultdict(lambda: defaultdict(list))
    if (run / "results.sqlite").exists():
        from intertask.experiments.store import ResultsStore

        with ResultsStore(run, readonly=True) as store:
            rows = store.rows()
        for r in rows:
            for k, tg in r["target_hours"].items():
                data[float(k)][r["condition"]].append((float(tg), float(r["total_hours"][k]), bool(r["reached"][k])))
    elif (run / "results.csv").exists():
        with open(run / "results.csv", newline="") as f:
            for r in csv.DictReader(f):
                data[float(r["threshold_s"])][r["condition"]].append((float(r["target_hours"]), float(r["total_hours"]), r["reached"] == "1"))
    else:
        raise SystemExit(f"{run}: neither results.sqlite nor results.csv is there")
    conds = {c for per in data.values() for c in per}

    def key(c):
        m = re.search(r"\d+", c)
        return (c != "scratch", int(m.group()) if m else 0, c)

    return data, sorted(conds, key=key)


def _se(x) -> float:
    return float(np.std(x, ddof=1) / np.sqrt(len(x))) if len(x) > 1 else float("nan")


def per_threshold(data, order, paper: bool, paper_name: str = "paper") -> None:
    for th in sorted(data):
        print(f"\n**Threshold {th:g} s**\n")
        print(f"| row | target h | total h | reached | p target (Student / Welch) | p total (Student / Welch) | {paper_name} target | {paper_name} total |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        base = data[th].get("scratch", [])
        for c in order:
            v = data[th][c]
            tg = [x[0] for x in v]
            to = [x[1] for x in v]
            if c == "scratch":
                ps = "-", "-"
            else:
                ps = (f"{_p(tg, [x[0] for x in base], True):.3f} / {_p(tg, [x[0] for x in base], False):.3f}",
                      f"{_p(to, [x[1] for x in base], True):.3f} / {_p(to, [x[1] for x in base], False):.3f}")
            pp = PAPER_001.get(th) if paper else None
            col = PAPER_COL.get(c)
            pt = f"{pp[col[0]]:.1f}" if pp and col else "-"
            ptot = f"{pp[col[1]]:.1f}" if pp and col else "-"
            print(f"| {c} | {np.mean(tg):.2f} ± {_se(tg):.2f} | {np.mean(to):.2f} ± {_se(to):.2f} | {sum(x[2] for x in v)}/{len(v)} | {ps[0]} | {ps[1]} | {pt} | {ptot} |")


def summary(data, order) -> None:
    """Seed 001 Table 2's shape: one line per threshold, target times of every row, then the transfer rows' totals."""
    cols = [(c, 0) for c in order] + [(c, 1) for c in order if c != "scratch"]
    n = {c: len(next(iter(data.values()))[c]) for c in order}
    names = [f"{LABEL.get(c, c)} {'target' if i == 0 and c != 'scratch' else 'total' if i else ''} ({n[c]})".replace("  ", " ") for c, i in cols]
    print("| threshold | " + " | ".join(names) + " | seed 001: scratch, rho5, rho10, total rho5, total rho10 |")
    print("| --- " * (len(cols) + 2) + "|")
    for th in sorted(data):
        base = [x[0] for x in data[th]["scratch"]]
        cells = []
        for c, i in cols:
            x = [v[i] for v in data[th][c]]
            cell = f"{np.mean(x):.1f} ± {_se(x):.1f}"
            if c != "scratch":
                cell += f" (p {_p(x, [v[i] for v in data[th]['scratch']] if i else base, True):.2f})"
            unreached = sum(not v[2] for v in data[th][c])
            if unreached and i == 0:
                cell += f", {unreached} unreached"
            cells.append(cell)
        pp = PAPER_001.get(th)
        label = f"{th:.1f}" if round(th, 1) == th else f"{th:g}"  # 7.0 as the paper writes it, 7.25 in full
        print(f"| {label} s | " + " | ".join(cells) + " | " + (", ".join(f"{v:g}" for v in pp) if pp else "-") + " |")
    if "transfer-5" in order and "transfer-10" in order:  # seed 001's third claim: rho5 beats rho10
        print("\nrho5 against rho10, Student's p (target; total): " + "; ".join(
            f"{th:g} s {_p(*[[v[0] for v in data[th][c]] for c in ('transfer-5', 'transfer-10')], True):.2f}, "
            f"{_p(*[[v[1] for v in data[th][c]] for c in ('transfer-5', 'transfer-10')], True):.2f}" for th in sorted(data)))


def plot(data, order, path, paper: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ths = sorted(data)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    colors = COLORS
    for ax, i, title in ((axes[0], 0, "4v3 (target) hours"), (axes[1], 1, "3v2 + 4v3 (total) hours")):
        for c in order:
            m = [np.mean([v[i] for v in data[t][c]]) for t in ths]
            e = [_se([v[i] for v in data[t][c]]) for t in ths]
            color = colors.get(c)
            n = len(data[ths[0]][c])
            ax.errorbar(ths, m, yerr=[0 if math.isnan(x) else x for x in e], marker="o", capsize=3, color=color, label=f"{LABEL.get(c, c)} (ours, {n} trials)")
            col = PAPER_COL.get(c)
            if paper and col:
                pts = [(t, PAPER_001[t][col[i]]) for t in ths if t in PAPER_001]
                if pts:
                    ax.plot(*zip(*pts), linestyle="--", marker="o", markerfacecolor="none", color=color, label=f"{LABEL.get(c, c)} (seed 001 Table 2)")
        ax.set_title(title)
        ax.set_xlabel("threshold: average hold time (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("simulated hours (mean ± SE; unreached = the cap)")
    axes[0].legend(fontsize=8)  # scratch's total is its target time: the same line in both panels
    fig.suptitle("Seed 001 Table 2: NEAT keepers, 3v2 -> 4v3 population transfer (rho)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _vals(data, th, c, i):
    return [v[i] for v in data[th][c]]


def summary_002(data, order) -> None:
    """Seed 002 Figure 2 (target hours per threshold) and Figure 3 (target and total at 8.5 s), then its claims."""
    ths = sorted(data)
    n = {c: len(data[ths[0]][c]) for c in order}
    print("Figure 2: 4v3 (target) hours, mean ± SE, Student's p against scratch\n")
    print("| row | " + " | ".join(f"{th:.1f} s" for th in ths) + " |")
    print("| --- " * (len(ths) + 1) + "|")
    for c in order:
        cells = []
        for th in ths:
            x = _vals(data, th, c, 0)
            cell = f"{np.mean(x):.1f} ± {_se(x):.1f}"
            if c != "scratch":
                cell += f" (p {_p(x, _vals(data, th, 'scratch', 0), True):.2f})"
            unreached = sum(not v[2] for v in data[th][c])
            if unreached:
                cell += f", {unreached} unreached"
            cells.append(cell)
        print(f"| {LABEL.get(c, c)} ({n[c]}) | " + " | ".join(cells) + " |")
    last = 8.5 if 8.5 in data else ths[-1]  # Figure 3's threshold
    print(f"\nFigure 3: hours to {last:.1f} s, mean ± SE, Student's p against scratch\n")
    print("| row | target | total |")
    print("| --- | --- | --- |")
    for c in order:
        cells = []
        for i in (0, 1):
            x = _vals(data, last, c, i)
            cell = f"{np.mean(x):.1f} ± {_se(x):.1f}"
            if c != "scratch":
                cell += f" (p {_p(x, _vals(data, last, 'scratch', i), True):.2f})"
            cells.append(cell)
        print(f"| {LABEL.get(c, c)} | " + " | ".join(cells) + " |")
    print(f"\nThresholds (of {len(ths)}) where a row is faster than scratch at 95 % (lower mean, Student's two-sided p < 0.05):\n")
    print("| row | target time | total time |")
    print("| --- | --- | --- |")
    for c in order:
        if c == "scratch":
            continue
        wins = []
        for i in (0, 1):
            hit = [th for th in ths if np.mean(_vals(data, th, c, i)) < np.mean(_vals(data, th, "scratch", i))
                   and _p(_vals(data, th, c, i), _vals(data, th, "scratch", i), True) < 0.05]
            wins.append(f"{len(hit)} ({', '.join(f'{t:g}' for t in hit) or 'none'})")
        print(f"| {LABEL.get(c, c)} | {wins[0]} | {wins[1]} |")
    if "transfer-5-rho_l" in order and "transfer-5-rho_i" in order:
        print("\nrho_L against rho_I, means and Student's p (target; total): " + "; ".join(
            f"{th:g} s {np.mean(_vals(data, th, 'transfer-5-rho_l', 0)):.0f} vs {np.mean(_vals(data, th, 'transfer-5-rho_i', 0)):.0f} h "
            f"p {_p(_vals(data, th, 'transfer-5-rho_l', 0), _vals(data, th, 'transfer-5-rho_i', 0), True):.2f}, "
            f"total p {_p(_vals(data, th, 'transfer-5-rho_l', 1), _vals(data, th, 'transfer-5-rho_i', 1), True):.2f}" for th in ths))


def plot_002(data, order, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ths = sorted(data)
    last = 8.5 if 8.5 in data else ths[-1]  # Figure 3's threshold
    fig, (ax2, ax3) = plt.subplots(1, 2, figsize=(11, 4.4), gridspec_kw={"width_ratios": [3, 2]})
    for c in order:
        m = [np.mean(_vals(data, t, c, 0)) for t in ths]
        e = [_se(_vals(data, t, c, 0)) for t in ths]
        n = len(data[ths[0]][c])
        ax2.errorbar(ths, m, yerr=[0 if math.isnan(x) else x for x in e], marker="o", capsize=3, color=COLORS.get(c), label=f"{LABEL.get(c, c)} (ours, {n} trials)")
        col = PAPER_COL.get(c)
        pts = [(t, PAPER_001[t][col[0]]) for t in ths if col and t in PAPER_001]
        if pts:
            ax2.plot(*zip(*pts), linestyle="--", marker="o", markerfacecolor="none", color=COLORS.get(c), label=f"{LABEL.get(c, c)} (seed 001 Table 2)")
    ax2.set_title("Figure 2: 4v3 (target) hours to each threshold")
    ax2.set_xlabel("threshold: average hold time (s)")
    ax2.set_ylabel("simulated hours (mean ± SE; unreached = the cap)")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    x = np.arange(len(order))
    for i, (name, off, hatch) in enumerate((("target", -0.2, None), ("total", 0.2, "//"))):
        m = [np.mean(_vals(data, last, c, i)) for c in order]
        e = [_se(_vals(data, last, c, i)) for c in order]
        ax3.bar(x + off, m, 0.4, yerr=[0 if math.isnan(v) else v for v in e], capsize=3, color=[COLORS.get(c) for c in order],
                alpha=0.85 if i == 0 else 0.45, hatch=hatch, label=name)
    ax3.set_xticks(x, [LABEL.get(c, c) for c in order])
    ax3.set_title(f"Figure 3: hours to {last:g} s (solid target, hatched total)")
    ax3.grid(alpha=0.3, axis="y")
    fig.suptitle("Seed 002: NEAT keepers, 3v2 -> 4v3 with rho_H (rho5, rho10), rho_I and rho_L")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="experiment directory with results.sqlite or results.csv")
    ap.add_argument("--paper", choices=("001", "002", "none"), default="001",
                    help="001: seed 001 Table 2's layout and values (default); 002: seed 002's Figures 2 and 3")
    ap.add_argument("--summary", action="store_true", help="seed 001 Table 2 in one table (with --paper 002: Figures 2 and 3 and the claims)")
    ap.add_argument("--png", default=None, help="draw target and total hours against the threshold into this file")
    args = ap.parse_args(argv)
    data, order = load(args.run)
    if args.paper == "002":  # Figure 2's legend order: scratch, rho_H after 5 and 10, then rho_I and rho_L
        order = sorted(order, key=lambda c: list(LABEL).index(c) if c in LABEL else len(LABEL))
    if args.summary:
        (summary_002 if args.paper == "002" else summary)(data, order)
    else:
        # seed 002 prints no values: its shared rows are shown beside seed 001 Table 2's, named as such
        per_threshold(data, order, args.paper != "none", "seed 001" if args.paper == "002" else "paper")
    if args.png:
        if args.paper == "002":
            plot_002(data, order, args.png)
        else:
            plot(data, order, args.png, args.paper == "001")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
