"""How the per-cycle code of the world and the benchmark players is compiled.

``kernel`` is ``numba.njit(cache=True)`` without numba's reference counting
of arrays (its internal ``_nrt=False`` option).  A compiled function
increments, on entry, and decrements, on exit, the reference count of every
array it is passed, one atomic operation each, and a Keepaway state is a
namedtuple of about 60 arrays: each call that passes it costs some 0.5 µs,
and a cycle makes thousands of calls with the state, a player's view or the
world.  Measured on a 3v2 cycle (perf, with the caller of each
``NRT_incref`` sampled under gdb), 42 % of the time went to those
operations.

A kernel may only read and write the arrays it is given.  It cannot
allocate one (numba refuses to compile it), and it must not return one or a
tuple holding one: the caller would release a reference it was never given.
Helpers that build and return views of the state are ``inline="always"``,
so they are compiled as part of their caller, in the caller's setting.
Functions that allocate scratch arrays say ``njit(..., _nrt=True)``
explicitly: numba compiles a function that leaves the option unset with the
setting of the caller it is compiled for.
"""

from __future__ import annotations

from numba import njit


def kernel(fn):
    """Compile ``fn`` as a cached nopython function without array reference counting."""
    return njit(cache=True, _nrt=False)(fn)
