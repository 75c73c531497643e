"""Run independent tasks in parallel: local processes (loky), a Dask cluster, or sequentially.

Every sweep and dataset job in gearfault is a list of independent runs mapped through
:func:`run_tasks`.  The guarantees, whatever the backend and the number of workers:

* **order** — results come back in task order;
* **seeds** — with ``seed`` given, task ``i`` receives child ``i`` of
  ``numpy.random.SeedSequence(seed)`` (the same as ``SeedSequence(seed).spawn(n)[i]``), so a
  task's random numbers depend only on the seed and its position, never on scheduling;
* **failures** — a task that raises is recorded as a failed :class:`TaskResult` with the
  exception type and message, and the other tasks go on;
* **lost workers** — a worker process that dies (killed by a signal, out of memory) ends the
  call with :class:`WorkerLostError`, saying how many tasks had finished: the process pool
  cannot tell which task it was running, so there is no result to record for it.

Backends go through joblib: ``"loky"`` (default; local worker processes), ``"dask"`` (joblib's
dask.distributed backend, on a scheduler address, an existing ``distributed.Client``, or an
in-process ``LocalCluster`` when neither is given) and ``"sequential"`` (in this process, no
pickling; for debugging and for tiny jobs).  A tqdm bar shows progress.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

__all__ = [
    "TaskFailedError",
    "TaskResult",
    "WorkerLostError",
    "failures",
    "run_tasks",
    "task_seeds",
    "values",
]

Backend = Literal["loky", "dask", "sequential"]
BACKENDS: tuple[str, ...] = ("loky", "dask", "sequential")


class TaskFailedError(RuntimeError):
    """Raised by :meth:`TaskResult.unwrap` for a failed task."""


class WorkerLostError(RuntimeError):
    """A worker process died while tasks were running (killed by a signal, out of memory)."""


def _worker_death_types() -> tuple[type[BaseException], ...]:
    """The exceptions by which joblib/loky and dask.distributed report a dead worker."""
    found: list[type[BaseException]] = []
    try:
        from joblib.externals.loky.process_executor import (
            BrokenProcessPool,
            TerminatedWorkerError,
        )

        found += [TerminatedWorkerError, BrokenProcessPool]
    except ImportError:  # pragma: no cover - joblib always ships loky
        pass
    try:
        from distributed.scheduler import KilledWorker

        found.append(KilledWorker)
    except ImportError:  # optional dependency
        pass
    return tuple(found)


@dataclass(frozen=True)
class TaskResult:
    """Outcome of one task.

    Attributes
    ----------
    index : int
        Position of the task in the input list.
    ok : bool
        True when the task returned normally.
    value : Any
        Its return value (None for a failed task).
    error_type : str or None
        Exception class name of a failed task.
    error_message : str or None
        Exception message of a failed task.
    seconds : float
        Wall-clock time of the task in its worker [s].
    """

    index: int
    ok: bool
    value: Any
    error_type: str | None
    error_message: str | None
    seconds: float

    @property
    def error(self) -> str | None:
        """``"Type: message"`` of a failed task, else None."""
        if self.ok:
            return None
        return f"{self.error_type}: {self.error_message}"

    def unwrap(self) -> Any:
        """The value, or :class:`TaskFailedError` naming the task and its error."""
        if not self.ok:
            raise TaskFailedError(f"task {self.index} failed: {self.error}")
        return self.value


def task_seeds(seed: int | np.random.SeedSequence, n_tasks: int) -> list[np.random.SeedSequence]:
    """The per-task seed sequences: child ``i`` of ``SeedSequence(seed)`` for task ``i``.

    Built directly from the spawn key, so the same ``SeedSequence`` object can be passed again
    (``spawn`` would advance it) and still give the same children.

    Parameters
    ----------
    seed : int or numpy.random.SeedSequence
        Root seed (a non-negative integer) or root sequence.
    n_tasks : int
        Number of tasks (>= 0).

    Returns
    -------
    list of numpy.random.SeedSequence
    """
    if isinstance(seed, np.random.SeedSequence):
        root = seed
    elif isinstance(seed, int | np.integer) and not isinstance(seed, bool) and seed >= 0:
        root = np.random.SeedSequence(int(seed))
    else:
        raise ValueError(
            f"seed must be a non-negative integer or a numpy.random.SeedSequence, got {seed!r}"
        )
    if isinstance(n_tasks, bool) or not isinstance(n_tasks, int) or n_tasks < 0:
        raise ValueError(f"n_tasks = {n_tasks!r} is out of range; allowed whole numbers >= 0")
    return [
        np.random.SeedSequence(
            entropy=root.entropy,
            spawn_key=(*root.spawn_key, i),
            pool_size=root.pool_size,
        )
        for i in range(n_tasks)
    ]


def _run_one(
    func: Callable[..., Any], index: int, task: Any, seed: np.random.SeedSequence | None
) -> TaskResult:
    """Run one task in a worker; an exception becomes a failed result."""
    start = time.perf_counter()
    try:
        value = func(task) if seed is None else func(task, seed)
    except Exception as exc:  # a failed run is recorded, the sweep goes on
        return TaskResult(
            index, False, None, type(exc).__name__, str(exc), time.perf_counter() - start
        )
    return TaskResult(index, True, value, None, None, time.perf_counter() - start)


def _progress_bar(total: int, enabled: bool, description: str | None) -> Any:
    from tqdm.auto import tqdm

    return tqdm(total=total, disable=not enabled, desc=description, unit="task")


def _check_workers(n_workers: int | None) -> int | None:
    if n_workers is None:
        return None
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise ValueError(f"n_workers = {n_workers!r} is out of range; allowed whole numbers >= 1")
    return n_workers


def run_tasks(
    func: Callable[..., Any],
    tasks: Iterable[Any],
    *,
    seed: int | np.random.SeedSequence | None = None,
    backend: Backend = "loky",
    n_workers: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    description: str | None = None,
    batch_size: int | Literal["auto"] = "auto",
    local_cluster_kwargs: dict[str, Any] | None = None,
) -> list[TaskResult]:
    """Map ``func`` over ``tasks`` on the chosen backend; results in task order.

    Parameters
    ----------
    func : callable
        ``func(task)``, or ``func(task, seed)`` when ``seed`` is given, with ``seed`` the task's
        ``numpy.random.SeedSequence`` (use ``numpy.random.default_rng(seed)``).  Must be
        picklable for the process backends (a module-level function; loky also takes lambdas
        and closures through cloudpickle).
    tasks : iterable
        The task arguments (materialised into a list).
    seed : int or numpy.random.SeedSequence, optional
        Root seed; task ``i`` gets child ``i`` (see :func:`task_seeds`).
    backend : {"loky", "dask", "sequential"}
        Where to run.
    n_workers : int, optional
        Worker processes (loky; default all cores) or workers of the local Dask cluster
        (default all cores), at most one per task; ignored for a given scheduler and for
        ``"sequential"``.
    scheduler : str or distributed.Client, optional
        Dask only: a scheduler address (``"tcp://host:8786"``) or a connected client.  None
        starts a ``LocalCluster`` for this call and closes it afterwards.
    progress : bool
        Show a tqdm progress bar.
    description : str, optional
        Label of the progress bar.
    batch_size : int or "auto"
        Tasks per dispatch (joblib's ``batch_size``); "auto" adapts to the task duration.
    local_cluster_kwargs : dict, optional
        Extra arguments of ``distributed.LocalCluster`` (e.g. ``processes=False`` for an
        in-process threaded cluster).  Defaults: one thread per worker, no dashboard.

    Returns
    -------
    list of TaskResult
        One per task, in task order.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r} is not allowed; choose one of {BACKENDS}")
    if not callable(func):
        raise ValueError(f"func must be callable, got {func!r}")
    workers = _check_workers(n_workers)
    if scheduler is not None and backend != "dask":
        raise ValueError(
            f"scheduler = {scheduler!r} is only used with backend='dask', got backend={backend!r}"
        )
    task_list = list(tasks)
    seeds: Sequence[np.random.SeedSequence | None] = (
        [None] * len(task_list) if seed is None else task_seeds(seed, len(task_list))
    )
    calls = [(i, t, s) for i, (t, s) in enumerate(zip(task_list, seeds, strict=True))]
    if not calls:
        return []
    with _progress_bar(len(calls), progress, description) as bar:
        if backend == "sequential":
            results = []
            for i, t, s in calls:
                results.append(_run_one(func, i, t, s))
                bar.update(1)
            return results
        if workers is not None:
            workers = min(workers, len(calls))  # no idle processes to start (1 000 would hang)
        if backend == "loky":
            stream = _joblib_stream(func, calls, workers or -1, "loky", batch_size, {})
            return _collect(stream, len(calls), bar)
        with ExitStack() as stack:
            client = _dask_client(stack, scheduler, workers, local_cluster_kwargs)
            stream = _joblib_stream(func, calls, -1, "dask", batch_size, {"client": client})
            return _collect(stream, len(calls), bar)


