"""The one loop that runs tasks on local processes or on Ray (campaigns and maps).

    with open_pool("local", workers=2) as pool:       # "ray": started or joined here
        pool.run(fn, tasks, sink, Retry(attempts=2, errors=True, record=True))

A task is plain data and `fn(task)` a module-level function (pickled by reference), run in a
worker process; `sink(task, result)` is called in this process for each task as it finishes, in
the order of completion. The backends:

- "local", 1 worker: every task in this process, one after the other;
- "local", N workers: a `ProcessPoolExecutor` of N processes (`START_METHOD`, spawn), at most
  2 N tasks in flight, so that a broken pool (a worker killed) costs only the tasks it held:
  they are retried on a new pool. A pool that breaks before any task has finished is an error
  (the workers cannot start, e.g. a script without an `if __name__ == "__main__":` guard);
- "ray": Ray tasks on the instance `cluster.ray_session` started or joined, a window of twice
  the cluster's CPUs in flight; Ray itself retries (`max_retries`, `retry_exceptions`).

`Retry` says what happens to a task whose worker dies, or that raises: run again up to
`attempts` times, then either handed to the sink as its result (`record`: a campaign's failed
rows) or raised, ending the run (a map fails fast). On an error or an interrupt the tasks not
started are cancelled and the exception goes on; local processes finish their running tasks
first, and those results are still sunk, while Ray's running tasks are cancelled. Results
never depend on the backend, the worker count or the order of completion as long as `fn` is
deterministic: the loop only moves them.
"""

from __future__ import annotations

import contextlib
import dataclasses
import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from snod_mujoco.core.errors import InputError
from snod_mujoco.parallel.cluster import CONNECT_TIMEOUT, check_timeout, ray_session

BACKENDS = ("local", "ray")
START_METHOD = "spawn"  # pyarrow (and Ray) keep threads: a fork could inherit a held lock

Sink = Callable[[Any, Any], None]  # sink(task, result, or the exception when `Retry.record`)


@dataclasses.dataclass(frozen=True)
class Retry:
    """What the loop does with a task that does not give a result.

    Attributes:
        attempts: runs of a task at most when its worker dies (or, with `errors`, when it
            raises); 1: never run again.
        errors: also run again a task that raised (False: only a dead worker's).
        record: after the last attempt, hand the exception to the sink as the task's result
            (True) or raise it, ending the run (False).
    """

    attempts: int = 1
    errors: bool = False
    record: bool = False


def check_pool(where: str, backend: object, workers: object, connect_timeout: object) -> float:
    """The pool options of a runner checked: InputError naming `where` and the field (`backend`,
    `workers`, `connect_timeout`); returns the timeout as a float [s]."""
    if backend not in BACKENDS:
        raise InputError(where, "backend", f"{backend!r} is not one of {', '.join(BACKENDS)}")
    if not (isinstance(workers, int) and workers >= 1):
        raise InputError(where, "workers", f"{workers!r} must be an integer >= 1")
    return check_timeout(connect_timeout, where, "connect_timeout")


@dataclasses.dataclass(frozen=True)
class Pool:
    """Where tasks run (`open_pool` makes one): the backend, its worker count, how local
    processes start, and the ray module when the backend is "ray"."""

    backend: str
    workers: int
    start_method: str = START_METHOD
    ray: Any = None

    def run(
        self, fn: Callable[[Any], Any], tasks: Sequence[Any], sink: Sink, retry: Retry = Retry()
    ) -> None:
        """Run `fn(task)` for every task, `sink(task, result)` here as each finishes (module
        docstring); returns when all have been sunk."""
        if self.backend == "ray":
            _run_ray(self.ray, fn, tasks, sink, retry, self.workers)
        elif self.workers == 1:
            _run_here(fn, tasks, sink, retry)
        else:
            _run_processes(fn, tasks, sink, retry, self.workers, self.start_method)


@contextlib.contextmanager
def open_pool(
    backend: str,
    workers: int,
    address: str | None = None,
    connect_timeout: float = CONNECT_TIMEOUT,
    start_method: str = START_METHOD,
) -> Iterator[Pool]:
    """A `Pool` for the block. For "ray" this starts a local instance of `workers` CPUs or
    joins the cluster at `address` (`cluster.ray_session`: InputError when none answers within
    `connect_timeout` [s]) and shuts it down after the block if it started it: enter it before
    writing anything."""
    if backend == "ray":
        with ray_session(workers, address, connect_timeout) as ray:
            yield Pool(backend, workers, start_method, ray)
    else:
        yield Pool(backend, workers, start_method)


