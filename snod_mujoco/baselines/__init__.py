"""Peer baselines: other people's planners, run on the same scenarios as our controllers.

A *peer* is a navigation planner a robotics user might pick instead of S-NOD, run by its own
simulator on exactly the scenario (robots, goals, scripted humans, duration) that a MuJoCo run
gets, and judged by the same metrics code (`sim.metrics`). Registered peers (`PEERS`):

    navground_hl     navground's HL (Guzzi et al. 2013), the "human-like" heuristic
    navground_orca   navground's ORCA (van den Berg et al. 2011, RVO2)
    navground_hrvo   navground's HRVO (Snape et al. 2011)

They run in navground (optional extra `navground`: pip install 'snod-mujoco[navground]'), a
kinematic 2D simulator; `baselines.navground` says how a scenario is set up there, and
docs/baselines.md what differs from a MuJoCo run. A campaign variant names a peer as its
`controller` (`campaign.spec`); `campaign.run` sends it to `run_peer` instead of `sim.Episode`.

The registry (`PEERS`, `missing_extra`) is `baselines.peers`, which `baselines.navground`
imports too; this package re-exports it. Importing it imports neither navground nor MuJoCo
(campaign files are validated without them); `run_peer` imports both when it runs.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

from snod_mujoco.baselines.peers import (
    EXTRA,
    PEERS,
    Peer,
    is_peer,
    missing_extra,
    missing_extra_message,
    navground_available,
    peer_names,
)
from snod_mujoco.task.params import GoalParams

if TYPE_CHECKING:
    from snod_mujoco.scenario.load import Scenario

# The parameters a peer reads: the goal every robot is given (`task.GoalParams`),
# navground's optimal speed and its task's tolerance. A peer variant sets or sweeps only these.
PEER_PARAMS = tuple(f.name for f in dataclasses.fields(GoalParams) if f.init)


def run_peer(scenario: Scenario, peer: str, *, stop_at_goal: bool = False) -> dict[str, Any]:
    """One episode of `scenario` run by `peer` in navground; its metrics JSON object (the
    layout of `sim.metrics.metrics_json`, plus `simulator` and `planner`).

    See `baselines.navground.simulate` for the arguments and errors.
    """
    from snod_mujoco.baselines.navground import simulate

    return simulate(scenario, peer, stop_at_goal=stop_at_goal).metrics


__all__ = [
    "EXTRA",
    "PEERS",
    "PEER_PARAMS",
    "Peer",
    "is_peer",
    "missing_extra",
    "missing_extra_message",
    "navground_available",
    "peer_names",
    "run_peer",
]
