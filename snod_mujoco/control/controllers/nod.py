"""NOD: the same controller without the slow regulator (Kus = 0), with its own Ku (`nod_Ku`)."""

from __future__ import annotations

from snod_mujoco.control import register
from snod_mujoco.control.opinion import OpinionController
from snod_mujoco.control.params import ControllerParams
from snod_mujoco.model import SnodParams


@register
class NodController(OpinionController):
    """Nonlinear opinion dynamics: u_s stays 0, so a large Ku can lock an opinion in (paper
    Prop. 2 and Fig. 3). The default nod_Ku (0.4) is the best of the campaign sweep: a fair
    baseline, not the paper's locking 2.3."""

    name = "nod"
    summary = "NOD: the same attention and coupling, no u_s (Kus = 0, Ku = nod_Ku)"
    rank = 1

    def opinion_model(self, params: ControllerParams) -> SnodParams:
        return params.opinion_model(Ku=params.nod_Ku, Kus=0.0)
