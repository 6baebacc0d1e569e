"""``"module:attribute"`` references, resolved on first use.

The task and learner registries name their functions this way so that
registering an entry imports nothing heavy (compiled kernels, torch).
"""

from __future__ import annotations

import importlib


def resolve(ref):
    """A ``"package.module:attribute.attribute"`` reference (or any other object, returned as is)."""
    if not isinstance(ref, str):
        return ref
    module, _, attr = ref.partition(":")
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj
