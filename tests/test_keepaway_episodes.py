"""The Keepaway world plays the same episodes as before: pinned durations, endings and final positions.

``tests/data/keepaway_episodes.json`` holds five of ``benchmarks/fingerprint.py``'s
configurations as commit 43695b9 played them (3v2 and 4v3, both server sets,
noisy asynchronous and synchronous, full state, hand-coded and random keepers).
The speed work on the compiled cycle must change none of them; a deliberate
change of the model updates the file from a new fingerprint.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from intertask.envs.keepaway.env import Keepaway

RUNS = json.loads((Path(__file__).parent / "data" / "keepaway_episodes.json").read_text())["runs"]


def _name(run):
    return f"{run['keepers']}v{run['takers']}-server{run['server']}-{run['policy']}-{run['observation']}{'-synch' if run['synch_mode'] else ''}"


@pytest.mark.parametrize("run", RUNS, ids=[_name(r) for r in RUNS])
def test_episodes_are_the_pinned_ones(run):
    task = Keepaway(run["keepers"], run["takers"], field=run["field"], server=run["server"], policy=run["policy"], n_worlds=2, seed=3,
                    observation=run["observation"], synch_mode=run["synch_mode"], max_episode_s=60.0)
    durations, endings = task.run_episodes(run["episodes"])
    np.testing.assert_array_equal(durations, np.array(run["durations"]))
    np.testing.assert_array_equal(endings, np.array(run["endings"]))
    np.testing.assert_array_equal(task.state.pos, np.array(run["positions"]))  # bit for bit: JSON keeps a float's repr
