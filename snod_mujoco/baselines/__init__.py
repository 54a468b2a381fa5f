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

Importing this package imports neither navground nor MuJoCo (campaign files are validated
without them); `run_peer` imports both when it runs.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from snod_mujoco.control.task_params import GoalParams
from snod_mujoco.core.errors import install_hint

if TYPE_CHECKING:
    from snod_mujoco.scenario.load import Scenario

EXTRA = "navground"  # the optional extra the peers need
# The parameters a peer reads: the goal every robot is given (`control.task_params.GoalParams`),
# navground's optimal speed and its task's tolerance. A peer variant sets or sweeps only these.
PEER_PARAMS = tuple(f.name for f in dataclasses.fields(GoalParams) if f.init)


@dataclass(frozen=True)
class Peer:
    """A registered peer planner.

    Attributes:
        name: the name a campaign variant gives as `controller`, e.g. "navground_hl".
        planner: navground's behaviour type name ("HL", "ORCA", "HRVO").
        summary: one line for listings.
    """

    name: str
    planner: str
    summary: str


PEERS: dict[str, Peer] = {
    p.name: p
    for p in (
        Peer("navground_hl", "HL", "navground HL: human-like heuristic (Guzzi et al. 2013)"),
        Peer("navground_orca", "ORCA", "navground ORCA: reciprocal velocity obstacles (RVO2)"),
        Peer("navground_hrvo", "HRVO", "navground HRVO: hybrid reciprocal velocity obstacles"),
    )
}


def peer_names() -> tuple[str, ...]:
    """Names of the registered peers, in registry order."""
    return tuple(PEERS)


def is_peer(name: str) -> bool:
    """Whether `name` is a registered peer (not one of our controllers)."""
    return name in PEERS


def navground_available() -> bool:
    """Whether navground (with its simulator, `navground.sim`) can be imported; imports nothing."""
    try:
        return importlib.util.find_spec("navground.sim") is not None
    except ModuleNotFoundError:  # no top-level `navground` package at all
        return False


def missing_extra(controller: str) -> str | None:
    """The optional extra that `controller` needs and that is not installed ("navground" for a
    peer without navground), or None when it can run here."""
    return EXTRA if is_peer(controller) and not navground_available() else None


def missing_extra_message() -> str:
    """What is wrong with a peer here, for an error or a note: "the navground extra is not
    installed: pip install 'snod-mujoco[navground]' ..." (`errors.install_hint`)."""
    return f"the {EXTRA} extra is not installed: {install_hint(EXTRA)}"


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
