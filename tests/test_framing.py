"""`recording.framing`: the floor rectangle the video (before the run) and the recording (after it)
frame, on real runs of the shipped scenarios: the robots in view, the humans' far walks not."""

from __future__ import annotations

import numpy as np
import pytest

from snod_mujoco.recording.framing import (
    MARGIN,
    NEAR,
    PLANNED_MARGIN,
    planned_region,
    run_region,
    widened,
)
from snod_mujoco.scenario.load import load_scenario, scenario_names
from snod_mujoco.sim import Episode


def _walks(episode: Episode) -> np.ndarray:
    """Every human's scripted positions over the run (N, 2) [m], 0.1 s apart."""
    t = np.arange(0.0, episode.duration + 1e-9, 0.1)
    return np.concatenate([h.poses(t)[:, :2] for h in episode.humans.movers])


@pytest.mark.parametrize("name", scenario_names())
def test_the_planned_frame_holds_every_s_nod_robot_at_every_period(name: str) -> None:
    episode = Episode(load_scenario(name), "snod")
    region = planned_region(episode.scene, episode.duration, episode.humans.movers)
    result = episode.run()
    assert region.contains(result.positions).all()  # the video's camera never moves


@pytest.mark.parametrize("name", ["team_agree", "team_disagree"])
def test_the_planned_frame_leaves_out_the_humans_far_walks(name: str) -> None:
    episode = Episode(load_scenario(name))
    region = planned_region(episode.scene, episode.duration, episode.humans.movers)
    scene = episode.scene
    ends = np.concatenate([scene.data.xpos[scene.robot_body_ids, :2], scene.goals])
    half_extent = 0.5 * np.ptp(ends, axis=0)
    assert region.contains(ends).all()
    assert np.all(region.half <= np.maximum(half_extent + NEAR + PLANNED_MARGIN, 2.0) + 1e-9)
    walks = _walks(episode)
    assert walks[:, 0].min() < -25.0  # the walkers go on far past the robots' starts
    assert not region.contains(walks).all()


def test_a_robot_that_leaves_the_planned_frame_widens_it_and_stays_in_view() -> None:
    # Goal-only robots in team_agree back away from the humans for metres past their starts.
    episode = Episode(load_scenario("team_agree"), "goal")
    region = planned_region(episode.scene, episode.duration, episode.humans.movers)
    result = episode.run()
    assert not region.contains(result.positions).all()
    for xy in result.positions:  # as the video does, frame by frame
        grown = widened(region, xy)
        assert grown is region or np.all(grown.half >= region.half)
        region = grown
        assert region.contains(xy).all()
    assert widened(region, result.positions[-1]) is region  # inside: the same rectangle


def test_the_run_frame_takes_humans_only_while_near_a_robot() -> None:
    episode = Episode(load_scenario("team_disagree"))
    result = episode.run()
    robots = result.positions
    scene = episode.scene
    humans = np.stack([h.poses(result.t)[:, :2] for h in episode.humans.movers], axis=1)
    region = run_region(robots, scene.goals, humans)
    assert region.contains(robots).all() and region.contains(scene.goals).all()
    near = np.linalg.norm(humans[:, :, None] - robots[:, None], axis=-1).min(axis=2) <= NEAR
    assert near.any() and (~near).any()
    assert region.contains(humans[near]).all() and not region.contains(humans[~near]).all()
    pts = np.concatenate([robots.reshape(-1, 2), scene.goals])
    assert np.all(region.half <= 0.5 * np.ptp(pts, axis=0) + NEAR + MARGIN + 1e-9)
