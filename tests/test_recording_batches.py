"""The recording's static part, events and blueprint are written from arrays built here
(`columns`, `blueprint_batch`), not through Rerun's archetypes: the files must hold exactly
what the archetypes would have logged, read back with Rerun's own reader, and the fixed cost
per file must stay a bounded number of calls into Rerun.

The references are Rerun's own API used plainly: `rec.log(entity, rr.Boxes3D(...),
static=True)`, `rec.send_property(name, rr.AnyValues(...))`, `rec.send_blueprint(
layout.blueprint(...))`, on a real MuJoCo model with every drawn geom type and real runs.
"""

from __future__ import annotations

import re
import types
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from snod_mujoco.control.opinion import OPINION_TELEMETRY
from snod_mujoco.core.contracts import Series, TelemetrySpec
from snod_mujoco.recording import Recording, RecordingObserver, read_events
from snod_mujoco.recording.blueprint_batch import BlueprintBatch
from snod_mujoco.recording.columns import StaticColumns
from snod_mujoco.recording.framing import Region
from snod_mujoco.recording.layout import blueprint
from snod_mujoco.recording.panels import panels
from snod_mujoco.recording.properties import run_properties
from snod_mujoco.recording.static import initial_kinematics, log_static, plan_bodies
from snod_mujoco.recording.styling import PlotStyle
from snod_mujoco.scenario import load_scenario
from snod_mujoco.sim import Episode

# Every geom type the recording draws, a textured floor, a robot with a body of its own and a
# mocap "human"; names with a space and a slash (escaped entity-path parts).
MJCF = """
<mujoco>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.9 0.9 0.9" rgb2="0.2 0.3 0.4"
             width="64" height="64"/>
    <material name="grid" texture="grid" rgba="1 0.8 0.8 1"/>
    <mesh name="tet" vertex="0 0 0  0.3 0 0  0 0.3 0  0 0 0.3"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" material="grid"/>
    <geom name="wall a/b" type="box" size="2 0.1 0.5" pos="0 3 0.5" euler="0 0 20"
          rgba="0.5 0.4 0.3 1"/>
    <geom name="post" type="cylinder" size="0.2 0.6" pos="2 -2 0.6" rgba="0.1 0.6 0.2 1"/>
    <geom name="rock" type="mesh" mesh="tet" pos="-2 -2 0" euler="10 20 30"/>
    <geom name="hidden" type="sphere" size="0.3" pos="5 5 1" group="3"/>
    <body name="robot0/base" pos="0 0 0.2">
      <freejoint/>
      <geom name="robot0/chassis" type="box" size="0.3 0.2 0.1" rgba="0.2 0.2 0.2 1"/>
      <geom name="robot0/nose" type="sphere" size="0.05" pos="0.3 0 0" rgba="1 1 0 1"/>
      <body name="robot0/arm" pos="0 0 0.15">
        <joint type="hinge" axis="0 0 1"/>
        <geom name="robot0/arm" type="capsule" size="0.04 0.2" euler="0 90 0"
              rgba="0.8 0.1 0.1 1"/>
      </body>
    </body>
    <body name="human 0/human" mocap="true" pos="1 1 0">
      <geom name="human 0/torso" type="ellipsoid" size="0.2 0.15 0.4" pos="0 0 1"
            rgba="0.7 0.5 0.4 1" contype="0" conaffinity="0"/>
      <geom name="human 0/legs" type="cylinder" size="0.15 0.4" pos="0 0 0.4"
            rgba="0.3 0.3 0.6 1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
"""


def _scene() -> types.SimpleNamespace:
    model = mujoco.MjModel.from_xml_string(MJCF)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    body = lambda name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)  # noqa: E731
    return types.SimpleNamespace(
        model=model,
        data=data,
        robot_names=["robot0"],
        robot_body_ids=[body("robot0/base")],
        human_names=["human 0"],
        human_body_ids=[body("human 0/human")],
        goals=np.array([[4.0, -1.0]]),
    )


