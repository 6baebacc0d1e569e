"""A process pool that stops everything it started: on Ctrl-C, on an error, and when its parent dies.

joblib's loky pool keeps its workers for reuse after a call, and a parent
interrupted while it iterates over results only abandons them: the workers go
on computing, and a parent killed with SIGTERM or SIGKILL leaves them as
orphans.  :func:`imap` is what the commands need instead:

* results are yielded as they come (``ordered=True``: in the order of the
  jobs), so the caller can commit each one at once;
* when the caller stops iterating -- it returned, raised, or was interrupted
  (KeyboardInterrupt) -- the workers are terminated and reaped before the
  exception goes on, so nothing it started keeps running;
* each worker asks the kernel to kill it when its parent dies (Linux
  ``PR_SET_PDEATHSIG``) and also watches its parent from a thread (every
  other system), so SIGTERM or SIGKILL of the parent leaves no orphan;
* workers ignore SIGINT: a Ctrl-C at a terminal reaches the whole process
  group, and the parent alone decides (no traceback from each worker);
* the number of workers is capped to the jobs and the usable cores.

Workers are started with ``spawn`` (fresh interpreters: no forked threads or
locks of the parent), as loky does.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager

TERMINATE_GRACE_S = 2.0  # after SIGTERM, a worker still alive this long later gets SIGKILL
MANAGER_JOIN_S = 5.0  # the pool's manager thread ends within this once its workers are dead


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity where the system tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def cap_workers(workers: int | None, jobs: int) -> int:
    """``workers`` (None or 0: all usable cores) capped to the jobs and the usable cores; at least 1."""
    n = usable_cores() if not workers else int(workers)
    return max(1, min(n, jobs, usable_cores()))


def _die_with_parent(parent_pid: int) -> None:
    """Worker initializer: ignore Ctrl-C, and end when the parent ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the thread below still watches
            pass
    if os.getppid() != parent_pid:  # the parent died before the line above took effect
        os._exit(1)

    def watch():
        # Compiled code keeps the GIL, so this runs between jobs at the latest; PDEATHSIG is the prompt path.
        while True:
            time.sleep(1.0)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="intertask-parent-watch", daemon=True).start()


@contextmanager
def _sigint_ignored_while_spawning():
    """SIGINT ignored in this process while it starts workers, so that they start with it ignored.

    A worker's initializer runs only after its interpreter has started and imported the parent's main
    module, and a Ctrl-C in that time would print a KeyboardInterrupt traceback from the worker.  An
    ignored signal stays ignored across ``exec`` (a handler does not), and Python keeps it so.  A Ctrl-C
    in this short window is lost; the next one is not.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _terminate(executor: ProcessPoolExecutor) -> None:
    """Kill the executor's workers (SIGTERM, then SIGKILL after a grace period) and reap them."""
    procs = list((getattr(executor, "_processes", None) or {}).values())
    for p in procs:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + TERMINATE_GRACE_S
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(1.0)
    manager = getattr(executor, "_executor_manager_thread", None)
    executor.shutdown(wait=False, cancel_futures=True)
    # The manager thread sees the dead workers and closes its wake-up pipe.  Wait for it: at exit
    # concurrent.futures writes to that pipe without the lock, and a close racing that write printed
    # "OSError: Bad file descriptor" after a Ctrl-C (CPython 3.11).
    if manager is not None:
        manager.join(MANAGER_JOIN_S)


def imap(fn: Callable, jobs: Iterable[tuple], workers: int, ordered: bool = True) -> Iterator:
    """``fn(*job)`` for each job, on ``workers`` processes, yielded as they finish (see the module docstring).

    ``fn`` must be importable by name (a module-level function).  With one worker the jobs run here, in
    this process, one after the other.  An exception of a job is raised here, after the other workers
    were stopped.  A caller that may stop iterating early (an exception of its own) should close the
    generator at once -- ``with contextlib.closing(imap(...)) as results:`` -- so that the workers are
    stopped then, not when the generator is garbage-collected.
    """
    jobs = list(jobs)
    n = cap_workers(workers, len(jobs))
    if n == 1:
        for job in jobs:
            yield fn(*job)
        return
    executor = ProcessPoolExecutor(
        max_workers=n, mp_context=multiprocessing.get_context("spawn"), initializer=_die_with_parent, initargs=(os.getpid(),)
    )
    finished_cleanly = False
    try:
        with _sigint_ignored_while_spawning():
            futures = [executor.submit(fn, *job) for job in jobs]  # the workers start here, one per submit
        if ordered:
            for fut in futures:
                yield fut.result()
        else:
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    yield fut.result()
        finished_cleanly = True
    finally:
        if finished_cleanly:
            executor.shutdown(wait=True)
        else:  # interrupted, an error, or the caller stopped early: stop every worker now
            _terminate(executor)


def ray_imap(fn: Callable, jobs: Iterable[tuple], workers: int | None = None, address: str | None = None,
             log_to_driver: bool = False) -> Iterator:
    """``fn(*job)`` for each job as Ray tasks of one CPU each, yielded as they finish.

    Ray's joblib backend cannot hand results back one by one (it supports no
    ``return_as`` generator), which callers need to commit each result at
    once; so the jobs go out as Ray tasks and come back through ``ray.wait``.
    At most ``workers`` are in flight (``None``: all of them, and the
    cluster's CPUs decide).  Ray is started on first use (the cluster at
    ``address``, or a local instance); ``log_to_driver`` shows the tasks'
    printed lines here.
    """
    import ray

    if not ray.is_initialized():
        try:
            ray.init(address=address, ignore_reinit_error=True, log_to_driver=log_to_driver)
        except (ConnectionError, RuntimeError) as exc:  # a bad --address: one line, not Ray's traceback
            raise ValueError(f"cannot start or reach Ray{f' at {address}' if address else ''}: {str(exc).splitlines()[0] if str(exc) else exc!r}") from None
    remote = ray.remote(num_cpus=1)(fn)
    workers = workers or None  # 0, as for imap: no limit of our own
    waiting = list(jobs)
    pending = []
    finished_cleanly = False
    try:
        while waiting or pending:
            while waiting and (workers is None or len(pending) < workers):
                pending.append(remote.remote(*waiting.pop(0)))
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                yield ray.get(ref)
        finished_cleanly = True
    finally:
        if not finished_cleanly:  # an error, Ctrl-C or a caller that stopped: cancel what still runs, as imap does
            for ref in pending:
                ray.cancel(ref, force=True)


def check_backend(backend: str, address: str | None) -> None:
    """ValueError (one line) for a backend that cannot run: unknown, --address without Ray, Ray not installed."""
    if backend not in ("local", "ray"):
        raise ValueError(f"unknown backend {backend!r}; choose local or ray")
    if address is not None and backend != "ray":
        raise ValueError("--address is the address of a Ray cluster: it needs --backend ray")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise ValueError("--backend ray needs Ray, which is not installed: pip install 'intertask[ray]'") from None
