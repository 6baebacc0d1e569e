"""Small compiled geometry helpers in the server's conventions (degrees)."""

from __future__ import annotations

import math

from numba import njit

DEG = math.pi / 180.0
RAD = 180.0 / math.pi


@njit(cache=True, inline="always")
def normalize_angle(a):
    """Map an angle in degrees to (-180, 180]."""
    while a > 180.0:
        a -= 360.0
    while a <= -180.0:
        a += 360.0
    return a


@njit(cache=True, inline="always")
def direction(dx, dy):
    """Direction of the vector (dx, dy) in degrees, atan2 convention."""
    if dx == 0.0 and dy == 0.0:
        return 0.0
    return math.atan2(dy, dx) * RAD


@njit(cache=True, inline="always")
def dist(ax, ay, bx, by):
    return math.sqrt((ax - bx) * (ax - bx) + (ay - by) * (ay - by))


@njit(cache=True, inline="always")
def angle_between(ax, ay, bx, by):
    """Unsigned angle in degrees, in [0, 180], between vectors a and b."""
    na = math.sqrt(ax * ax + ay * ay)
    nb = math.sqrt(bx * bx + by * by)
    if na == 0.0 or nb == 0.0:
        return 0.0
    c = (ax * bx + ay * by) / (na * nb)
    if c > 1.0:
        c = 1.0
    elif c < -1.0:
        c = -1.0
    return math.acos(c) * RAD
