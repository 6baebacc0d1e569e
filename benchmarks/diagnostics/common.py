"""Shared by the diagnostics that patch a scratch copy of the package.

``replace`` is the exact string replacement that stops, naming the code it
expected, when the package has changed under a patch; ``run_fidelity`` copies
the installed ``intertask`` to a temporary directory, lets the caller patch
the copy, and runs ``benchmarks/fidelity.py`` on it (noisy observation) with
the copy first on ``PYTHONPATH``.  The copy has its own numba cache, keyed
on its source; the package itself is never touched.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Callable

FIDELITY = Path(__file__).resolve().parent.parent / "fidelity.py"


def replace(text: str, old: str, new: str, where: str, who: str, count: int = 1) -> str:
    found = text.count(old)
    if found != count:
        raise SystemExit(f"{who}: expected {count} occurrence(s) of {old.strip()!r} in {where}, found {found}; the package changed, update this diagnostic")
    return text.replace(old, new)


def run_fidelity(who: str, patch: Callable[[Path], None], label: str, *, episodes: int, workers: int, seed: int, servers: str = "19", synch_modes: str = "async", keep: str | None = None) -> int:
    """Patch a scratch copy with ``patch(copy_dir)`` and run the fidelity table on it; fidelity.py's exit status."""
    spec = importlib.util.find_spec("intertask")
    if spec is None or spec.origin is None:
        raise SystemExit(f"{who}: the intertask package is not installed")
    root = Path(keep) if keep else Path(tempfile.mkdtemp(prefix=f"intertask-{who}-"))
    dst = root / "intertask"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(Path(spec.origin).parent, dst, ignore=shutil.ignore_patterns("__pycache__"))
    patch(dst)
    print(f"DIAGNOSTIC (not the model): {label}; scratch copy {dst}", flush=True)
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, str(FIDELITY), "--episodes", str(episodes), "--observations", "noisy",
           "--synch-modes", synch_modes, "--servers", servers, "--workers", str(workers), "--seed", str(seed)]
    try:
        return subprocess.call(cmd, env=env)
    finally:
        if not keep:
            shutil.rmtree(root, ignore_errors=True)
