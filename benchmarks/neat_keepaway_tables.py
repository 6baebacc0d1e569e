"""Seed 001 Table 2 / seed 002 Figures 2-3 from a run's results.csv, beside the papers' values, Student's and Welch's t.

The experiment report (``intertask report``) gives Welch's t-test; seeds 001
and 002 used Student's (equal variances).  This prints both, per row and
threshold, with seed 001 Table 2's values where the thresholds match::

    python benchmarks/neat_keepaway_tables.py runs/seed001-table2-neat-quick [--paper 001]
"""

from __future__ import annotations

import argparse
import csv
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="experiment directory with results.csv")
    ap.add_argument("--paper", choices=("001", "none"), default="001")
    args = ap.parse_args(argv)
    rows = list(csv.DictReader(open(Path(args.run) / "results.csv")))
    data = defaultdict(lambda: defaultdict(list))  # threshold -> condition -> [(target, total, reached)]
    order = []
    for r in rows:
        c = r["condition"]
        if c not in order:
            order.append(c)
        data[float(r["threshold_s"])][c].append((float(r["target_hours"]), float(r["total_hours"]), r["reached"] == "1"))
    order.sort(key=lambda c: (c != "scratch", int(re.search(r"\d+", c).group()) if re.search(r"\d+", c) else 0, c))
    paper_col = {"scratch": (0, 0), "transfer-5": (1, 3), "transfer-10": (2, 4)}
    for th in sorted(data):
        print(f"\n**Threshold {th:g} s**\n")
        print("| row | target h | total h | reached | p target (Student / Welch) | p total (Student / Welch) | paper target | paper total |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        base = data[th].get("scratch", [])
        for c in order:
            v = data[th][c]
            tg = [x[0] for x in v]
            to = [x[1] for x in v]
            se = lambda x: np.std(x, ddof=1) / np.sqrt(len(x)) if len(x) > 1 else 0.0  # noqa: E731
            if c == "scratch":
                ps = "-", "-"
            else:
                ps = (f"{_p(tg, [x[0] for x in base], True):.3f} / {_p(tg, [x[0] for x in base], False):.3f}",
                      f"{_p(to, [x[1] for x in base], True):.3f} / {_p(to, [x[1] for x in base], False):.3f}")
            pp = PAPER_001.get(th) if args.paper == "001" else None
            col = paper_col.get(c)
            pt = f"{pp[col[0]]:.1f}" if pp and col else "-"
            ptot = f"{pp[col[1]]:.1f}" if pp and col else "-"
            print(f"| {c} | {np.mean(tg):.2f} ± {se(tg):.2f} | {np.mean(to):.2f} ± {se(to):.2f} | {sum(x[2] for x in v)}/{len(v)} | {ps[0]} | {ps[1]} | {pt} | {ptot} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
