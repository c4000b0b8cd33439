"""The complex-step driver compiled ahead in a helper process, while this one compiles and
runs the float64 one (issue 23, the first run).

A trim, and everything after it (Floquet, the moving block, ``rotor-gym demo``), needs the
compiled driver :func:`rotor_gym.model.equations.run_batch` in two dtypes: float64 for the
residuals and every simulation, complex128 for the complex-step Newton Jacobian and the
Floquet transition matrix. With an empty numba cache each is compiled once, one after the
other in one process (docs/numerics.md, "The first run", has the figures). Inside
:func:`alongside`, the first rotor built starts one helper process per wanted dtype
(a fresh interpreter running ``_helper_main``) that compiles the driver for that rotor's numba
types (:func:`rotor_gym.model.system.run_batch_signature`) into numba's cache, and this
process goes on compiling and running the float64 path. The first evaluation of the helper's
dtype (:func:`wait`, called by the two places that run the driver) waits for the helper and
then numba loads its machine code from the cache, as a second run would.

Contract:

* The results do not change: the helper compiles the same source with the same numba and
  LLVM for the same machine, and this process loads it from the cache as any later process
  does.
* No helper starts (and nothing changes) when numba's cache is off or NUMBA_DISABLE_JIT is
  set, when this process may use fewer than two threads (``parallel.threads()``: a study
  worker runs with ``ROTOR_GYM_THREADS = 1``), when ``ROTOR_GYM_COMPILE_AHEAD=0``, when a
  driver of that dtype is already compiled in this process (for any section kind: the
  helper serves a first run, and a warm process pays nothing for the check), or when it is
  in the cache on disk already (:func:`cached_on_disk`; then this process loads it itself
  in well under a second).
* The helper runs the compiled physics on no thread of its own (it compiles only), with BLAS
  and OpenMP held to one thread; it exits when its parent is gone (checked every
  ``_PARENT_POLL_S``) and is terminated at its parent's exit if still running. A child forked
  meanwhile (AsyncVectorEnv, a process pool) does not own it: it neither waits for it nor
  stops it.
* Whatever happens to the helper (it fails, is killed, its cache entry is lost because two
  processes saved numba's index of run_batch at the same instant), :func:`wait` returns and
  numba compiles in this process, as without a helper: slower, never different. numba writes
  every cache file through a temporary file and a rename, so a killed helper leaves no torn
  entry. :func:`outcomes` records how each helper ended.

The private part of numba this leans on: :func:`cached_on_disk` reads numba's cache index of
``run_batch`` (``Dispatcher._cache``, ``Cache._index_key``, ``IndexDataCacheFile._load_index``
of the numba range pinned in pyproject.toml). tests/test_compile_ahead.py fails when that stops
answering; at run time an unanswerable query counts as "not known to be cached", and no helper
starts.
"""

from __future__ import annotations

import atexit
import contextlib
import contextvars
import os
import pickle
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from rotor_gym.model import equations

__all__ = ["alongside", "rotor_built", "wait", "cached_on_disk", "why_no_helper", "why_never",
           "outcomes", "HelperOutcome"]

_STATE_ARG = 7                  # run_batch(m, section, b0, b1, n_steps, h, psi0, x0, ...)
_PARENT_POLL_S = 0.5            # the helper's check that its parent still runs
_WAIT_LIMIT_S = 900.0           # a helper that takes longer is killed; this process compiles
_ENV_SWITCH = "ROTOR_GYM_COMPILE_AHEAD"

# dtypes wanted by the innermost alongside() block (a context variable: a build in another
# thread or task does not see this one's request)
_WANTED: contextvars.ContextVar[frozenset[str]] = contextvars.ContextVar(
    "rotor_gym_compile_ahead", default=frozenset())


@dataclass(frozen=True)
class _Helper:
    proc: subprocess.Popen
    dtype: str
    started: float
    stderr: object          # a temporary file: the helper's last line when it fails


@dataclass(frozen=True)
class HelperOutcome:
    """How one helper ended: ``dtype`` it compiled, ``returncode`` (0: compiled and saved;
    None: still running when this process stopped waiting, then killed), ``seconds`` from
    its start to the end of :func:`wait`, ``waited`` seconds this process waited for it,
    ``message`` its last line of stderr when it failed."""

    dtype: str
    returncode: int | None
    seconds: float
    waited: float
    message: str = ""


_HELPERS: dict[str, _Helper] = {}
_ON_DISK: set[tuple] = set()    # signatures found in numba's cache by this process
_OUTCOMES: list[HelperOutcome] = []
_LOCK = threading.Lock()


def _key(dtype) -> str:
    return np.dtype(dtype).name


@contextlib.contextmanager
def alongside(*dtypes) -> Iterator[None]:
    """Inside the block, the first rotor built (``system.assemble_rotor``) starts a helper
    compiling the driver for each of ``dtypes`` (e.g. ``np.complex128``), where
    :func:`why_no_helper` finds no reason against it."""
    token = _WANTED.set(_WANTED.get() | {_key(d) for d in dtypes})
    try:
        yield
    finally:
        _WANTED.reset(token)


