"""Utility curves of Server Job Scheduling: u_j(t), the value of finishing a job of type j at completion time t.

Seed 002 (§6, Figure 4) runs SJS with four utility functions that the text
does not give: the figure is an image the extraction lost, and the task's
source (Whiteson & Stone, JMLR 2006) is not at hand.  So the curves are data,
not code: a named **curve set** of one piecewise-linear curve per job type,
defined on completion times t in [0, 200] (the longest an episode can make a
job wait).  Every output that depends on the curves names the set.

The default set, ``provisional-v1``, is ours and **provisional**: it follows
what seed 002 says and implies (every curve non-positive and non-increasing:
a job never gains by waiting; type 3 shaped like type 1 and type 4 like type
2, as the hand-coded mapping 1 -> {1, 3}, 2 -> {2, 4} of §6.1 implies) and
makes the order of service matter (types 1 and 3 lose utility ever faster
with age; types 2 and 4 have a knee: cheap to delay while young, expensive
after).  Its numbers are not the paper's, so seed
002's threshold of -8,150 means nothing under it.

A curve set file (TOML or JSON) names the set and gives each job type's
curve as breakpoints ``[t, u]``, with t rising from 0 to 200; between
breakpoints the curve is linear.  Two breakpoints at the same t make a step
(the curve takes the second value from that t on)::

    name = "my-curves"
    description = "what they model"
    [curves]
    1 = [[0, 0], [200, -100]]
    2 = [[0, 0], [50, -10], [200, -250]]
    3 = [[0, 0], [200, -160]]
    4 = [[0, 0], [100, -10], [100, -40], [200, -190]]

A set may define more types than a task uses (a 2-type task uses curves 1
and 2).  A bad file is refused with a one-line ``ValueError``.
"""

from __future__ import annotations

import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HORIZON = 200  # the curves' domain is [0, HORIZON]: no job can take longer (200 jobs, one per timestep)


@dataclass(frozen=True)
class UtilityCurves:
    """A named curve set: ``points[j]`` are the breakpoints ``(t, u)`` of job type ``j + 1``."""

    name: str
    points: tuple[tuple[tuple[float, float], ...], ...]
    description: str = ""
    provisional: bool = False

    @property
    def job_types(self) -> int:
        """How many job types the set defines curves for."""
        return len(self.points)

    def __call__(self, job_type: int, t: float) -> float:
        """u_j(t) for job type ``job_type`` (1-based) at completion time ``t``."""
        if not 1 <= job_type <= self.job_types:
            raise ValueError(f"curve set {self.name!r} has job types 1..{self.job_types}, got {job_type}")
        return _piecewise(self.points[job_type - 1], float(t))

    def table(self, job_types: int) -> np.ndarray:
        """u_j(t) at the integer completion times t = 0..HORIZON, shape ``(job_types, HORIZON + 1)``.

        Completion times are whole timesteps, so the compiled kernels look the
        curves up in this table instead of interpolating.
        """
        if job_types > self.job_types:
            raise ValueError(f"curve set {self.name!r} has no curve for job type {self.job_types + 1} (it defines types 1..{self.job_types})")
        out = np.empty((job_types, HORIZON + 1))
        for j in range(job_types):
            out[j] = [_piecewise(self.points[j], float(t)) for t in range(HORIZON + 1)]
        return out

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "provisional": self.provisional,
            "curves": {str(j + 1): [list(p) for p in pts] for j, pts in enumerate(self.points)},
        }


def _piecewise(points, t: float) -> float:
    """The piecewise-linear curve through ``points`` at ``t`` (a repeated t is a step: its later value holds)."""
    value = points[0][1]
    for (t0, u0), (t1, u1) in itertools.pairwise(points):
        if t < t0:
            break
        if t1 == t0:  # a step at t0
            value = u1
        elif t <= t1:
            value = u0 + (u1 - u0) * (t - t0) / (t1 - t0)
        else:
            value = u1
    return value


def make_curves(name: str, curves: dict, description: str = "", provisional: bool = False, where: str = "") -> UtilityCurves:
    """A validated curve set from ``{job type: [[t, u], ...]}`` (keys 1..J, as ints or strings).

    ``where`` (a file name) prefixes the error messages.
    """
    at = f"{where}: " if where else ""
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"{at}a curve set needs a non-empty 'name' (every result names its curves)")
    if not isinstance(curves, dict) or not curves:
        raise ValueError(f"{at}curve set {name!r} needs a 'curves' table, one entry per job type (1 = [[0, 0], [200, -100]])")
    by_type = {}
    for key, pts in curves.items():
        try:
            j = int(key)
        except (TypeError, ValueError):
            raise ValueError(f"{at}curve set {name!r}: job types are numbered 1, 2, ...; got {key!r}") from None
        if j < 1 or str(key).strip() != str(j):
            raise ValueError(f"{at}curve set {name!r}: job types are numbered 1, 2, ...; got {key!r}")
        by_type[j] = _check_points(pts, f"{at}curve set {name!r}, job type {j}")
    for j in range(1, max(by_type) + 1):
        if j not in by_type:
            raise ValueError(f"{at}curve set {name!r} is missing job type {j} (it defines {', '.join(map(str, sorted(by_type)))})")
    points = tuple(by_type[j] for j in range(1, len(by_type) + 1))
    return UtilityCurves(name=name.strip(), points=points, description=str(description), provisional=bool(provisional))


