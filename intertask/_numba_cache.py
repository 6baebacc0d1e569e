"""Keep numba's on-disk cache consistent with the package source.

numba keys a cached function on the file that defines it, not on the files
of the functions it calls, so an edit to ``players/skills.py`` would leave a
cached ``cycle.advance`` running the old skill code.  We therefore point numba's
cache at a directory named after a hash of the *compiled* part of the
package: every module that uses numba, and every package module those import
(transitively), since a compiled function may read their constants and
NamedTuples.  An edit to any of them gives a fresh cache; an edit elsewhere
(the CLI, the viewer, the reports, a docstring in ``viz/``) reuses it.

An explicit ``NUMBA_CACHE_DIR`` is respected (a per-source subdirectory is
used under it).  ``INTERTASK_NUMBA_CACHE`` overrides the base directory.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path


def _module_file(package_dir: Path, dotted: str) -> Path | None:
    """The file of ``intertask.a.b`` (a module or a package's ``__init__``) or None."""
    parts = dotted.split(".")
    if parts[0] != package_dir.name:
        return None
    base = package_dir.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


# A module-level import statement: unindented ``import a.b`` or ``from x import y`` (names in
# parentheses may span lines).  A regular expression, not ``ast``: this runs at every import of
# intertask, and parsing the compiled modules' syntax trees took a quarter of a second.  A
# docstring line that happens to read like an import can only add a file to the key, never drop one.
_IMPORT = re.compile(r"^(?:from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)|import[ \t]+([^\n]+))", re.M)


def _names(text: str) -> list[str]:
    text = re.sub(r"#[^\n]*", "", text).strip("() \t\n\\")
    return [part.split()[0] for part in text.replace("\\\n", " ").split(",") if part.split()]


def _imports(package_dir: Path, path: Path) -> set[Path]:
    """The package's own files that ``path`` imports at module level.

    Imports inside functions (a renderer, a plot) are indented and not
    followed: compiled code cannot reach them.
    """
    rel = path.relative_to(package_dir.parent).with_suffix("")
    here = list(rel.parts[:-1])
    found = set()
    for m in _IMPORT.finditer(path.read_text(encoding="utf-8")):
        source, what, plain = m.groups()
        if plain is not None:
            names = _names(plain)
        else:
            level = len(source) - len(source.lstrip("."))
            mod = source.lstrip(".")
            if level:
                mod = ".".join(here[: len(here) - level + 1] + ([mod] if mod else []))
            names = [mod] + [f"{mod}.{n}" for n in _names(what)]
        for name in names:
            f = _module_file(package_dir, name)
            if f is not None:
                found.add(f)
    return found


def compiled_sources(package_dir: Path) -> list[Path]:
    """Every module that uses numba, and the package modules they import, transitively."""
    todo = [p for p in package_dir.rglob("*.py") if b"numba" in p.read_bytes() and p.name != "_numba_cache.py"]
    seen: set[Path] = set()
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen.add(p)
        todo.extend(_imports(package_dir, p) - seen)
    return sorted(seen)


def source_hash(package_dir: Path) -> str:
    h = hashlib.sha1()
    for path in compiled_sources(package_dir):
        h.update(str(path.relative_to(package_dir)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def configure() -> Path:
    import numba

    package_dir = Path(__file__).resolve().parent
    base = os.environ.get("INTERTASK_NUMBA_CACHE") or os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "intertask", "numba")
    cache_dir = Path(base) / source_hash(package_dir)
    numba.config.CACHE_DIR = str(cache_dir)
    return cache_dir
