"""Physics stepping: human poses, `mj_step`, contact onsets, and the health check.

A control period of n physics steps is advanced in one of three ways, with bit-identical results
(tested):
- fine: one `mj_step` at a time, each human's mocap pose written before the step and contact
  onsets checked after it;
- coarse: while no chassis is near anything it could touch, the n steps are one call into MuJoCo.
  Mocap poses act on nothing but contacts, so only the pose before the last step matters (it is
  what sensors and `xpos` show afterwards). If a contact shows up anyway, the period is redone
  fine from a saved state, so an onset is always timed to its physics step.
- near: while no contact is possible but a human could come within `PERSONAL_ZONE` (1.2 m) of a
  chassis, the n steps are taken one by one with the poses written as for coarse stepping
  (nothing else between steps), and each step's geom positions are logged for the per-step
  proximity metrics (`world.contacts`); the humans' positions there come from their scripts.
  Fine steps log their geom positions too, so the metrics see every physics step where a robot
  and a human are that close. A contact that shows up anyway is redone fine, as for coarse.
Coarse stepping needs the humans' poses to be known functions of time (`HumanDriver.scripted`);
with any mover that is not, every period is stepped fine.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np

from snod_mujoco.core.errors import SimulationError
from snod_mujoco.core.events import CollisionEvent
from snod_mujoco.world.contacts import PERSONAL_ZONE, ContactMonitor
from snod_mujoco.world.mocap import HumanDriver
from snod_mujoco.world.scene import Scene

# State saved before a coarse stretch of steps, enough to redo it exactly (includes mocap).
# (As an int: converting the enum costs MuJoCo's bindings a third of the call.)
_STATE = int(mujoco.mjtState.mjSTATE_INTEGRATION)
_GAP_MARGIN = 0.02  # [m] extra room when deciding that no contact can begin
_DOF_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_BADQPOS),
    int(mujoco.mjtWarning.mjWARN_BADQVEL),
    int(mujoco.mjtWarning.mjWARN_BADQACC),
}


class Stepper:
    """Advances a scene's physics, moving the humans and watching contacts.

    Args:
        scene: the scene whose `data` is stepped.
        humans: writes the humans' mocap poses (None: humans stay where they are).
        contacts: watches contact onsets after each step (None: not watched, never coarse).
        coarse: allow coarse stepping (the attribute of that name can change it later; False
            steps every period fine, which tests compare against).
    """

    def __init__(
        self,
        scene: Scene,
        humans: HumanDriver | None = None,
        contacts: ContactMonitor | None = None,
        coarse: bool = True,
    ) -> None:
        self.coarse = coarse
        self.scene = scene
        self.humans = humans if humans is not None and scene.n_humans else None
        self.contacts = contacts
        self._m, self._d = scene.model, scene.data
        self._dt = scene.timestep
        self._state = np.empty(mujoco.mj_stateSize(self._m, _STATE))
        self._reach: dict[int, tuple[float, float, float]] = {}  # see _contact_possible
        # Speed bounds for coarse stepping: a chassis centre moves no faster than its wheel
        # rims (the chassis is coaxial with the axle midpoint, so spinning moves no surface
        # toward anything) unless something pushes it, which is a contact; 1.1x for slip.
        rim = scene.wheel_speed_limit.max(axis=1) * scene.wheel_radius
        self._v_robot = 1.1 * float(rim.max()) if scene.n_robots else 0.0
        self._v_human = max((s.max_speed for s in scene.human_scripts), default=0.0)
        self._can_coarse = contacts is not None and (humans is None or humans.scripted)
        # Near stepping takes human centres from the scripts: exact where the human geoms sit
        # on their mocap bodies' vertical axes (the shipped human).
        hg = scene.human_geom_ids
        on_axis = bool(np.all(self._m.geom_pos[hg, :2] == 0.0))
        self._can_near = self.humans is None or on_axis
        if contacts is not None and self.humans is not None:
            contacts.script_positions = self._script_positions
        d = self._d
        # Views of the data's arrays, taken once (each attribute access builds a new view).
        self._qpos, self._qvel = d.qpos, d.qvel
        self._mpos, self._mquat = d.mocap_pos, d.mocap_quat
        self._warn, self._warn_info = d.warning.number, d.warning.lastinfo
        self.reset()

    def reset(self) -> None:
        """Forget the warnings on record (after the data was reset)."""
        self._warn_seen = np.zeros_like(self._warn).tobytes()

    # ---------------------------------------------------------------- stepping

    def step(self, n: int) -> list[CollisionEvent]:
        """Advance n physics steps; returns the collision onsets, in time order.

        When allowed (`coarse`, contacts watched, scripted humans): coarse if neither a contact
        nor a human within `PERSONAL_ZONE` of a chassis is possible within the n steps, near if
        only the latter is; fine otherwise. A MuJoCo fatal error (e.g. more contacts than its
        arena holds) is a `SimulationError` at the time reached.
        """
        try:
            if self.coarse and self._can_coarse and n > 1:
                possible = self._contact_possible(n)
                if possible is False:
                    return self._step_coarse(n)
                if possible is None and self._can_near:
                    return self._step_near(n)
            return self._step_fine(n)
        except mujoco.FatalError as err:
            raise SimulationError(float(self._d.time), "", f"MuJoCo error: {err}") from None

    def _contact_possible(self, n: int) -> bool | None:
        """Could any chassis touch anything during the next n steps (True)? If not, could it
        come within `PERSONAL_ZONE` of a human (None)? Neither: False. Conservative.

        Each chassis centre moves at most `_v_robot`, each human at its script's maximum
        speed; a gap larger than what both can close in n steps (plus a margin for one step of
        sensor lag and rounding) cannot close. The second, wider threshold for humans (the
        personal zone) is what makes the per-step proximity metrics see every step within it.
        """
        reach = self._reach.get(n)
        if reach is None:  # the thresholds of n steps (the same n every control period)
            horizon = (n + 2) * self._dt
            v_robot = self._v_robot
            v_human = self._v_human if self.humans is not None else 0.0
            reach_wall = v_robot * horizon + _GAP_MARGIN
            reach_human = (v_robot + v_human) * horizon + _GAP_MARGIN
            reach_robot = 2.0 * v_robot * horizon + _GAP_MARGIN
            reach = self._reach[n] = (reach_wall, reach_human, reach_robot)
        reach_wall, reach_human, reach_robot = reach
        human, robot, wall = self.contacts.nearest_gaps(reach_wall + 0.1)  # type: ignore[union-attr]
        if human <= reach_human or robot <= reach_robot:
            return True
        if wall <= reach_wall:
            return True
        return None if human <= reach_human + PERSONAL_ZONE else False

    def _step_coarse(self, n: int) -> list[CollisionEvent]:
        """n steps in one call into MuJoCo; redone fine if a contact shows up anyway."""
        m, d, contacts = self._m, self._d, self.contacts
        assert contacts is not None
        mujoco.mj_getState(m, d, self._state, _STATE)
        if self.humans is not None:
            k0 = int(self._state.item(0) / self._dt + 0.5)  # the state starts with data.time
            pos, quat, idx = self.humans.row_at(k0 + n - 1, stride=n)
            self._mpos[idx] = pos
            self._mquat[idx] = quat
        mujoco.mj_step(m, d, n)  # nstep, positional: a keyword costs the bindings more
        if contacts.touching():
            mujoco.mj_setState(m, d, self._state, _STATE)
            return self._step_fine(n)
        contacts.untouched()  # as update() would: no onset, the last state's gaps forgotten
        return []

    def _step_near(self, n: int) -> list[CollisionEvent]:
        """n steps one by one, posed as for coarse stepping, each step's geom positions logged;
        redone fine if a contact shows up anyway."""
        m, d, contacts = self._m, self._d, self.contacts
        assert contacts is not None
        mujoco.mj_getState(m, d, self._state, _STATE)
        k0 = int(self._state.item(0) / self._dt + 0.5)  # the state starts with data.time
        start = len(contacts.step_log)
        if self.humans is not None:
            pos, quat, idx = self.humans.row_at(k0 + n - 1, stride=n)
            self._mpos[idx] = pos
            self._mquat[idx] = quat
            start = contacts.log_scripted(k0, n)
        step, log, snapshot = mujoco.mj_step, contacts.step_log.append, contacts.geom_snapshot
        for _ in range(n):
            step(m, d)
            log(snapshot())
        if contacts.touching():
            contacts.drop_log(start)
            mujoco.mj_setState(m, d, self._state, _STATE)
            return self._step_fine(n)
        contacts.untouched()  # as update() would: no onset, the last state's gaps forgotten
        contacts.compact()
        return []

    def _script_positions(self, steps: np.ndarray) -> np.ndarray:
        """Human centres (S, M, 2) [m] at physics steps `steps` (S,), from the scripts."""
        assert self.humans is not None
        return self.humans.poses(np.asarray(steps) * self._dt)[..., :2]

    def _step_fine(self, n: int) -> list[CollisionEvent]:
        """n steps one by one: mocap poses before each; after each, contact onsets and (for the
        proximity metrics) a copy of the geom positions."""
        m, d = self._m, self._d
        step = mujoco.mj_step
        events: list[CollisionEvent] = []
        after = self._after_step()
        if self.humans is not None:
            # Poses for these n steps as precomputed rows: one or two small copies per step.
            k0 = int(d.time / self._dt + 0.5)
            pos, quat, idx = self.humans.rows(k0, n)
            mpos, mquat = self._mpos, self._mquat
            for p, q in zip(pos, quat, strict=True):
                mpos[idx] = p
                if q is not None:
                    mquat[idx] = q
                step(m, d)
                if after is not None:
                    new = after()
                    if new:
                        events.extend(new)
        elif after is not None:
            for _ in range(n):
                step(m, d)
                new = after()
                if new:
                    events.extend(new)
        elif n > 0:
            step(m, d, nstep=n)  # nothing to do between steps: one call into MuJoCo
        if self.contacts is not None and self.contacts.logs_steps:
            self.contacts.compact()
        return events

    def _after_step(self) -> Callable[[], list[CollisionEvent]] | None:
        """What runs after each fine step: `ContactMonitor.update`, preceded by appending the
        geom positions to its step log when it has robots and humans (one bytes copy)."""
        contacts = self.contacts
        if contacts is None:
            return None
        update = contacts.update
        if not contacts.logs_steps:
            return update
        log, snapshot = contacts.step_log.append, contacts.geom_snapshot

        def after() -> list[CollisionEvent]:
            log(snapshot())
            return update()

        return after

    # ---------------------------------------------------------------- health

    def check_finite(self, t: float | None = None) -> None:
        """Raise SimulationError if any qpos/qvel is not finite or MuJoCo raised a warning.

        Args:
            t: simulated time to report [s]; defaults to `data.time`.

        The error names the robot whose state is not finite, or for a bad-qpos/qvel/qacc
        warning the robot owning the dof MuJoCo reports ("" when not tied to a robot). MuJoCo
        itself resets the state after such a warning, so the warning counters are the signal
        that matters. Cheap enough for every control period (a few µs).
        """
        scene, d = self.scene, self._d
        # One sum per array: NaN or inf anywhere makes it non-finite (Python floats: for a few
        # dozen numbers tolist + sum costs a third of numpy's sum).
        if not math.isfinite(sum(self._qpos.tolist()) + sum(self._qvel.tolist())):
            t = float(d.time) if t is None else float(t)
            for name, (q0, q1), (v0, v1) in zip(
                scene.robot_names, scene.robot_qpos.tolist(), scene.robot_dofs.tolist(), strict=True
            ):
                if not (np.isfinite(d.qpos[q0:q1]).all() and np.isfinite(d.qvel[v0:v1]).all()):
                    raise SimulationError(t, name, "non-finite state (qpos/qvel)")
            raise SimulationError(t, "", "non-finite state (qpos/qvel)")
        # Warning counters only grow: any change since the last check is a new warning (one
        # bytes comparison, the cheapest test of a small array).
        if self._warn.tobytes() != self._warn_seen:
            t = float(d.time) if t is None else float(t)
            seen = np.frombuffer(self._warn_seen, dtype=self._warn.dtype)
            new = np.flatnonzero(self._warn != seen)
            self._warn_seen = self._warn.tobytes()
            kinds = [mujoco.mjtWarning(int(i)).name for i in new]
            # For bad qpos/qvel/qacc MuJoCo stores the offending dof in lastinfo (and resets
            # the state, so the NaN itself is gone): map it back to its robot.
            robot = ""
            for i in new:
                if int(i) in _DOF_WARNINGS:
                    robot = scene.robot_of_dof(int(self._warn_info[i]))
                    break
            raise SimulationError(t, robot, f"MuJoCo warning: {', '.join(kinds)}")
