"""The robot-robot network (scenario table `[network]`): its parameters and the adjacency it gives.

    A_ii = a_self,  A_ik = sign * strength * exp(-dist_ik / decay)   (i != k)

`a_self` is the opinion model's (`control.opinion_model.OpinionParams`); only teams (two robots
or more) use the rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from snod_mujoco.core.fields import check_ranges, param


@dataclass(frozen=True)
class NetworkParams:
    """Robot-robot coupling a_ik = sign * strength * exp(-dist_ik / decay), i != k."""

    sign: str = param(
        "agree",
        choices=("agree", "disagree"),
        doc="`agree` (a_ik > 0: robots lean the same way) or `disagree` (< 0)",
    )
    strength: float = param(0.1, ge=0, doc="|a_ik| between two robots at distance 0")
    decay: float = param(3.0, gt=0, unit="m", doc="distance over which |a_ik| falls by a factor e")

    def __post_init__(self) -> None:
        check_ranges(self)

    @property
    def sign_value(self) -> float:
        """+1 for "agree", -1 for "disagree"."""
        return 1.0 if self.sign == "agree" else -1.0


def adjacency(
    robot_dist: list[list[float]], net: NetworkParams, a_self: float
) -> list[list[float]]:
    """The R x R adjacency of eq. (5) from the robots' distances [m] (NaN on the diagonal)."""
    if len(robot_dist) <= 1:
        return [[a_self]]
    c, k = net.sign_value * net.strength, -1.0 / net.decay
    A = [[c * math.exp(k * x) for x in row] for row in robot_dist]
    for i in range(len(A)):
        A[i][i] = a_self
    return A
