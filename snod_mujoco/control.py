"""Opinion-driven steering: observations -> (v, omega), for S-NOD, NOD and goal-only robots.

The controller owns every robot's opinion state (z_i, u_s,i) and integrates the multi-agent S-NOD
(paper eq. 6) at the control rate with `dynamics.rk4_step_small`, inputs held over the control
period (zero-order hold, as on a real robot). It sees only `sensing.Observations`, never MuJoCo.

Per robot i, with the human j* that carries the highest collision risk (see `risk`):

    r_j     = hill(rho_j) * max(cos eta_j, 0)                risk of human j, in [0, 1]
    u_i     = u0 + att_gain * r_j*                           attention (u0 < d / a_self: quiet)
    h_i     = human_gain * r_j* * clip(tan eta_h,j*, +-proxy_max)   human opinion proxy (sec. IV-B)
    b_i     = -bearing_gain * r_j* * sin eta_j*              evidence: pass on the side away from
                                                             where the human is
    A_ii    = a_self,  A_ik = sign * strength * exp(-dist_ik / decay)   (i != k)
    tau_z  dz_i/dt  = -d z_i + tanh((u_i - u_s,i + Ku z_i^2)(sum_k A_ik z_k + h_i) + b_i)
    tau_us du_s,i/dt = -u_s,i + Kus z_i^4
    omega_i = -k_theta wrap(theta_i - theta_goal,i) + k_z z_i,   v_i = cruise_speed

Signs: positive z, eta, eta_h are counter-clockwise, i.e. "left", for robots and humans alike. A
human veering to its own left (eta_h > 0) pushes the robot to its left: both swerve the same way.
The NOD baseline is the same law with Kus = 0 (u_s stays 0) and its own Ku (`nod_Ku`, by default
S-NOD's); the goal baseline holds z = 0 and just drives to the goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from snod_mujoco.dynamics import SpikeDetector, rk4_step, rk4_step_small
from snod_mujoco.params import check_ranges, param

CONTROLLERS = ("snod", "nod", "goal")


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of the opinion controller (the README's parameter table says why each)."""

    # Opinion dynamics (paper eq. 6): Fig. 6's d, a_self, Ku; Fig. 5's Kus and tau_us / tau_z.
    d: float = param(1.0, gt=0)  # damping
    a_self: float = param(1.0, gt=0)  # self-reinforcement a_ii; u0* = d / a_self
    u0: float = param(0.8, ge=0)  # basal attention, below u0* so a lone robot never spikes
    Ku: float = param(2.3, ge=0)  # S-NOD positive-feedback gain on z^2
    Kus: float = param(6.0, ge=0)  # slow-regulator gain
    tau_z: float = param(0.15, gt=0)  # opinion time constant [s]
    tau_us: float = param(1.5, gt=0)  # slow regulator time constant [s] (10 tau_z)
    nod_Ku: float = param(2.3, ge=0)  # the NOD baseline's Ku (> d^3 / 3a: subcritical)
    noise: float = param(0.0, ge=0)  # additive white noise intensity on z [1/sqrt(s)]
    # Largest RK4 step of the opinions [s]. One step per 0.1 s control period stays within
    # 0.01 of z (5 mm of path) from a 0.01 s reference on the shipped scenarios.
    ode_dt: float = param(0.1, gt=0)
    # Attention u = u0 + att_gain * risk.
    att_gain: float = param(0.6, ge=0)
    att_range: float = param(3.0, gt=0)  # distance at which the Hill factor is 1/2 [m]
    att_power: float = param(4.0, gt=0)  # Hill exponent
    # Inputs from the human.
    human_gain: float = param(1.0, ge=0)  # weight of the proxy tan(eta_h)
    proxy_max: float = param(2.0, gt=0)  # bound on |tan(eta_h)|
    bearing_gain: float = param(0.0, ge=0)  # evidence to pass away from the human's bearing
    # Steering.
    cruise_speed: float = param(0.8, gt=0)  # [m/s]
    k_theta: float = param(0.8, ge=0)  # heading regulation gain [1/s]
    k_z: float = param(2.5, ge=0)  # opinion steering gain [rad/s]
    goal_tolerance: float = param(0.3, gt=0)  # stop when this close to the goal [m]
    # Decision spikes (DESIGN.md section 2).
    z_on: float = param(0.5, gt=0)
    z_off: float = param(0.25, gt=0)

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.z_off >= self.z_on:
            raise ValueError("z_off: must be smaller than z_on")


