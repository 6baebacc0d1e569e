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


def inlined(fn):
    """Compile ``fn`` into each caller (numba's ``inline="always"``): for hot functions with long argument lists.

    numba passes a namedtuple argument field by field, and an array as its
    whole descriptor (data pointer, shape, strides and more), so one call
    that hands over the Keepaway state (61 arrays), the server parameters
    and the task's settings stores some 700 machine words on the stack and
    the callee reads them back.  Measured on a 3v2 cycle (perf, with the
    samples placed on the instructions of numba's own assembly), that
    copying was a third of the time.  Compiled into its caller, such a
    function costs nothing to call; the code it runs is the same, so no
    result changes (``benchmarks/fingerprint.py``).  Like a helper that
    builds a view, it is compiled in its caller's setting (no reference
    counting in a kernel).  The same holds, at a smaller scale, for the
    players' planning steps (``players.predict.move_step`` and the helpers
    it calls), which take the 18 fields of a ``PlayerModel`` and a dozen
    scalars and run a hundred times and more per cycle.  Only functions
    called from few places are inlined: each call site compiles its own
    copy (inlining every function that takes the state took the first
    compile from 1.6 to 4.3 minutes).
    """
    return njit(cache=True, inline="always")(fn)
