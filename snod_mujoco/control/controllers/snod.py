"""S-NOD: opinions with the slow regulator u_s (paper eq. (5)), the project's controller."""

from __future__ import annotations

from snod_mujoco.control import register
from snod_mujoco.control.opinion import OpinionController
from snod_mujoco.control.params import ControllerParams
from snod_mujoco.model import SnodParams


@register
class SnodController(OpinionController):
    """Spiking NOD: each decision is a spike, after which u_s returns the robot to its
    ultrasensitive state, ready to decide again."""

    name = "snod"
    summary = "S-NOD: opinion spikes with the slow regulator u_s (Ku, Kus)"
    rank = 0

    def opinion_model(self, params: ControllerParams) -> SnodParams:
        return params.opinion_model(Ku=params.Ku, Kus=params.Kus)
