"""Threads for batched physics, and BLAS held to one thread.

The compiled functions of :mod:`rotor_gym.model.equations` release the GIL (``nogil``), so a
batch of rotors is split into contiguous chunks run on a small thread pool. Each rotor is
computed by one thread from its own inputs only, so results are bitwise identical for any
thread count. ``ROTOR_GYM_THREADS`` sets the count (default: the CPUs this process may use).
A forked child (gymnasium's AsyncVectorEnv, a process-pool sweep) starts a pool of its own.

numpy's multithreaded BLAS on the small matrices of this code (a few hundred rows at most)
oversubscribes the cores as soon as a second process runs: two trims side by side took 3.4x
longer each, 12x with a third process busy. :func:`single_threaded_blas` holds it to one
thread; the hot paths (trim, Floquet, the env) run inside it.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import Any

__all__ = ["threads", "run_split", "single_threaded_blas", "blas_single_thread"]

_POOL: ThreadPoolExecutor | None = None
_MIN_EVALS_PER_THREAD = 256     # right-hand sides below which a thread costs more than it saves


def _forget_pool() -> None:
    """A forked child inherits the pool object but not its threads: start afresh there."""
    global _POOL
    _POOL = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool)


def threads() -> int:
    """Threads a batch is split over: ``ROTOR_GYM_THREADS`` or the CPUs of this process."""
    env = os.environ.get("ROTOR_GYM_THREADS")
    if env:
        from rotor_gym.config import ConfigError

        try:
            n = int(env)
        except ValueError:
            n = 0
        if not 1 <= n <= 1024:
            raise ConfigError(f"environment variable ROTOR_GYM_THREADS = {env!r} is not "
                              "accepted: a whole number of threads in [1, 1024], or unset")
        return n
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:                                  # not on Linux
        return max(1, os.cpu_count() or 1)


def run_split(fn: Callable[..., Any], bsz: int, evals: int, head: tuple, tail: tuple) -> None:
    """Call ``fn(*head, b0, b1, *tail)`` over [0, bsz) in contiguous chunks, on several threads
    when the work (``evals`` right-hand sides in all) is large enough."""
    global _POOL
    nt = min(threads(), bsz, max(1, evals // _MIN_EVALS_PER_THREAD))
    if nt <= 1:
        fn(*head, 0, bsz, *tail)
        return
    if _POOL is None or _POOL._max_workers < nt:
        _POOL = ThreadPoolExecutor(max_workers=nt, thread_name_prefix="rotor_gym")
    edges = [round(bsz * k / nt) for k in range(nt + 1)]
    futures = [_POOL.submit(fn, *head, a, c, *tail)
               for a, c in zip(edges[:-1], edges[1:]) if c > a]
    for f in futures:
        f.result()


def blas_single_thread(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Decorator: run ``fn`` inside :func:`single_threaded_blas`."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with single_threaded_blas():
            return fn(*args, **kwargs)
    return wrapper


# threadpoolctl's controller: finding the loaded BLAS and OpenMP libraries costs a few ms (it
# walks the process's shared objects), which every trim, Floquet analysis and rotor build
# paid several times over (their blocks nest); kept, and found again when a module has been
# imported since (a library loaded with it would otherwise not be held)
_CONTROLLER: Any = None
_CONTROLLER_MODULES = -1


def _blas_controller() -> Any:
    global _CONTROLLER, _CONTROLLER_MODULES
    import sys

    if _CONTROLLER is None or _CONTROLLER_MODULES != len(sys.modules):
        from threadpoolctl import ThreadpoolController

        _CONTROLLER, _CONTROLLER_MODULES = ThreadpoolController(), len(sys.modules)
    return _CONTROLLER


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """numpy's and scipy's BLAS (and OpenMP) held to one thread inside the block
    (threadpoolctl), restored to what they had at its end."""
    try:
        ctl = _blas_controller()
    except ImportError:                                     # pragma: no cover
        yield
        return
    with ctl.limit(limits=1):
        yield
