"""The reactive pedestrians (`humans.reactive`, `social_force`, `orca`; issue 23): closed-form
expectations on standalone movers, the social force against navground's own, a real MuJoCo
episode (coarse stepping exact, bit-identical reruns), the navground peers' loop moving the
humans exactly as the MuJoCo loop does, and bad input."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from snod_mujoco import cli
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.segments import box_edges
from snod_mujoco.humans.base import Sighting, States, Surroundings, WorldView, plan_movers
from snod_mujoco.humans.orca import OrcaType
from snod_mujoco.humans.reactive import MAX_SPEED_RATIO, TOUCH_MARGIN
from snod_mujoco.humans.scripts import WaypointWalker
from snod_mujoco.humans.sight import Sight, WallEdges, as_complex, as_plane
from snod_mujoco.humans.social_force import SocialForceType, force_params, social_force
from snod_mujoco.humans.twins import reactive_twin
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

DT = 0.002  # [s] the physics step
BODY = 0.25  # [m] the human model's radius
ROBOT = 0.2  # [m] the diffdrive chassis' radius
MODELS = [SocialForceType, OrcaType]


def walk(specs, seconds, robot=None, walls=(), together=True, lag=False):
    """Movers stepped standalone at their decisions, as the world would: each sees the others
    where their paths put them (lag: one physics step earlier, as the world shows them: the
    pose written for the step before) and a robot at robot(t) = (x, y, vx, vy) (None: no
    robot); together: decided as the world decides them (`plan_movers`: one call per model),
    else one by one (`plan`). Returns the movers and every human's position at each decision
    (K, M, 2)."""
    movers = [s.mover() for s in specs]
    n_r = 0 if robot is None else 1
    for m in movers:
        m.bind(Surroundings(tuple(walls), np.full(n_r, ROBOT), BODY, DT))
        m.reset(0)
    plans, every = list(enumerate(movers)), [m.decision_steps for m in movers]
    sight, out = Sighting(DT), []
    for k in range(0, round(seconds / DT), every[0]):
        t = k * DT
        xy = np.array([m.poses(max(t - DT, 0.0) if lag else t)[:2] for m in movers])
        r = np.zeros((0, 4)) if robot is None else np.array([robot(t)])
        robots = States(r[:, :2], np.zeros(n_r), r[:, 2:])
        humans = States(xy, np.zeros(len(xy)), sight.see(k, xy))
        if together:
            plan_movers(plans, every, k, t, robots, humans)
        else:
            for j, m in plans:
                rest = np.arange(len(xy)) != j
                others = States(*(a[rest] for a in humans))
                m.plan(t, WorldView(t, robots, others))
        out.append(xy)
    return movers, np.array(out)


@pytest.mark.parametrize("model", MODELS)
def test_a_human_walks_to_its_goal_at_its_desired_speed_and_stands(model: type) -> None:
    (mover,), xy = walk([model(start=(0.0, 0.0), waypoints=((8.0, 0.0),))], 9.0)
    period = mover.decision_steps * DT
    speed = np.hypot(*np.diff(xy[:, 0], axis=0).T) / period
    np.testing.assert_allclose(xy[:, 0, 1], 0.0, atol=1e-9)  # a straight line in free space
    assert np.all(speed <= MAX_SPEED_RATIO * 1.2 + 1e-9)
    np.testing.assert_allclose(speed[15:30], 1.2, rtol=0.02)  # at 1.2 m/s once up to speed
    assert 7.7 <= xy[-1, 0, 0] <= 8.0 and np.all(xy[-5:, 0] == xy[-1, 0])  # arrived, stands


@pytest.mark.parametrize("model", MODELS)
def test_two_humans_head_on_avoid_each_other(model: type) -> None:
    a = model(start=(-4.0, 0.0), waypoints=((4.0, 0.0),))
    b = model(start=(4.0, 0.05), waypoints=((-4.0, 0.0),))
    _, xy = walk([a, b], 10.0)
    gap = np.hypot(*(xy[:, 0] - xy[:, 1]).T)
    assert gap.min() > 2 * BODY  # never overlap
    assert np.abs(xy[:, :, 1]).max() > 0.15  # they stepped aside
    assert xy[-1, 0, 0] > 3.6 and xy[-1, 1, 0] < -3.6  # and both got there


@pytest.mark.parametrize("model", MODELS)
def test_a_human_stops_at_a_wall_rather_than_crossing_it(model: type) -> None:
    wall = box_edges(2.1, 0.0, 0.1, 3.0, 0.0)  # a wall 0.2 m thick across its way, x in [2, 2.2]
    (_,), xy = walk([model(start=(0.0, 0.0), waypoints=((4.0, 0.0),))], 8.0, walls=wall)
    assert xy[:, 0, 0].max() <= 2.0 - BODY + 1e-9  # its body never entered the wall
    assert xy[-1, 0, 0] > 1.0  # it walked up to it


def standing_robot(t: float) -> tuple[float, float, float, float]:
    """A robot standing 0.1 m off the human's line (exactly on it, a symmetric social force or
    ORCA stalls in front of it: neither side is preferred)."""
    return (3.0, -0.1, 0.0, 0.0)


@pytest.mark.parametrize("model", MODELS)
def test_an_aware_human_goes_round_a_robot_and_a_distracted_one_walks_into_it(
    model: type,
) -> None:
    aware = model(start=(0.0, 0.0), waypoints=((6.0, 0.0),))
    distracted = model(start=(0.0, 0.0), waypoints=((6.0, 0.0),), sees_robots=False)
    (_,), seen = walk([aware], 8.0, robot=standing_robot)
    (_lost,), blind = walk([distracted], 8.0, robot=standing_robot)
    touch = BODY + ROBOT + TOUCH_MARGIN
    gap_seen = np.hypot(seen[:, 0, 0] - 3.0, seen[:, 0, 1] + 0.1)
    gap_blind = np.hypot(blind[:, 0, 0] - 3.0, blind[:, 0, 1] + 0.1)
    assert gap_seen.min() > touch and np.abs(seen[:, 0, 1]).max() > 0.2  # round it
    assert seen[-1, 0, 0] > 5.6  # and on to its goal
    first = int(np.argmax(gap_blind < touch))  # the distracted one: straight into it
    assert gap_blind[first] < touch and np.all(blind[: first + 1, 0, 1] == 0.0)
    # Touched, it stepped straight back (at recoil_speed, along -x) at its next decision.
    assert blind[first + 1, 0, 0] < blind[first, 0, 0]
    assert blind[:, 0, 0].max() < 3.0  # it never walked through


def test_a_touched_human_steps_back_then_stands_for_its_recoil_time() -> None:
    def robot(t: float) -> tuple[float, float, float, float]:  # drives at it, stops overlapping
        x = min(-2.0 + t, -0.4)
        return (x, 0.0, 1.0 if x < -0.4 else 0.0, 0.0)

    spec = SocialForceType(start=(0.0, 0.0), recoil_speed=0.3, recoil_time=1.0)
    (mover,), xy = walk([spec], 6.0, robot=robot)
    period = mover.decision_steps * DT
    dx = np.diff(xy[:, 0, 0]) / period
    back = np.flatnonzero(dx > 0)
    assert len(back) >= 1 and np.allclose(dx[back], 0.3)  # stepped away at 0.3 m/s
    assert np.allclose(xy[:, 0, 1], 0.0)  # straight away from the robot
    gap = xy[-1, 0, 0] + 0.4
    assert gap >= BODY + ROBOT + TOUCH_MARGIN  # no longer touched
    assert np.all(dx[back[-1] + 1 :] == 0.0)  # and stands (no waypoint to walk to)


@pytest.mark.parametrize("model", MODELS)
def test_a_paused_human_stands_at_its_waypoint_then_walks_on(model: type) -> None:
    if model is OrcaType:
        pytest.importorskip("navground.core")
    spec = model(start=(0.0, 0.0), waypoints=((2.0, 0.0), (2.0, 2.0)), speed=1.0,
                 pauses=(1.1, 0.0))  # fmt: skip
    (mover,), xy = walk([spec], 7.0)
    period = mover.decision_steps * DT
    step = np.hypot(*np.diff(xy[:, 0], axis=0).T)
    # It walks from the first decision; its first stand is the pause, within tolerance of the
    # waypoint, 1.1 s rounded up to whole decisions; then it walks on.
    first = int(np.flatnonzero(step == 0.0)[0])
    assert first > 0 and np.all(step[:first] > 0.0)
    run = int(np.flatnonzero(step[first:] > 0.0)[0])  # decisions standing before it walks on
    assert run == math.ceil(1.1 / period - 1e-9)
    assert np.hypot(xy[first + 1, 0, 0] - 2.0, xy[first + 1, 0, 1]) < spec.tolerance
    assert xy[-1, 0, 1] > 1.5  # then walked on to the last waypoint
    twin = reactive_twin(
        WaypointWalker(start=(0.0, 0.0), waypoints=((2.0, 0.0),), speeds=(1.0,), pauses=(2.0,)),
        "social_force",
        {},
    )
    assert twin.pauses == (2.0,)  # a twin carries its script's pauses


def test_the_social_force_of_walkers_deciding_together_is_navgrounds() -> None:
    """Robot-free: W walkers with their own parameters, seeing a random subset of the others
    and of a few more bodies, and walls; each one's velocity is navground's SocialForce for
    that walker alone (navground computes in float32)."""
    core = pytest.importorskip("navground.core")
    rng = np.random.default_rng(1)
    for _ in range(40):
        w, extra = int(rng.integers(1, 7)), int(rng.integers(0, 4))
        specs = [
            SocialForceType(
                start=(0.0, 0.0),
                speed=rng.uniform(0.5, 2.0),
                tau=rng.uniform(0.2, 1.0),
                strength=rng.uniform(0.5, 5.0),
                length=rng.uniform(0.1, 0.6),
                wall_strength=rng.uniform(1.0, 20.0),
                wall_length=rng.uniform(0.1, 0.5),
                sight_angle=rng.uniform(0.5, 3.0),
                out_of_sight=rng.uniform(0.0, 1.0),
                step_duration=rng.uniform(0.2, 2.0),
            )
            for _ in range(w)
        ]
        x, v, target = (
            rng.uniform(-3, 3, (w, 2)),
            rng.uniform(-1, 1, (w, 2)),
            rng.uniform(-8, 8, (w, 2)),
        )
        pos = np.concatenate([x, rng.uniform(-4, 4, (extra, 2))])  # the walkers, then others
        vel = np.concatenate([v, rng.uniform(-1.3, 1.3, (extra, 2))])
        seen = rng.random((w, w + extra)) < 0.7
        seen[np.arange(w), np.arange(w)] = False  # nobody sees itself
        walls = WallEdges(rng.uniform(-5, 5, (int(rng.integers(0, 4)), 4)))
        gap, away = walls.away(as_complex(x))
        sight = Sight(pos, vel, seen, w + extra, np.zeros(0), gap, as_plane(away))
        dt = rng.uniform(0.05, 0.3, w)
        ours = social_force(np.array([force_params(s) for s in specs]), x, v, target, sight, dt)
        for i, spec in enumerate(specs):
            b = core.Behavior.make_type("SocialForce")
            b.kinematics = core.kinematics.OmnidirectionalKinematics(max_speed=100.0)
            b.optimal_speed = spec.speed
            b.tau, b.v_a, b.v_r, b.u_a, b.u_r = (
                spec.tau,
                spec.strength,
                spec.length,
                spec.wall_strength,
                spec.wall_length,
            )
            b.phi, b.c, b.step_duration = spec.sight_angle, spec.out_of_sight, spec.step_duration
            b.position, b.velocity, b.orientation = x[i], v[i], 0.0
            b.actuated_twist = core.Twist2(v[i], 0.0, frame=core.Frame.absolute)
            b.target = core.Target.Point(target[i], tolerance=0.0)
            b.environment_state.neighbors = [
                core.Neighbor(p, BODY, u, 0)
                for p, u in zip(pos[seen[i]], vel[seen[i]], strict=True)
            ]
            b.environment_state.line_obstacles = [
                core.LineSegment(e[:2], e[2:]) for e in walls.edges
            ]
            ref = np.asarray(b.compute_cmd(dt[i], frame=core.Frame.absolute).velocity, float)
            scale = 1 + np.abs(ref).max()
            np.testing.assert_allclose(ours[i], ref, rtol=1e-4, atol=1e-4 * scale)


@pytest.mark.parametrize("model", MODELS)
def test_walkers_deciding_together_walk_as_each_deciding_alone(model: type) -> None:
    """The world decides the walkers of one model in one vectorised call (`plan_all`); each
    one's own `plan` (the same code for one walker, seeing the others) gives the same walk, to
    rounding: a crowd with a robot among it and walls about it, touches included."""
    pytest.importorskip("navground.core")
    rng = np.random.default_rng(3)
    specs = [
        model(
            start=tuple(rng.uniform(-3, 3, 2)),
            waypoints=(tuple(rng.uniform(-3, 3, 2)), tuple(rng.uniform(-3, 3, 2))),
            speed=rng.uniform(0.8, 1.6),
            view_range=rng.uniform(2.0, 6.0),
            sees_robots=bool(j % 3),
        )
        for j in range(8)
    ]
    walls = box_edges(0.0, 3.6, 4.0, 0.1, 0.0) + box_edges(0.0, -3.6, 4.0, 0.1, 0.0)

    def robot(t: float) -> tuple[float, float, float, float]:
        return (-3.0 + 0.6 * t, 0.2, 0.6, 0.0)

    grouped, a = walk(specs, 8.0, robot=robot, walls=walls, lag=True)
    alone, b = walk(specs, 8.0, robot=robot, walls=walls, together=False, lag=True)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    assert np.abs(np.diff(a, axis=0)).sum() > 10.0  # they did walk
    assert [m.decisions for m in grouped] == [m.decisions for m in alone] == [40] * 8
    t = np.arange(len(a)) * grouped[0].decision_steps * DT
    gap = np.hypot(a[:, :, 0] - (-3.0 + 0.6 * t)[:, None], a[:, :, 1] - 0.2)
    assert gap.min() < BODY + ROBOT + TOUCH_MARGIN  # the robot touched someone


MIXED = """
world = "corridor"
duration = 6.0
controller = "goal"
[[robots]]
start = [-6.0, 0.0]
heading = 0.0
goal = [6.0, 0.0]
[[humans]]
type = "social_force"
start = [3.0, 0.1]
waypoints = [[-6.0, 0.0]]
[[humans]]
type = "orca"
start = [-2.0, 1.0]
waypoints = [[5.0, -1.0]]
decision_period = 0.15
[[humans]]
type = "social_force"
start = [0.0, -1.5]
waypoints = [[0.0, -0.3], [0.0, 1.5]]
pauses = [1.3, 0.0]
sees_robots = false
[[humans]]
type = "walker"
start = [-8.0, -1.5]
heading = 0.0
speed = 0.8
"""


class Log:
    """Observer: the whole state after every period."""

    def start(self, episode: Episode) -> None:
        self.state = []

    def step(self, episode: Episode, info: object) -> None:
        d = episode.scene.data
        self.state.append(np.concatenate([d.qpos, d.mocap_pos.ravel(), d.mocap_quat.ravel()]))

    def close(self, episode: Episode) -> None:
        pass


@pytest.fixture
def mixed(tmp_path: Path) -> str:
    path = tmp_path / "mixed.toml"
    path.write_text(MIXED)
    return str(path)


def test_a_mujoco_episode_is_coarse_stepped_exactly_and_reruns_bit_identically(mixed: str) -> None:
    pytest.importorskip("navground.core")
    episode = Episode(load_scenario(mixed))
    assert episode.humans.planned and episode.humans.scripted  # coarse stepping allowed
    runs = []
    for coarse in (True, False):
        episode.stepper.coarse = coarse
        log = Log()
        result = episode.run(observers=[log])
        runs.append((np.array(log.state), result))
    (coarse, a), (fine, b) = runs
    assert np.array_equal(coarse, fine)
    drop = ("wall_time", "provenance")
    assert {k: v for k, v in a.metrics.items() if k not in drop} == {
        k: v for k, v in b.metrics.items() if k not in drop
    }
    log = Log()
    Episode(load_scenario(mixed)).run(observers=[log])
    assert np.array_equal(np.array(log.state), coarse)  # a new episode: the same run
    sf, orca = episode.humans.movers[:2]
    assert sf.decisions == 30 and orca.decision_steps == 75 and orca.decisions == 40
    # The humans stayed between the corridor's walls (|y| <= 2 - their radius).
    d = episode.scene.data
    ids = episode.scene.human_mocap_ids
    assert np.all(np.abs(d.mocap_pos[ids, 1]) <= 2.0 - BODY + 1e-9)
    assert d.mocap_pos[ids[0], 0] < 0.0  # the first walked past the robot's start line


def humans_in_both_loops(sc) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The humans' positions (K, H, 2) [m] after each of the scenario's K control periods as
    the MuJoCo loop posed them (mocap); navground HL's loop's humans at every physics step
    (S + 1, H, 2) [m]; and the steps (K,) of that array the MuJoCo rows match."""
    from snod_mujoco.baselines.navground import simulate

    peer = simulate(sc, "navground_hl")
    log = Log()
    episode = Episode(sc)
    result = episode.run(observers=[log])
    ids = episode.scene.human_mocap_ids
    nq = episode.scene.model.nq
    mocap = np.array(log.state)[:, nq : nq + 3 * episode.scene.model.nmocap].reshape(
        len(result.t), -1, 3
    )[:, ids, :2]
    # After period k the mocap holds the pose written before its last physics step.
    steps = np.arange(1, len(result.t) + 1) * sc.physics.substeps - 1
    return mocap, peer.humans, steps


