"""The parallel runner: same results on every backend, per-task seeds, failures recorded."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest

from gearfault.parallel import (
    TaskFailedError,
    WorkerLostError,
    failures,
    run_tasks,
    task_seeds,
    values,
)


def seeded_task(task: int, seed: np.random.SeedSequence) -> tuple[int, float]:
    """Draws from the task's own generator; task 3 fails."""
    if task == 3:
        raise ValueError(f"task {task} refuses to run")
    rng = np.random.default_rng(seed)
    return task, float(rng.standard_normal(4).sum())


def slow_first(task: int) -> int:
    """Earlier tasks take longer, so completion order differs from task order."""
    time.sleep(0.02 * (4 - task))
    return task * task


def lyapunov_task(r: float) -> float:
    """A real workload: the logistic exponent at r."""
    from gearfault.simulator import reference_systems as rs
    from gearfault.simulator.lyapunov import lyapunov_map

    return lyapunov_map(rs.logistic, [0.3], [r], iterations=2000, transient=100).exponent


def _values(results: list) -> list:
    return [(r.index, r.ok, r.value, r.error) for r in results]


@pytest.fixture(scope="module")
def reference() -> list:
    return _values(
        run_tasks(seeded_task, range(8), seed=2024, backend="sequential", progress=False)
    )


def test_sequential_reference_is_right(reference: list) -> None:
    seeds = np.random.SeedSequence(2024).spawn(8)  # numpy's own spawn: the ground truth
    for index, ok, value, error in reference:
        if index == 3:
            assert not ok and error == "ValueError: task 3 refuses to run"
            continue
        assert ok and value[0] == index
        assert value[1] == float(np.random.default_rng(seeds[index]).standard_normal(4).sum())
    drawn = [v[2][1] for v in reference if v[1]]
    assert len(set(drawn)) == len(drawn)  # every task has its own stream


@pytest.mark.parametrize("workers", [1, 2])
def test_loky_matches_sequential(reference: list, workers: int) -> None:
    results = run_tasks(
        seeded_task, range(8), seed=2024, backend="loky", n_workers=workers, progress=False
    )
    assert _values(results) == reference


def test_dask_local_cluster_matches_sequential(reference: list) -> None:
    pytest.importorskip("distributed")
    results = run_tasks(
        seeded_task,
        range(8),
        seed=2024,
        backend="dask",
        n_workers=2,
        progress=False,
        local_cluster_kwargs={"processes": False},
    )
    assert _values(results) == reference


def test_dask_with_a_given_client(reference: list) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            results = run_tasks(
                seeded_task, range(8), seed=2024, backend="dask", scheduler=client, progress=False
            )
    assert _values(results) == reference


def test_order_kept_when_completion_order_differs() -> None:
    results = run_tasks(slow_first, range(5), backend="loky", n_workers=2, progress=False)
    assert values(results) == [0, 1, 4, 9, 16]
    assert all(r.seconds > 0.0 for r in results)


def test_real_workload_same_on_loky() -> None:
    rs_values = [2.8, 3.2, 4.0]
    seq = values(run_tasks(lyapunov_task, rs_values, backend="sequential", progress=False))
    par = values(run_tasks(lyapunov_task, rs_values, backend="loky", n_workers=2, progress=False))
    assert seq == par
    assert seq[0] == pytest.approx(np.log(0.8), abs=1e-6)


def test_failure_is_recorded_and_others_complete() -> None:
    results = run_tasks(seeded_task, range(6), seed=1, backend="loky", n_workers=2, progress=False)
    failed = failures(results)
    assert [r.index for r in failed] == [3]
    assert failed[0].error_type == "ValueError" and "refuses" in str(failed[0].error_message)
    assert sum(r.ok for r in results) == 5
    with pytest.raises(TaskFailedError, match="task 3 failed: ValueError"):
        values(results)


def killed_on_task_two(task: int) -> int:
    """Task 2 kills its own worker process, as the OOM killer or ``kill -9`` would."""
    import os
    import signal

    if task == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    return task


def test_a_killed_worker_is_one_clear_error_and_the_cli_says_it_in_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """joblib raised TerminatedWorkerError, which the CLI printed as a 38-line traceback, exit 1."""
    with pytest.raises(WorkerLostError, match=r"a worker process died \(TerminatedWorkerError"):
        run_tasks(killed_on_task_two, range(4), backend="loky", n_workers=2, progress=False)

    import gearfault.parallel as parallel
    from gearfault.cli import main

    def lost(*args: object, **kwargs: object) -> list:
        raise WorkerLostError("a worker process died (TerminatedWorkerError: …) after 1 of 2")

    monkeypatch.setattr(parallel, "_collect", lost)
    code = main(
        ["sweep", "--param", "backlash", "--from", "0", "--to", "5e-5", "--num", "2",
         "--workers", "2", "--no-progress", "--out", str(tmp_path / "sw")]
    )  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "gearfault: error: a worker process died" in err
    assert not (tmp_path / "sw").exists()


def test_task_seeds_are_reproducible_and_independent_of_reuse() -> None:
    root = np.random.SeedSequence(99)
    a = task_seeds(root, 4)
    b = task_seeds(root, 4)  # the same root object again: same children (spawn would advance)
    assert [s.generate_state(2).tolist() for s in a] == [s.generate_state(2).tolist() for s in b]
    assert [s.generate_state(2).tolist() for s in a] == [
        s.generate_state(2).tolist() for s in np.random.SeedSequence(99).spawn(4)
    ]
    assert len({tuple(s.generate_state(2)) for s in a}) == 4
    # task i gets child i whatever the number of tasks
    assert task_seeds(99, 10)[2].generate_state(2).tolist() == a[2].generate_state(2).tolist()


def test_without_seed_func_gets_the_task_only() -> None:
    assert values(run_tasks(abs, [-1, -2], backend="sequential", progress=False)) == [1, 2]
    assert run_tasks(abs, [], progress=False) == []


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            dict(backend="spark"),
            "backend = 'spark' is not allowed; choose one of ('loky', 'dask', 'sequential')",
        ),
        (dict(n_workers=0), "n_workers = 0 is out of range; allowed whole numbers >= 1"),
        (
            dict(scheduler="tcp://x:1"),
            "scheduler = 'tcp://x:1' is only used with backend='dask', got backend='loky'",
        ),
        (
            dict(seed=-1),
            "seed must be a non-negative integer or a numpy.random.SeedSequence, got -1",
        ),
    ],
)
def test_bad_arguments(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        run_tasks(abs, [1], progress=False, **kwargs)  # type: ignore[arg-type]
