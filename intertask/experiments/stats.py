"""Metrics and statistics of a transfer experiment, as the papers define them.

For each condition (row) and threshold:

* target time: simulated hours of target training until the 1,000-episode
  moving average first reaches the threshold; a trial that never reaches it
  within the maximum counts as the maximum (and is counted as unreached);
* total time: source time + target time;
* Welch's t-test (unequal variances) of each transfer row against the
  scratch row, on target time and on total time.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats


def finite_or_none(x):
    """``x`` as a float, or None where it is NaN or infinite (JSON has neither: ``--json`` prints null)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class Summary:
    n: int
    mean: float
    std: float
    sem: float

    @classmethod
    def of(cls, x) -> "Summary":
        x = np.asarray(x, dtype=float)
        n = x.size
        if n == 0:
            return cls(0, math.nan, math.nan, math.nan)
        std = float(x.std(ddof=1)) if n > 1 else 0.0
        return cls(n, float(x.mean()), std, std / math.sqrt(n) if n > 1 else 0.0)


def welch_t(a, b) -> tuple[float, float]:
    """(t, two-sided p) of Welch's t-test; NaN where it is undefined (fewer than 2 each, or no variance)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.size < 2 or b.size < 2 or (a.std() == 0 and b.std() == 0):
        return math.nan, math.nan
    with warnings.catch_warnings():  # nearly identical samples: scipy warns, the answer stands
        warnings.simplefilter("ignore", RuntimeWarning)
        r = stats.ttest_ind(a, b, equal_var=False)
    return float(r.statistic), float(r.pvalue)


def condition_table(rows: list[dict], conditions, threshold: float, max_hours: float) -> list[dict]:
    """One entry per condition: target / total time summaries, unreached count, p-values vs scratch."""
    key = str(float(threshold))
    by = {}
    for r in rows:
        by.setdefault(r["condition"], []).append(r)
    scratch = by.get("scratch", [])
    s_target = [r["target_hours"][key] for r in scratch]
    s_total = [r["total_hours"][key] for r in scratch]
    out = []
    for c in conditions:
        rs = by.get(c.key, [])
        target = [r["target_hours"][key] for r in rs]
        total = [r["total_hours"][key] for r in rs]
        source = [r["source_hours"] for r in rs]
        unreached = sum(not r["reached"][key] for r in rs)
        entry = {
            "condition": c.key,
            "label": c.label,
            "source_episodes": c.source_episodes,
            "trials": len(rs),
            "unreached": unreached,
            "source": Summary.of(source),
            "target": Summary.of(target),
            "total": Summary.of(total),
            "p_target": math.nan,
            "p_total": math.nan,
        }
        if c.key != "scratch" and scratch and rs:
            entry["t_target"], entry["p_target"] = welch_t(target, s_target)
            entry["t_total"], entry["p_total"] = welch_t(total, s_total)
        out.append(entry)
    return out