def test_the_peers_loop_moves_the_humans_as_the_mujoco_loop_does(mixed: str) -> None:
    pytest.importorskip("navground.core")

    # Robot-free for the humans: the one robot parks far off, seen by nobody.
    text = MIXED.replace("[-6.0, 0.0]\nheading", "[-9.5, 1.5]\nheading").replace(
        "goal = [6.0, 0.0]", "goal = [-9.0, 1.5]"
    )
    text = text.replace('type = "social_force"', 'type = "social_force"\nsees_robots = false')
    text = text.replace('type = "orca"', 'type = "orca"\nsees_robots = false')
    text = text.replace("sees_robots = false\nstart = [0.0, -1.5]", "start = [0.0, -1.5]")
    Path(mixed).write_text(text)
    mocap, peer, steps = humans_in_both_loops(load_scenario(mixed))
    tolerance = 1e-12  # [m]: stated; they agree bit for bit
    assert np.abs(mocap - peer[steps]).max() <= tolerance
    assert np.abs(np.diff(peer[:, :3, 0], axis=0)).sum() > 5.0  # they did walk


@pytest.mark.parametrize(
    ("line", "field", "what"),
    [
        ("tau = 0.0", "humans[0].tau", "> 0"),
        ("radius = -0.1", "humans[0].radius", "> 0"),
        ("decision_period = 0.0", "humans[0].decision_period", "> 0"),
        ("pauses = [1.0, 2.0]", "humans[0].pauses", "2 entries for 1 waypoints"),
        ("pauses = [-1.0]", "humans[0].pauses", ">= 0"),
        ("pauses = [6.5]", "humans[0].pauses[0]", "longer than the run (duration 6 s)"),
    ],
)
def test_bad_parameters_are_one_line_naming_the_field(
    mixed: str, line: str, field: str, what: str
) -> None:
    Path(mixed).write_text(MIXED.replace("start = [3.0, 0.1]", f"start = [3.0, 0.1]\n{line}"))
    with pytest.raises(InputError, match=rf"mixed\.toml: {re.escape(field)}: .*{re.escape(what)}"):
        load_scenario(mixed)


def test_an_unknown_model_is_exit_2_with_one_line(
    mixed: str, capsys: pytest.CaptureFixture[str]
) -> None:
    Path(mixed).write_text(MIXED.replace('"social_force"', '"socialforce"', 1))
    assert cli.main(["run", mixed, "--no-record"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "humans[0].type: 'socialforce' is not one of" in err[0]
    assert "'social_force'" in err[0] and "'orca'" in err[0]
