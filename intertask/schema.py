"""Typed fields of spec sections and registry entries, checked with one-line answers."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Field:
    """One field of a spec section or one task option."""

    types: type | tuple[type, ...]
    default: Any = None
    required: bool = False
    choices: tuple | None = None
    help: str = ""

    def check(self, value, path: str) -> str | None:
        """Why ``value`` is not allowed for this field, or None."""
        types = self.types if isinstance(self.types, tuple) else (self.types,)
        if isinstance(value, bool) and bool not in types:
            return f"must be {_type_names(types)}, got {value!r}"
        if not isinstance(value, types):
            return f"must be {_type_names(types)}, got {value!r}"
        if isinstance(value, float) and not math.isfinite(value):
            return f"must be finite, got {value!r}"
        if self.choices is not None and value not in self.choices:
            return f"allowed values: {', '.join(map(str, self.choices))}; got {value!r}"
        return None


def _type_names(types) -> str:
    return " or ".join(t.__name__ for t in types)