def _joblib_stream(
    func: Callable[..., Any],
    calls: list[tuple[int, Any, np.random.SeedSequence | None]],
    n_jobs: int,
    backend: str,
    batch_size: int | Literal["auto"],
    backend_params: dict[str, Any],
) -> Iterator[TaskResult]:
    import joblib

    with joblib.parallel_config(backend=backend, **backend_params):
        parallel = joblib.Parallel(
            n_jobs=n_jobs, return_as="generator_unordered", batch_size=batch_size
        )
        yield from parallel(joblib.delayed(_run_one)(func, i, t, s) for i, t, s in calls)


def _collect(stream: Iterator[TaskResult], total: int, bar: Any) -> list[TaskResult]:
    ordered: list[TaskResult | None] = [None] * total
    done = 0
    try:
        for result in stream:
            ordered[result.index] = result
            done += 1
            bar.update(1)
    except _worker_death_types() as exc:
        raise WorkerLostError(
            f"a worker process died ({type(exc).__name__}: killed by a signal, or out of "
            f"memory) after {done} of {total} tasks had finished"
        ) from exc
    missing = [i for i, r in enumerate(ordered) if r is None]
    if missing:
        raise RuntimeError(f"the backend returned no result for tasks {missing[:10]}")
    return [r for r in ordered if r is not None]


