"""Wall time of seed 002's whole SJS experiment (every row, every run), and its throughput.

    python benchmarks/sjs_neat_speed.py [--quick] [--workers 2] [--out DIR]

Runs ``experiments/seed002_sjs_neat.toml`` into a fresh results directory
(a temporary one unless ``--out``) and reports the wall time, the
generations run (source + target), generations per second and SJS
decisions per second (a decision is one timestep of one episode; a
generation plays 50 x 5 fitness episodes and 95 champion episodes of 200
decisions).  Not a timed test: the 2-core machine is shared, so read the
numbers as upper bounds of the cost.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from intertask.experiments.runner import run_experiment  # noqa: E402
from intertask.experiments.spec import load_spec  # noqa: E402
from intertask.experiments.store import ResultsStore  # noqa: E402

SPEC = Path(__file__).resolve().parents[1] / "experiments" / "seed002_sjs_neat.toml"
EPISODES_PER_GENERATION = 50 * 5 + 95
DECISIONS_PER_EPISODE = 200


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="the spec's [quick] version (labelled QUICK)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default=None, help="results directory (default: a temporary one)")
    a = p.parse_args(argv)
    spec = load_spec(SPEC, quick=a.quick)
    out = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="sjs-neat-speed-"))
    t0 = time.perf_counter()
    run_experiment(spec, out, workers=a.workers, progress=False)
    wall = time.perf_counter() - t0
    with ResultsStore(out, readonly=True) as store:
        rows = store.rows()
    generations = sum(r["source_hours"] + r["target_sim_hours"] for r in rows)
    result = {
        "experiment": spec.name, "quick": spec.quick, "runs": len(rows), "workers": a.workers, "wall_s": round(wall, 1),
        "generations": int(generations), "generations_per_s": round(generations / wall, 2),
        "decisions_per_s": round(generations * EPISODES_PER_GENERATION * DECISIONS_PER_EPISODE / wall),
        "results": str(out),
    }
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
