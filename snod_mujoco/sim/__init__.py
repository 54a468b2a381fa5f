"""The closed loop: an `Episode` wires one scenario once and runs it many times.

from snod_mujoco.sim import Episode, run
"""

from snod_mujoco.sim.episode import Episode, RunResult, make_scene, run
from snod_mujoco.sim.observers import HistoryObserver, MetricsObserver, Observer, StepInfo

__all__ = [
    "Episode",
    "HistoryObserver",
    "MetricsObserver",
    "Observer",
    "RunResult",
    "StepInfo",
    "make_scene",
    "run",
]
