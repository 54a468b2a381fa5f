"""Two knobs of the shared speed law that are off by default (docs/design.md, "Backing off" and
"Enough room"): `speed_gap`, the room past a mover beyond which slowing down buys nothing, and
`reverse_time`, the longest backing off from humans in a row (`control.backoff`)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from snod_mujoco.control.backoff import BackOffBudget
from snod_mujoco.control.risk import GAP_CAP
from snod_mujoco.control.speed import SPEED_FACTORS, SpeedParams, _scores, speed_factor
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

LAW, CRUISE, R = SpeedParams(), 0.8, 0.45  # defaults; cruise [m/s]; robot + human radii [m]
# A human crossing from the left 4 m ahead, 2 m to the side, at 1 m/s: at cruise the robot
# passes it 1.4 m off, slowing to 0.75 x cruise leaves nearly 2 m.
CROSSING = (4.0, 2.0, 0.0, -1.0, R)


def factor(mover: tuple, enough: float = GAP_CAP) -> float:
    return speed_factor([mover], 0.0, CRUISE, LAW.top_speed, LAW.speed_horizon, 1,
                        LAW.reverse_factor, LAW.reverse_gap, enough)  # fmt: skip


def test_by_default_the_robot_slows_for_more_room_up_to_the_cap() -> None:
    scores = dict(_scores([CROSSING], SPEED_FACTORS, CRUISE, 1.0, 0.0, LAW.top_speed, 5.0))
    assert 1.0 < scores[1.0] < scores[0.75] - 0.3  # the precondition: slower buys room
    assert LAW.speed_gap == GAP_CAP and factor(CROSSING) == 0.75


def test_with_enough_room_it_keeps_cruise_speed() -> None:
    # 1.4 m at cruise is as good as 2 m once 1 m is enough; a mover it would pass closer than
    # that still slows it.
    assert factor(CROSSING, enough=1.0) == 1.0
    close = (4.0, 2.0, 0.0, -0.6, R)  # at cruise 0.35 m off, at 0.75 x cruise about 1 m
    assert factor(close, enough=1.0) == 0.75


def test_the_budget_rests_a_robot_from_backing_off_as_long_as_it_backed() -> None:
    budget = BackOffBudget(2, limit=0.5, dt=0.1)
    for _ in range(5):  # 0.5 s of backing: spent
        assert budget.allowed(0)
        budget.record(0, True)
        budget.record(1, False)
    assert not budget.allowed(0) and budget.allowed(1)
    for _ in range(4):  # paid back one second per second
        budget.record(0, False)
        assert not budget.allowed(0)
    budget.record(0, False)
    assert budget.allowed(0)
    unlimited = BackOffBudget(1, limit=0.0, dt=0.1)
    for _ in range(1000):
        unlimited.record(0, True)
    assert unlimited.allowed(0)


def _longest_backing(path: Path, reverse_time: float) -> tuple[float, bool]:
    """The longest backing off in a row [s] of the robot of `path` under S-NOD, and whether it
    reached its goal."""
    sc = load_scenario(str(path))
    sc = dataclasses.replace(
        sc,
        controller_params=sc.controller_params.with_component("speed", reverse_time=reverse_time),
    )
    episode = Episode(sc, "snod")
    episode.reset(0)
    longest = run = 0
    for _ in range(episode.periods(episode.duration)):
        decision = episode.decide()
        episode.advance(decision)
        run = run + 1 if decision.output.command.v[0] < 0.0 else 0
        longest = max(longest, run)
    reached = bool(((episode.positions[0] - sc.robots[0].goal) ** 2).sum() < 0.3**2)
    return longest * episode.dt, reached


# Two people abreast, 0.7 m apart, walking down the robot's line at 0.7 m/s (social force):
# their side evidence cancels exactly, so only the speed law answers them.
PAIR = """world = "open"
duration = 30.0
controller = "snod"
[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [12.0, 0.0]
""" + "".join(
    f'[[humans]]\ntype = "social_force"\nstart = [8.0, {y}]\nwaypoints = [[-12.0, {y}]]\n'
    "speed = 0.7\n"
    for y in (-0.35, 0.35)
)


@pytest.mark.parametrize("limit", [1.0, 2.0])
def test_a_robot_retreating_before_a_person_walking_at_it_stops_after_its_budget(
    tmp_path: Path, limit: float
) -> None:
    # Without a budget the robot backs away before them, a stretch at a time, for the whole run,
    # and never arrives; with one it backs off at most `limit` in a row, stands, and they (social
    # force) step around it.
    path = tmp_path / "pair.toml"
    path.write_text(PAIR)
    _, reached = _longest_backing(path, 0.0)
    assert not reached
    longest, reached = _longest_backing(path, limit)
    assert longest <= limit + 1e-9 and reached


@pytest.mark.parametrize("controller", ["snod", "nod"])
def test_a_person_met_exactly_head_on_is_passed_on_the_right(
    tmp_path: Path, controller: str
) -> None:
    # One person walking exactly down the robot's line: the side evidence of both lanes is the
    # same, and with no noise the opinion left z = 0 never (the robot backed away before the
    # person for the whole run); the pedestrians' convention (`risk.KEEP_RIGHT`) decides.
    path = tmp_path / "exact.toml"
    path.write_text(PAIR.split("[[humans]]")[0] + '[[humans]]\ntype = "waypoints"\n'
                    "start = [8.0, 0.0]\nwaypoints = [[-12.0, 0.0]]\nspeeds = [0.7]\n")  # fmt: skip
    episode = Episode(load_scenario(str(path)), controller)
    lowest, result = math.inf, None
    episode.reset(0)
    for _ in range(episode.periods(episode.duration)):
        episode.advance(episode.decide())
        lowest = min(lowest, float(episode.positions[0][1]))
    result = episode.run().metrics["robots"][0]
    assert result["reached_goal"] and result["collisions"]["human"] == 0
    assert lowest < -0.3  # it swerved to its right
