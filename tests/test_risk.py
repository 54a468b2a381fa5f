"""The geometry behind attention, side evidence and the speed law (snod_mujoco/control/risk.py),
checked on encounters whose answer is known from the geometry alone."""

from __future__ import annotations

import math

import pytest

from snod_mujoco.control.inputs import InputParams
from snod_mujoco.control.risk import GAP_CAP, KEEP_RIGHT, cpa, mover_risk
from snod_mujoco.control.speed import SpeedParams, speed_factor
from snod_mujoco.task.params import TaskParams

P, LAW, TASK = InputParams(), SpeedParams(), TaskParams()  # the defaults of each component
R = 0.45  # robot 0.2 m + human 0.25 m [m]
HILL = (P.att_time, P.att_power, P.att_gap, P.side_shift)


def risk(rx, ry, vx, vy, heading=0.0, goal_heading=0.0, t_goal=math.inf):
    """A mover at (rx, ry) [m] moving (vx, vy) [m/s], for a robot at the origin at cruise."""
    return mover_risk(rx, ry, vx, vy, R, heading, goal_heading, TASK.cruise_speed, *HILL, t_goal)


def test_cpa_of_a_mover_walking_straight_at_the_robot() -> None:
    t, gap = cpa(10.0, 0.0, -2.0, 0.0, R)
    assert t == pytest.approx(5.0) and gap == pytest.approx(-R)
    t, gap = cpa(10.0, 1.0, -2.0, 0.0, R)  # a parallel line 1 m to the left
    assert t == pytest.approx(5.0) and gap == pytest.approx(1.0 - R)
    t, gap = cpa(-3.0, 0.0, -1.0, 0.0, R)  # behind and moving away
    assert math.isinf(t) and gap == pytest.approx(3.0 - R)
    t, gap = cpa(10.0, 1.0, -2.0, 0.0, R, t_max=2.0)  # the robot stops after 2 s
    assert t == 2.0 and gap == pytest.approx(math.hypot(6.0, 1.0) - R)


def test_a_head_on_mover_is_a_risk_with_no_side_to_prefer_but_the_convention() -> None:
    m = risk(4.0, 0.0, -1.0, 0.0)  # as another robot is judged: no convention
    assert m.risk > 0.8 and m.side == 0.0  # the robots' coupling breaks their ties
    # A human: keep right, by a nudge any real asymmetry outweighs.
    human = mover_risk(4.0, 0.0, -1.0, 0.0, R, 0.0, 0.0, TASK.cruise_speed, *HILL,
                       keep_right=KEEP_RIGHT)  # fmt: skip
    assert human.risk == m.risk and human.side == -KEEP_RIGHT
    offset = mover_risk(4.0, -0.1, -1.0, 0.0, R, 0.0, 0.0, TASK.cruise_speed, *HILL,
                        keep_right=KEEP_RIGHT)  # fmt: skip
    assert offset.side > KEEP_RIGHT  # 0.1 m to the right of the line: pass on the left


def test_the_side_is_away_from_an_offset_oncoming_human() -> None:
    left, right = risk(4.0, 0.2, -1.0, 0.0), risk(4.0, -0.2, -1.0, 0.0)
    assert left.side < 0.0 < right.side  # pass on the side away from the human's line
    assert left.side == pytest.approx(-right.side)


def test_a_crossing_human_is_passed_behind_if_early_and_in_front_if_late() -> None:
    # From the left, walking right at 1 m/s across the robot's path 3 m ahead, which the robot
    # reaches in 3.75 s: the human gets there at 3.0 s (early), 3.75 s or 4.5 s (late).
    early, timed, late = (risk(3.0, y, 0.0, -1.0) for y in (3.0, 3.75, 4.5))
    assert min(early.risk, timed.risk, late.risk) > 0.4
    assert early.side > 0.0  # left: behind it, where it came from
    assert timed.side == pytest.approx(0.0, abs=1e-12)  # either way: the opinion decides
    assert late.side < 0.0  # right: ahead of it, away from where it comes from
    assert risk(3.0, -3.0, 0.0, 1.0).side == pytest.approx(-early.side)  # mirrored


def test_movers_that_pass_wide_or_walk_away_carry_no_risk() -> None:
    assert risk(3.0, 2.0, 0.8, 0.0).risk == 0.0  # beside, walking the robot's way and speed
    assert risk(-2.0, 0.0, -1.0, 0.0).risk == 0.0  # behind, walking away
    wide = risk(6.0, 2.0, -1.0, 0.0)  # passes 2 m to the side
    assert wide.risk < 0.01


def test_a_turn_into_the_path_raises_the_risk_at_once() -> None:
    before = risk(3.0, 1.0, -1.0, 0.0)  # walking past 1 m to the left
    after = risk(3.0, 1.0, -1.0 * math.cos(0.5), -math.sin(0.5))  # turned 29 deg toward it
    assert after.risk > 2 * before.risk and after.risk > 0.9


def test_a_teammate_beyond_the_goal_is_no_threat() -> None:
    # A parked robot 1 m past the goal, which the robot reaches in 2.5 s.
    hill = (P.att_time, P.att_power, P.robot_gap, P.side_shift)
    parked = mover_risk(3.0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, TASK.cruise_speed, *hill, 2.5)
    assert parked.risk < 0.1
    unbounded = mover_risk(3.0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, TASK.cruise_speed, *hill)
    assert unbounded.risk > 0.5


def test_the_goal_is_no_refuge_from_a_human_who_walks_through_it() -> None:
    # The goal 2 m ahead, reached in 2.5 s; a human crossing from the left walks through it at
    # 5 s, when the robot stands there: a risk, though the robot's path is clear until then (at
    # 2.5 s the human is still 2.5 m away).
    m = risk(2.0, 5.0, 0.0, -1.0, t_goal=2.5)
    assert m.risk > 0.25  # met in 5 s: time factor 0.29, miss factor 1
    # Walking through 1.5 m beyond the goal instead: the standing robot is passed wide.
    assert risk(3.5, 5.0, 0.0, -1.0, t_goal=2.5).risk < 0.05
    # cpa's second piece: the robot stops at t_max, the mover walks on at its own velocity.
    t, gap = cpa(2.0, 5.0, -TASK.cruise_speed, -1.0, R, t_max=2.5, vx=0.0, vy=-1.0)
    assert t == pytest.approx(5.0) and gap == pytest.approx(-R)


def test_a_parked_robot_is_judged_standing() -> None:
    # A robot standing (speed 0, t_goal 0): a walker coming at it is a risk, one passing 2 m
    # off is not.
    hill = (P.att_time, P.att_power, P.att_gap, P.side_shift)
    at_it = mover_risk(0.0, 3.0, 0.0, -1.0, R, 0.0, 0.0, 0.0, *hill, 0.0)
    wide = mover_risk(2.5, 3.0, 0.0, -1.0, R, 0.0, 0.0, 0.0, *hill, 0.0)
    assert at_it.risk > 0.7 and wide.risk < 0.01  # met in 3 s: time factor 0.76


def test_the_speed_law_runs_from_a_mover_closing_from_behind() -> None:
    # Walking the robot's way at 1.3 m/s, 1 m behind: met in 2 s at cruise; only speeding up
    # gets away (at top speed, not within the horizon).
    assert speed((-1.0, 0.0, 1.3, 0.0, R)) > 1.0
    # The same walker ahead, walking away: followed by steering, not by speed.
    assert speed((2.0, 0.0, 0.5, 0.0, R)) == 1.0


def speed(*movers, heading=0.0):
    return speed_factor(list(movers), heading, TASK.cruise_speed, LAW.top_speed, LAW.speed_horizon)


