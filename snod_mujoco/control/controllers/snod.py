"""S-NOD: opinions with the slow regulator u_s (paper eq. (5)), the project's controller."""

from __future__ import annotations

from dataclasses import dataclass

from snod_mujoco.control import register
from snod_mujoco.control.opinion import OpinionController
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.model import SnodParams


@dataclass(frozen=True)
class SnodControllerParams:
    """S-NOD's own gains (Fig. 5's Ku, Fig. 4's Kus); the rest is the shared opinion model."""

    Ku: float = param(2.3, ge=0, doc="positive feedback gain on z^2")
    Kus: float = param(6.0, ge=0, doc="gain of the slow regulator u_s on z^4")

    def __post_init__(self) -> None:
        check_ranges(self)


@register
class SnodController(OpinionController):
    """Spiking NOD: each decision is a spike, after which u_s returns the robot to its
    ultrasensitive state, ready to decide again."""

    name = "snod"
    summary = "S-NOD: opinion spikes with the slow regulator u_s (Ku, Kus)"
    rank = 0
    Params = SnodControllerParams

    def opinion_model(self) -> SnodParams:
        return self.opinion.model(Ku=self.own.Ku, Kus=self.own.Kus)