def _dask_client(
    stack: ExitStack,
    scheduler: Any,
    n_workers: int | None,
    local_cluster_kwargs: dict[str, Any] | None,
) -> Any:
    """A dask.distributed client: connect to ``scheduler`` or start a LocalCluster."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # optional dependency
        raise ValueError(
            "backend='dask' needs dask.distributed: pip install 'gearfault[dask]'"
        ) from exc
    if scheduler is None:
        options: dict[str, Any] = {
            "n_workers": n_workers or os.cpu_count() or 1,
            "threads_per_worker": 1,
            "dashboard_address": None,
        }
        options.update(local_cluster_kwargs or {})
        cluster = stack.enter_context(LocalCluster(**options))
        return stack.enter_context(Client(cluster))
    if isinstance(scheduler, str):
        return stack.enter_context(Client(scheduler))
    if isinstance(scheduler, Client):
        return scheduler
    raise ValueError(
        f"scheduler must be an address string or a distributed.Client, got {scheduler!r}"
    )


def values(results: Sequence[TaskResult]) -> list[Any]:
    """The values of all tasks, raising :class:`TaskFailedError` at the first failure."""
    return [r.unwrap() for r in results]


def failures(results: Sequence[TaskResult]) -> list[TaskResult]:
    """The failed results."""
    return [r for r in results if not r.ok]
