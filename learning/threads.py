"""Thread control for the numerical kernels: a worker count and single-threaded BLAS.

The grid evaluator splits work into chunks run on a small thread pool (numpy releases the GIL
in its loops and in BLAS calls); inside it, and during GP fits (small matrices, where BLAS
threads only add synchronisation overhead on a busy machine), BLAS is held to one thread.
Results do not depend on the worker count: every chunk is computed the same way whatever
thread runs it.
"""

from __future__ import annotations

import contextlib
import os
from typing import Iterator

from graspchain.errors import InputError

try:  # a dependency of scikit-learn, so normally present
    from threadpoolctl import threadpool_limits as _threadpool_limits
except ImportError:  # pragma: no cover - fallback without thread control
    _threadpool_limits = None


def default_jobs() -> int:
    """Worker threads to use: the CPUs this process may run on, at most 4."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        n = os.cpu_count() or 1
    return max(1, min(4, n))


def resolve_jobs(n_jobs: int | None) -> int:
    """``n_jobs`` checked (a positive integer), or :func:`default_jobs` for ``None``."""
    if n_jobs is None:
        return default_jobs()
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs < 1:
        raise InputError(f"n_jobs: expected None or an integer >= 1, got {n_jobs!r}")
    return n_jobs


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Hold BLAS/OpenMP libraries to one thread inside the ``with`` block."""
    if _threadpool_limits is None:  # pragma: no cover
        yield
        return
    with _threadpool_limits(limits=1):
        yield
