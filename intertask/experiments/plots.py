"""Plots as the papers draw them (matplotlib, written to PNG files)."""

from __future__ import annotations

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def learning_curve_png(logs, path, title="", window=1000, labels=None, threshold_s=None, quick=False):
    """Hold time (moving average over ``window`` episodes) against simulated hours.

    ``logs`` are :class:`~intertask.envs.keepaway.training.EpisodeLog` objects
    (one curve each) -- the papers' learning-curve axes.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, log in enumerate(logs):
        if len(log) == 0:
            continue
        label = labels[i] if labels else None
        ax.plot(log.hours, log.moving_average_s(window), lw=1.2, label=label)
    if threshold_s is not None:
        ax.axhline(threshold_s, color="k", ls="--", lw=0.8, label=f"threshold {threshold_s:g} s")
    ax.set_xlabel("training time (simulated hours)")
    ax.set_ylabel(f"episode duration (s), {window}-episode moving average")
    ax.set_title(title + ("  [QUICK run]" if quick else ""), fontsize=9)
    ax.grid(alpha=0.3)
    if labels or threshold_s is not None:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def bars_png(rows, path, title="", ylabel="hours", quick=False):
    """Grouped bars with error bars: rows = [(label, {series: (mean, err)})]."""
    plt = _pyplot()
    series = list(rows[0][1].keys()) if rows else []
    x = np.arange(len(rows))
    width = 0.8 / max(1, len(series))
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * len(rows)), 4.2))
    for k, name in enumerate(series):
        means = [r[1][name][0] for r in rows]
        errs = [r[1][name][1] for r in rows]
        ax.bar(x + (k - (len(series) - 1) / 2) * width, means, width, yerr=errs, capsize=3, label=name)
    ax.set_xticks(x)
    ax.set_xticklabels([r[0] for r in rows], fontsize=8)
    ax.set_ylabel(ylabel)
    ax.set_title(title + ("  [QUICK run]" if quick else ""), fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