def _run_here(fn: Callable[[Any], Any], tasks: Sequence[Any], sink: Sink, retry: Retry) -> None:
    """Every task in this process, in order (no worker can die here: `attempts` counts only
    with `errors`)."""
    runs = retry.attempts if retry.errors else 1
    for task in tasks:
        for attempt in range(1, runs + 1):
            try:
                result = fn(task)
                break
            except Exception as err:
                if attempt == runs and not retry.record:
                    raise
                result = err
        sink(task, result)


_NO_WORKERS = (
    "the worker processes died before finishing any task (a script that runs a campaign or a "
    "map with workers > 1 needs an `if __name__ == '__main__':` guard)"
)


def _run_processes(
    fn: Callable[[Any], Any],
    tasks: Sequence[Any],
    sink: Sink,
    retry: Retry,
    workers: int,
    start_method: str,
) -> None:
    """The tasks on a process pool, at most 2 per worker in flight; a pool that breaks is
    replaced and the tasks it held are retried (module docstring)."""
    queue = [(task, 1) for task in reversed(tasks)]  # (task, its attempt); popped: in order
    context = multiprocessing.get_context(start_method)
    finished = False
    while queue:
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
        running: dict[Any, tuple[Any, int]] = {}
        broken = False
        try:
            while (queue or running) and not broken:
                while queue and len(running) < 2 * workers:
                    task, attempt = queue.pop()
                    running[pool.submit(fn, task)] = (task, attempt)
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    task, attempt = running.pop(future)
                    try:
                        result = future.result()
                    except BrokenProcessPool as err:
                        if not finished:
                            raise RuntimeError(_NO_WORKERS) from err
                        broken = True
                        _again(queue, task, attempt, err, sink, retry, died=True)
                    except Exception as err:
                        _again(queue, task, attempt, err, sink, retry, died=False)
                    else:
                        finished = True
                        sink(task, result)
            for task, attempt in running.values():  # the pool broke under them
                _again(queue, task, attempt, BrokenProcessPool("worker died"), sink, retry, True)
        except BaseException:  # an error or an interrupt: keep what the running tasks finish
            pool.shutdown(wait=True, cancel_futures=True)
            for future, (task, _) in running.items():
                if future.done() and not future.cancelled() and future.exception() is None:
                    sink(task, future.result())
            raise
        pool.shutdown(wait=True)


def _again(
    queue: list, task: Any, attempt: int, err: BaseException, sink: Sink, retry: Retry, died: bool
) -> None:
    """A task that failed: queued for another attempt, sunk with its error, or the error
    raised, as `retry` says."""
    if (died or retry.errors) and attempt < retry.attempts:
        queue.append((task, attempt + 1))
    elif retry.record:
        sink(task, err)
    else:
        raise err


def _run_ray(
    ray: Any, fn: Callable[[Any], Any], tasks: Sequence[Any], sink: Sink, retry: Retry, workers: int
) -> None:
    """The tasks as Ray tasks, at most twice the cluster's CPUs in flight; Ray retries a task
    whose worker dies (and, with `retry.errors`, one that raises)."""
    remote = ray.remote(max_retries=retry.attempts - 1, retry_exceptions=retry.errors)(fn)
    queue = list(reversed(tasks))
    running: dict[Any, Any] = {}
    window = 2 * max(workers, int(ray.cluster_resources().get("CPU", workers)))
    try:
        while queue or running:
            while queue and len(running) < window:
                task = queue.pop()
                running[remote.remote(task)] = task
            done, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
            for ref in done:
                task = running.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as err:  # after Ray's retries
                    if not retry.record:
                        raise
                    result = getattr(err, "cause", None) or err
                sink(task, result)
    finally:
        # Only the tasks still running (an error or an interrupt): force-cancelling finished
        # ones crashes Ray's core worker now and then ("Tried to complete task that was not
        # pending"), which took the whole process down with exit status 1.
        with contextlib.suppress(Exception):
            for ref in running:
                ray.cancel(ref, force=True)
