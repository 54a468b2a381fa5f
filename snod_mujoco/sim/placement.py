"""Checks of a scenario's placements against its built world: what no run could make sense of.

`check_placements(scene, scenario)` (called by `sim.Episode` when it builds a scene) raises
`InputError` naming the file and the field for:

- a robot start or goal outside the world's usable extent: the custom numeric `usable_extent`
  (x_min x_max y_min y_max [m]) when the world declares one (the corridor: between its walls,
  along their length; a goal past the walls' end is almost certainly a mistake), else its
  floor (the extent of its plane geoms; a world without a finite floor has no extent to check);
  and outside every free rectangle when the world names them (`usable_regions`: a corner's arms);
- a generated world (`world.layouts`) whose narrowest passage (a corridor's or a door's width)
  is narrower than a robot's chassis plus 5 cm (named at `world.<field>`);
- two robots whose chassis overlap at the start (centres closer than the two radii);
- a robot that starts inside a wall (MuJoCo's signed distance from its chassis to a wall geom
  below -1 mm);
- a goal inside a wall: a chassis centred on the goal would penetrate a wall by more than
  `goal_tolerance`, so the robot could never get within `goal_tolerance` of it;
- a human that starts on a robot (its pose at t = 0 overlaps a chassis): the run would open on a
  collision that no controller caused;
- a scripted human whose path runs through a wall or obstacle (its disc reaches a footprint
  edge, `world.statics`, at some time of the run, sampled every `PATH_SAMPLE` s): a script does
  not avoid walls, so its path must go around them.

Accepted on purpose: humans off the floor (past a corridor's open end), humans on each other, a
robot starting on its goal (it is parked: `scenario.scenario_notes`).
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from snod_mujoco.core.errors import InputError
from snod_mujoco.core.segments import edge_distances
from snod_mujoco.humans.base import is_scripted
from snod_mujoco.world.extent import floor_extent, usable_extent, usable_regions
from snod_mujoco.world.layouts import is_layout
from snod_mujoco.world.scene import Scene
from snod_mujoco.world.statics import static_segments
from snod_mujoco.world.worlds import world_label

if TYPE_CHECKING:
    from snod_mujoco.scenario.load import Scenario

_TOUCH = 1e-3  # [m]: a chassis this deep into a wall at the start is inside it
_FAR = 1.0  # [m]: distances beyond this are not computed exactly (mj_geomDistance distmax)
# [s]: a scripted human's path is checked against the walls this often: at 2.5 m/s (the fastest
# a human may walk) it moves 5 cm in between, a fifth of its 0.25 m radius, so it cannot cross
# a wall between two samples.
PATH_SAMPLE = 0.02
PASSAGE_SLACK = 0.05  # [m]: a passage must be this much wider than a robot's chassis


def _wall_name(m: mujoco.MjModel, g: int) -> str:
    return m.geom(g).name or f"geom {g}"


def _wall_overlap(
    m: mujoco.MjModel, d: mujoco.MjData, chassis: int, walls: np.ndarray
) -> tuple[float, int]:
    """The most negative signed distance [m] from the chassis to a wall, and that wall."""
    worst, which = math.inf, -1
    for w in walls.tolist():
        dist = mujoco.mj_geomDistance(m, d, chassis, w, _FAR, None)
        if dist < worst:
            worst, which = dist, w
    return worst, which


def check_placements(scene: Scene, scenario: Scenario) -> None:
    """Raise InputError for the first placement that no run could make sense of (module
    docstring). Reads the scene's model only: its data may be anywhere in a run."""
    file, m = scenario.source, scene.model
    radius = scene.robot_radius.tolist()
    if is_layout(scene.world) and radius:
        passage = scene.world.layout().passage
        need = 2 * max(radius) + PASSAGE_SLACK
        if passage is not None and passage[1] < need:
            raise InputError(
                file,
                f"world.{passage[0]}",
                f"{passage[1]:g} m is narrower than a robot ({2 * max(radius):g} m wide, "
                f"{need:g} m with room to pass)",
            )
    for i, k in itertools.combinations(range(len(scenario.robots)), 2):
        gap = math.dist(scenario.robots[i].start, scenario.robots[k].start)
        if gap < radius[i] + radius[k]:
            need = radius[i] + radius[k]
            raise InputError(
                file,
                f"robots[{k}].start",
                f"overlaps robots[{i}] (centres {gap:.3f} m apart, the chassis need {need:.3f} m)",
            )
    walls = scene.wall_geom_ids
    tol = scenario.controller_params.task.goal_tolerance
    if len(walls):
        d = mujoco.MjData(m)  # its own data at t = 0 (qpos0: the start poses), moved below
        mujoco.mj_kinematics(m, d)
        chassis = scene.chassis_geom_ids.tolist()
        for i in range(len(scenario.robots)):
            depth, w = _wall_overlap(m, d, chassis[i], walls)
            if depth < -_TOUCH:
                raise InputError(
                    file,
                    f"robots[{i}].start",
                    f"inside the wall {_wall_name(m, w)!r} ({-depth:.3f} m deep)",
                )
        q0 = scene.robot_qpos[:, 0].tolist()
        for i, r in enumerate(scenario.robots):  # every chassis on its goal
            d.qpos[q0[i] : q0[i] + 2] = r.goal
        mujoco.mj_kinematics(m, d)
        for i in range(len(scenario.robots)):
            depth, w = _wall_overlap(m, d, chassis[i], walls)
            if depth < -tol:
                raise InputError(
                    file,
                    f"robots[{i}].goal",
                    f"inside the wall "
                    f"{_wall_name(m, w)!r}: a robot there is {-depth:.3f} m deep, "
                    f"more than goal_tolerance {tol:g} m",
                )
    # After the walls: a goal inside a wall is named as such, not as outside the extent.
    extent = usable_extent(scene)
    where = f"{world_label(scenario.world)} world's usable extent"
    if extent is None:
        extent, where = floor_extent(scene), "world's floor"
    for i, r in enumerate(scenario.robots):
        for name in ("start", "goal"):
            x, y = getattr(r, name)
            if extent is not None and not (
                extent[0] <= x <= extent[1] and extent[2] <= y <= extent[3]
            ):
                raise InputError(
                    file,
                    f"robots[{i}].{name}",
                    f"({x:g}, {y:g}) is outside the "
                    f"{where}, x in [{extent[0]:g}, {extent[1]:g}] m, "
                    f"y in [{extent[2]:g}, {extent[3]:g}] m",
                )
    regions = usable_regions(scene)
    for i, r in enumerate(scenario.robots):
        for name in ("start", "goal"):
            x, y = getattr(r, name)
            if regions and not any(a <= x <= b and c <= y <= d for a, b, c, d in regions):
                shown = "; ".join(f"x in [{a:g}, {b:g}], y in [{c:g}, {d:g}]" for a, b, c, d in
                                  regions)  # fmt: skip
                raise InputError(
                    file,
                    f"robots[{i}].{name}",
                    f"({x:g}, {y:g}) is behind the walls of the {world_label(scenario.world)} "
                    f"world: starts and goals lie in its free parts, {shown} m",
                )
    if len(walls):
        _check_paths(scene, scenario)
    for j, h in enumerate(scenario.humans):
        hx, hy, _ = h.start_pose()
        for i, r in enumerate(scenario.robots):
            gap = math.dist((hx, hy), r.start)
            need = radius[i] + float(scene.human_radius[j])
            if gap < need:
                raise InputError(
                    file,
                    f"humans[{j}].start",
                    f"on robots[{i}] at t = 0 (centres "
                    f"{gap:.3f} m apart, less than the {need:.3f} m of the two "
                    "radii)",
                )


def _check_paths(scene: Scene, scenario: Scenario) -> None:
    """InputError for the first scripted human whose disc reaches a wall's footprint edge at
    some sample of its path over the run (module docstring)."""
    edges = static_segments(scene.model, scene.wall_geom_ids)
    t = np.arange(0.0, scenario.duration + PATH_SAMPLE, PATH_SAMPLE)
    for j, human in enumerate(scenario.humans):
        mover = human.mover()
        if not is_scripted(mover):  # a reactive mover answers for itself
            continue
        p = np.asarray(mover.poses(t))[:, :2]  # (T, 2)
        gap, _ = edge_distances(p, edges)  # (T, S)
        hit = np.flatnonzero(gap.min(axis=1) < float(scene.human_radius[j]))
        if hit.size:
            s = hit[0]
            x, y = p[s]
            raise InputError(
                scenario.source,
                f"humans[{j}]",
                f"its path runs into a wall or obstacle at t = {t[s]:.2f} s, at ({x:.2f}, "
                f"{y:.2f}) m: a scripted human does not avoid walls, route it around them",
            )
