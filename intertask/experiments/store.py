"""The results store: one SQLite file per experiment directory, one row per finished trial.

Every finished trial is committed at once (one transaction), so a run that is
killed -- even with SIGKILL -- loses at most the trials in flight, and the
same command started again runs only the missing ones.  The store remembers
the spec it was made for (its hash and text) and refuses a different one:
results of two specs are never mixed.

A store opened for writing holds an exclusive lock on its directory (an
``flock`` on ``results.lock``, which names the process that holds it), so two
runs on one directory never both do every trial; the operating system drops
the lock when the process ends, however it ends.  A store opened with
``readonly=True`` (reports) takes no lock and writes nothing.

A file that is not an intertask store -- empty, random bytes, another SQLite
database, a damaged one, a directory -- is refused with a :class:`StoreError`
(a ValueError) naming the file, and nothing is ever written into it.
"""

from __future__ import annotations

import json
import os
import socket
import sqlite3
import sys
import time
from pathlib import Path

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: no lock (msvcrt's locks are advisory per byte range)
    fcntl = None

# One transaction, so that a kill while the store is created never leaves half a schema.
SCHEMA = """
BEGIN;
CREATE TABLE IF NOT EXISTS experiment (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
    condition     TEXT NOT NULL,
    trial         INTEGER NOT NULL,
    seed          INTEGER NOT NULL,
    spec_hash     TEXT NOT NULL,
    source_hours  REAL NOT NULL,
    row           TEXT NOT NULL,
    wall_s        REAL NOT NULL,
    finished_at   TEXT NOT NULL DEFAULT (datetime('now')),
    PRIMARY KEY (condition, trial)
);
COMMIT;
"""
TABLES = ("experiment", "trials")

DB_NAME = "results.sqlite"
LOCK_NAME = "results.lock"
_SQLITE_MAGIC = b"SQLite format 3\x00"


class StoreError(ValueError):
    """A results store that cannot be used (one line naming the file and the problem)."""


class SpecMismatch(StoreError):
    pass


class StoreLocked(StoreError):
    """Another process is writing to the experiment directory."""


class ResultsStore:
    def __init__(self, directory, readonly: bool = False):
        self.directory = Path(directory)
        self.path = self.directory / DB_NAME
        self.readonly = readonly
        self._lock_file = None
        self.db = None
        if self.directory.exists() and not self.directory.is_dir():
            raise StoreError(f"{self.directory} is a file, not an experiment directory")
        if readonly:
            if not self.path.exists():
                raise FileNotFoundError(f"no results in {self.directory} (expected {self.path}); run the experiment first")
        else:
            try:
                self.directory.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise StoreError(f"cannot create the experiment directory {self.directory}: {exc.strerror or exc}") from None
        existed = self._check_file()
        if not readonly:
            self._take_lock()
        try:
            if readonly:
                self.db = sqlite3.connect(self.path.resolve().as_uri() + "?mode=ro", uri=True, timeout=60)
            else:
                self.db = sqlite3.connect(self.path, timeout=60)
            if existed:
                self._check_tables()
            else:
                self.db.executescript(SCHEMA)
        except sqlite3.DatabaseError as exc:
            self.close()
            raise self._damaged(exc) from None
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ checks
    def _check_file(self) -> bool:
        """Whether a store file is already there; refuses one that cannot be an SQLite database."""
        p = self.path
        if not p.exists():
            return False
        if not p.is_file():
            raise StoreError(f"{p} is a {'directory' if p.is_dir() else 'special file'}, not an intertask results store")
        try:
            with open(p, "rb") as f:
                head = f.read(len(_SQLITE_MAGIC))
        except OSError as exc:
            raise StoreError(f"cannot read the results store {p}: {exc.strerror or exc}") from None
        if not head:
            raise StoreError(f"{p} is empty (0 bytes), not an intertask results store; delete it to start over")
        if head != _SQLITE_MAGIC:
            raise StoreError(f"{p} is not an SQLite database, so not an intertask results store; move it away to start over")
        return True

    def _check_tables(self) -> None:
        names = {n for (n,) in self.db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        missing = [t for t in TABLES if t not in names]
        if missing:
            raise StoreError(
                f"{self.path} is an SQLite database but not an intertask results store (no {' or '.join(repr(t) for t in missing)} table)"
            )
        check = [r[0] for r in self.db.execute("PRAGMA quick_check")]
        if check != ["ok"]:
            raise StoreError(f"{self.path} is damaged (SQLite's check: {'; '.join(map(str, check[:3]))}); restore it or move it away to start over")

    def _damaged(self, exc: Exception) -> StoreError:
        return StoreError(f"{self.path} cannot be read as an intertask results store (SQLite: {exc}); restore it or move it away to start over")

    def _sql(self, sql: str, params=()) -> list:
        try:
            return self.db.execute(sql, params).fetchall()
        except sqlite3.DatabaseError as exc:
            raise self._damaged(exc) from None

    # ------------------------------------------------------------------ lock
    def _take_lock(self) -> None:
        self._lock_file = lock_directory(self.directory, LOCK_NAME, "the experiment directory", "intertask run")

    def close(self):
        if self.db is not None:
            self.db.close()
            self.db = None
        if self._lock_file is not None:
            self._lock_file.close()  # closing the file drops the flock
            self._lock_file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------------ spec
    def bind(self, spec_hash: str, spec_json: str) -> None:
        """Record the spec, or refuse if the directory holds another one."""
        row = self._sql("SELECT value FROM experiment WHERE key = 'spec_hash'")
        if not row:
            try:
                with self.db:
                    self.db.execute("INSERT INTO experiment VALUES ('spec_hash', ?)", (spec_hash,))
                    self.db.execute("INSERT INTO experiment VALUES ('spec', ?)", (spec_json,))
            except sqlite3.DatabaseError as exc:
                raise self._damaged(exc) from None
        elif row[0][0] != spec_hash:
            raise SpecMismatch(
                f"{self.path} holds results of another spec (hash {row[0][0]}, this spec {spec_hash}); "
                f"results of two specs are never mixed: use another directory, or delete it to start over"
            )

    def spec_hash(self) -> str | None:
        row = self._sql("SELECT value FROM experiment WHERE key = 'spec_hash'")
        return row[0][0] if row else None

    def spec_json(self) -> str | None:
        row = self._sql("SELECT value FROM experiment WHERE key = 'spec'")
        return row[0][0] if row else None

    # ------------------------------------------------------------------ trials
    def done(self) -> set[tuple[str, int]]:
        return {(c, t) for c, t in self._sql("SELECT condition, trial FROM trials")}

    def add(self, row: dict) -> None:
        try:
            with self.db:  # one transaction per trial: committed before the next starts
                self.db.execute(
                    "INSERT OR REPLACE INTO trials (condition, trial, seed, spec_hash, source_hours, row, wall_s) VALUES (?, ?, ?, ?, ?, ?, ?)",
                    (row["condition"], row["trial"], row["seed"], row["spec_hash"], row["source_hours"], json.dumps(row), row["wall_s"]),
                )
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"cannot record trial {row['trial']} of {row['condition']!r} in {self.path} (SQLite: {exc})") from None

    def rows(self) -> list[dict]:
        out = []
        for condition, trial, text in self._sql("SELECT condition, trial, row FROM trials ORDER BY condition, trial"):
            try:
                row = json.loads(text)
            except (json.JSONDecodeError, TypeError) as exc:
                raise StoreError(f"{self.path} is damaged: the row of trial {trial} of {condition!r} is not valid JSON ({exc})") from None
            if not isinstance(row, dict) or row.get("condition") != condition or row.get("trial") != trial:
                raise StoreError(f"{self.path} is damaged: the row of trial {trial} of {condition!r} is not that trial's result")
            out.append(row)
        return out


def lock_directory(directory: Path, name: str, what: str, who: str):
    """Hold an exclusive ``flock`` on ``directory/name`` (naming this process in it); returns the open file.

    Closing the file, or the process ending however it ends, releases the lock.
    A held lock raises ``StoreLocked`` naming its holder (``who`` says what kind
    of run holds such a lock; ``what`` names the directory in the message).
    """
    if fcntl is None:  # pragma: no cover
        return None
    path = Path(directory) / name
    try:
        f = open(path, "a+")
    except OSError as exc:
        raise StoreError(f"cannot lock {what} {directory} ({path}: {exc.strerror or exc})") from None
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        holder = f.read().strip()
        f.close()
        raise StoreLocked(f"{directory} is in use by another {who} ({describe_holder(holder)}); "
                          f"wait for it to finish or stop it, or use another directory") from None
    except OSError as exc:
        f.close()
        raise StoreError(f"cannot lock {what} {directory} ({path}: {exc.strerror or exc})") from None
    try:
        f.seek(0)
        f.truncate()
        f.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "since": time.strftime("%Y-%m-%d %H:%M:%S"), "command": " ".join(sys.argv)}) + "\n")
        f.flush()
    except OSError as exc:  # e.g. a full disk: the lock is dropped with the file
        f.close()
        raise StoreError(f"cannot lock {what} {directory} ({path}: {exc.strerror or exc})") from None
    return f


def describe_holder(text: str) -> str:
    """'pid 123 on host, since ..., running: intertask run ...' from a lock file's content."""
    try:
        h = json.loads(text)
        return f"pid {h['pid']} on {h['host']}, since {h['since']}: {h['command']}"
    except (ValueError, KeyError, TypeError):
        return "holder unknown"
