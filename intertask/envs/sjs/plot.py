"""The figure of a utility curve set: u_j(t) for every job type over t in [0, 200].

``intertask sjs plot-utilities --out docs/sjs_utilities.png`` (or
``plot_utilities(None, path)``) draws the default set.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from intertask.envs.sjs.utilities import HORIZON, load_curves


def plot_utilities(utilities=None, out="sjs_utilities.png") -> Path:
    """Plot the curve set ``utilities`` (name, file or set; None = the default) to ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = load_curves(utilities)
    t = np.arange(HORIZON + 1)
    table = curves.table(curves.job_types)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    # seed 002 pairs the types 1 ~ 3 and 2 ~ 4: one colour per pair, bold for the source task's types
    for j in range(curves.job_types):
        ax.plot(t, table[j], "-" if j % 2 == 0 else "--", color=f"C{j % 2}", lw=2.4 if j < 2 else 1.2, label=f"job type {j + 1}")
    for edge in (50, 100, 150):
        ax.axvline(edge, color="0.85", lw=0.8, zorder=0)
    ax.set_xlim(0, HORIZON)
    ax.set_xlabel("completion time t (timesteps from creation to completion)")
    ax.set_ylabel("utility u(t)")
    title = f"SJS utility curves: {curves.name}"
    if curves.provisional:
        title += " (PROVISIONAL, not seed 002's Figure 4)"
    ax.set_title(title, fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out
