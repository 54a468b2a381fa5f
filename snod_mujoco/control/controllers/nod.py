"""NOD: the same controller without the slow regulator (Kus = 0), with its own Ku."""

from __future__ import annotations

from dataclasses import dataclass

from snod_mujoco.control import register
from snod_mujoco.control.opinion import OpinionController
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.model import SnodParams


@dataclass(frozen=True)
class NodControllerParams:
    """NOD's own gain. Its default is the best of the campaign sweep {0.4, 0.6, 1.2, 2.3}
    (README, results: 99.9 % mean success over the eight families): a fair baseline, not the
    paper's 2.3, which locks its decisions."""

    Ku: float = param(0.4, ge=0, doc="positive feedback gain on z^2 (NOD has no u_s)")

    def __post_init__(self) -> None:
        check_ranges(self)


@register
class NodController(OpinionController):
    """Nonlinear opinion dynamics: u_s stays 0, so a large Ku can lock an opinion in (paper
    Prop. 2 and Fig. 3)."""

    name = "nod"
    summary = "NOD: the same attention and coupling, no u_s (Kus = 0, its own Ku)"
    rank = 1
    Params = NodControllerParams

    def opinion_model(self) -> SnodParams:
        return self.opinion.model(Ku=self.own.Ku, Kus=0.0)
