"""The task: what each robot is asked to do, apart from how a controller does it.

`GoalTask` decides, once per control period and per robot, from what the robot senses: whether
it has arrived (within `goal_tolerance` of its goal now), is parked (arrived, and already there
the period before), is on alert (its controller's attention above that of `alert_risk`), and
whether the run has succeeded (every robot has arrived at some period) or timed out (its periods
are spent). Its parameters are `TaskParams` (`GoalParams`: what a navground peer is given too).
Controllers read the task's decisions; the metrics read the task, never a controller's word on
its own success. Imports nothing of `control/`, `world/` or `sim/`.
"""

from snod_mujoco.task.goal import GoalTask, TaskStatus
from snod_mujoco.task.params import GoalParams, TaskParams

__all__ = ["GoalParams", "GoalTask", "TaskParams", "TaskStatus"]
