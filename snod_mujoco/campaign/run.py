"""Running a campaign: every (sample, variant) pair, on local processes or on Ray.

One task is one sample: its scenario is drawn once and every variant still to do runs on it back
to back, so the world is built once per sample (`Episode.load` reuses it when only the controller
side differs). Tasks are plain data (`Task`: the campaign file's path, text and sha256, a sample
index, variant names); each worker process keeps the campaign it loaded and the last `Episode`.

    folder = run_campaign(load_campaign("scenarios/campaigns/head_on.toml"), workers=2)

Failures: a variant whose run raises is retried once on a freshly built world, then reported as
a `failed` row with the error; a task that raises as a whole (the sample cannot be drawn, a worker
dies) is retried once more (`TASK_RETRY`, through `parallel.loop`: local processes resubmit it,
Ray's `max_retries`), then every variant it had left becomes a failed row. Nothing is dropped.

Determinism: a row depends only on (campaign file, sample, variant), never on the backend, the
worker count or the order of completion; `results.read_rows` sorts them. A variant whose
controller is a peer planner (`baselines.PEERS`) runs in navground (`baselines.run_peer`), also
deterministic, on the same drawn sample. Only `wall_time` (and the copy of it inside
`metrics_json`) differs between two runs.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import hashlib
import json
import os
import signal
import tempfile
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from snod_mujoco.campaign.results import (
    RowStore,
    episode_row,
    failed_row,
    read_rows,
)
from snod_mujoco.campaign.summary import write_summary
from snod_mujoco.core.errors import InputError, Interrupted
from snod_mujoco.core.provenance import provenance
from snod_mujoco.io.outputs import check_folder
from snod_mujoco.parallel.cluster import CONNECT_TIMEOUT
from snod_mujoco.parallel.loop import BACKENDS, START_METHOD, Retry, check_pool, open_pool
from snod_mujoco.parallel.progress import Progress

__all__ = [
    "BACKENDS",  # re-exported: the backends a campaign runs on are the pool's
    "RUNS_DIR",
    "TASK_RETRY",
    "Task",
    "file_digest",
    "identity",
    "run_campaign",
    "run_task",
    "task_failed_rows",
]

RUNS_DIR = Path("runs") / "campaigns"
# A task that raises as a whole (or whose worker dies) runs at most twice, then its variants are
# failed rows: a campaign never stops for one sample.
TASK_RETRY = Retry(attempts=2, errors=True, record=True)


@dataclasses.dataclass(frozen=True)
class Task:
    """One sample's work, as plain data.

    Attributes:
        path: the campaign file (read when it still has `sha256`, else `text` is used).
        text: the campaign file's text (lets a worker without the file, e.g. on a Ray cluster,
            load the same campaign).
        sha256: hex digest of the file's bytes.
        index: the sample index.
        variants: names of the variants to run on it (those without a row yet).
    """

    path: str
    text: str
    sha256: str
    index: int
    variants: tuple[str, ...]


def file_digest(path: str | os.PathLike) -> str:
    """sha256 of a file's bytes, as hex."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


_cache: dict[str, Any] = {}  # per process: the loaded campaign and the last Episode


def _campaign(task: Task):
    """The task's campaign, loaded once per process (from the file if unchanged, else from
    the text carried by the task, written under the same file name)."""
    from snod_mujoco.campaign import load_campaign

    if _cache.get("sha256") != task.sha256:
        path = Path(task.path)
        if path.is_file() and file_digest(path) == task.sha256:
            campaign = load_campaign(path)
        else:
            with tempfile.TemporaryDirectory() as tmp:
                copy = Path(tmp) / path.name
                copy.write_text(task.text, encoding="utf-8")
                campaign = load_campaign(copy)
        _cache.update(sha256=task.sha256, campaign=campaign)
    return _cache["campaign"]


def _run_variant(scenario, fresh: bool) -> dict[str, Any]:
    """The metrics of one episode, on the cached world unless `fresh`; a peer planner
    (`baselines.PEERS`) runs in its own simulator (`baselines.run_peer`), the cache untouched."""
    from snod_mujoco.baselines import is_peer, run_peer
    from snod_mujoco.sim import Episode

    if is_peer(scenario.controller):
        return run_peer(scenario, scenario.controller)
    episode = _cache.pop("episode", None)
    episode = Episode(scenario) if fresh or episode is None else episode.load(scenario)
    metrics = episode.run().metrics
    _cache["episode"] = episode  # kept only after a run that did not raise
    return metrics


def _family(campaign) -> str:
    return str(getattr(campaign.family, "name", campaign.family))


def identity(campaign, digest: str, index: int, variant, scenario=None) -> dict[str, Any]:
    """The key and identity columns of a row."""
    params = None if scenario is None else dataclasses.asdict(scenario.controller_params)
    return {
        "campaign": campaign.name,
        "family": _family(campaign),
        "campaign_sha256": digest,
        "sample": int(index),
        "variant": variant.name,
        "controller": variant.controller,
        "variant_params": json.dumps(dict(variant.params)),
        "controller_params": None if params is None else json.dumps(params),
    }


