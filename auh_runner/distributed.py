"""Backends that run many independent tasks: local processes (default) or a Ray cluster.

One code path for both: a task is a picklable function applied to one item; :func:`map_unordered` yields
``(index, result)`` as tasks finish, and the caller (a BEM build, a training sweep, an evaluation) caches and
assembles the results itself, on the driver. Workers therefore need no shared file system: on a real cluster
every node only needs the same ``auh-recovery`` install.

Failures: a task that raises is retried up to ``max_retries`` times on either backend; on Ray a task whose
worker process or node dies is retried as well (Ray's own ``max_retries`` for system failures). Whatever had
finished before an unrecoverable failure has already been handed to the caller, so a rerun resumes. Bad input
(``ValueError``, ``TypeError``, ``FileNotFoundError`` from the task) is not retried: the same input fails the
same way, so the error reaches the caller at once, unchanged, as if the task had run here.

This module is infrastructure shared by :mod:`hydro` and :mod:`agents`; it imports Ray only when asked for it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any

BACKENDS = ("local", "ray")
"""The values of every command's ``--backend``."""
INSTALL_HINT = ("Ray is not installed; `--backend ray` needs the optional extra: "
                "pip install 'auh-recovery[distributed]' (from a checkout: pip install -e '.[distributed]'), "
                "or use --backend local")
DEFAULT_MAX_RETRIES = 2
"""Retries of a failed task before the run stops with its error."""
RAY_ADDRESS_ENV = "RAY_ADDRESS"
INPUT_ERRORS = (ValueError, TypeError, FileNotFoundError)
"""Exceptions that say the task's input is wrong: raised to the caller as they are, never retried."""


class BackendUnavailableError(RuntimeError):
    """The asked-for backend cannot run here (Ray not installed); the message says how to install it."""


class TaskFailedError(RuntimeError):
    """A task kept failing after its retries; ``item`` names it."""

    def __init__(self, label: str, attempts: int, cause: BaseException) -> None:
        super().__init__(f"task {label} failed {attempts} time(s); last error: {type(cause).__name__}: {cause}")
        self.label = label


def check_backend(backend: str) -> None:
    """Raise ``ValueError`` for an unknown backend and :class:`BackendUnavailableError` if Ray is missing."""
    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r}; allowed: {list(BACKENDS)}")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError as exc:
            raise BackendUnavailableError(INSTALL_HINT) from exc


@contextlib.contextmanager
def ray_session(address: str | None = None, num_cpus: int | None = None) -> Iterator[Any]:
    """Connect to Ray for the duration of the block; yield the ``ray`` module.

    Parameters
    ----------
    address : str, optional
        A running cluster (``ray://host:10001`` for Ray Client, ``host:6379`` or ``auto`` on a cluster node).
        Default: the ``RAY_ADDRESS`` environment variable, and without it a private local instance.
    num_cpus : int, optional
        CPUs of a private local instance (default: all of this machine's).

    A session that is already connected (``ray.init`` called by the user or by a test) is reused and left open.
    """
    check_backend("ray")
    import ray

    if ray.is_initialized():
        yield ray
        return
    addr = address or os.environ.get(RAY_ADDRESS_ENV) or None
    kwargs: dict[str, Any] = {"address": addr, "log_to_driver": False}
    if addr is None:
        kwargs.update(num_cpus=num_cpus, include_dashboard=False)
    ray.init(**kwargs)
    try:
        yield ray
    finally:
        ray.shutdown()


def _attempt(fn: Callable[[Any], Any], item: Any, label: str, max_retries: int) -> Any:
    """Run ``fn(item)``, retrying exceptions up to ``max_retries`` times (the local backend's retry)."""
    for k in range(max_retries + 1):
        try:
            return fn(item)
        except INPUT_ERRORS:
            raise
        except Exception as exc:  # noqa: BLE001 - any other task error is retried, then reported with its label
            if k == max_retries:
                raise TaskFailedError(label, k + 1, exc) from exc
    raise AssertionError("unreachable")


class _InputError:
    """An input error carried back from a Ray task as a value (so that Ray does not retry it)."""

    def __init__(self, exc: BaseException) -> None:
        self.exc = exc


def limit_threads(n: int) -> None:
    """Keep this worker process's numba and BLAS/OpenMP thread pools to ``n`` threads (its share of the CPUs).

    Without it every worker runs a pool as wide as the machine: two Ray workers stepping environments
    each ran 2 numba threads on 2 CPUs and spent their time spinning in the kernel (trainings 4× slower).
    """
    import numba
    from threadpoolctl import threadpool_limits

    numba.set_num_threads(max(1, min(int(n), int(numba.config.NUMBA_NUM_THREADS))))  # type: ignore[attr-defined]
    threadpool_limits(limits=max(1, int(n)))


