"""argparse value types shared by the command-line modules (each error names the flag)."""

from __future__ import annotations

import argparse
import math


def int_at_least(name: str, low: int):
    """A whole number >= ``low``."""

    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a whole number, got {text!r}") from None
        if v < low:
            raise argparse.ArgumentTypeError(f"{name} must be at least {low}, got {v}" if low > 0 else f"{name} must not be negative, got {v}")
        return v

    return parse


def positive_float(name: str):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not (v > 0 and math.isfinite(v)):
            raise argparse.ArgumentTypeError(f"{name} must be a positive number, got {text}")
        return v

    return parse


def field(text):
    """``--field``: one side in metres (``20``) or ``LENGTHxWIDTH`` (``25x20``), each a finite number > 0."""
    usage = f"--field takes a side in metres (20) or LENGTHxWIDTH (25x20), got {text!r}"
    parts = text.strip().lower().replace("x", ",").split(",")
    if len(parts) > 2:
        raise argparse.ArgumentTypeError(usage)
    try:
        vals = [float(x) for x in parts]  # an empty part ('25x') is refused here, not read as 25
    except ValueError:
        raise argparse.ArgumentTypeError(usage) from None
    bad = [x for x in vals if not math.isfinite(x) or x <= 0]
    if bad:
        raise argparse.ArgumentTypeError(f"--field sides must be finite numbers of metres > 0, got {text!r}")
    return vals[0] if len(vals) == 1 else tuple(vals)
