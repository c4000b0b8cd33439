"""The executor seam of the sweep engine: anything with the ``concurrent.futures`` interface.

* ``workers >= 1`` (default: the CPUs of this process): a local process pool
  (``ProcessPoolExecutor``, spawn start method, so that no thread pool or BLAS state is
  inherited);
* ``workers = 0``: in this process, one point after another (debugging, pdb);
* ``dask = "local"``: a local Dask cluster of ``workers`` single-threaded worker processes;
  ``dask = "tcp://host:port"``: the Dask scheduler at that address. Both through
  ``distributed.Client.get_executor()`` (the optional extra ``rotor-gym[dask]``).

Every worker runs the compiled physics on one thread (``ROTOR_GYM_THREADS = 1``) with BLAS
held to one thread, so that N workers use N cores and no more: two trims side by side with
multithreaded BLAS ran 3.4 times slower each on a quiet 2-core machine. The numbers do not
depend on the executor: a point's inputs (its neighbour's record included) are fixed by the
spec, and the physics gives bitwise the same result for any thread count.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor

from rotor_gym.analysis.sweep.point import worker_setup
from rotor_gym.analysis.sweep.spec import StudyError

__all__ = ["InProcessExecutor", "open_executor", "default_workers"]


class InProcessExecutor(Executor):
    """Runs each submitted call at once in this process (``workers = 0``)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as err:          # noqa: B036 - handed to the caller's future
            fut.set_exception(err)
        return fut


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def open_executor(workers: int | None = None, dask: str | None = None) -> Iterator[Executor]:
    """The executor for a sweep (see the module docstring); closed on exit."""
    n = default_workers() if workers is None else int(workers)
    if n < 0 or (dask is not None and n < 1):
        raise StudyError(f"--workers must be >= 1 (0: in this process, without Dask), got {n}")
    if dask is not None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise StudyError("--dask needs the distributed package: pip install "
                             "'rotor-gym[dask]'") from None
        if dask == "local":
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        else:
            cluster = None
            try:
                client = Client(dask, timeout=20)
            except OSError as err:
                raise StudyError(f"no Dask scheduler at {dask!r} ({err})") from None
        try:
            client.run(worker_setup)
            yield client.get_executor()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        return
    if n == 0:
        yield InProcessExecutor()
        return
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=worker_setup) as pool:
        yield pool