@dataclasses.dataclass(frozen=True)
class _Limited:
    """``fn`` run with :func:`limit_threads` (the worker-side wrapper of every task)."""

    fn: Callable[[Any], Any]
    threads: int

    def __call__(self, item: Any) -> Any:
        limit_threads(self.threads)
        return self.fn(item)


def _call(fn: Callable[[Any], Any], item: Any) -> Any:
    """The Ray task: one item through ``fn`` (``fn`` arrives through the object store)."""
    try:
        return fn(item)
    except INPUT_ERRORS as exc:
        return _InputError(exc)


def map_unordered(fn: Callable[[Any], Any], items: Sequence[Any], backend: str = "local", jobs: int = 1,
                  address: str | None = None, cpus_per_task: float = 1.0, max_retries: int = DEFAULT_MAX_RETRIES,
                  labels: Sequence[str] | None = None) -> Iterator[tuple[int, Any]]:
    """Apply ``fn`` to every item; yield ``(index, result)`` in the order the tasks finish.

    Parameters
    ----------
    fn : callable
        A picklable function of one item (a module-level function or a ``functools.partial`` of one).
    items : sequence
        The tasks' inputs (picklable).
    backend : {"local", "ray"}
        ``local``: ``jobs`` processes on this machine; ``ray``: one Ray task per item. Workers keep their thread
        pools to their share of the CPUs (:func:`limit_threads`); ``jobs = 1`` runs here and leaves them be.
    jobs : int
        Local processes (``jobs = 1``: in this process, one item after another).
    address : str, optional
        The Ray cluster (see :func:`ray_session`).
    cpus_per_task : float
        CPUs each Ray task reserves (Ray limits its BLAS/OpenMP threads to them).
    max_retries : int
        Retries of a task that raises (and on Ray of one whose worker dies) before :class:`TaskFailedError`.
    labels : sequence of str, optional
        Names of the items for error messages (default: their index).
    """
    check_backend(backend)
    if max_retries < 0:
        raise ValueError(f"max_retries = {max_retries}; allowed: ≥ 0")
    if jobs < 1:
        raise ValueError(f"jobs = {jobs}; allowed: ≥ 1")
    names = [str(i) for i in range(len(items))] if labels is None else [str(s) for s in labels]
    if not items:
        return
    if backend == "ray":
        yield from _map_ray(_Limited(fn, max(1, math.ceil(cpus_per_task))), items, address, cpus_per_task,
                            max_retries, names)
        return
    if jobs == 1:
        for i, it in enumerate(items):
            yield i, _attempt(fn, it, names[i], max_retries)
        return
    from joblib import Parallel, delayed

    limited = _Limited(fn, max(1, (os.cpu_count() or 1) // jobs))
    # Each task carries only its own item: a closure over ``items`` was pickled whole for every dispatch
    # (0.18 MB and ~37 ms of CPU per piece for the 4 089 pieces of the default BEM build, ~15 % of it).
    yield from Parallel(n_jobs=jobs, return_as="generator_unordered")(
        delayed(_indexed)(i, limited, items[i], names[i], max_retries) for i in range(len(items)))


def _indexed(i: int, fn: Callable[[Any], Any], item: Any, label: str, max_retries: int) -> tuple[int, Any]:
    """One local task: ``(i, fn(item))`` with the local retries (module level, so it pickles by reference)."""
    return i, _attempt(fn, item, label, max_retries)


def _map_ray(fn: Callable[[Any], Any], items: Sequence[Any], address: str | None, cpus_per_task: float,
             max_retries: int, names: Sequence[str]) -> Iterator[tuple[int, Any]]:
    with ray_session(address) as ray:
        remote = ray.remote(_call).options(num_cpus=cpus_per_task, max_retries=max_retries, retry_exceptions=True)
        fn_ref = ray.put(fn)
        pending = {remote.remote(fn_ref, it): i for i, it in enumerate(items)}
        try:
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                i = pending.pop(done[0])
                try:
                    result = ray.get(done[0])
                except Exception as exc:  # noqa: BLE001 - RayTaskError wraps the task's own exception
                    cause = getattr(exc, "cause", None) or exc
                    raise TaskFailedError(names[i], max_retries + 1, cause) from exc
                if isinstance(result, _InputError):
                    raise result.exc
                yield i, result
        finally:
            for ref in pending:  # a stopped run (error, Ctrl-C) cancels what has not finished
                ray.cancel(ref)
