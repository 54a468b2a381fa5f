"""Opinion-driven steering: observations -> (v, omega), for S-NOD, NOD and goal-only robots.

The controller owns every robot's opinion state (z_i, u_s,i) and integrates the multi-agent S-NOD
(paper eq. 6) at the control rate with `dynamics.rk4_step`, inputs held over the control period
(zero-order hold, as on a real robot). It sees only `sensing.RobotObservation`s, never MuJoCo.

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
The NOD baseline is the same law with Kus = 0 (u_s stays 0) and its own, larger, Ku (`nod_Ku`); the
goal baseline holds z = 0 and just drives to the goal.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from snod_mujoco.dynamics import SpikeDetector, rk4_step, rk4_step_small
from snod_mujoco.params import check_ranges, param

CONTROLLERS = ("snod", "nod", "goal")


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of the opinion controller (defaults documented in README "Tuning")."""

    # Opinion dynamics (paper eq. 6); Fig. 6 values for d, a_self, Ku, Kus, tau_us / tau_z.
    d: float = param(1.0, gt=0)  # damping
    a_self: float = param(1.0, gt=0)  # self-reinforcement a_ii; u0* = d / a_self
    u0: float = param(0.8, ge=0)  # basal attention, below u0* so a lone robot never spikes
    Ku: float = param(2.3, ge=0)  # S-NOD positive-feedback gain on z^2
    Kus: float = param(6.0, ge=0)  # slow-regulator gain
    tau_z: float = param(0.15, gt=0)  # opinion time constant [s]
    tau_us: float = param(1.5, gt=0)  # slow regulator time constant [s] (20 tau_z)
    nod_Ku: float = param(2.3, ge=0)  # the NOD baseline's (large) Ku
    noise: float = param(0.0, ge=0)  # additive white noise intensity on z [1/sqrt(s)]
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


def wrap(angle: np.ndarray) -> np.ndarray:
    """Wrap angles to [-pi, pi) [rad]."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _as_list(x: np.ndarray) -> list:
    return x.tolist()


def risk(rho: np.ndarray, eta: np.ndarray, p: ControllerParams) -> np.ndarray:
    """Collision risk of each human in [0, 1]: near (Hill in rho) and ahead (cos eta > 0)."""
    hill = 1.0 / (1.0 + (np.asarray(rho) / p.att_range) ** p.att_power)
    return hill * np.maximum(np.cos(eta), 0.0)


class OpinionController:
    """S-NOD (`kind="snod"`), NOD (`"nod"`) or goal-only (`"goal"`) steering for R robots.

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
        self.z = np.zeros(self.n)
        self.us = np.zeros(self.n)
        self.reached = np.zeros(self.n, dtype=bool)
        self.detector = SpikeDetector(self.n, z_on=params.z_on, z_off=params.z_off)
        # Constant pieces of the inputs, built once (this runs at the control rate).
        self._rows = np.arange(self.n)
        self._u0 = np.full(self.n, params.u0)
        self._zeros = np.zeros(self.n)
        self._A_self = np.full((1, 1), params.a_self)
        self._coupling = self.sign * network.strength
        self._diag = np.eye(self.n, dtype=bool)

    def _inputs(self, obs: Any) -> tuple[np.ndarray, ...]:
        """Attention u, human proxy h, evidence b (R,) and adjacency A (R, R) from observations."""
        p = self.p
        if obs.rho.shape[1]:
            r = risk(obs.rho, obs.eta, p)  # (R, M)
            j = np.argmax(r, axis=1)  # the riskiest human gets each robot's attention
            rows = self._rows
            rj = r[rows, j]
            u = p.u0 + p.att_gain * rj
            # The heading of a human not yet seen moving is unknown (NaN): no proxy then.
            tan = np.tan(obs.eta_h[rows, j])
            proxy = np.where(np.isnan(tan), 0.0, np.clip(tan, -p.proxy_max, p.proxy_max))
            h = (p.human_gain * rj) * proxy
            b = (-p.bearing_gain * rj) * np.sin(obs.eta[rows, j])
        else:
            u, h, b = self._u0, self._zeros, self._zeros
        if self.n == 1:
            return u, h, b, self._A_self
        # robot_dist has NaN on the diagonal; the self term is a_self.
        A = self._coupling * np.exp(obs.robot_dist * (-1.0 / self.net.decay))
        A[self._diag] = self.p.a_self
        return u, h, b, A

    def step(self, t: float, obs: Any) -> ControlOutput:
        """Integrate the opinions over one control period and return the commands.

        Args:
            t: time at the start of the period [s].
            obs: `sensing.Observations` of all robots at time t.
        """
        p = self.p
        u, h, b, A = self._inputs(obs)
        if self.kind != "goal":
            # A few robots: plain-float RK4 (numpy's per-call overhead would dominate).
            step, conv = (rk4_step_small, _as_list) if self.n <= 8 else (rk4_step, np.asarray)
            z, us = step(
                conv(self.z), conv(self.us), self.dt,
                A=conv(A), u=conv(u), Ku=self.Ku, Kus=self.Kus,
                d=p.d, tau_z=p.tau_z, tau_us=p.tau_us, b=conv(b), h=conv(h),
            )  # fmt: skip
            self.z, self.us = np.asarray(z), np.asarray(us)
            if p.noise > 0:  # Euler-Maruyama increment, drawn outside the RK stages
                xi = self.rng.standard_normal(self.n)
                self.z = self.z + (p.noise / p.tau_z) * np.sqrt(self.dt) * xi
        spikes = self.detector.update(t + self.dt, self.z)

        to_goal = self.goals - obs.position
        self.reached |= np.hypot(to_goal[:, 0], to_goal[:, 1]) < p.goal_tolerance
        theta_goal = np.arctan2(to_goal[:, 1], to_goal[:, 0])
        omega = p.k_z * self.z - p.k_theta * wrap(obs.heading - theta_goal)
        v = np.where(self.reached, 0.0, p.cruise_speed)
        omega[self.reached] = 0.0
        gain = u - self.us + self.Ku * self.z**2
        return ControlOutput(
            v=v, omega=omega, z=self.z.copy(), us=self.us.copy(), u=u, gain=gain,
            spikes=spikes, reached=self.reached.copy(),
        )  # fmt: skip


def with_overrides(params: ControllerParams, **changes: Any) -> ControllerParams:
    """A copy of `params` with some fields changed (validated like the original)."""
    return dataclasses.replace(params, **changes)
