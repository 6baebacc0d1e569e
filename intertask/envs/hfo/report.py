"""Seed 004's tables and Figure 2 from a curriculum run: ``intertask hfo report RUN_DIR [--png FILE]``.

A run directory holds one folder per agent with its ``progress.json``
(:func:`intertask.envs.hfo.curriculum.run_curriculum`).  The report gives,
per agent, the cumulative iterations (agent actions and network updates) at
which each phase first reached its threshold (and a phase still training, as
of its last checkpoint), beside the paper's Table 3
(empty goal: the full-observation column at the end of Phase 5, the partial
column at the end of Phase 6) or Table 4 (defended goal, the last phase);
the figure plots every greedy evaluation's goal rate against cumulative
iterations, with the phase changes marked (seed 004's Figure 2) and the
paper's iteration counts drawn as stars at a goal rate of 1 (Table 3) or at
their goal rates (Table 4).
"""

from __future__ import annotations

import json
from pathlib import Path

# seed 004 Table 3 (iterations x 10^3 to a 1.00 goal rate) and Table 4 (iterations x 10^3, goal rate)
PAPER_TABLE3 = {"Agent1": (710, 980), "Agent2": (820, 890), "Agent3": (2290, 2620), "Agent4": (2300, 2580)}
PAPER_TABLE4 = {"Agent5": (2950, 0.97), "Agent6": (2730, 1.00), "Agent7": (5210, 0.96), "Agent8": (4370, 0.92)}


