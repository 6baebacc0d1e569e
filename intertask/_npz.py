"""Read an ``.npz`` archive of plain arrays, never pickle, with one clear line for anything else.

``np.load(..., allow_pickle=False)`` answers a file that is not an archive
(random bytes, a renamed text file) with "Cannot load file containing pickled
data when allow_pickle=False", which is wrong for such files and invites
loading them unsafely, and a truncated archive with ``zipfile.BadZipFile``.
:func:`read_npz` says what the file is instead, in a ValueError naming it.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from pathlib import Path

import numpy as np

_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")  # a zip archive's first bytes (an empty archive: the second)


def read_npz(path, what: str, keys=None) -> dict[str, np.ndarray]:
    """Every array of the archive at ``path`` (only those named in ``keys``, when given: the others are
    never read); ``what`` names the kind of file in messages ("learner file").

    Raises FileNotFoundError when there is no such file, and ValueError when it is a directory, not an
    npz archive, truncated or damaged, or holds an object (pickled) array -- which is refused, never loaded.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{what} {path} does not exist")
    if not path.is_file():
        raise ValueError(f"{what} {path} is not a file")
    try:
        with open(path, "rb") as f:
            head = f.read(4)
    except OSError as exc:
        raise ValueError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    if head not in _ZIP_MAGIC:
        raise ValueError(f"{path} is not an intertask {what} (not an .npz archive)")
    try:
        with np.load(path, allow_pickle=False) as f:
            return {k: f[k] for k in f.files if keys is None or k in keys}
    except ValueError as exc:
        if "pickle" in str(exc) or "Object arrays" in str(exc):
            raise ValueError(f"{path} holds a pickled (object) array; an intertask {what} holds plain arrays, so it is refused") from None
        raise ValueError(f"{path} is not a readable {what} ({exc})") from None
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, KeyError) as exc:
        raise ValueError(f"{path} is truncated or damaged ({type(exc).__name__}: {exc})") from None


def json_entry(arrays: dict, key: str, path, what: str) -> dict:
    """The JSON object stored as the string array ``key`` (popped from ``arrays``)."""
    if key not in arrays:
        raise ValueError(f"{path} is not an intertask {what} (it has no {key!r} entry)")
    raw = arrays.pop(key)
    if raw.shape != () or raw.dtype.kind not in "US":
        raise ValueError(f"{path} is not an intertask {what} (its {key} metadata are not a string)")
    try:
        meta = json.loads(str(raw[()]))
    except ValueError as exc:
        raise ValueError(f"{path} is not an intertask {what} (its {key} metadata are not JSON: {exc})") from None
    if not isinstance(meta, dict):
        raise ValueError(f"{path} is not an intertask {what} (its {key} metadata are a {type(meta).__name__}, not a JSON object)")
    return meta
