"""Shared by the diagnostics: play the same 3v2 worlds as ``benchmarks/fidelity.py``, under a variant.

A diagnostic asks what a change the model does not make would do to the
benchmark numbers.  The changes are real switches of the package, never
edits of its source: a see schedule written into a task's state after it is
built (``see_phase.py``, ``launch_timing.py``) or
:meth:`~intertask.envs.keepaway.env.Keepaway.set_diagnostic`
(``keeper_back_dash.py``, ``decisions_per_cycle.py``).  :func:`play` plays
worlds ``first_world..`` of a seed one task per world, as
:func:`~intertask.envs.keepaway.evaluate.evaluate` does, so that a variant's
row and the model's differ only by the variant.
"""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

import numpy as np

from intertask.envs.keepaway.env import Keepaway
from intertask.envs.keepaway.evaluate import EPISODES_PER_WORLD, _episodes_per_world
from intertask.envs.keepaway.referee import ENDED_LIMIT, ENDED_OUT

POLICIES = ("hold", "random", "hand")


def reference_19() -> dict:
    """The real rcssserver 19 figures (mean, out, std, median, ... per policy), as ``benchmarks/fidelity.py`` compares them."""
    spec = importlib.util.spec_from_file_location("fidelity", Path(__file__).resolve().parents[1] / "fidelity.py")
    fidelity = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fidelity)
    return fidelity.REFERENCE_19


def episode_jobs(episodes: int, workers: int) -> list[tuple[int, list[int]]]:
    """(first world, episodes per world) chunks: the same worlds for every variant."""
    counts = _episodes_per_world(episodes, max(1, -(-episodes // EPISODES_PER_WORLD)))
    chunk = max(1, len(counts) // max(1, 4 * workers))
    return [(w0, counts[w0 : w0 + chunk]) for w0 in range(0, len(counts), chunk)]


def play(schedule: str, policy: str, server: int, seed: int, first_world: int, counts: list[int], diagnostic: dict | None = None):
    """Episode durations (cycles) and endings of worlds first_world.. under one see schedule and diagnostic.

    ``schedule``: ``async`` (asynchronous noisy run), ``model`` (synchronous,
    the model's launch phases), or see phases 1..4 forced on every player
    (one digit) or per player (five digits, keepers first).  ``diagnostic``:
    keyword arguments of :meth:`Keepaway.set_diagnostic`.
    """
    durations, endings = [], []
    for i, n in enumerate(counts):
        if n == 0:
            continue
        task = Keepaway(3, 2, 20.0, server, 4, policy, n_worlds=1, seed=seed, first_world=first_world + i, observation="noisy", synch_mode=schedule != "async")
        if schedule not in ("model", "async"):
            # drawn once, at the task's reset; kept for the whole run
            task.state.see_phase[0, :] = [int(c) for c in schedule] if len(schedule) > 1 else int(schedule)
        if diagnostic:
            task.set_diagnostic(**diagnostic)
        d, e = task.run_episodes(n)
        durations.append(d[0])
        endings.append(e[0])
    return np.concatenate(durations), np.concatenate(endings)


def summarise(durations: np.ndarray, endings: np.ndarray) -> dict:
    finished = endings != ENDED_LIMIT
    d = durations[finished] / 10.0
    return {"episodes": int(len(durations)), "finished": int(finished.sum()), "mean_hold_finished_s": float(d.mean()), "sem_s": float(d.std(ddof=1) / np.sqrt(len(d))), "std_s": float(d.std(ddof=1)), "median_s": float(np.median(d)), "ended_out_of_finished": float((endings[finished] == ENDED_OUT).mean())}


def play_jobs(schedule: str, policy: str, server: int, seed: int, jobs, workers: int, diagnostic: dict | None = None) -> dict:
    """:func:`summarise` of one schedule, policy and diagnostic over ``jobs``, on ``workers`` processes."""
    if workers == 1:
        parts = [play(schedule, policy, server, seed, w0, c, diagnostic) for w0, c in jobs]
    else:
        from joblib import Parallel, delayed

        parts = Parallel(n_jobs=workers)(delayed(play)(schedule, policy, server, seed, w0, c, diagnostic) for w0, c in jobs)
    return summarise(np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))


def compare_rows(benchmark: str, title: str, rows: list[tuple[str, str, dict | None]], *, episodes: int, workers: int, seed: int, server: int = 19) -> int:
    """Print one line per (label, schedule, diagnostic) row -- the three policies' finished-episode
    mean and out-share -- beside the real server's, then one JSON line; returns 0."""
    jobs = episode_jobs(episodes, workers)
    print(f"DIAGNOSTIC (not the model): {title}; 3v2 20x20, server {server}, noisy observation, {episodes} episodes per row", flush=True)
    out = []
    t0 = time.perf_counter()
    for label, schedule, diagnostic in rows:
        line = f"{label:<30}"
        for policy in POLICIES:
            s = play_jobs(schedule, policy, server, seed, jobs, workers, diagnostic)
            out.append({"row": label, "schedule": schedule, "diagnostic": diagnostic or {}, "policy": policy, "server": server, **s})
            line += f" | {policy} {s['mean_hold_finished_s']:5.2f} s {100 * s['ended_out_of_finished']:4.1f}%"
        print(line, flush=True)
    if server == 19:
        ref = reference_19()
        print(f"{'rcssserver 19 (synch_mode=1)':<30}" + "".join(f" | {p} {ref[p]['mean']:5.2f} s {100 * ref[p]['out']:4.1f}%" for p in POLICIES))
    print(json.dumps({"benchmark": benchmark, "diagnostic": True, "episodes": episodes, "seed": seed, "wall_s": round(time.perf_counter() - t0, 1), "rows": out}))
    return 0