def rotor_built(signature_of: Callable[[type], tuple]) -> None:
    """Called by ``system.assemble_rotor`` once the rotor's numba types are known:
    ``signature_of(dtype)`` gives the driver's argument types for that dtype."""
    wanted = _WANTED.get()
    if not wanted or why_never() is not None:
        return
    compiled = {str(sig[_STATE_ARG].dtype) for sig in equations.run_batch.signatures}
    for name in sorted(wanted):
        with _LOCK:
            if name in _HELPERS:
                continue
        if name in compiled:
            # a driver of this dtype runs here already: the helper is for a first run (a
            # rotor of another section kind compiles its own specialization here)
            continue
        sig = signature_of(np.dtype(name).type)
        if why_no_helper(sig) is None:
            _start(sig, name)


def why_never() -> str | None:
    """The reason (one line) why no helper starts in this process whatever the driver, or
    None when one may (``rotor-gym info`` reports it)."""
    from numba.core import config as numba_config

    from rotor_gym.numba_setup import cache_location
    from rotor_gym.parallel import threads

    if os.environ.get(_ENV_SWITCH, "1") == "0":
        return f"{_ENV_SWITCH}=0"
    if numba_config.DISABLE_JIT:
        return "NUMBA_DISABLE_JIT is set"
    if not cache_location().enabled:
        return "numba's cache is off"
    if threads() < 2:
        return "this process may use one thread"
    return None


def why_no_helper(sig: tuple) -> str | None:
    """None when a helper would compile the driver of signature ``sig``; else the reason
    (one line) why not."""
    never = why_never()
    if never is not None:
        return never
    sig = tuple(sig)
    if sig in equations.run_batch.overloads:
        return "already compiled in this process"
    if sig in _ON_DISK:
        return "in numba's cache already"
    found = cached_on_disk(sig)
    if found:
        _ON_DISK.add(sig)       # asked once per process: numba's cache keeps what it holds
    if found is not False:
        return "in numba's cache already (or the cache cannot be read)"
    return None


def cached_on_disk(sig: tuple) -> bool | None:
    """Whether numba's cache holds the driver of signature ``sig`` for this source, numba
    and machine; None when the cache cannot be asked (numba's private cache index: see the
    module docstring)."""
    disp = equations.run_batch
    try:
        cache = disp._cache
        key = cache._index_key(tuple(sig), disp.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:           # noqa: BLE001 - any change of numba's internals: unknown
        return None


def _start(sig: tuple, name: str) -> None:
    env = dict(os.environ, ROTOR_GYM_THREADS="1", OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1", **{_ENV_SWITCH: "0"})
    if not sys.executable:      # an embedded interpreter: no helper can be started
        return
    try:
        err = tempfile.TemporaryFile()
    except OSError:             # no writable temporary folder: compile in this process
        return
    try:
        proc = subprocess.Popen([sys.executable, "-c", _HELPER_CODE],
                                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=err,
                                env=env)
    except OSError:             # no helper can be started here: compile in this process
        err.close()
        return
    assert proc.stdin is not None
    try:
        proc.stdin.write(pickle.dumps((os.getpid(), tuple(sig))))
        proc.stdin.close()
    except OSError:             # it died at once: wait() records how (its stderr)
        pass
    with _LOCK:
        _HELPERS[name] = _Helper(proc, name, time.perf_counter(), err)


def wait(dtype) -> None:
    """Before the driver's first call with states of ``dtype``: wait for a helper compiling
    it, if one runs (a dictionary lookup otherwise)."""
    if not _HELPERS:
        return
    with _LOCK:
        h = _HELPERS.pop(_key(dtype), None)
    if h is not None:
        _finish(h, _WAIT_LIMIT_S)


def _finish(h: _Helper, limit: float) -> None:
    t0 = time.perf_counter()
    try:
        rc: int | None = h.proc.wait(timeout=limit)
    except subprocess.TimeoutExpired:
        h.proc.kill()
        h.proc.wait()
        rc = None
    msg = ""
    if rc != 0:
        h.stderr.seek(0)
        lines = h.stderr.read().decode(errors="replace").strip().splitlines()
        msg = lines[-1] if lines else ""
    h.stderr.close()
    now = time.perf_counter()
    _OUTCOMES.append(HelperOutcome(h.dtype, rc, now - h.started, now - t0, msg))


def outcomes() -> list[HelperOutcome]:
    """How the helpers of this process ended, in the order this process stopped waiting."""
    return list(_OUTCOMES)


def _forget_helpers() -> None:
    """A forked child does not own its parent's helpers: it neither waits for nor stops
    them (the parent does)."""
    _HELPERS.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_helpers)


@atexit.register
def _stop_helpers() -> None:
    """At this process's exit: helpers still running are terminated (a compile it never
    needed)."""
    with _LOCK:
        left = list(_HELPERS.values())
        _HELPERS.clear()
    for h in left:
        h.proc.terminate()
        _finish(h, 10.0)


def _watch_parent(parent: int) -> None:
    """The helper's thread: exit as soon as the parent is gone (re-parented)."""
    while os.getppid() == parent:
        time.sleep(_PARENT_POLL_S)
    os._exit(3)


def _helper_main() -> int:
    parent, sig = pickle.loads(sys.stdin.buffer.read())
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    equations.run_batch.compile(sig)
    return 0


_HELPER_CODE = ("import sys\nfrom rotor_gym.model.compile_ahead import _helper_main\n"
                "sys.exit(_helper_main())")
