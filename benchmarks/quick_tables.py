"""Wall time of every shipped experiment's --quick run: what "a paper's table on a laptop in minutes" costs.

    python benchmarks/quick_tables.py [--workers 2] [--only seed001,seed004] [--json]

Each spec in ``experiments/`` that has a ``[quick]`` table is run with
``--quick`` into a fresh temporary directory, as a user would run it (a
separate ``intertask`` process, so imports and the numba cache load count),
one after another.  Reported per spec: the wall seconds and the exit code.
Run the suite once before (or run this twice): the first run of anything
compiles the simulator, which this does not try to separate out.

QUICK runs are smoke tests of each pipeline with smaller settings (each
spec's ``[quick]`` comment says which); their numbers are not the papers'
protocol.  The full tables' costs are in docs/speed.md.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from intertask._argtypes import int_at_least

ROOT = Path(__file__).resolve().parents[1]

# (label, intertask arguments before --out); the curricula take --out themselves, the harness specs too
RUNS = [
    ("seed000_table2_cmac", ["run", "experiments/seed000_table2_cmac.toml", "--quick"]),
    ("seed000_table3_rbf", ["run", "experiments/seed000_table3_rbf.toml", "--quick"]),
    ("seed000_table3_nn", ["run", "experiments/seed000_table3_nn.toml", "--quick"]),
    ("seed000_controls_cmac", ["run", "experiments/seed000_controls_cmac.toml", "--quick"]),
    ("seed001_table2_neat", ["run", "experiments/seed001_table2_neat.toml", "--quick"]),
    ("seed002_keepaway_neat", ["run", "experiments/seed002_keepaway_neat.toml", "--quick"]),
    ("seed002_sjs_neat", ["run", "experiments/seed002_sjs_neat.toml", "--quick"]),
    ("seed003_rotate_nfq", ["run", "experiments/seed003_rotate_nfq.toml", "--quick"]),
    ("seed003_skills_rotate", ["run", "experiments/seed003_skills_rotate.toml", "--quick"]),
    ("seed003_skills_dribble", ["run", "experiments/seed003_skills_dribble.toml", "--quick"]),
    ("seed003_skills_receive", ["run", "experiments/seed003_skills_receive.toml", "--quick"]),
    ("seed004_table3", ["hfo", "curriculum", "experiments/seed004_table3.toml", "--quick"]),
    ("seed004_table4", ["hfo", "curriculum", "experiments/seed004_table4.toml", "--quick"]),
    ("seed004_table4_unshaped", ["hfo", "curriculum", "experiments/seed004_table4_unshaped.toml", "--quick"]),
]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int_at_least("--workers", 0), default=2, help="--workers of each run (default 2; 0: all cores)")
    ap.add_argument("--only", default=None, help="comma-separated labels or label prefixes (default: every spec)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    runs = RUNS
    if args.only:
        wanted = [w.strip() for w in args.only.split(",") if w.strip()]
        runs = [r for r in RUNS if any(r[0].startswith(w) for w in wanted)]
        if not runs:
            raise SystemExit(f"--only {args.only!r} names none of: {', '.join(r[0] for r in RUNS)}")
    rows = []
    for label, cmd in runs:
        with tempfile.TemporaryDirectory(prefix=f"quick-{label}-") as out:
            argv_ = [sys.executable, "-m", "intertask.cli", *cmd, "--out", out, "--workers", str(args.workers)]
            t0 = time.perf_counter()
            proc = subprocess.run(argv_, cwd=ROOT, capture_output=True, text=True)
            wall = time.perf_counter() - t0
        rows.append({"spec": label, "wall_s": round(wall, 1), "rc": proc.returncode})
        if not args.json:
            print(f"{label:26s} {wall:8.1f} s  rc {proc.returncode}", flush=True)
        if proc.returncode != 0:
            print(proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "(no error output)", file=sys.stderr)
    total = round(sum(r["wall_s"] for r in rows), 1)
    if args.json:
        print(json.dumps({"workers": args.workers, "runs": rows, "total_s": total}))
    else:
        print(f"{'all (QUICK)':26s} {total:8.1f} s")
    return 0 if all(r["rc"] == 0 for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