def _store(path: Path, blueprint_store: bool = False) -> dict[str, dict[str, Any]]:
    """Every entity of the file's recording (or blueprint) store: {entity: {component:
    (static, index names, column metadata, arrow type, rows)}}, row ids and the values of
    `log_time` left out (they differ between any two writes)."""
    reader = RrdReader(str(path))
    store = reader.blueprints()[0] if blueprint_store else reader.recordings()[0]
    out: dict[str, dict[str, Any]] = {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        kinds = {f.name: (f.metadata or {}).get(b"rerun:kind") for f in batch.schema}
        index = sorted(n for n, k in kinds.items() if k == b"index")
        keys = [batch.column(n).to_pylist() for n in index if n != "log_time"]
        rows = list(zip(*keys, strict=True)) if keys else [()] * batch.num_rows
        for field in batch.schema:
            if kinds[field.name] != b"data":
                continue
            meta = sorted((k, v) for k, v in field.metadata.items() if k != b"rerun:is_sorted")
            values = batch.column(field.name).to_pylist()
            entry = out.setdefault(chunk.entity_path, {}).setdefault(
                field.name, [chunk.is_static, index, meta, str(field.type), []]
            )
            entry[4].extend(zip(rows, values, strict=True))
    for components in out.values():
        for entry in components.values():
            entry[4].sort(key=repr)
    return out


def _write(path: Path, write: Any) -> Path:
    rec = rr.RecordingStream("snod_mujoco_test")
    stream = rec.binary_stream()
    write(rec)
    rec.flush(timeout_sec=60)
    rec.disconnect()
    path.write_bytes(stream.read(flush=True) or b"")
    return path


class _Logged(StaticColumns):
    """A real StaticColumns that also remembers what it was given, to log it again through
    Rerun's archetypes."""

    def __init__(self) -> None:
        super().__init__()
        self.calls: list[tuple[str, str, dict[str, Any]]] = []

    def fields(self, entity: str, archetype: str, **fields: Any) -> None:
        self.calls.append((entity, archetype, fields))
        super().fields(entity, archetype, **fields)


def test_static_geometry_is_what_rerun_archetypes_log(tmp_path: Path) -> None:
    scene = _scene()
    model, bodies = scene.model, plan_bodies(scene.model, scene)
    kin = initial_kinematics(model, scene.data)
    static = _Logged()
    properties = {"run": {"scenario": "x", "seed": 3, "noise": 0.5, "seed_matters": True}}
    for name, values in properties.items():
        static.properties(name, values)
    log_static(model, kin, bodies, scene.goals, 40.0, static, PANELS["opinion"])
    kinds = {archetype for _, archetype, _ in static.calls}
    assert {"Boxes3D", "Ellipsoids3D", "Cylinders3D", "Capsules3D", "Mesh3D"} <= kinds

    def reference(rec: rr.RecordingStream) -> None:
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for entity, archetype, fields in static.calls:
            cls = getattr(rr, archetype)
            # The path styles have no strips (they come per step): `from_fields`, as before.
            arch = cls.from_fields(**fields) if archetype == "LineStrips3D" else cls(**fields)
            rec.log(entity, arch, static=True)
        for name, values in properties.items():
            rec.send_property(name, rr.AnyValues(**values))

    ours = _store(_write(tmp_path / "ours.rrd", static.send))
    theirs = _store(_write(tmp_path / "theirs.rrd", reference))
    ours.pop("/__properties")  # the recording's start time: when each stream was made
    theirs.pop("/__properties")
    assert ours == theirs
    # What the model says is drawn, and nothing else (the group-3 sphere is hidden).
    assert "/world/env/hidden" not in ours
    assert "/world/robots/robot0/base/chassis" in ours
    assert "/world/robots/robot0/arm/arm" in ours
    assert "/world/humans/human\\ 0/human/torso" in ours
    # The textured floor: its texture's mean colour times the material's, not plain white.
    (color,) = ours["/world/env/floor"]["Boxes3D:colors"][4][0][1]
    assert color >> 8 != 0xFFFFFF


def _blueprint_ids(store: dict[str, dict[str, Any]]) -> dict[str, str]:
    """The views' and containers' ids by what they are: a view by its name, a container by
    its contents (views and containers, in order)."""
    uuid = r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}"
    names: dict[str, str] = {}
    for entity, components in store.items():
        m = re.fullmatch(rf"/view/({uuid})", entity)
        if m:
            names[m.group(1)] = "view:" + components["ViewBlueprint:display_name"][4][0][1][0]
    for _ in range(len(store)):
        for entity, components in store.items():
            m = re.fullmatch(rf"/container/({uuid})", entity)
            if m and m.group(1) not in names:
                kids = [names.get(re.search(uuid, c).group(0)) for c in
                        components["ContainerBlueprint:contents"][4][0][1]]  # fmt: skip
                if all(kids):
                    names[m.group(1)] = "container:" + "|".join(kids)  # type: ignore[arg-type]
    return names


def _canonical(store: dict[str, dict[str, Any]]) -> dict[str, str]:
    """The blueprint store, {entity: its components}, every id replaced by what it names
    (`_blueprint_ids`; the viewport's root container is a uuid's 16 bytes)."""
    names = _blueprint_ids(store)

    def named(text: str) -> str:
        for uid, name in names.items():
            text = text.replace(uid, name)
            text = text.replace(repr(list(bytes.fromhex(uid.replace("-", "")))), repr(name))
        return text

    return {named(entity): named(repr(components)) for entity, components in store.items()}


