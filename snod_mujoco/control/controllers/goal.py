"""Goal-only: no opinion (z = 0), drive straight at the goal; the baseline that ignores humans."""

from __future__ import annotations

from snod_mujoco.control import register
from snod_mujoco.control.opinion import OpinionController


@register
class GoalController(OpinionController):
    """Steers by goal regulation alone; attention is still computed, for the record. No
    parameters of its own; of the opinion model it keeps only the (idle) spike detector."""

    name = "goal"
    summary = "goal-only: z = 0, drive straight at the goal"
    rank = 2

    def opinion_model(self) -> None:
        return None
