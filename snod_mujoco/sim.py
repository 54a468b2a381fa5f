"""The closed loop: humans -> actuation -> mj_step x substeps -> sensing -> control -> record.

One control period: sense (MuJoCo sensors only), decide (the opinion controller, no MuJoCo),
write wheel commands, then advance `substeps` physics steps during which the humans move and
contacts are watched. Metrics and the optional recording observe; they never feed back.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from snod_mujoco.actuation import Actuation
from snod_mujoco.config import Scenario
from snod_mujoco.contacts import ContactMonitor
from snod_mujoco.control import CONTROLLERS, ControlOutput, OpinionController
from snod_mujoco.errors import InputError, SimulationError
from snod_mujoco.humans import HumanDriver
from snod_mujoco.metrics import RunMetrics
from snod_mujoco.scene import Scene, build_scene
from snod_mujoco.sensing import Sensing


@dataclass
class RunResult:
    """What a run produced: the metrics JSON object and the per-control-step history."""

    metrics: dict[str, Any]
    t: np.ndarray  # control step end times (K,) [s]
    positions: np.ndarray  # robot positions (K, R, 2) [m], ground truth
    z: np.ndarray  # opinions (K, R)
    us: np.ndarray  # slow regulators (K, R)
    u: np.ndarray  # attention (K, R)
    events: list[Any] = field(default_factory=list)  # collision events


def _check_commands(t: float, out: ControlOutput, robots: list[str]) -> None:
    """Raise SimulationError naming the robot whose opinion state or command is not finite."""
    state = np.column_stack((out.z, out.us, out.v, out.omega))
    if not np.isfinite(state).all():
        i = int(np.flatnonzero(~np.isfinite(state).all(axis=1))[0])
        z, us, v, w = state[i]
        raise SimulationError(
            t, robots[i], f"controller blew up: z={z}, u_s={us}, v={v}, omega={w}"
        )


def make_scene(scenario: Scenario) -> Scene:
    """Assemble the MuJoCo scene of a scenario."""
    return build_scene(
        world=scenario.world,
        robots=scenario.robots,
        humans=scenario.humans,
        timestep=scenario.physics.timestep,
    )


def run(
    scenario: Scenario,
    *,
    controller: str | None = None,
    seed: int | None = None,
    duration: float | None = None,
    save: str | os.PathLike | None = None,
    on_step: Callable[[float, ControlOutput], None] | None = None,
    stop_at_goal: bool = False,
) -> RunResult:
    """Simulate a scenario headless.

    Args:
        scenario: the validated scenario.
        controller: "snod", "nod" or "goal" (default: the scenario's).
        seed: opinion-noise seed (default: the scenario's).
        duration: simulated time limit [s] (default: the scenario's).
        save: write a Rerun recording of the run to this .rrd path (None: no recording).
        on_step: called after every control step with (t [s], ControlOutput).
        stop_at_goal: end the run as soon as every robot has reached its goal (default: run
            the scenario's whole duration, so that a human walking into a parked robot, or a
            robot that leaves its goal, still counts).
    """
    kind = controller or scenario.controller
    if kind not in CONTROLLERS:
        raise InputError("--controller", "controller", f"{kind!r} is not one of {CONTROLLERS}")
    seed = scenario.seed if seed is None else seed
    duration = scenario.duration if duration is None else duration
    dt = scenario.physics.control_period
    substeps = scenario.physics.substeps

    wall0 = time.perf_counter()
    scene = make_scene(scenario)
    data = scene.data
    humans = HumanDriver(scene)
    sensing = Sensing(scene)
    actuation = Actuation(scene)
    contacts = ContactMonitor(scene)
    ctrl = OpinionController(
        kind, scenario.controller_params, scenario.network, scene.goals, dt, seed=seed
    )
    # build_scene placed every human at its t = 0 pose and ran mj_forward: sensors are valid.
    recording = None
    if save is not None:
        from snod_mujoco.recording import Recording  # rerun is imported only when recording

        recording = Recording(save, scene, scenario=scenario.name, controller=kind)
    body_ids = scene.robot_body_ids
    metrics = RunMetrics(scene.robot_names, data.xpos[body_ids, :2])

    n_periods = round(duration / dt)
    hist_t, hist_pos, hist_z, hist_us, hist_u = [], [], [], [], []
    steps = 0
    t = 0.0
    try:
        for k in range(n_periods):
            t = k * dt
            obs = sensing.observe_batch(data)
            out = ctrl.step(t, obs)
            _check_commands(t, out, scene.robot_names)
            actuation.apply(data, out.v, out.omega)
            events = scene.step(substeps, humans, contacts)
            steps += substeps
            t = (k + 1) * dt
            scene.check_finite(t)
            positions = data.xpos[body_ids, :2].copy()
            metrics.update(t, positions, contacts.human_clearance(data), out.spikes, out.reached)
            metrics.add_collisions(events)
            hist_t.append(t)
            hist_pos.append(positions)
            hist_z.append(out.z)
            hist_us.append(out.us)
            hist_u.append(out.u)
            if recording is not None:
                recording.log_step(t, data, out.z, out.us, out.u, out.gain)
                for i in np.flatnonzero(out.spikes):
                    recording.log_spike(t, int(i), int(out.spikes[i]), positions[i])
                for ev in events:
                    recording.log_collision(
                        ev.time, scene.robot_names.index(ev.robot), ev.kind, ev.other, ev.position
                    )
            if on_step is not None:
                on_step(t, out)
            if stop_at_goal and out.reached.all():
                break
    finally:
        if recording is not None:
            recording.close()
    result = metrics.to_dict(
        scenario=scenario.name,
        controller=kind,
        seed=seed,
        sim_time=t,
        steps=steps,
        wall_time=time.perf_counter() - wall0,
    )
    n = len(scene.robot_names)
    return RunResult(
        metrics=result,
        t=np.array(hist_t),
        positions=np.array(hist_pos).reshape(-1, n, 2),
        z=np.array(hist_z).reshape(-1, n),
        us=np.array(hist_us).reshape(-1, n),
        u=np.array(hist_u).reshape(-1, n),
        events=metrics.events,
    )
