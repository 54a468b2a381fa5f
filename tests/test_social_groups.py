"""Walking groups in the social force (`humans.social_groups`, the `group` field of
`social_force`; issue 23, item 1): the group terms on states of known answer, a group that keeps
together where its members alone drift apart, the gaze term making it walk abreast, groups
deciding in one call as each group alone, a robot-free MuJoCo episode moved alike by the
navground peers' loop, and the bad input the loader refuses in one line with exit 2."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from test_reactive_humans import humans_in_both_loops, walk

from snod_mujoco import cli
from snod_mujoco.core.errors import FieldError
from snod_mujoco.humans.groups import GroupMember
from snod_mujoco.humans.social_force import SocialForceType
from snod_mujoco.humans.social_groups import group_force, groups
from snod_mujoco.humans.twins import check_twin, reactive_twin
from snod_mujoco.scenario.load import load_scenario

BETA = (4.0, 3.0, 1.0, math.pi / 2, 0.3)  # the paper's beta1, beta2, beta3, phi; gap [m]


def _terms(x, v, group, radius=0.25):
    """The group terms of walkers at x (complex) moving at v (complex), all deciding."""
    x, v = np.asarray(x, complex), np.asarray(v, complex)
    known = groups(group, [radius] * len(x), [BETA[-1]] * len(x))
    return group_force(np.tile(BETA, (len(x), 1)), x, v, np.arange(len(x)), x, known)


def test_the_group_terms_are_the_papers_on_states_of_known_answer() -> None:
    # Two abreast 0.9 m apart walking +x: the centre is at 90 degrees, within sight; 0.45 m
    # from it, under (N - 1) / 2 = 0.5 m; farther than 0.3 + 2 x 0.25 m: no term at all.
    f = _terms([0.0, 0.9j], [1.0, 1.0], ["a", "a"])
    np.testing.assert_array_equal(f, [0.0, 0.0])
    # One 2 m ahead of the other: the leader would turn its head 180 degrees, 90 beyond its
    # vision field (f_vis = -beta1 (pi / 2) V), and both are 1 m from the centre (f_att =
    # beta2 toward it); the follower sees the centre straight ahead.
    f = _terms([2.0, 0.0], [1.2, 1.0], ["a", "a"])
    np.testing.assert_allclose(f, [-4.0 * (math.pi / 2) * 1.2 - 3.0, 3.0], atol=1e-12)
    # The centre at 45 degrees behind the side: 45 degrees beyond the field.
    f = _terms([1.0, 0.0, 0.0], [1.0, 1.0j, 0.0], ["a", None, "a"])
    # (the one in no group feels nothing; the standing one turns no head)
    np.testing.assert_allclose(f[1:], [0.0, 0.0], atol=1e-12)
    f = _terms([0.0, -1.0 - 1.0j], [1.0, 0.0], ["a", "a"])
    centre = (-0.5 - 0.5j) - 0.0
    gaze = -4.0 * (3 * math.pi / 4 - math.pi / 2) * 1.0
    np.testing.assert_allclose(f[0], gaze + 3.0 * centre / abs(centre), atol=1e-12)
    # Overlapping members 0.6 m apart (< 0.8 m) push each other apart with beta3 each, a
    # third member within reach of one only; centre attraction is off (within 1 m of it).
    f = _terms([0.0, 0.6, 1.3], [0.0, 0.0, 0.0], ["a", "a", "a"])
    np.testing.assert_allclose(f, [-1.0, 1.0 - 1.0, 1.0], atol=1e-12)
    # Two groups side by side: nobody feels the other group.
    f = _terms([0.0, 0.6, 0.3j, 0.6 + 0.3j], [0.0] * 4, ["a", "a", "b", "b"])
    np.testing.assert_allclose(f, [-1.0, 1.0, -1.0, 1.0], atol=1e-12)


def _three(group, speeds=(1.2, 1.2, 0.8), starts=((0.0, 0.8), (0.0, 0.0), (0.0, -0.8)), **kw):
    return [
        SocialForceType(start=s, waypoints=((14.0, s[1]),), speed=v, group=group, **kw)
        for s, v in zip(starts, speeds, strict=True)
    ]


def _from_centre(xy: np.ndarray) -> np.ndarray:
    """Each walker's distance [m] to the walkers' mean position, at each decision (K, M)."""
    return np.abs((xy - xy.mean(axis=1, keepdims=True)) @ [1.0, 1.0j])


def test_a_group_keeps_together_where_alone_its_slow_member_falls_behind() -> None:
    _, alone = walk(_three(None), 12.0)
    _, grouped = walk(_three("friends"), 12.0)
    assert _from_centre(alone).max() > 2.5  # 0.4 m/s slower for 12 s
    assert _from_centre(grouped).max() < 1.5
    # The group walks on (at its slow member's pace, or a little under: the gaze slows the
    # ones ahead).
    progress = grouped[-1, :, 0] - grouped[0, :, 0]
    assert progress.min() > 0.5 * 0.8 * 12.0 and progress.max() < 0.8 * 12.0 + 1.0


def test_with_the_gaze_term_a_group_walks_abreast_rather_than_in_file() -> None:
    # Starting nearly in single file, the one in front slowest, over 20 s at low density.
    def spread(gaze: float) -> tuple[float, float]:
        specs = _three(
            "trio", (1.2, 1.0, 0.8), ((0.0, 0.1), (-0.8, 0.0), (-1.6, -0.1)), group_gaze=gaze
        )
        _, xy = walk(specs, 20.0)
        late = xy[len(xy) // 2 :]  # the second half: settled
        return float(np.ptp(late[:, :, 0], axis=1).mean()), float(
            np.ptp(late[:, :, 1], axis=1).mean()
        )

    forward, sideways = spread(4.0)
    assert forward < 0.3 * sideways  # abreast: they spread across the walking direction
    blind_forward, blind_sideways = spread(1e-6)  # (a gaze strength must be > 0)
    assert blind_forward > 2 * forward and blind_forward / blind_sideways > 0.5


def test_groups_deciding_in_one_call_walk_as_each_group_alone() -> None:
    # Two groups and a loner, further apart than they see (view_range 5 m): the masks of one
    # vectorised call keep each group's terms its own.
    a = _three("a", starts=((0.0, 0.8), (0.0, 0.0), (-0.5, -0.8)))
    b = [
        SocialForceType(start=(s, 20.0), waypoints=((8.0, 18.0),), speed=v, group="b")
        for s, v in ((0.0, 1.3), (-1.0, 0.9))
    ]
    loner = [SocialForceType(start=(0.0, -20.0), waypoints=((10.0, -20.0),))]
    _, together = walk(a + b + loner, 6.0)
    parts = [walk(specs, 6.0)[1] for specs in (a, b, loner)]
    np.testing.assert_allclose(together, np.concatenate(parts, axis=1), rtol=0, atol=1e-12)


def test_the_twins_of_a_scripted_group_are_a_group_walking_its_path() -> None:
    pair = [
        GroupMember(
            group="pair",
            start=(0.0, 0.0),
            waypoints=((6.0, 0.0), (6.0, 6.0)),
            speed=1.0,
            delay=0.4,
            corner_radius=1.5,
            offset=offset,
        )
        for offset in ((0.0, 0.4), (-0.6, -0.4))
    ]
    twins = [reactive_twin(m, "social_force", {"view_range": 4.0}) for m in pair]
    for member, twin in zip(pair, twins, strict=True):
        assert isinstance(twin, SocialForceType) and twin.group == "pair"
        assert (twin.speed, twin.delay, twin.view_range) == (1.0, 0.4, 4.0)
        assert (*twin.start, twin.heading) == member.start_pose()
        # It ends where its script stands in formation at the end; its corner is where its
        # two offset lines meet (left of the path by 0.4 m: (5.6, 0.4); right: (6.4, -0.4)).
        np.testing.assert_allclose(twin.waypoints[-1], member.poses(30.0)[:2], atol=1e-12)
    np.testing.assert_allclose([t.waypoints[0] for t in twins], [(5.6, 0.4), (6.4, -0.4)])
    _, xy = walk(twins, 22.0)  # (a group walks slower than its desired speed)
    assert _from_centre(xy).max() < 1.0  # together through the turn
    ends = np.array([t.waypoints[-1] for t in twins])
    assert np.abs(xy[-1] - ends).max() < 0.5  # and there (within tolerance and the push)
    with pytest.raises(FieldError, match="'orca' has no groups"):
        reactive_twin(pair[0], "orca", {})
    with pytest.raises(FieldError, match="taken from each drawn human"):
        check_twin("social_force", {"group": "all"})


GROUP = """
world = "open"
duration = 3.0
controller = "goal"
[[robots]]
start = [-9.0, 9.0]
heading = 0.0
goal = [-8.5, 9.0]
[[humans]]
type = "social_force"
start = [0.0, 0.4]
waypoints = [[6.0, 0.4]]
group = "pair"
sees_robots = false
[[humans]]
type = "social_force"
start = [-1.0, -0.4]
waypoints = [[6.0, -0.4]]
speed = 0.9
group = "pair"
sees_robots = false
"""


def test_the_peers_loop_moves_a_group_as_the_mujoco_loop_does(tmp_path: Path) -> None:
    pytest.importorskip("navground.core")
    path = tmp_path / "group.toml"
    path.write_text(GROUP)
    mocap, peer, steps = humans_in_both_loops(load_scenario(str(path)))
    assert np.abs(mocap - peer[steps]).max() <= 1e-12  # [m]: stated (bit for bit)
    # The one behind caught up more than its slower speed alone would let it.
    assert peer[-1, 1, 0] - peer[-1, 0, 0] > -1.0 + 0.3


BAD = {
    "group of one": ('group = "pair"', 'group = "solo"', "humans[0].group: 'solo' has one member"),
    "zero gaze": ('group = "pair"', 'group = "pair"\ngroup_gaze = 0.0', "humans[0].group_gaze: "),
    "negative pull": (
        'group = "pair"',
        'group = "pair"\ngroup_attraction = -1.0',
        "humans[0].group_attraction: ",
    ),
    "empty name": ('group = "pair"', 'group = ""', "humans[0].group: must be a non-empty name"),
    "periods differ": (
        'group = "pair"',
        'group = "pair"\ndecision_period = 0.1',
        "humans[1].decision_period: 0.2 s differs from humans[0]'s 0.1 s",
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_groups_are_one_line_and_exit_2(tmp_path: Path, capsys, case: str) -> None:
    old, new, field = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(GROUP.replace(old, new, 1))
    assert cli.main(["scenario", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: "), err
    assert field in err[0], err
