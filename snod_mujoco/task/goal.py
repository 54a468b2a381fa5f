"""`GoalTask`: every robot's goal, and what is decided from it once per control period.

Each period, before the controller steps, `update(position)` takes the robots' sensed positions
(what the controller sees, `Observations.position`) and decides per robot:

    distance_i = |goal_i - p_i|                       [m], math.hypot of the difference
    arrived_i  = distance_i < goal_tolerance          within the tolerance now
    parked_i   = arrived_i and reached_i (before)     arrived now and at some earlier period:
                                                      it stands at its goal
    reached_i  = reached_i (before) or arrived_i      latched: has arrived at some period

`arrived` stops a robot at its goal (`control.steering`); `parked` is what perception judges
standing (`control.inputs`): on the period it first arrives a robot is still judged on its way.
`reached` is what the metrics count (`reached_goal`, `time_to_goal`: the end of the first period
whose start found the robot within the tolerance). The run has succeeded once every robot has
reached its goal (`succeeded`; `Episode.run(stop_at_goal=True)` ends there) and has timed out
once its periods are spent without that (`timed_out`).

A robot is *on alert* while its controller's attention is above the attention of a mover at the
task's `alert_risk` (`alert(u)`, the controller's attention this period; the level is computed
once, from the controller's own map from risk to attention, `attention`). A controller with no
attention has no robot on alert. On alert the goal approach does not slow a robot and a parked
one may leave its goal (`control.steering`).

Plain Python floats and lists: this runs every control period.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

from snod_mujoco.task.params import GoalParams


class TaskStatus(NamedTuple):
    """The task's decisions for one control period, R robots (new lists every period).

    Attributes:
        distance: [R] distance to the goal [m], from the sensed position.
        arrived: [R] within `goal_tolerance` of the goal now.
        parked: [R] arrived now and at some earlier period (it stands at its goal).
        reached: [R] arrived at this period or an earlier one (latched; the metrics' goal flag).
        alert: [R] on alert (set by `GoalTask.alert` once the controller's attention is known).
    """

    distance: list[float]
    arrived: list[bool]
    parked: list[bool]
    reached: list[bool]
    alert: list[bool]


class GoalTask:
    """The goals of R robots and the task's per-period decisions (module docstring).

    Args:
        params: the task's parameters (`GoalParams` or `TaskParams`; `alert_risk` where the
            task has one).
        goals: (R, 2) goal positions [m].
        attention: the controller's attention as a function of a mover's risk (in [0, 1]);
            None: the controller has none, no robot is ever on alert.
        periods: the run's length in control periods (`timed_out`); None: unbounded.
    """

    def __init__(
        self,
        params: GoalParams,
        goals: Sequence[Sequence[float]],
        attention: Callable[[float], float] | None = None,
        periods: int | None = None,
    ) -> None:
        self.params = params
        self._goals = [[float(g[0]), float(g[1])] for g in goals]
        self.n = len(self._goals)
        self._tolerance = params.goal_tolerance
        alert_risk = getattr(params, "alert_risk", None)
        # The attention above which a robot is on alert, computed once.
        self._level = (
            attention(alert_risk) if attention is not None and alert_risk is not None else None
        )
        self.periods = periods
        self.reset()

    def reset(self) -> None:
        """A new run: nobody has reached a goal, no period decided yet."""
        n = self.n
        self.k = 0
        self._reached = [False] * n
        self.status = TaskStatus([math.inf] * n, [False] * n, [False] * n, [False] * n, [False] * n)

    def update(self, position: Sequence[Sequence[float]]) -> TaskStatus:
        """Decide this period from the robots' sensed positions (R, 2) [m]
        (`Observations.position`)."""
        hypot, tolerance = math.hypot, self._tolerance
        distance = [
            hypot(g[0] - p[0], g[1] - p[1]) for g, p in zip(self._goals, position, strict=True)
        ]
        arrived = [d < tolerance for d in distance]
        before = self._reached
        parked = [r and a for r, a in zip(before, arrived, strict=True)]
        reached = [r or a for r, a in zip(before, arrived, strict=True)]
        self._reached = reached
        self.k += 1
        self.status = TaskStatus(distance, arrived, parked, reached, [False] * self.n)
        return self.status

    def alert(self, u: Sequence[float]) -> list[bool]:
        """Which robots are on alert this period, from their controller's attention u (R,);
        recorded in `status.alert` (and returned)."""
        flags, level = self.status.alert, self._level
        if level is not None:
            for i, ui in enumerate(u):
                flags[i] = ui > level
        return flags

    @property
    def succeeded(self) -> bool:
        """Every robot has reached its goal (at this period or an earlier one)."""
        return all(self._reached)

    @property
    def timed_out(self) -> bool:
        """The run's periods are spent and not every robot has reached its goal."""
        return self.periods is not None and self.k >= self.periods and not self.succeeded