@dataclass(frozen=True)
class NetworkParams:
    """Robot-robot coupling a_ik = sign * strength * exp(-dist_ik / decay), i != k."""

    sign: str = param("agree", choices=("agree", "disagree"))
    strength: float = param(0.1, ge=0)
    decay: float = param(3.0, gt=0)  # distance over which |a_ik| falls by e [m]

    def __post_init__(self) -> None:
        check_ranges(self)


@dataclass(frozen=True)
class ControlOutput:
    """One control step for all R robots: commands, opinion state and spike onsets."""

    v: np.ndarray  # forward speed command (R,) [m/s]
    omega: np.ndarray  # yaw rate command (R,) [rad/s]
    z: np.ndarray  # opinion after the step (R,)
    us: np.ndarray  # slow regulator after the step (R,)
    u: np.ndarray  # attention used over the step (R,)
    gain: np.ndarray  # effective gain u - u_s + Ku z^2 (R,)
    spikes: np.ndarray  # +1 / -1 at a spike onset this step, else 0 (R,) int8
    reached: np.ndarray  # goal reached (R,) bool


def wrap(angle: float) -> float:
    """Wrap an angle to [-pi, pi) [rad]."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def risk(rho: float, eta: float, p: ControllerParams) -> float:
    """Collision risk of a human in [0, 1]: near (Hill in rho [m]) and ahead (cos eta > 0)."""
    ahead = math.cos(eta)
    if ahead <= 0.0:
        return 0.0
    return ahead / (1.0 + (rho / p.att_range) ** p.att_power)


class OpinionController:
    """S-NOD (`kind="snod"`), NOD (`"nod"`) or goal-only (`"goal"`) steering for R robots.

    The per-robot arithmetic is plain Python floats: with a few robots and humans, numpy's
    per-call overhead would cost more than the arithmetic (this runs at the control rate).

    Args:
        kind: one of CONTROLLERS.
        params, network: controller and coupling parameters.
        goals: goal positions (R, 2) [m].
        dt: control period [s].
        seed: seed of the opinion noise (used only when params.noise > 0).
    """

    def __init__(
        self,
        kind: str,
        params: ControllerParams,
        network: NetworkParams,
        goals: np.ndarray,
        dt: float,
        seed: int = 0,
    ) -> None:
        if kind not in CONTROLLERS:
            raise ValueError(f"unknown controller {kind!r}; valid: {', '.join(CONTROLLERS)}")
        self.kind = kind
        self.p = params
        self.net = network
        self.goals = np.asarray(goals, dtype=float).reshape(-1, 2)
        self.n = len(self.goals)
        self.dt = float(dt)
        self.rng = np.random.default_rng(seed)
        self.Ku = params.nod_Ku if kind == "nod" else params.Ku
        self.Kus = params.Kus if kind == "snod" else 0.0
        self.sign = 1.0 if network.sign == "agree" else -1.0
        self.z = [0.0] * self.n
        self.us = [0.0] * self.n
        self.reached = [False] * self.n
        self.detector = SpikeDetector(self.n, z_on=params.z_on, z_off=params.z_off)
        self._goals = self.goals.tolist()
        # The opinions integrate in RK4 steps of at most ode_dt, inputs held over the period.
        self._ode_steps = max(1, math.ceil(self.dt / params.ode_dt - 1e-9))
        self._ode_dt = self.dt / self._ode_steps

    def _inputs(self, obs: Any) -> tuple[list[float], ...]:
        """Attention u, human proxy h, evidence b (R,) and adjacency A (R x R) from observations."""
        p, n = self.p, self.n
        u, h, b = [p.u0] * n, [0.0] * n, [0.0] * n
        if obs.rho.shape[1]:
            rho, eta, eta_h = obs.rho.tolist(), obs.eta.tolist(), obs.eta_h.tolist()
            for i in range(n):
                # The riskiest human gets the robot's attention.
                risks = [risk(x, e, p) for x, e in zip(rho[i], eta[i], strict=True)]
                j = max(range(len(risks)), key=risks.__getitem__)  # first of equals
                r = risks[j]
                u[i] += p.att_gain * r
                # The heading of a human not yet seen moving is unknown (NaN): no proxy then.
                if r > 0.0 and not math.isnan(eta_h[i][j]):
                    proxy = min(max(math.tan(eta_h[i][j]), -p.proxy_max), p.proxy_max)
                    h[i] = p.human_gain * r * proxy
                b[i] = -p.bearing_gain * r * math.sin(eta[i][j])
        if n == 1:
            return u, h, b, [[p.a_self]]
        # a_ik = sign * strength * exp(-dist_ik / decay); robot_dist is NaN on the diagonal.
        c, k = self.sign * self.net.strength, -1.0 / self.net.decay
        A = [[c * math.exp(k * x) for x in row] for row in obs.robot_dist.tolist()]
        for i in range(n):
            A[i][i] = p.a_self
        return u, h, b, A

    def step(self, t: float, obs: Any) -> ControlOutput:
        """Integrate the opinions over one control period and return the commands.

        Args:
            t: time at the start of the period [s].
            obs: `sensing.Observations` of all robots at time t.
        """
        p, n = self.p, self.n
        u, h, b, A = self._inputs(obs)
        if self.kind != "goal":
            args = dict(A=A, u=u, Ku=self.Ku, Kus=self.Kus, d=p.d, tau_z=p.tau_z,
                        tau_us=p.tau_us, b=b, h=h)  # fmt: skip
            for _ in range(self._ode_steps):
                if n <= 8:  # plain-float RK4; numpy's pays off only for bigger teams
                    self.z, self.us = rk4_step_small(self.z, self.us, self._ode_dt, **args)
                else:
                    z, us = rk4_step(np.array(self.z), np.array(self.us), self._ode_dt, **args)
                    self.z, self.us = z.tolist(), us.tolist()
            if p.noise > 0:  # Euler-Maruyama increment, drawn outside the RK stages
                kick = (p.noise / p.tau_z) * math.sqrt(self.dt)
                xi = self.rng.standard_normal(n).tolist()
                self.z = [z + kick * x for z, x in zip(self.z, xi, strict=True)]
        z_arr = np.array(self.z)
        spikes = self.detector.update(t + self.dt, z_arr)

        v, omega, gain = [0.0] * n, [0.0] * n, [0.0] * n
        pos, heading = obs.position.tolist(), obs.heading.tolist()
        for i in range(n):
            dx, dy = self._goals[i][0] - pos[i][0], self._goals[i][1] - pos[i][1]
            self.reached[i] = self.reached[i] or math.hypot(dx, dy) < p.goal_tolerance
            if not self.reached[i]:  # stop at the goal, and stay stopped
                v[i] = p.cruise_speed
                theta_goal = math.atan2(dy, dx)
                omega[i] = p.k_z * self.z[i] - p.k_theta * wrap(heading[i] - theta_goal)
            gain[i] = u[i] - self.us[i] + self.Ku * self.z[i] * self.z[i]
        return ControlOutput(
            v=np.array(v), omega=np.array(omega), z=z_arr, us=np.array(self.us),
            u=np.array(u), gain=np.array(gain), spikes=spikes, reached=np.array(self.reached),
        )  # fmt: skip
