"""Which code computed a result: the package version and, in a git checkout, its commit.

A trial row and a curriculum phase record carry :func:`code_version`, so that a
study whose runs span code changes (a resumed run, ``--reuse``, a curriculum
trained over several days) says which code computed each part.  Outside a git
checkout (an installed wheel, a cluster node without git) the commit is None.
"""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

from intertask import __version__


def _git(root: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10, check=True).stdout


@functools.lru_cache(maxsize=1)
def code_version() -> dict:
    """``{"intertask": version, "commit": sha or None, "dirty": tracked files changed or None}``, once per process."""
    root = Path(__file__).resolve().parents[1]
    commit = dirty = None
    if (root / ".git").exists():
        try:
            commit = _git(root, "rev-parse", "HEAD").strip() or None
            dirty = bool(_git(root, "status", "--porcelain", "--untracked-files=no").strip())
        except (OSError, subprocess.SubprocessError):
            commit = dirty = None
    return {"intertask": __version__, "commit": commit, "dirty": dirty}