SERIES = panels(OPINION_TELEMETRY).entities
# The plots of the opinion controllers, of a controller with no series of its own, and of one
# with a vector opinion (three options) beside a scalar of column 1.
PANELS = {
    "opinion": panels(OPINION_TELEMETRY),
    "bare": panels(TelemetrySpec()),
    "options": panels(
        TelemetrySpec(
            (Series("z", "choice/z", "z", options=3), Series("r", "choice/r", "r", column=1))
        )
    ),
}
STYLES = {
    "none": None,
    "all": {e: PlotStyle((-1.0 - i, 2.0 + i), "LeftBottom") for i, e in enumerate(SERIES)},
    "mixed": {
        "opinion/z": PlotStyle(None, "RightTop"),
        "clearance/human": PlotStyle((0.0, 3.0), "LeftTop"),
        "command/v": PlotStyle((-0.1, 0.7), None),
        "opinion/u_s": PlotStyle(None, None),
    },
}


@pytest.mark.parametrize("layout", PANELS.keys())
@pytest.mark.parametrize("styles", STYLES.keys())
@pytest.mark.parametrize(
    "region, speed",
    [
        (Region(np.array([0.0, 0.0]), np.array([5.0, 5.0])), 1.0),
        (Region(np.array([-12.5, 3.25]), np.array([1.5, 8.0])), 2.5),
    ],
    ids=["square", "tall"],
)
def test_blueprint_batch_is_the_blueprint_rerun_logs(
    tmp_path: Path, layout: str, styles: str, region: Region, speed: float
) -> None:
    style, plots = STYLES[styles], PANELS[layout]

    def send(bp: Any) -> Any:
        return lambda rec: rec.send_blueprint(bp, make_active=False, make_default=True)

    ours = _store(
        _write(tmp_path / "ours.rrd", send(BlueprintBatch(region, plots, speed, style))), True
    )
    theirs = _store(
        _write(tmp_path / "theirs.rrd", send(blueprint(region, plots, speed, style))), True
    )
    a, b = _canonical(ours), _canonical(theirs)
    assert not [e for e in [*a, *b] if re.search("[0-9a-f]{8}-", e)]  # every id named
    assert a == b


class _Calls:
    """Counts the calls a recording makes into Rerun (the calls still happen)."""

    METHODS = ("log", "send_columns", "send_record_batch", "send_property", "send_blueprint")

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.count = dict.fromkeys(self.METHODS, 0)
        for name in self.METHODS:
            monkeypatch.setattr(rr.RecordingStream, name, self._counting(name))

    def _counting(self, name: str) -> Any:
        method = getattr(rr.RecordingStream, name)

        def counted(rec: rr.RecordingStream, *args: Any, **kwargs: Any) -> Any:
            self.count[name] += 1
            return method(rec, *args, **kwargs)

        return counted


def test_a_recording_makes_a_bounded_number_of_calls_into_rerun(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Each call into Rerun costs 25-300 us of Python and more in Rerun (docs/design.md), the
    # bulk of a recording's fixed cost: one per static entity and property, one record batch
    # per flush, per group of events and for the whole blueprint; no per-view blueprint logs.
    episode = Episode(load_scenario("team_disagree"))
    observer = RecordingObserver(tmp_path / "run.rrd", flush_every=40)
    calls = _Calls(monkeypatch)
    episode.run(duration=10.0, observers=[observer])
    recording = observer.recording
    assert isinstance(recording, Recording)
    path = tmp_path / "run.rrd"
    spikes = [text for _, _, text in read_events(path) if " spike " in text]
    assert spikes, "some robot must spike, or the event batches are not exercised"
    static = sum(1 for _ in _static_entities(path))
    assert static > 20  # the geoms of three robots and two humans, goals, paths, styles
    assert calls.count["log"] == static  # one call per static entity
    assert calls.count["send_property"] == len(run_properties(episode))
    assert calls.count["send_columns"] == 0
    assert calls.count["send_blueprint"] == 1
    # Per flush: the data, and per robot with spikes in it one batch, one for the log lines.
    flushes = -(-recording.steps // 40)
    robots = len(episode.scene.robot_names)
    assert calls.count["send_record_batch"] <= flushes * (1 + robots + 1) + 1  # 1: blueprint


def _static_entities(path: Path) -> Any:
    for chunk in RrdReader(str(path)).stream():
        if chunk.is_static and not chunk.entity_path.startswith("/__properties"):
            yield chunk.entity_path
