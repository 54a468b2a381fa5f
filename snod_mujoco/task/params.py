"""The task's parameters: what each robot is asked to do (component `task`, set in a scenario's
`[controller_params]`); the decisions made from them are `task.goal.GoalTask`'s.

`GoalParams` is what every robot is given, whoever plans its way: the navground peers read it too
(`baselines.PEER_PARAMS` is its fields). `TaskParams` adds how our controllers treat their goal.
"""

from __future__ import annotations

from dataclasses import dataclass

from snod_mujoco.core.fields import check_ranges, param


@dataclass(frozen=True)
class GoalParams:
    """The goal every robot is given: the speed to keep and how close counts as there."""

    # Physical range: a wheeled robot, not a projectile (the wheels' limits cap the rest).
    cruise_speed: float = param(0.8, ge=0.01, le=10, unit="m/s", doc="nominal forward speed")
    goal_tolerance: float = param(
        0.3, gt=0, unit="m", doc="a robot this close to its goal has reached it and stops"
    )

    def __post_init__(self) -> None:
        check_ranges(self)


@dataclass(frozen=True)
class TaskParams(GoalParams):
    """The goal, and how our controllers approach and guard it."""

    # Within approach_radius the robot slows down and turns on the spot toward a goal beside or
    # behind it, where a constant speed would orbit it (control/steering.py reads it).
    approach_radius: float = param(
        1.5, ge=0, unit="m", doc="slow down within this distance of the goal (0: off)"
    )
    # Risk above which a robot stops slowing for its goal, and a parked robot leaves its goal to
    # let a human by (1: never).
    alert_risk: float = param(
        0.2,
        ge=0,
        le=1,
        doc="risk above which a robot stops slowing for its goal, and a parked robot leaves its "
        "goal to let a human by (1: never)",
    )
