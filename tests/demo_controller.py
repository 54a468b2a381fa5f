"""A controller a user adds in one file: S-NOD with gains of its own, under their own names.

Dropped into `snod_mujoco/control/controllers/` it is found with no other edit (the folder is
scanned on first use); tests/test_controller_params.py loads it from here, registers it, and
checks that the command line, campaigns, the scenario validation and the reference know it.
"""

from __future__ import annotations

from dataclasses import dataclass

from snod_mujoco.control import register
from snod_mujoco.control.opinion import OpinionController
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.model import SnodParams


@dataclass(frozen=True)
class WaryParams:
    """The wary controller's own gains: a weaker positive feedback than S-NOD's, so that it
    decides later, and a stronger slow regulator, so that it lets go sooner."""

    feedback: float = param(1.5, ge=0, le=10, doc="positive feedback gain (S-NOD's Ku) on z^2")
    regulator: float = param(9.0, ge=0, le=100, doc="slow regulator gain (S-NOD's Kus) on z^4")

    def __post_init__(self) -> None:
        check_ranges(self)


@register
class WaryController(OpinionController):
    """S-NOD on the shared components, with its own gains."""

    name = "wary_demo"
    summary = "demo: S-NOD with its own gains (feedback, regulator)"
    rank = 50
    Params = WaryParams

    def opinion_model(self) -> SnodParams:
        return self.opinion.model(Ku=self.own.feedback, Kus=self.own.regulator)
