"""Where a Keepaway cycle goes: a sampling profile of the compiled code, by part of the cycle.

Runs one world with the hand-coded keepers under Linux ``perf`` and sorts the
samples into the parts of a cycle by the compiled function they fell in:

* physics -- the server's commands, movement, collisions, stamina (``sim.rcss``);
* perception -- each player's world model: prediction, see, hearing (``players.perception``);
* interception predictions -- who is fastest to the ball and the planned
  interception run (``players.interception``, ``skills.intercept``, the
  movement models of ``players.predict``);
* holder's decision -- the keeper with the ball: state variables, policy,
  hold and pass kicks;
* GetOpen -- the least congested grid point and the run to it;
* takers -- the takers' other skills (marking, holding, facing the ball);
* maths library -- sin, cos, atan2 and friends, called from all of the above;
* cycle -- the rest: the cycle's own control flow and bookkeeping, and
  whatever the compiler put into it (with the per-cycle steps compiled into
  ``advance`` since the Keepaway speed work, their own code lands here).

numba's cached object code carries no symbols, so the world is compiled
afresh in a temporary cache and the script writes perf's symbol map
(``/tmp/perf-PID.map``) from the compiled library before it samples.  Needs
``perf`` (Linux) and the permission to profile one's own processes.

    python benchmarks/cycle_profile.py [--keepers 3 --takers 2 --field 20] [--observation noisy] [--seconds 10]

The same script profiles another checkout: ``PYTHONPATH=DIR python benchmarks/cycle_profile.py``.
"""

import argparse
import collections
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

PARTS = (  # first match wins, searched in the function's dotted name
    ("physics", r"^intertask\.sim\.rcss\."),
    ("perception", r"\.perception\.|\.beliefs\."),
    ("interception predictions", r"\.interception\.|\.skills\.intercept|\.predict\."),
    ("holder's decision", r"keeper_with_ball|\.variables\.|\.policies\.|hold_ball|kick_to|kick_ball_close|freeze_ball|accelerate_ball|collide_with|_line_circle"),
    ("GetOpen", r"get_open|least_congested|nr_in_cone|move_to_pos|keeper_without_ball"),
    ("takers", r"taker_command|\.mark|turn_body_to|closest_in_range|sort_closest"),
    ("referee", r"\.referee\."),
)
LIBM = r"^(__)?(ieee754_)?(sin|cos|sincos|atan2?|exp|log|acos|asin|pow|sqrt|fmod)(_fma|f)?"


def part_of(name):
    if re.match(LIBM, name) or re.match(r"^__(sincos|atan2|ieee754)", name):
        return "maths library"
    if name.startswith("_ZN"):
        dotted = readable(name)
        for part, pattern in PARTS:
            if re.search(pattern, dotted):
                return part
        return "cycle"
    return "outside the compiled world (Python, numba runtime)"


def readable(name):
    """``_ZN9intertask7players6skills9interceptB4v...E...`` -> ``intertask.players.skills.intercept``."""
    if not name.startswith("_ZN"):
        return name
    parts, i = [], 3
    while i < len(name) and name[i].isdigit():
        j = i
        while name[j].isdigit():
            j += 1
        n = int(name[i:j])
        parts.append(name[j:j + n])
        i = j + n
    return ".".join(parts) or name


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--keepers", type=int, default=3)
    ap.add_argument("--takers", type=int, default=2)
    ap.add_argument("--field", type=float, default=20.0)
    ap.add_argument("--server", type=int, default=9)
    ap.add_argument("--observation", default="noisy")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--frequency", type=int, default=2000, help="perf samples per second")
    ap.add_argument("--top", type=int, default=15, help="functions listed by their own share")
    args = ap.parse_args()
    if shutil.which("perf") is None:
        raise SystemExit("cycle_profile: perf is not installed (Linux perf is needed to sample compiled code)")
    cache = tempfile.mkdtemp(prefix="intertask-profile-")
    os.environ["NUMBA_CACHE_DIR"] = cache  # compiled afresh, so the library's symbols are at hand
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    import intertask
    from intertask.envs.keepaway import cycle
    from intertask.envs.keepaway.env import Keepaway

    print(f"compiling {os.path.dirname(intertask.__file__)} afresh (a few minutes) ...", file=sys.stderr, flush=True)
    task = Keepaway(args.keepers, args.takers, field=args.field, server=args.server, policy="hand", n_worlds=1, seed=1, observation=args.observation)
    cycle.run_cycles(task.params, task.config, task.state, 5)
    symbols = []
    for cres in cycle.run_cycles.overloads.values():
        lib = cres.library
        for fn in lib._final_module.functions:
            if fn.is_declaration:
                continue
            address = lib.get_pointer_to_function(fn.name)
            if address:
                symbols.append((address, fn.name))
    symbols.sort()
    map_path = f"/tmp/perf-{os.getpid()}.map"
    with open(map_path, "w") as fh:
        for i, (address, name) in enumerate(symbols):
            size = (symbols[i + 1][0] - address) if i + 1 < len(symbols) else 1 << 16
            fh.write(f"{address:x} {size:x} {name}\n")
    data = os.path.join(cache, "perf.data")
    perf = subprocess.Popen(["perf", "record", "-F", str(args.frequency), "-p", str(os.getpid()), "-o", data], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    cycles = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < args.seconds:
        cycle.run_cycles(task.params, task.config, task.state, 5000)
        cycles += 5000
    wall = time.perf_counter() - t0
    perf.send_signal(signal.SIGINT)
    perf.wait()
    script = subprocess.run(["perf", "script", "-i", data, "-F", "ip,sym"], capture_output=True, text=True).stdout
    os.remove(map_path)
    shutil.rmtree(cache, ignore_errors=True)
    by_part = collections.Counter()
    by_function = collections.Counter()
    n = 0
    for line in script.splitlines():
        fields = line.split()
        name = fields[1] if len(fields) > 1 else "[unknown]"
        n += 1
        by_part[part_of(name)] += 1
        by_function[readable(name)] += 1
    if n == 0:
        raise SystemExit("cycle_profile: perf recorded no samples (is profiling allowed? see /proc/sys/kernel/perf_event_paranoid)")
    label = f"{args.keepers}v{args.takers} {args.field:g}x{args.field:g} server {args.server} {args.observation}"
    print(f"{label}: {cycles / wall:,.0f} cycles/s under perf, {n:,} samples")
    us_per_cycle = 1e6 * wall / cycles
    print(f"  share   us/cycle  part (the whole cycle: {us_per_cycle:.1f} us under perf)")
    for part, c in by_part.most_common():
        print(f"  {100 * c / n:5.1f} %  {us_per_cycle * c / n:6.2f}    {part}")
    print("  functions by their own share:")
    for fn, c in by_function.most_common(args.top):
        print(f"  {100 * c / n:5.1f} %  {fn}")
    print(json.dumps({"benchmark": "cycle_profile", "world": label, "package": os.path.dirname(intertask.__file__), "samples": n, "us_per_cycle": round(us_per_cycle, 2),
                      "parts": {k: round(v / n, 4) for k, v in by_part.most_common()}, "functions": {k: round(v / n, 4) for k, v in by_function.most_common(args.top)}}))


if __name__ == "__main__":
    main()