def run_task(task: Task) -> list[dict[str, Any]]:
    """Run the task's variants on its sample; one row each, failed rows included. Raises only
    when the sample itself cannot be drawn (or the campaign loaded)."""
    from snod_mujoco.campaign import sample

    campaign = _campaign(task)
    drawn = sample(campaign, task.index)
    variants = {v.name: v for v in campaign.variants}
    rows = []
    for name in task.variants:
        variant = variants[name]
        scenario, error = None, None
        for attempt in range(2):  # one retry, on a freshly built world
            try:
                scenario = variant.apply(drawn.scenario)
                metrics = _run_variant(scenario, fresh=attempt > 0)
                ident = identity(campaign, task.sha256, task.index, variant, scenario)
                rows.append(episode_row(ident, drawn.params, metrics))
                break
            except Exception as err:  # reported in the row, never dropped
                error = err
        else:
            ident = identity(campaign, task.sha256, task.index, variant, scenario)
            rows.append(failed_row(ident, drawn.params, error))
    return rows


def task_failed_rows(campaign, task: Task, error: BaseException) -> list[dict[str, Any]]:
    """Failed rows for every variant of a task that raised as a whole."""
    variants = {v.name: v for v in campaign.variants}
    return [
        failed_row(identity(campaign, task.sha256, task.index, variants[n]), None, error)
        for n in task.variants
    ]


@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM raises `errors.Interrupted` (a KeyboardInterrupt) while a campaign runs, so
    buffered rows are written; its `exit_status` is 143."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Interrupted(signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_campaign(
    campaign,
    *,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
    out_dir: str | os.PathLike = RUNS_DIR,
    progress: bool = True,
    samples: int | None = None,
    fresh: bool = False,
    batch_rows: int = 64,
    start_method: str = START_METHOD,
    variants: Sequence[str] | None = None,
    connect_timeout: float = CONNECT_TIMEOUT,
) -> Path:
    """Run every (sample < samples, variant) pair of a campaign that has no row yet, and write
    the rows and the summary under `out_dir/<campaign.name>/`; returns that folder.

    Args:
        campaign: a loaded `Campaign` (its `source` is the file whose sha256 keys the results).
        workers: processes (local) or CPUs of the local Ray instance.
        backend: "local" (a process pool) or "ray".
        address: the Ray cluster to join (default: a local instance), reached before any write.
        out_dir: parent of the campaign's result folder.
        progress: show progress on stderr.
        samples: run only the first `samples` samples (default: the campaign's `samples`).
        fresh: delete the folder's results first, also when they came from another version of
            the campaign file (otherwise that is an `InputError`, field `campaign`).
        batch_rows: rows per Parquet part (a part is also written every 10 s).
        start_method: how the local backend starts its processes ("spawn", "forkserver",
            "fork").
        variants: the variants to run (`Campaign.select`; default: all). One whose extra is
            not installed (a peer without navground) is skipped: manifest `skipped`, summary.
        connect_timeout: how long `address` may take to answer [s].

    Raises:
        InputError: bad arguments; `results.CampaignChanged` (field `campaign`): the folder
            holds results of another version of the file; field `results`: another run is
            writing the folder; field `--address ADDR`: no Ray cluster answered there.
    """
    check_pool("run_campaign", backend, workers, connect_timeout)
    if samples is not None and not (isinstance(samples, int) and samples >= 1):
        raise InputError("run_campaign", "samples", f"{samples!r} must be an integer >= 1")
    chosen, skipped = campaign.runnable(campaign.select(variants))
    if not chosen:
        from snod_mujoco.baselines import missing_extra_message

        what = f"nothing to run: {', '.join(skipped)} cannot run here, {missing_extra_message()}"
        raise InputError(campaign.source, "variants", what)
    path = Path(campaign.source)
    data = path.read_bytes()
    text, digest = data.decode("utf-8"), hashlib.sha256(data).hexdigest()
    names = tuple(v.name for v in chosen)
    folder = check_folder(Path(out_dir) / campaign.name, "results")  # before any work
    # The file's text lets `snod campaign verify` redo rows after the file moved or changed.
    manifest = {
        "campaign": campaign.name,
        "file": str(path),
        "campaign_sha256": digest,
        "family": _family(campaign),
        "samples": campaign.samples,
        "variants": [v.name for v in campaign.variants],
        "skipped": skipped,
        "provenance": provenance(),
        "campaign_toml": text,
    }
    n = campaign.samples if samples is None else min(samples, campaign.samples)
    # Ray first (`open_pool`): a cluster that does not answer is an error before anything is
    # written.
    with (
        _terminate_as_interrupt(),
        open_pool(backend, workers, address, connect_timeout, start_method) as pool,
        _folder_lock(folder),
    ):
        store = RowStore.open(folder, manifest, fresh=fresh, batch_rows=batch_rows)
        tasks = []
        for index in range(n):
            todo = tuple(v for v in names if (index, v) not in store.done)
            if todo:
                tasks.append(Task(str(path), text, digest, index, todo))
        total = n * len(names)
        left = sum(len(t.variants) for t in tasks)
        bar = Progress(total, done=total - left, enabled=progress, label=campaign.name)

        def sink(task: Task, result: list[dict] | BaseException) -> None:
            if isinstance(result, BaseException):
                result = task_failed_rows(campaign, task, result)
            store.add(result)
            bar.update(len(result))

        bar.start()
        try:
            pool.run(run_task, tasks, sink, TASK_RETRY)
        finally:
            store.close()
            bar.close()
        rows = [r for r in read_rows(folder) if r["sample"] < n]
        write_summary(folder, rows, name=campaign.name, variants=manifest["variants"])
    return folder


@contextlib.contextmanager
def _folder_lock(folder: Path) -> Iterator[None]:
    """Hold `folder/.lock` (flock) during a run: a second run on the folder is refused."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            what = "another campaign run is writing here"
            raise InputError(str(folder), "results", what) from None
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