def load_run(run_dir) -> dict[str, dict]:
    """Every agent's progress record under ``run_dir`` (a one-line error when there is none)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise FileNotFoundError(f"run directory {run_dir} does not exist")
    runs = {}
    for p in sorted(run_dir.glob("*/progress.json")):
        try:
            runs[p.parent.name] = json.loads(p.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"{p} is not a progress file ({exc})") from None
    if not runs:
        raise ValueError(f"{run_dir} holds no agent's progress.json (run `intertask hfo curriculum SPEC --out {run_dir}` first)")
    return runs


def phase_rows(progress: dict) -> list[dict]:
    """Per phase: where it first reached its threshold, in cumulative agent actions and updates (None if it did not)."""
    rows, steps0, updates0 = [], 0, 0
    for ph in progress["phases"]:
        hit = next((e for e in ph["evaluations"] if e["goal_rate"] >= ph["threshold"]), None)
        rows.append({
            "phase": ph["phase"], "observation": ph.get("observation", "full"), "goalie": ph["goalie"], "threshold": ph["threshold"],
            "reached": hit is not None, "best_goal_rate": max((e["goal_rate"] for e in ph["evaluations"]), default=None),
            "cumulative_steps": None if hit is None else steps0 + hit["steps"],
            "cumulative_updates": None if hit is None else updates0 + hit["updates"],
            "phase_steps": ph["steps"], "wall_s": ph["wall_s"], "capacity": ph.get("capacity"), "reward": ph.get("reward", "sparse"),
            "reused_from": ph.get("reused_from"),
        })
        steps0 += ph["steps"]
        updates0 += ph["updates"]
    return rows


def phase_in_progress(progress: dict) -> dict | None:
    """The phase being trained, as of its last checkpoint (``progress["current"]``), or None."""
    cur = progress.get("current")
    if not cur:
        return None
    steps0 = sum(ph["steps"] for ph in progress["phases"])
    updates0 = sum(ph["updates"] for ph in progress["phases"])
    tr = cur["trainer"]
    evals = [{**e, "cumulative_steps": steps0 + e["steps"], "cumulative_updates": updates0 + e["updates"]} for e in tr["rows"]]
    return {"phase": cur["phase"], "phase_steps": tr["steps"], "phase_updates": tr["updates"], "wall_s": cur["wall_s"],
            "best_goal_rate": max((e["goal_rate"] for e in evals), default=None),
            "last_goal_rate": evals[-1]["goal_rate"] if evals else None, "evaluations": evals}


def _rate(v):
    return "-" if v is None else f"{v:.2f}"


def _k(v):
    return "-" if v is None else f"{v / 1000:,.0f}"


def report_text(runs: dict[str, dict]) -> str:
    lines = []
    label = next(iter(runs.values())).get("label", "")
    lines.append(f"seed 004 curriculum: {label}")
    for name, prog in runs.items():
        rows = phase_rows(prog)
        lines.append(f"\n{name} ({prog['advance']}, seed {prog['seed']}): iterations x 10^3 at each phase's threshold (agent actions / updates)")
        for r in rows:
            got = f"{_k(r['cumulative_steps'])} / {_k(r['cumulative_updates'])}" if r["reached"] else f"not reached (best {r['best_goal_rate']})"
            goalie = r["goalie"] + ("" if r["capacity"] is None else f" at {r['capacity']:g}")
            reused = "" if r["reused_from"] is None else f" (reused from {r['reused_from']})"
            lines.append(f"  phase {r['phase']} ({r['observation']}, goalie {goalie}, {r['reward']} reward, to {r['threshold']:.2f}): {got};"
                         f" {r['phase_steps']:,} steps in {r['wall_s']:.0f} s{reused}")
        cur = phase_in_progress(prog)
        if cur is not None:
            lines.append(f"  phase {cur['phase']} in progress (its last checkpoint): {cur['phase_steps']:,} steps, {cur['phase_updates']:,} updates"
                         f" in {cur['wall_s']:.0f} s; greedy goal rate best {_rate(cur['best_goal_rate'])}, last {_rate(cur['last_goal_rate'])}")
        if name in PAPER_TABLE3:
            full, partial = PAPER_TABLE3[name]
            lines.append(f"  the paper's Table 3: full observation {full:,}, partial {partial:,}")
        if name in PAPER_TABLE4:
            it, rate = PAPER_TABLE4[name]
            lines.append(f"  the paper's Table 4: {it:,} (goal rate {rate:.2f})")
    return "\n".join(lines)


def report_json(runs: dict[str, dict]) -> dict:
    return {name: {"advance": prog["advance"], "seed": prog["seed"], "phases": phase_rows(prog), "in_progress": phase_in_progress(prog),
                   "paper_table3": PAPER_TABLE3.get(name), "paper_table4": PAPER_TABLE4.get(name)} for name, prog in runs.items()}


def write_figure(runs: dict[str, dict], path, unit: str = "steps") -> Path:
    """Goal rate against cumulative iterations, phase changes marked, the paper's counts as stars (Figure 2)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    key = "cumulative_steps" if unit == "steps" else "cumulative_updates"
    fig, axes = plt.subplots(len(runs), 1, figsize=(8, 2.6 * len(runs)), squeeze=False, sharex=True)
    for ax, (name, prog) in zip(axes[:, 0], runs.items()):
        x0 = 0
        for ph in prog["phases"]:
            xs = [e[key] / 1000 for e in ph["evaluations"]]
            ax.plot(xs, [e["goal_rate"] for e in ph["evaluations"]], color="C0", lw=1.2)
            ax.axvline(x0 / 1000, color="grey", ls=":", lw=0.8)
            ax.text(x0 / 1000, 1.02, f"P{ph['phase']}", fontsize=7, color="grey")
            x0 += ph["steps"] if unit == "steps" else ph["updates"]
        cur = phase_in_progress(prog)
        if cur is not None:  # drawn as far as its last checkpoint
            ax.plot([e[key] / 1000 for e in cur["evaluations"]], [e["goal_rate"] for e in cur["evaluations"]], color="C0", lw=1.2, alpha=0.6)
            ax.axvline(x0 / 1000, color="grey", ls=":", lw=0.8)
            ax.text(x0 / 1000, 1.02, f"P{cur['phase']} (in progress)", fontsize=7, color="grey")
        if name in PAPER_TABLE3:
            full, partial = PAPER_TABLE3[name]
            ax.plot([full, partial], [1.0, 1.0], "*", color="C3", ms=9, label="seed 004 Table 3 (full, partial)")
        if name in PAPER_TABLE4:
            it, rate = PAPER_TABLE4[name]
            ax.plot([it], [rate], "*", color="C3", ms=9, label="seed 004 Table 4")
        ax.set_ylim(-0.05, 1.1)
        ax.set_ylabel("greedy goal rate")
        ax.set_title(f"{name} ({prog['advance']})", fontsize=9)
        if name in PAPER_TABLE3 or name in PAPER_TABLE4:
            ax.legend(fontsize=7, loc="lower right")
    axes[-1, 0].set_xlabel(f"iterations x 10^3 ({'agent actions' if unit == 'steps' else 'network updates'})")
    fig.suptitle(next(iter(runs.values())).get("label", ""), fontsize=9)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
