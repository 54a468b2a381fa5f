"""The contracts between the world and the controllers: types only, importing nothing of
`world/`, `control/` or `sim/`, so either side depends on this module and not on the other.

- `Observations`: what every robot senses at one control instant (a perception,
  `snod_mujoco.perception`, fills it from the sensors' readings; the controllers read it).
- `Command`, `ControlOutput`: what a controller gives back each control period, the body
  commands and the telemetry it declared.
- `TelemetrySpec` (`Series`, `Event`): what a controller declares it reports. The recording's
  series and plots, the metrics' decision fields, the campaign's decision columns and what
  `[expect.<controller>]` may check all come from this one declaration.
- `Passage`: a way through that the robots know, like their goals (a door of a generated
  world, a gap of a `[[passages]]` table): the options of a multi-option controller.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

Pair = tuple[float, float]


class Observations(NamedTuple):
    """What every robot senses at one control instant (world frame unless stated).

    R robots; robot i perceives M_i humans (the oracle: every human, M_i = M; a sensing
    perception: its confirmed tracks, which differ from robot to robot and from one period to
    the next). Robot i's own quantities are element i, per-human and pair quantities row i, in
    one order of its humans (`human_id[i]`). A field that nobody reads (the controller's
    `reads`, `perception.base`) may be None: not computed.

    Attributes:
        time: `data.time` of the observation [s].
        position: [R][2] own position (wheel-axle midpoint) [m].
        heading: [R] own yaw, CCW from +x [rad].
        speed: [R] signed forward speed (velocimeter x, robot frame) [m/s].
        yaw_rate: [R] gyro z [rad/s] (CCW positive; the world yaw rate on flat floor).
        goal: [R][2] own goal [m] (known, not sensed).
        human_position: [R][M_i][2] the humans robot i perceives, their positions [m].
        human_id: [R][M_i] who each is: the oracle's human index, a tracker's track id (ids
            of one robot's tracks are never reused within a run).
        human_rel: [R][M_i] (x ahead, y left) of each human in robot i's frame [m].
        rho: [R][M_i] centre-to-centre distance [m].
        rho_surface: [R][M_i] surface-to-surface distance of the two vertical cylinders
            (rho - robot_radius - human_radius) [m]; < 0 means overlap.
        eta: [R][M_i] bearing of each human in the robot frame (0 ahead, + left) [rad].
        eta_h: [R][M_i] wrap(human_heading - atan2(p_robot - p_human)) [rad]; NaN if unknown.
        human_heading: [R][M_i] estimated human heading [rad]; NaN if unknown.
        human_heading_known: [R][M_i] False until a human has been seen moving.
        human_velocity: [R][M_i] (vx, vy) estimated human velocity [m/s] (zero at first).
        robot_rel: [R][R] (x, y) of robot k in robot i's frame [m]; (NaN, NaN) for k = i.
        robot_dist: [R][R] centre-to-centre distances [m]; NaN for k = i.
        robot_bearing: [R][R] bearing of robot k in robot i's frame [rad]; NaN for k = i.
        radius: [R] own footprint radius [m] (known from the robot description, not sensed).
        obstacles: [R] the static edges robot i perceives (walls, pillars, boxes), each
            (x1, y1, x2, y2) in the world frame [m] (`core.segments`); empty in the open.
    """

    time: float
    position: list[list[float]]
    heading: list[float]
    speed: list[float]
    yaw_rate: list[float]
    goal: list[list[float]]
    human_position: list[list[list[float]]]
    human_id: list[list[int]]
    human_rel: list[list[Pair]]
    rho: list[list[float]]
    rho_surface: list[list[float]]
    eta: list[list[float]]
    eta_h: list[list[float]]
    human_heading: list[list[float]]
    human_heading_known: list[list[bool]]
    human_velocity: list[list[Pair]]
    robot_rel: list[list[Pair]]
    robot_dist: list[list[float]]
    robot_bearing: list[list[float]]
    radius: list[float]
    obstacles: list[list[tuple[float, float, float, float]]]

    def radius_sums(self, i: int) -> list[float]:
        """Robot i's radius plus each human's it perceives [m] (M_i,): centre distance less
        surface distance."""
        return [a - c for a, c in zip(self.rho[i], self.rho_surface[i], strict=True)]


class Passage(NamedTuple):
    """A known way through: the opening between two points a and b (a door between its jambs,
    a gap between two anchors) that a robot crosses on its way to its goal; known, like the
    goals, not sensed (what is in it is perceived: `Observations`).

    Attributes:
        a, b: the opening's two ends (x, y) [m], a != b.
        name: what the recording and errors call it ("door1"; one word).
    """

    a: Pair
    b: Pair
    name: str = ""

    @property
    def width(self) -> float:
        """|b - a| [m]."""
        return ((self.b[0] - self.a[0]) ** 2 + (self.b[1] - self.a[1]) ** 2) ** 0.5

    @property
    def centre(self) -> Pair:
        """The opening's midpoint (x, y) [m]."""
        return (0.5 * (self.a[0] + self.b[0]), 0.5 * (self.a[1] + self.b[1]))


class Command(NamedTuple):
    """The body commands of R robots for one control period (lists or 1-D arrays of R)."""

    v: Sequence[float]  # forward speed [m/s]
    omega: Sequence[float]  # yaw rate [rad/s]


class ControlOutput(NamedTuple):
    """What a controller gives back for one control period.

    Attributes:
        command: the commands the world carries out.
        report: the values of the controller's `TelemetrySpec`, one per key in its order
            (`TelemetrySpec.Report`, a NamedTuple: `report.z`): each series (R,) per robot (a
            list, what the shipped controllers return: a few floats into an array every period
            cost more than everything downstream does with them; or an array), or (R, options)
            for a vector series; each event (R,) ints, 0 where none began.
    """

    command: Command
    report: tuple[Any, ...]


@dataclass(frozen=True)
class Series:
    """One quantity a controller reports every period, per robot.

    Attributes:
        key: its name in the report (`report.<key>`), e.g. "z".
        entity: where the recording plots it, e.g. "opinion/z" (one entity, every robot's line).
        title: the plot's title.
        options: values per robot: 1, a scalar; n > 1, a vector (an opinion over n options:
            one line per robot and option).
        column: 0, the controller's own column of plots; 1, beside the commands.
        state: part of the controller's state, which must stay finite (checked every period:
            `SimulationError` naming the robot otherwise).
        label: how an error names it (default: the key), e.g. "u_s".
    """

    key: str
    entity: str
    title: str
    options: int = 1
    column: int = 0
    state: bool = False
    label: str = ""

    def __post_init__(self) -> None:
        if self.options < 1 or self.column not in (0, 1):
            raise ValueError(f"series {self.key!r}: options >= 1, column 0 or 1")


@dataclass(frozen=True)
class Event:
    """Onsets a controller reports, per robot: an int code each period, 0 where none began.

    Attributes:
        key: its name in the report, e.g. "spikes".
        name: the word for one onset in the event log, e.g. "spike".
        words: what each code means, ((code, words), ...), e.g. ((1, "up (left)"), ...).
        on: the series on whose plot the onsets are drawn as dots (at its value then); None:
            markers in the scene and the event log only.
        decision: decision events: the metrics' decision fields (`spikes` per robot: counts
            per code, times and codes; the decision latency), the campaign's decision columns
            and `[expect]`'s turns come from them. At most one event of a spec is one.
    """

    key: str
    name: str
    words: tuple[tuple[int, str], ...]
    on: str | None = None
    decision: bool = False

    def word(self, code: int) -> str:
        """What an onset of `code` is called ("up (left)"); the code itself if undeclared."""
        return dict(self.words).get(code, str(code))


@dataclass(frozen=True)
class TelemetrySpec:
    """What a controller reports: its series, then its events, in the report's order.

    Attributes:
        series: the per-period quantities.
        events: the onsets.
        risk: the series whose value says how much risk a robot sees (the opinion controllers'
            attention u); None: none.
        risk_threshold: the value of `risk` from which a robot counts as at risk (the decision
            latency runs from there); None: never.
        choice: the series of each robot's chosen option (0-based; < 0: none yet), a controller
            choosing among options (`control.multi`); None: none. The metrics' option fields
            come from it (the choice at the end; its changes, the onsets of the event drawn
            `on` it); the recording draws a line from each robot to its option's point.
        option_names: what each option is called ("door1", ...), one per option.
        option_points: where each option is (x, y) [m] (a passage's centre), one per option;
            () where the options are no places (the two sides of a mover): no line drawn.
    """

    series: tuple[Series, ...] = ()
    events: tuple[Event, ...] = ()
    risk: str | None = None
    risk_threshold: float | None = None
    choice: str | None = None
    option_names: tuple[str, ...] = ()
    option_points: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        keys = self.keys
        if len(set(keys)) != len(keys):
            raise ValueError(f"telemetry keys repeat: {keys}")
        if sum(e.decision for e in self.events) > 1:
            raise ValueError("at most one event of a telemetry spec is its decision events")
        named = {s.key for s in self.series}
        for e in self.events:
            if e.on is not None and e.on not in named:
                raise ValueError(f"event {e.key!r} is drawn on {e.on!r}, which is no series")
        if self.risk is not None and self.risk not in named:
            raise ValueError(f"risk {self.risk!r} is no series")
        if self.choice is not None and self.choice not in named:
            raise ValueError(f"choice {self.choice!r} is no series")
        if self.option_points and len(self.option_points) != len(self.option_names):
            raise ValueError("option_points: one per option (option_names)")

    @property
    def keys(self) -> tuple[str, ...]:
        """The report's fields: every series' key, then every event's."""
        return (*(s.key for s in self.series), *(e.key for e in self.events))

    @functools.cached_property
    def Report(self) -> type:
        """The report's NamedTuple class, fields `keys` (built once per spec)."""
        return NamedTuple("Report", [(k, Any) for k in self.keys])  # type: ignore[misc]

    @property
    def decisions(self) -> Event | None:
        """The decision events (None: the controller makes no decisions to count)."""
        return next((e for e in self.events if e.decision), None)

    @property
    def switches(self) -> Event | None:
        """The changes of the chosen option: the event drawn on `choice` (None: none)."""
        if self.choice is None:
            return None
        return next((e for e in self.events if e.on == self.choice), None)

    def index(self, key: str) -> int:
        """Where `key` is in the report."""
        return self.keys.index(key)

    def series_of(self, key: str) -> Series | None:
        """The series called `key` (None: no such series)."""
        return next((s for s in self.series if s.key == key), None)
