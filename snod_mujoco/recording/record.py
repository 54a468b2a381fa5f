"""`record`: run an episode with a Rerun recording of it written to a file.

The recording is one more observer of the run (`RecordingObserver`); what a file needs around it
lives here, not in the loop (`sim.Episode.run` knows nothing of files or of Rerun):

- the path is checked before anything runs (`InputError`, field "path"), and so is the run's
  length (`Episode.periods`), so a bad run leaves no file behind;
- the recording is written to a temporary file beside the path and renamed onto it once closed
  and verified (`io.outputs.OutputSet`): a run that raises leaves an earlier file at the path as
  it was, and keeps its own recording as `<stem>.failed.rrd` (`SimulationError`) or
  `<stem>.interrupted.rrd` (SIGINT or SIGTERM under `io.interrupt.install`), named in the
  error's `partial`;
- the writer's own errors (Rerun raises RuntimeError for a full disk) become an `OutputError`
  naming the file.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

from snod_mujoco.core.errors import InputError, OutputError, SnodError
from snod_mujoco.io.outputs import OutputSet, output_path_problem, rrd_footer_problem, rrd_problem
from snod_mujoco.recording.observer import RecordingObserver

if TYPE_CHECKING:
    from snod_mujoco.sim.episode import Episode, RunResult
    from snod_mujoco.sim.observers import Observer, StepInfo


def record(
    episode: Episode,
    path: str | os.PathLike,
    *,
    seed: int | None = None,
    duration: float | None = None,
    observers: Sequence[Observer] = (),
    stop_at_goal: bool = False,
    outputs: OutputSet | None = None,
    verify: bool = False,
) -> RunResult:
    """`episode.run(...)` with a Rerun recording of the run written to `path` [.rrd].

    Args:
        episode: the episode to run (reset first, as `Episode.run` does).
        path: the recording's file.
        seed, duration, observers, stop_at_goal: as `Episode.run`; the recording observes
            the run after the other observers.
        outputs: the caller's `OutputSet` to put the recording in, renamed into place with the
            caller's other outputs when the caller commits (default: the run's own, committed
            before returning; an `OutputError` if the file cannot be completed).
        verify: check the file with `rerun rrd verify` before it is renamed into place (`snod
            run` does; about 35 ms), not only its footer (the default).

    Raises:
        InputError: `path` is not a writable .rrd path (field "path"), or the run is invalid.
        OutputError: the file could not be written or completed (field "path").
    """
    problem = output_path_problem(path, ".rrd")
    if problem is not None:
        raise InputError(str(path), "path", problem)
    episode.periods(episode.scenario.duration if duration is None else duration)
    outs = outputs if outputs is not None else OutputSet()
    check = rrd_problem if verify else rrd_footer_problem
    temp = outs.reserve(path, "path", keep_partial=True, verify=check)
    watcher = _WriteErrors(RecordingObserver(temp), str(path))
    try:
        result = episode.run(
            seed=seed,
            duration=duration,
            observers=[*observers, watcher],
            stop_at_goal=stop_at_goal,
        )
    except BaseException as err:
        if outputs is None:
            outs.abort(err)  # keeps a failed or interrupted run's recording
        if isinstance(err, InputError) and err.file == str(temp):
            raise InputError(str(path), err.field, err.what) from None
        raise
    if outputs is None:
        outs.commit()
    return result


class _WriteErrors:
    """An observer that writes a file, its writer's own errors (Rerun raises RuntimeError for a
    full disk) reported as `OutputError` naming the file."""

    def __init__(self, observer: Observer, path: str) -> None:
        self.observer, self.path = observer, path
        # The observation fields it reads are its observer's (`perception.base.reads_of`).
        self.reads = getattr(observer, "reads", None)

    def _call(self, method: str, *args: object) -> None:
        try:
            getattr(self.observer, method)(*args)
        except (RuntimeError, OSError) as err:
            if isinstance(err, SnodError):
                raise
            what = err.strerror if isinstance(err, OSError) and err.strerror else err
            raise OutputError(self.path, "path", f"write failed: {what}") from None

    def start(self, episode: Episode) -> None:
        self._call("start", episode)

    def step(self, episode: Episode, info: StepInfo) -> None:
        self._call("step", episode, info)

    def close(self, episode: Episode) -> None:
        self._call("close", episode)
