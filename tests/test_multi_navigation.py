"""Navigating with several options (issue 25, items 3-5): the `doors` world and its passages,
the two-option special case (snod_multi with N_o = 2 decides as snod, to rounding), a door that
people walk into makes S-NOD spike to another, and bad options are one line, exit 2."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import mujoco
import numpy as np
import pytest

from snod_mujoco import cli
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.scenario.passages import passages_of
from snod_mujoco.sim import Episode
from snod_mujoco.world.generate import world_spec
from snod_mujoco.world.layouts import layout_class

DOORS = """description = "three doors, the middle one walked into"
duration = {duration}
[world]
type = "doors"
door_y = [-2.5, 0.0, 2.5]
door_widths = [1.2, 1.2, 1.0]
[[robots]]
start = [-5.0, 0.0]
heading = 0.0
goal = [5.0, 0.0]
{extra}
"""
# A person who walks into the middle door at 2-5 s and stands in it.
BLOCKER = """[[humans]]
type = "waypoints"
start = [3.0, 0.3]
waypoints = [[0.0, 0.0]]
speeds = [1.0]
delay = 2.0
"""


def _write(tmp_path: Path, text: str, name: str = "d") -> str:
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return str(path)


def _cli(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return int(code), err.getvalue().strip()


def test_the_doors_world_has_its_openings_where_its_passages_say() -> None:
    world = layout_class("doors")(door_y=(-3.0, 0.5, 3.0), door_widths=(1.0, 1.5, 0.8))
    passages = world.layout().passages
    assert [p.name for p in passages] == ["door1", "door2", "door3"]
    assert [round(p.width, 9) for p in passages] == [1.0, 1.5, 0.8]
    m = world_spec(world).compile()
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    geomid = np.zeros(1, dtype=np.int32)

    def ray(y: float) -> float:  # along +x at height 0.11 m from x = -3
        pnt, vec = np.array([-3.0, y, 0.11]), np.array([1.0, 0.0, 0.0])
        return float(
            mujoco.mj_ray(m, d, pnt, vec, np.array([1, 0, 0, 0, 0, 0], np.uint8), 1, -1, geomid)
        )

    for p in passages:  # through each opening, 5 cm inside its ends: nothing within 6 m
        for y in (p.a[1] + 0.05, p.centre[1], p.b[1] - 0.05):
            assert ray(y) == -1 or ray(y) > 6.0
        for y in (p.a[1] - 0.05, p.b[1] + 0.05):  # just beside: the wall across, at x = -0.05
            assert ray(y) == pytest.approx(2.95, abs=1e-6)


def test_snod_multi_with_two_options_decides_as_snod(tmp_path: Path) -> None:
    # Head-on: the two options are the sides of the oncoming human; z = (x, -x) is eq. (5).
    scenario = load_scenario("head_on")
    a = Episode(scenario, "snod").run(duration=8.0)
    b = Episode(scenario, "snod_multi").run(duration=8.0)
    assert b.z.shape == (*a.z.shape, 2)
    np.testing.assert_allclose(b.z[..., 0], a.z, atol=1e-9)
    np.testing.assert_array_equal(b.z[..., 1], -b.z[..., 0])
    np.testing.assert_allclose(b.us, a.us, atol=1e-9)
    sa, sb = a.metrics["robots"][0]["spikes"], b.metrics["robots"][0]["spikes"]
    assert sa["directions"] and sb["times"] == sa["times"]
    assert sb["directions"] == [1 if d == 1 else 2 for d in sa["directions"]]  # left = option 0
    np.testing.assert_allclose(b.positions, a.positions, atol=1e-6)


def test_a_door_walked_into_makes_snod_multi_spike_to_another(tmp_path: Path) -> None:
    path = _write(tmp_path, DOORS.format(duration=20.0, extra=BLOCKER))
    scenario = load_scenario(path)
    assert len(passages_of(scenario)) == 3
    ep = Episode(scenario, "snod_multi")
    ep.reset()
    choices, spikes, times, path = [], [], [], []
    while ep.t < 20.0 - 1e-9:
        info = ep.step()
        choices.append(info.output.report.choice[0])
        spikes.append(info.output.report.spikes[0])
        times.append(info.t)
        path.append(info.positions[0])
        if info.task.reached[0]:
            break
    choices = np.array(choices)
    # All open, the middle door is the nearest: chosen, and the first spike goes to it.
    assert choices[0] == 1 and next(s for s in spikes if s) == 2
    # As the person walks into it, the robot spikes to a side door, keeps it, and arrives.
    later = [(t, s) for s, t in zip(spikes, times, strict=True) if s in (1, 3)]
    assert later and 2.0 < later[0][0] < 6.0
    assert choices[-1] in (0, 2) and info.task.reached[0] and times[-1] < 20.0
    # Through the door it chose: where its path crosses x = 0 lies within that opening.
    door = passages_of(scenario)[int(choices[-1])]
    path = np.array(path)
    k = int(np.argmax(path[:, 0] > 0.0))
    assert door.a[1] < np.interp(0.0, path[k - 1 : k + 1, 0], path[k - 1 : k + 1, 1]) < door.b[1]


@pytest.mark.parametrize(
    ("table", "world", "field", "what"),
    [
        ("options = 1", "doors", "controller_params.options", "at least 2"),
        ("options = 4", "doors", "controller_params.options", "option 4 has no passage"),
        ("options = 3", "open", "controller_params.options", "no passages"),
        ("open_gain = nan", "doors", "controller_params.open_gain", "not a finite number"),
    ],
)
def test_bad_options_are_one_line_and_exit_2(tmp_path, table, world, field, what) -> None:
    head = (
        DOORS
        if world == "doors"
        else DOORS.replace(
            '[world]\ntype = "doors"\ndoor_y = [-2.5, 0.0, 2.5]\ndoor_widths = [1.2, 1.2, 1.0]',
            'world = "open"',
        )
    )
    text = head.format(duration=1.0, extra="")
    text = 'controller = "snod_multi"\n' + text + f"\n[controller_params]\n{table}\n"
    code, err = _cli(["run", _write(tmp_path, text), "--no-record", "--duration", "0.1"])
    assert code == 2 and len(err.splitlines()) == 1
    assert field in err and what in err and "d.toml" in err


def test_bad_passages_are_one_line_and_exit_2(tmp_path: Path) -> None:
    beside = DOORS.format(duration=1.0, extra="[[passages]]\na = [0.0, 0.0]\nb = [0.0, 1.0]\n")
    code, err = _cli(["scenario", "check", _write(tmp_path, beside, "b")])
    assert code == 2 and "passages: the world type 'doors' declares its own" in err
    same = (
        DOORS.format(duration=1.0, extra="").replace(
            '[world]\ntype = "doors"\ndoor_y = [-2.5, 0.0, 2.5]\ndoor_widths = [1.2, 1.2, 1.0]',
            'world = "open"',
        )
        + "[[passages]]\na = [0.0, 1.0]\nb = [0.0, 1.0]\n"
    )
    code, err = _cli(["scenario", "check", _write(tmp_path, same, "s")])
    assert code == 2 and "passages[0].b" in err and "two distinct ends" in err
    few = DOORS.format(duration=1.0, extra="").replace(
        "door_widths = [1.2, 1.2, 1.0]", "door_widths = [1.2, 1.2]"
    )
    code, err = _cli(["scenario", "check", _write(tmp_path, few, "f")])
    assert code == 2 and "world.door_widths" in err and "one per door" in err


# Four doors; the robot's nearest (door2, y = -1.14) is walked into at about 4 s and stood in
# for 5.6 s; two more people walk into door4 (y = 3.6), far from the robot's goal. After its
# early spike toward door2 the robot's opinion swings to door1 with door4's far negative, so no
# z_ij falls back below z_off: a detector that re-armed only at neutral saw no second spike, and
# the robot waited at door2 and pushed into the person.
STANDER = """description = "four doors, the nearest one stood in"
duration = 30.0
[world]
type = "doors"
door_y = [-3.64, -1.14, 1.28, 3.6]
door_widths = [1.35, 1.05, 0.88, 1.05]
[[robots]]
start = [-6.0, -0.43]
heading = -0.17
goal = [6.0, -2.48]
[[humans]]
type = "waypoints"
start = [5.28, 2.71]
waypoints = [[0.8, -1.14], [0.0, -1.14], [-7.0, -1.14]]
speeds = [1.17, 1.17, 1.17]
pauses = [0.0, 5.6, 0.0]
[[humans]]
type = "waypoints"
start = [4.15, 1.97]
waypoints = [[0.8, 3.6], [0.0, 3.6], [-7.0, 3.6]]
speeds = [0.91, 0.91, 0.91]
pauses = [0.0, 3.05, 0.0]
delay = 0.65
[[humans]]
type = "waypoints"
start = [2.7, -2.56]
waypoints = [[0.8, 3.6], [0.0, 3.6], [-7.0, 3.6]]
speeds = [1.11, 1.11, 1.11]
pauses = [0.0, 1.47, 0.0]
"""


def test_a_swing_to_another_door_without_returning_to_neutral_is_a_spike(tmp_path: Path) -> None:
    ep = Episode(load_scenario(_write(tmp_path, STANDER)), "snod_multi")
    ep.reset()
    spikes, touched = [], []
    while ep.t < 30.0 - 1e-9:
        info = ep.step()
        spikes.append(info.output.report.spikes[0])
        touched += [e for e in info.events if e.kind != "wall"]
        if info.task.reached[0]:
            break
    onsets = [s for s in spikes if s]
    assert onsets[0] == 2 and 1 in onsets[1:]  # door2 first, then a spike toward door1
    assert info.output.report.choice[0] == 0 and info.task.reached[0] and not touched


# Every door stood in for the whole run (each person walks into its door by 1.5 s and stays).
STANDERS = "".join(
    f'[[humans]]\ntype = "waypoints"\nstart = [1.5, {y}]\nwaypoints = [[0.0, {y}]]\n'
    "speeds = [1.0]\n"
    for y in (-2.5, 0.0, 2.5)
)


@pytest.mark.parametrize("controller", ["snod_multi", "nod_multi", "nearest_door", "door_goal"])
def test_a_person_standing_in_the_chosen_door_stops_the_robot_short(
    tmp_path: Path, controller: str
) -> None:
    # The multi-option controllers steer to a passage, not around people, and the shared speed
    # law leaves standing people to the steering: without `options.standing_cap` each of them
    # drove into the person in its door. It waits outside the intimate zone instead.
    scenario = load_scenario(_write(tmp_path, DOORS.format(duration=15.0, extra=STANDERS)))
    robot = Episode(scenario, controller).run().metrics["robots"][0]
    assert robot["collisions"]["human"] == 0
    assert robot["min_clearance_human"] >= scenario.controller_params.speed.reverse_gap - 0.02
