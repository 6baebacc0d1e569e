"""Time to threshold and learning curves, for any task's metric.

A trainer's log is two arrays of the same length: ``scores`` (the task's
metric at each scored point: an episode's hold time, a generation champion's
evaluation) and ``times`` (the training time at the end of that point, in
the task family's time unit).  The papers' rule is the same for all of them:
the time to a threshold is the time at the end of the first point whose
``window``-point average reaches the threshold -- rises to it when higher is
better, falls to it when lower is better.  Seed 000 averages 1,000 episodes;
a NEAT log of champions' evaluations uses ``window = 1``.
"""

from __future__ import annotations

import numpy as np

CURVE_POINTS_PER_UNIT = 4  # the curve stored with a trial: 4 points per time unit (every 0.25 h)


def moving_average(scores: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` scores at each point (shorter windows at the start)."""
    scores = np.asarray(scores, dtype=float)
    c = np.cumsum(np.concatenate([[0.0], scores]))
    n = np.arange(1, scores.size + 1)
    lo = np.maximum(0, n - window)
    return (c[n] - c[lo]) / (n - lo)


def time_to_threshold(scores, times, threshold: float, window: int, higher_is_better: bool = True) -> float | None:
    """Time at the end of the first full ``window`` whose average reaches ``threshold``; None if none does."""
    scores = np.asarray(scores, dtype=float)
    if scores.size < window:
        return None
    c = np.cumsum(np.concatenate([[0.0], scores]))
    ma = (c[window:] - c[:-window]) / window  # ma[k] is the mean of points k .. k + window - 1
    hit = np.nonzero(ma >= threshold if higher_is_better else ma <= threshold)[0]
    if hit.size == 0:
        return None
    return float(np.asarray(times)[hit[0] + window - 1])


def compact_curve(scores, times, window: int, step: float = 1.0 / CURVE_POINTS_PER_UNIT) -> list[list[float]]:
    """[time, moving average] sampled every ``step`` time units (what the report plots)."""
    times = np.asarray(times, dtype=float)
    if times.size == 0:
        return []
    ma = moving_average(scores, window)
    grid = np.arange(step, times[-1] + 1e-9, step)
    idx = np.searchsorted(times, grid, side="right") - 1
    idx = idx[idx >= 0]
    return [[round(float(times[i]), 4), round(float(ma[i]), 4)] for i in idx]