def _check_points(pts, what: str) -> tuple[tuple[float, float], ...]:
    if not isinstance(pts, (list, tuple)) or len(pts) < 2:
        raise ValueError(f"{what}: give at least two breakpoints [t, u], from t = 0 to t = {HORIZON}")
    out = []
    for p in pts:
        if not isinstance(p, (list, tuple)) or len(p) != 2 or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in p):
            raise ValueError(f"{what}: a breakpoint is a pair of numbers [t, u], got {p!r}")
        t, u = float(p[0]), float(p[1])
        if not (math.isfinite(t) and math.isfinite(u)):
            raise ValueError(f"{what}: breakpoints must be finite, got {list(p)!r}")
        out.append((t, u))
    if out[0][0] != 0 or out[-1][0] != HORIZON:
        raise ValueError(f"{what}: breakpoints must run from t = 0 to t = {HORIZON}, got t = {out[0][0]:g} .. {out[-1][0]:g}")
    for (t0, u0), (t1, u1) in itertools.pairwise(out):
        if t1 < t0:
            raise ValueError(f"{what}: breakpoint times must not decrease, got t = {t0:g} then {t1:g}")
        if u1 > u0:
            raise ValueError(f"{what}: utility must not increase with completion time, got u({t0:g}) = {u0:g} then u({t1:g}) = {u1:g}")
    times = [t for t, _ in out]
    for t0, t2 in zip(times, times[2:]):
        if t0 == t2:
            raise ValueError(f"{what}: at most two breakpoints may share a time (a step), got three at t = {t0:g}")
    positive = [(t, u) for t, u in out if u > 0]
    if positive:
        t, u = positive[0]
        raise ValueError(f"{what}: utility must not be positive, got u({t:g}) = {u:g}")
    return tuple(out)


# The provisional default.  Types 1 and 3 lose utility ever faster as they
# wait (slopes 0.2, 0.4, 0.6, 0.8 per step over the four 50-step age ranges;
# type 3 twice type 1); types 2 and 4 are cheap to delay until a knee, then
# lose it fast (type 2: slope 0.2 to t = 50, then 1.6; type 4: 0.1 to
# t = 100, then 1.8).  Every curve is convex, so within a type serving the
# oldest job first is never worse, and the types differ in urgency, so the
# order across types matters too.  Over an episode the completion times sum
# to 15,050 whatever the order (mean 75.25 per job), which keeps scores
# within an order of magnitude of seed 002's -8,150 -- by construction, not
# from the paper's curves.
PROVISIONAL_V1 = make_curves(
    "provisional-v1",
    {
        1: [[0, 0], [50, -10], [100, -30], [150, -60], [200, -100]],
        2: [[0, 0], [50, -10], [200, -250]],
        3: [[0, 0], [50, -20], [100, -60], [150, -120], [200, -200]],
        4: [[0, 0], [100, -10], [200, -190]],
    },
    description="intertask's provisional curves (seed 002's Figure 4 is lost): types 1, 3 accelerating (3 = 2 x 1); "
    "types 2, 4 with a knee at t = 50, 100",
    provisional=True,
)

BUILTIN = {PROVISIONAL_V1.name: PROVISIONAL_V1}
DEFAULT = PROVISIONAL_V1.name


def load_curves(source: str | Path | UtilityCurves | None = None) -> UtilityCurves:
    """A curve set: a built-in name (``provisional-v1``), a ``.toml`` / ``.json`` file, or a set itself.

    ``None`` gives the default set.
    """
    if source is None:
        return BUILTIN[DEFAULT]
    if isinstance(source, UtilityCurves):
        return source
    text = str(source)
    if text in BUILTIN:
        return BUILTIN[text]
    path = Path(text)
    if path.suffix.lower() not in (".toml", ".json"):
        raise ValueError(f"utilities must be a curve set name ({', '.join(BUILTIN)}) or a .toml / .json file, got {text!r}")
    if not path.is_file():
        raise FileNotFoundError(f"utility curve file not found: {text}")
    try:
        if path.suffix.lower() == ".toml":
            data = tomllib.loads(path.read_text())
        else:
            data = json.loads(path.read_text())
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not valid {path.suffix[1:].upper()}: {str(exc).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a table with 'name' and 'curves'")
    unknown = sorted(set(data) - {"name", "description", "curves"})
    if unknown:
        raise ValueError(f"{path}: unknown key {unknown[0]!r} (a curve set has name, description, curves)")
    name = data.get("name")
    if isinstance(name, str) and name.strip() in BUILTIN:
        raise ValueError(f"{path}: {name.strip()!r} is the name of a built-in curve set; give this set its own name")
    return make_curves(name, data.get("curves"), data.get("description", ""), provisional=False, where=str(path))
