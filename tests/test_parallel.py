"""The one task loop (`snod_mujoco.parallel.loop`): the same results whatever the worker count,
and each `Retry` policy on real worker processes: a worker killed mid-task, a task that raises
once or always, the tasks not started cancelled when one fails fast."""

from __future__ import annotations

import os
import time
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import pytest

from snod_mujoco.core.errors import InputError
from snod_mujoco.parallel.loop import Retry, check_pool, open_pool

# The task functions run in spawned workers, which import this module by name (the parent's
# sys.path is theirs). A task is (what, folder, key): `folder` holds a marker per attempt.


def _mark(folder: str, key: int) -> int:
    """Count this attempt of task `key` (a file per attempt); returns how many came before."""
    before = len(list(Path(folder).glob(f"{key}.*")))
    Path(folder, f"{key}.{os.getpid()}.{time.monotonic_ns()}").touch()
    return before


def work(task: tuple[str, str, int]) -> int:
    what, folder, key = task
    before = _mark(folder, key)
    if what == "die" or (what == "die_once" and before == 0):
        time.sleep(1.0)  # the other tasks finish first: the pool had started
        os._exit(3)
    if what == "raise" or (what == "raise_once" and before == 0):
        raise ValueError(f"task {key} raised")
    if what == "slow":
        time.sleep(0.3)
    return key * key


def attempts(folder: Path, key: int) -> int:
    return len(list(folder.glob(f"{key}.*")))


def run(tasks, workers: int, retry: Retry) -> dict[int, object]:
    got: dict[int, object] = {}

    def sink(task, result) -> None:
        assert task[2] not in got, "a task sunk twice"
        got[task[2]] = result

    with open_pool("local", workers) as pool:
        pool.run(work, tasks, sink, retry)
    return got


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_every_task_is_sunk_once_with_its_result_whatever_the_worker_count(tmp_path, workers):
    tasks = [("ok", str(tmp_path), k) for k in range(11)]
    assert run(tasks, workers, Retry()) == {k: k * k for k in range(11)}


def test_a_task_whose_worker_dies_runs_once_more_on_a_new_pool(tmp_path) -> None:
    tasks = [("ok", str(tmp_path), 0), ("die_once", str(tmp_path), 1), ("ok", str(tmp_path), 2)]
    assert run(tasks, 2, Retry(attempts=2)) == {0: 0, 1: 1, 2: 4}
    assert attempts(tmp_path, 1) == 2 and attempts(tmp_path, 0) == 1


def test_a_task_whose_worker_always_dies_is_recorded_or_raised(tmp_path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    recorded = run(
        [("ok", str(tmp_path / "a"), 0), ("die", str(tmp_path / "a"), 1)],
        2,
        Retry(attempts=2, record=True),
    )
    assert recorded[0] == 0 and isinstance(recorded[1], BrokenProcessPool)
    assert attempts(tmp_path / "a", 1) == 2
    with pytest.raises(BrokenProcessPool):
        run([("ok", str(tmp_path / "b"), 0), ("die", str(tmp_path / "b"), 1)], 2, Retry())
    assert attempts(tmp_path / "b", 1) == 1


def test_a_pool_whose_workers_die_before_any_task_finishes_is_an_error(tmp_path) -> None:
    with pytest.raises(RuntimeError, match="died before finishing any task"):
        run([("die", str(tmp_path), 0)], 2, Retry(attempts=2, record=True))


@pytest.mark.parametrize("workers", [1, 2])
def test_a_task_that_raises_is_retried_only_with_errors(tmp_path, workers) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    tasks = [("raise_once", str(tmp_path / "a"), 5)]
    assert run(tasks, workers, Retry(attempts=2, errors=True)) == {5: 25}
    with pytest.raises(ValueError, match="task 5 raised"):
        run([("raise_once", str(tmp_path / "b"), 5)], workers, Retry(attempts=2))
    assert attempts(tmp_path / "b", 5) == 1
    failed = run([("raise", str(tmp_path / "b"), 6)], workers, Retry(2, errors=True, record=True))
    assert isinstance(failed[6], ValueError) and attempts(tmp_path / "b", 6) == 2


def test_failing_fast_cancels_the_tasks_not_started_and_sinks_the_finished(tmp_path) -> None:
    tasks = [("raise", str(tmp_path), 0)] + [("slow", str(tmp_path), k) for k in range(1, 30)]
    got: dict[int, object] = {}
    with pytest.raises(ValueError), open_pool("local", 2) as pool:
        pool.run(work, tasks, lambda task, result: got.__setitem__(task[2], result), Retry())
    started = [k for k in range(1, 30) if attempts(tmp_path, k)]
    assert len(started) < 10  # at most 2 per worker in flight when task 0 raised
    assert all(got[k] == k * k for k in got) and set(got) <= set(started)


@pytest.mark.parametrize(
    ("backend", "workers", "timeout", "field"),
    [
        ("dask", 1, 30, "backend"),
        ("local", 0, 30, "workers"),
        ("local", 1.5, 30, "workers"),
        ("ray", 1, 0, "connect_timeout"),
        ("ray", 1, float("nan"), "connect_timeout"),
    ],
)
def test_bad_pool_options_are_input_errors_naming_the_caller(backend, workers, timeout, field):
    with pytest.raises(InputError) as err:
        check_pool("run_thing", backend, workers, timeout)
    assert (err.value.file, err.value.field) == ("run_thing", field)
