"""Parameters of the opinion controllers and of the robot-robot network (scenario tables
`[controller_params]` and `[network]`; a field's name in TOML is its name here)."""

from __future__ import annotations

from dataclasses import dataclass

from snod_mujoco.core.errors import FieldError
from snod_mujoco.model.params import SnodParams
from snod_mujoco.scenario.fields import check_ranges, param


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of the opinion controllers (the README's parameter table says why each)."""

    # Opinion dynamics (paper eq. (5)): Fig. 5's d, a_self, Ku; Fig. 4's Kus and tau_us / tau_z.
    d: float = param(1.0, gt=0)  # damping
    a_self: float = param(1.0, gt=0)  # self-reinforcement a_ii; u0* = d / a_self
    u0: float = param(0.7, ge=0)  # basal attention, below u0* so a lone robot never spikes
    Ku: float = param(2.3, ge=0)  # S-NOD positive-feedback gain on z^2
    Kus: float = param(6.0, ge=0)  # slow-regulator gain
    tau_z: float = param(0.15, ge=1e-3)  # opinion time constant [s], at least 1 ms
    tau_us: float = param(1.5, ge=1e-3)  # slow regulator time constant [s] (10 tau_z)
    # The NOD baseline's Ku: the best of the campaign sweep {0.4, 0.6, 1.2, 2.3} (README, results:
    # 99.9 % mean success over the eight families); the paper's 2.3 locks its decisions.
    nod_Ku: float = param(0.4, ge=0)
    # Additive white noise on z [sqrt(s)]: tau_z dz = f dt + noise dW, i.e. each control
    # period z += (noise / tau_z) sqrt(dt) xi.
    noise: float = param(0.0, ge=0)
    # Largest RK4 step of the opinions [s]. One step per 0.1 s control period stays within
    # 0.01 of z (5 mm of path) from a 0.01 s reference on the shipped scenarios.
    # At least 0.1 ms; a period takes at most limits.MAX_RK4_STEPS steps (checked per scenario).
    ode_dt: float = param(0.1, ge=1e-4)
    # Attention u = u0 + att_gain * risk, risk from every mover's closest point of approach
    # (control/risk.py): how soon, and how close, it would pass the robot on its heading.
    att_gain: float = param(0.7, ge=0)
    att_time: float = param(4.0, gt=0)  # time to the CPA at which the time factor is 1/2 [s]
    att_power: float = param(4.0, gt=0, le=64)  # Hill exponent of the time factor
    att_gap: float = param(0.5, gt=0)  # CPA gap at which the miss factor is 1/2 [m]
    robot_weight: float = param(1.0, ge=0, le=1)  # other robots count as movers (0: ignored)
    # A robot's att_gap: teammates drive in formation and park beside each other, closer than
    # the room a human is given.
    robot_gap: float = param(0.3, gt=0)  # [m]
    # Inputs from the movers.
    human_gain: float = param(0.0, ge=0)  # weight of the proxy tan(eta_h) of the riskiest human
    proxy_max: float = param(2.0, gt=0)  # bound on |tan(eta_h)|
    side_gain: float = param(2.0, ge=0)  # evidence b toward the side that buys clearance
    side_shift: float = param(0.8, gt=0, le=10)  # lane shift the side is judged at [m]
    # Steering.
    # Physical ranges: a wheeled robot, not a projectile (the wheels' limits cap the rest).
    cruise_speed: float = param(0.8, ge=0.01, le=10)  # [m/s]
    k_theta: float = param(1.4, ge=0, le=100)  # heading regulation gain [1/s]
    k_z: float = param(2.5, ge=0, le=100)  # opinion steering gain [rad/s]
    goal_tolerance: float = param(0.3, gt=0)  # stop when this close to the goal [m]
    # Speed law (control/speed.py, control/steering.py), the same for every controller: slow
    # down with the risk, and near the goal with the heading error, so a robot cannot orbit
    # its goal.
    speed_horizon: float = param(5.0, ge=0)  # movers met within this time set the speed [s]
    top_speed: float = param(1.2, ge=0.01, le=10)  # fastest forward speed the law may pick [m/s]
    approach_radius: float = param(1.5, ge=0)  # slow down within this distance of the goal [m]
    # Backing off (control/speed.py): when every forward speed, standing included, would let a
    # human within reverse_gap (the intimate zone), the robot may reverse at up to
    # reverse_factor x cruise_speed (0: never).
    reverse_factor: float = param(1.0, ge=0, le=1)
    reverse_gap: float = param(0.45, ge=0)  # [m]
    # Risk above which a robot stops slowing for its goal, and a parked robot leaves its goal to
    # let a human by (1: never).
    alert_risk: float = param(0.2, ge=0, le=1)
    # Decision spikes (docs/design.md).
    z_on: float = param(0.5, gt=0)
    z_off: float = param(0.25, gt=0)

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.z_off >= self.z_on:
            raise FieldError("z_off", "must be smaller than z_on")

    def opinion_model(self, Ku: float, Kus: float) -> SnodParams:
        """The S-NOD constants of these parameters with the given Ku and Kus."""
        return SnodParams(d=self.d, Ku=Ku, Kus=Kus, tau_z=self.tau_z, tau_us=self.tau_us)


@dataclass(frozen=True)
class NetworkParams:
    """Robot-robot coupling a_ik = sign * strength * exp(-dist_ik / decay), i != k."""

    sign: str = param("agree", choices=("agree", "disagree"))
    strength: float = param(0.1, ge=0)
    decay: float = param(3.0, gt=0)  # distance over which |a_ik| falls by e [m]

    def __post_init__(self) -> None:
        check_ranges(self)

    @property
    def sign_value(self) -> float:
        """+1 for "agree", -1 for "disagree"."""
        return 1.0 if self.sign == "agree" else -1.0
