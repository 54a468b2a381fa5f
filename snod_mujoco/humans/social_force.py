"""The social-force pedestrian (Helbing & Molnar 1995), `type = "social_force"`.

The model is navground's `SocialForce` behaviour (navground 0.7, `navground.core.behaviors.
social_force`), term for term, written again in numpy over all neighbours at once: navground's
is pure Python, about 50 us per neighbour and decision, ten times a human's whole budget
(benchmarks/bench_humans.py). tests/test_social_force.py checks the two agree on robot-free
scenes. At each decision (period dt), at x moving at v toward a waypoint at desired speed v0:

    e = (waypoint - x) / |waypoint - x|
    F = (v0 e - v) / tau                                       relaxation
      + sum_b w(-f_b) f_b,  f_b = -grad_x V(b(x - x_b, v_b s)),  V(b) = A exp(-b / B)
      + sum_edges w(-f_e) f_e,  f_e = -grad_x U(d_e(x)),          U(d) = A_w exp(-d / B_w)
    v' = v + dt F, capped at 1.3 v0 (`humans.reactive`)

with b(d, s) = sqrt((|d| + |d - s|)^2 - |s|^2) / 2 the semi-minor axis of the ellipse a
neighbour b moving at v_b is expected to sweep over `step_duration` s (s = v_b step_duration),
its gradient as navground writes it, d_e the distance to a wall's footprint edge, and the
anisotropy w(f) = 1 when f points within `sight_angle` of e (in sight), `out_of_sight`
otherwise. Neighbours are the humans and, unless distracted, the robots within view range;
their radii play no part (as in the paper and navground). Robots and humans repel alike.
Walkers of one `group` name walk as a group: Moussaid et al. 2010's gaze, attraction and
repulsion are added to F (`humans.social_groups`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, cast

import numpy as np

from snod_mujoco.core.errors import FieldError
from snod_mujoco.core.fields import param
from snod_mujoco.humans import register
from snod_mujoco.humans.groups import GroupMember
from snod_mujoco.humans.reactive import ReactiveWalker
from snod_mujoco.humans.reactive_type import ReactiveType
from snod_mujoco.humans.sight import Sight, as_complex, as_plane
from snod_mujoco.humans.social_groups import Groups, check_group, group_force, groups


@register
@dataclass(frozen=True)
class SocialForceType(ReactiveType):
    """A social-force pedestrian (module docstring; the shared fields: `humans.reactive`)."""

    name: ClassVar[str] = "social_force"
    rank: ClassVar[int] = 10
    summary: ClassVar[str] = (
        "A reactive pedestrian, Helbing & Molnar's social force (navground's SocialForce): "
        "it avoids humans, robots (unless distracted) and walls, and steps back when touched."
    )

    strength: float = param(
        2.1, ge=0, le=100.0, doc="A: the neighbours' repulsive potential at contact", unit="m^2/s^2"
    )
    length: float = param(
        0.3, gt=0, le=10.0, doc="B: the length over which a neighbour's repulsion fades", unit="m"
    )
    wall_strength: float = param(
        10.0, ge=0, le=1000.0, doc="A_w: the walls' repulsive potential at contact", unit="m^2/s^2"
    )
    wall_length: float = param(
        0.2, gt=0, le=10.0, doc="B_w: the length over which a wall's repulsion fades", unit="m"
    )
    sight_angle: float = param(
        1.75,
        ge=0,
        le=math.pi,
        doc="half-angle of its field of sight (2 phi = 200 degrees)",
        unit="rad",
    )
    out_of_sight: float = param(
        0.5, ge=0, le=1.0, doc="c: the weight of forces from outside its field of sight"
    )
    step_duration: float = param(
        1.0, gt=0, le=10.0, doc="the time ahead a neighbour's ellipse reaches", unit="s"
    )

    group: str | None = param(
        None,
        doc="a group's name: the social_force humans of one name walk as a group (Moussaid et "
        "al. 2010: gaze, attraction, repulsion; two or more, one decision_period); left out: "
        "alone",
    )
    group_gaze: float = param(
        4.0,
        gt=0,
        le=100.0,
        doc="beta1: how hard turning its head to see its group's centre slows it",
        unit="1/s",
    )
    group_attraction: float = param(
        3.0,
        gt=0,
        le=100.0,
        doc="beta2: its pull toward its group's centre, beyond (N - 1) / 2 m of it",
        unit="m/s^2",
    )
    group_repulsion: float = param(
        1.0, gt=0, le=100.0, doc="beta3: its push from each member too close", unit="m/s^2"
    )
    group_sight: float = param(
        1.5708,
        gt=0,
        le=math.pi,
        doc="half-angle of the vision field its group's centre should stay in (90 degrees)",
        unit="rad",
    )
    group_gap: float = param(
        0.3,
        ge=0,
        le=10.0,
        doc="members closer than this, body to body, push apart",
        unit="m",
    )

    def __post_init__(self) -> None:
        if self.group is not None and (not isinstance(self.group, str) or not self.group):
            raise FieldError("group", "must be a non-empty name")
        super().__post_init__()

    def check_run(self, duration: float, humans: tuple = ()) -> None:
        """FieldError for a group of one, members that differ in decision_period, or a
        scripted group's name (`humans`: every human of the scenario); a pause longer than the
        run (`ReactiveType.check_run`)."""
        super().check_run(duration, humans)
        if self.group is not None:
            check_group(self, humans, SocialForceType, GroupMember)

    def mover(self) -> SocialForceWalker:
        """A run-time social-force walker at its t = 0 state."""
        return SocialForceWalker(self)


def force_params(spec: SocialForceType) -> tuple[float, ...]:
    """A walker's constants as `social_force` stacks them (one row each): desired speed,
    tau, A, B, A_w, B_w, cos(sight_angle), c, step_duration, then the group terms' beta1,
    beta2, beta3, phi, gap (`humans.social_groups`)."""
    return (spec.speed, spec.tau, spec.strength, spec.length, spec.wall_strength,
            spec.wall_length, math.cos(spec.sight_angle), spec.out_of_sight,
            spec.step_duration, spec.group_gaze, spec.group_attraction, spec.group_repulsion,
            spec.group_sight, spec.group_gap)  # fmt: skip


def _weights(
    force: np.ndarray, e_conj: np.ndarray, neg_cos: np.ndarray, c: np.ndarray
) -> np.ndarray:
    """w(-f) of forces (W, K) on W walkers heading along e (W,), complex (x + iy; e_conj: its
    conjugate (W, 1)): 1 where -f points within the walker's field of sight (angle phi,
    neg_cos = -cos(phi) (W, 1)), else its c ((W, 1) each)."""
    # -(f e*).real > cos(phi) |f|, written without negating a (W, K) array (the same bits).
    return np.where((force * e_conj).real < neg_cos * np.abs(force), 1.0, c)


def social_force(
    params: np.ndarray,
    x: np.ndarray,
    v: np.ndarray,
    target: np.ndarray,
    sight: Sight,
    dt: np.ndarray,
) -> np.ndarray:
    """The social-force velocities (W, 2) [m/s] after dt (W,) [s] of W walkers (module
    docstring), uncapped: at x (W, 2) [m] moving at v (W, 2) [m/s] toward target (W, 2) [m],
    their constants `params` (W, 9) (`force_params`), each pushed by the bodies it sees and
    by every wall edge (`sight`)."""
    speed, tau, a, b_len, a_w, b_w, cos_phi, c, ahead = params.T[:9]
    # Plane vectors as complex numbers x + iy (`humans.reactive.as_complex`).
    xc, vc = as_complex(x), as_complex(v)
    delta = as_complex(target) - xc
    dist = np.abs(delta)
    there = dist == 0.0
    e = delta / np.where(there, 1.0, dist)
    force = (speed * e - vc) / tau
    look = e.conj()[:, None], -cos_phi[:, None], c[:, None]  # what `_weights` compares with
    if sight.seen.any():
        d = xc[:, None] - as_complex(sight.position)[None, :]  # (W, K)
        s = as_complex(sight.velocity)[None, :] * ahead[:, None]
        d2 = d - s
        n1, n2, n3 = np.abs(d), np.abs(d2), np.abs(s)
        b = 0.5 * np.sqrt(np.maximum((n1 + n2) ** 2 - n3**2, 0.0))
        # b > 0 implies n1, n2 > 0: n1 = 0 (d = 0) gives n2 = n3 and n2 = 0 (d = s) gives
        # n1 = n3, so b = 0 exactly either way.
        ok = sight.seen & (b > 0)
        b_safe, n1s, n2s = np.where(ok, b, 1.0), np.where(ok, n1, 1.0), np.where(ok, n2, 1.0)
        grad = (0.5 / b_safe) * (2 * d + 2 * d2 + (0.5 * n1s / n2s) * d2 + (0.5 * n2s / n1s) * d)
        # -grad_x V = -V'(b) grad b, V'(b) = -A exp(-b / B) / B; nothing from the unseen.
        f = grad * np.where(ok, a[:, None] * np.exp(-b / b_len[:, None]) / b_len[:, None], 0.0)
        force = force + (_weights(f, *look) * f).sum(axis=1)
    if sight.wall_gap.shape[1]:
        gap = sight.wall_gap  # (W, S)
        unit = as_complex(sight.wall_away) / np.where(gap > 0, gap, 1.0)
        f = unit * (a_w[:, None] / b_w[:, None] * np.exp(-gap / b_w[:, None]))
        force = force + (_weights(f, *look) * f).sum(axis=1)
    if sight.groups is not None:
        crowd, me = sight.crowd, sight.crowd_index
        assert crowd is not None and me is not None
        force = force + group_force(params[:, 9:], xc, vc, me, as_complex(crowd), sight.groups)
    out = vc + dt * force
    out[there] = 0.0  # at its target: it stops
    return as_plane(out)


class SocialForceWalker(ReactiveWalker):
    """The run-time social-force pedestrian."""

    spec: SocialForceType

    def __init__(self, spec: SocialForceType) -> None:
        self._force = force_params(spec)
        self._group = spec.group
        super().__init__(spec)

    @classmethod
    def _groups(cls, walkers: Sequence[ReactiveWalker]) -> Groups | None:
        sf = cast(Sequence[SocialForceWalker], walkers)
        names = [w._group for w in sf]
        if not any(names):
            return None
        return groups(names, [w._row[0] for w in sf], [w._force[13] for w in sf])  # body, gap

    @classmethod
    def _commands(
        cls,
        walkers: list[ReactiveWalker],
        x: np.ndarray,
        v: np.ndarray,
        target: np.ndarray,
        sight: Sight,
        period: np.ndarray,
    ) -> np.ndarray:
        params = np.array([w._force for w in walkers])  # type: ignore[attr-defined]
        return social_force(params, x, v, target, sight, period)
