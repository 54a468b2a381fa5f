"""The registry of peer planners: their names, navground's behaviour for each, and whether the
optional extra they need is installed here (`missing_extra`). Imports neither navground nor
MuJoCo, so campaign files are validated without them; `baselines.navground` runs a peer.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

from snod_mujoco.core.errors import install_hint

EXTRA = "navground"  # the optional extra the peers need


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


__all__ = [
    "EXTRA",
    "PEERS",
    "Peer",
    "is_peer",
    "missing_extra",
    "missing_extra_message",
    "navground_available",
    "peer_names",
]