def test_the_speed_law_yields_to_a_crossing_human() -> None:
    # Crossing from the left at 1 m/s, timed to meet the robot 3 m ahead.
    assert speed((3.0, 3.75, 0.0, -1.0, R)) < 1.0
    assert speed() == 1.0  # nobody around


def test_the_speed_law_speeds_up_away_from_a_human_closing_from_behind_the_side() -> None:
    # Coming at the robot's flank from behind-left: going faster gets out of its way.
    assert speed((-1.5, 1.5, 1.0, -1.0, R)) > 1.0


def test_the_speed_law_leaves_standing_and_same_way_movers_to_steering() -> None:
    assert speed((3.0, 0.0, 0.0, 0.0, R)) == 1.0  # a standing human on the path
    assert speed((3.0, 0.0, 0.4, 0.0, R)) == 1.0  # a slower human walking the robot's way
    assert speed((3.0, 0.0, -1.0, 0.0, R)) == 1.0  # head-on: waiting does not help


def test_gap_cap_bounds_the_side_evidence() -> None:
    for y in (-3.0, -0.5, 0.0, 0.5, 3.0):
        for vy in (-1.0, 0.0, 1.0):
            m = risk(4.0, y, -0.5, vy)
            assert -1.0 <= m.side <= 1.0 and 0.0 <= m.risk <= 1.0
    assert P.att_gap < GAP_CAP


def backing(*movers, n_humans=None, factor=LAW.reverse_factor):
    """The speed law with backing off as the defaults have it."""
    return speed_factor(list(movers), 0.0, TASK.cruise_speed, LAW.top_speed, LAW.speed_horizon,
                        n_humans, factor, LAW.reverse_gap)  # fmt: skip


# A human crossing from the left at 1.3 m/s, 0.6 m ahead and 1.2 m to the side: every forward
# speed, standing included, lets it within 0.15 m or into the robot (whose front is in its
# path); backing off lets it pass 0.6 m in front.
CUTTING = (0.6, 1.2, 0.0, -1.3, R)


def test_a_human_walking_into_the_robot_makes_it_back_off() -> None:
    assert backing(CUTTING) < 0.0
    # Forward only (reverse_factor 0): the least central of the colliding speeds, not reverse.
    assert backing(CUTTING, factor=0.0) >= 0.0


def test_backing_off_answers_humans_only() -> None:
    # The same mover as another robot (n_humans = 0): robots backing away from each other would
    # do so for good.
    assert backing(CUTTING, n_humans=0) >= 0.0
    assert backing(CUTTING, n_humans=1) < 0.0


def test_no_backing_off_from_a_human_who_walks_on_at_the_robot() -> None:
    # Head-on at 1 m/s, 3 m away: backing at cruise only delays the contact past the horizon,
    # and it is scored over the whole CPA, so it buys nothing; and not from one who passes
    # beside the robot when it stands (more than reverse_gap away).
    assert backing((3.0, 0.0, -1.0, 0.0, R)) >= 0.0
    assert backing((3.0, 1.2, -0.5, 0.0, R)) >= 0.0


def test_speeds_that_all_touch_are_ranked_by_how_central_the_contact_is() -> None:
    # A human coming from ahead-left, 0.8 m ahead: every forward speed ends in contact; the
    # gaps are compared below zero (clipped at 0 they would all tie, and the tie-break would
    # keep cruise), so the robot speeds up to come nearest to slipping past.
    from snod_mujoco.control.speed import _scores

    near = [(0.8, 0.9, -0.5, -1.0, R)]
    scores = dict(_scores(near, (0.0, 0.5, 1.0, 1.5), TASK.cruise_speed, 1.0, 0.0, 10.0, 5.0))
    assert max(scores.values()) < 0.0
    assert len(set(scores.values())) == len(scores)  # a strict ranking, no ties at 0
    assert backing(near[0], factor=0.0) == 1.5
