"""Run independent tasks on worker processes (the default) or on a Ray cluster.

Dataset jobs and evaluation protocols (validation trials, grid baselines, benchmark seeds) are
lists of independent, seeded tasks. :func:`imap_unordered` runs ``func(arg)`` for every ``arg``
and yields ``(arg, result)`` pairs as they complete:

- ``backend="local"``: in this process for ``workers=1``, else a spawn-context process pool;
- ``backend="ray"``: Ray tasks (``pip install graspchain[ray]``) on the cluster at ``address``,
  or on a local ``ray.init()`` with ``workers`` CPUs when no address is given. A task whose worker
  dies is retried by Ray (``max_retries``); since every task is a pure function of its argument,
  a retry returns the same bytes and nothing is lost or duplicated.

``init(*init_args)`` builds the per-process context (e.g. a pybullet ``World``) once per worker
process; ``func(ctx, arg)`` receives it. Results travel back to the caller, which does all the
writing, so a cluster needs no shared filesystem.
"""

from __future__ import annotations

from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from typing import Any, Callable, Iterable, Iterator

from graspchain.errors import GraspchainError, InputError

BACKENDS = ("local", "ray")
_CTX: dict[Any, Any] = {}


def _context(init: Callable | None, init_args: tuple) -> Any:
    key = (init, init_args)
    if key not in _CTX:
        _CTX.clear()  # one context per process: a new job replaces the old one
        _CTX[key] = init(*init_args) if init is not None else None
    return _CTX[key]


def _call(func: Callable, init: Callable | None, init_args: tuple, arg: Any) -> Any:
    return func(_context(init, init_args), arg)


def _local(func, args, workers, init, init_args) -> Iterator[tuple[Any, Any]]:
    if workers <= 1:
        for arg in args:
            yield arg, _call(func, init, init_args, arg)
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        todo = iter(args)
        running = {}
        for arg in todo:  # keep at most 2 tasks per worker in flight
            running[pool.submit(_call, func, init, init_args, arg)] = arg
            if len(running) >= 2 * workers:
                break
        while running:
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                arg = running.pop(fut)
                yield arg, fut.result()
                nxt = next(todo, _END)
                if nxt is not _END:
                    running[pool.submit(_call, func, init, init_args, nxt)] = nxt


_END = object()


def _reachable(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast on a cluster address nobody listens at (``ray.init`` retries for minutes)."""
    import socket

    if address == "auto":
        return
    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise InputError(f"--address: expected HOST:PORT, ray://HOST:PORT or auto, got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise InputError(f"--address {address}: no Ray cluster answers there ({exc.strerror or exc})") from None


def _ray(func, args, workers, init, init_args, address, max_retries) -> Iterator[tuple[Any, Any]]:
    try:
        import ray
    except ImportError:
        raise InputError("--backend ray: Ray is not installed (pip install 'graspchain[ray]')") from None
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                  "configure_logging": False}
        if address:
            kwargs["address"] = address
        else:
            kwargs["num_cpus"] = max(1, workers)
        try:
            ray.init(**kwargs)
        except ConnectionError as exc:
            raise InputError(f"--address {address}: cannot connect to a Ray cluster ({exc})") from None
    remote = ray.remote(max_retries=max_retries, retry_exceptions=False)(_call)
    pending = {}
    args = list(args)
    limit = 2 * max(1, int(ray.cluster_resources().get("CPU", workers)))
    it = iter(args)
    for arg in it:
        pending[remote.remote(func, init, init_args, arg)] = arg
        if len(pending) >= limit:
            break
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            arg = pending.pop(ref)
            try:
                result = ray.get(ref)
            except ray.exceptions.RayError as exc:
                raise GraspchainError(f"Ray task for {arg!r} failed after {max_retries} retries: "
                                      f"{exc.__class__.__name__}") from None
            yield arg, result
            nxt = next(it, _END)
            if nxt is not _END:
                pending[remote.remote(func, init, init_args, nxt)] = nxt


def check_backend(backend: str = "local", workers: int = 1, address: str | None = None) -> None:
    """Raise :class:`InputError` for a bad backend, worker count or unreachable Ray address
    (call before writing anything)."""
    if backend not in BACKENDS:
        raise InputError(f"--backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
    if workers < 1:
        raise InputError(f"--workers: expected a positive integer, got {workers}")
    if address and backend != "ray":
        raise InputError("--address is only used with --backend ray")
    if address:
        _reachable(address)


def imap_unordered(func: Callable[[Any, Any], Any], args: Iterable, *, workers: int = 1, backend: str = "local",
                   address: str | None = None, init: Callable | None = None, init_args: tuple = (),
                   max_retries: int = 3) -> Iterator[tuple[Any, Any]]:
    """Yield ``(arg, func(ctx, arg))`` for every ``arg`` as results arrive (see the module doc).

    ``func`` and ``init`` must be module-level functions (they are sent by reference)."""
    check_backend(backend, workers, address)
    if backend == "ray":
        return _ray(func, args, workers, init, init_args, address, max_retries)
    return _local(func, args, workers, init, init_args)


def imap_ordered(func: Callable[[Any, Any], Any], args: Iterable, **kwargs) -> Iterator[tuple[Any, Any]]:
    """:func:`imap_unordered`, but yields ``(arg, result)`` in the order of ``args`` (results
    that arrive early wait), so what a caller writes from them does not depend on the backend."""
    args = list(args)
    done: dict[int, Any] = {}
    nxt = 0
    for (i, _), result in imap_unordered(_indexed, [(i, (func, a)) for i, a in enumerate(args)], **kwargs):
        done[i] = result
        while nxt in done:
            yield args[nxt], done.pop(nxt)
            nxt += 1


def _indexed(ctx: Any, task: tuple) -> Any:
    _, (func, arg) = task
    return func(ctx, arg)

