"""The MJCF files under models/: compile, run, named elements, READMEs, conventions."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import step_random_wheels, unnamed, warning_count

MODELS = Path(__file__).resolve().parent.parent / "models"
MODEL_FILES = sorted(MODELS.glob("*/*.xml"))
ORDER = ["compiler", "option", "visual", "default", "asset", "worldbody", "contact"]
ORDER += ["actuator", "sensor", "keyframe"]


def test_expected_models_exist():
    names = {p.relative_to(MODELS).as_posix() for p in MODEL_FILES}
    assert {"diffdrive/diffdrive.xml", "human/human.xml"} <= names
    assert {"worlds/open.xml", "worlds/corridor.xml"} <= names


@pytest.mark.parametrize("path", MODEL_FILES, ids=lambda p: p.stem)
def test_model_compiles_runs_and_is_named(path):
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    step_random_wheels(model, data, 2.0)
    assert warning_count(data) == 0
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    assert unnamed(model) == []


@pytest.mark.parametrize("path", MODEL_FILES, ids=lambda p: p.stem)
def test_model_element_order(path):
    """Top-level sections follow compiler, option, default, asset, worldbody, ... keyframe."""
    tags = [el.tag for el in ET.parse(path).getroot()]
    known = [t for t in tags if t in ORDER]
    assert known == sorted(known, key=ORDER.index), tags
    assert len(set(tags)) == len(tags), f"a section appears twice: {tags}"


@pytest.mark.parametrize("folder", sorted({p.parent for p in MODEL_FILES}), ids=lambda p: p.name)
def test_every_model_folder_has_a_readme(folder):
    readme = folder / "README.md"
    assert readme.is_file()
    assert len(readme.read_text().split()) > 50  # says something, not a placeholder


def robot_on_floor() -> tuple[mujoco.MjModel, mujoco.MjData]:
    spec = mujoco.MjSpec.from_file(str(MODELS / "worlds" / "open.xml"))
    robot = mujoco.MjSpec.from_file(str(MODELS / "diffdrive" / "diffdrive.xml"))
    spec.attach(robot, prefix="r/", frame=spec.worldbody.add_frame())
    model = spec.compile()
    return model, mujoco.MjData(model)


def test_robot_rests_on_three_points_carrying_its_weight():
    model, data = robot_on_floor()
    mujoco.mj_step(model, data, nstep=500)  # 1 s to settle
    touching = sorted({model.geom(c.geom[1]).name for c in data.contact[: data.ncon]})
    assert touching == ["r/caster", "r/left_wheel", "r/right_wheel"]
    normal = []
    for i in range(data.ncon):
        f = np.zeros(6)
        mujoco.mj_contactForce(model, data, i, f)
        normal.append(f[0])
    weight = model.body_subtreemass[1] * -model.opt.gravity[2]
    # At rest the normal forces carry the weight; 1 % covers the residual settling motion.
    assert sum(normal) == pytest.approx(weight, rel=0.01)
    assert min(normal) > 0.1 * weight  # every support point bears load: no rocking
    assert np.abs(data.qvel).max() < 1e-3


def test_robot_dimensions_and_limits_match_readme():
    """The numbers the README states are the model's (radius 0.2 m, up to ~1 m/s)."""
    model, _ = robot_on_floor()
    wheel = model.geom("r/left_wheel")
    assert wheel.size[0] == pytest.approx(0.05)  # wheel radius [m]
    track = model.body("r/left_wheel").pos[1] - model.body("r/right_wheel").pos[1]
    assert track == pytest.approx(0.34)
    assert model.geom("r/chassis").size[0] == pytest.approx(0.2)
    top_speed = model.actuator("r/left_wheel").ctrlrange[1] * wheel.size[0]
    assert 1.0 <= top_speed <= 1.5  # [m/s]: a small indoor robot
    assert model.body_subtreemass[1] == pytest.approx(6.6)  # [kg]


def test_human_is_a_mocap_cylinder_1_7_m_tall():
    model = mujoco.MjModel.from_xml_path(str(MODELS / "human" / "human.xml"))
    body = model.body("human")
    assert model.body_mocapid[body.id] == 0
    g = model.geom("body")
    assert g.type[0] == mujoco.mjtGeom.mjGEOM_CYLINDER
    assert g.size[0] == pytest.approx(0.25)
    assert g.pos[2] - g.size[1] == pytest.approx(0.0)  # from the floor ...
    assert g.pos[2] + g.size[1] == pytest.approx(1.7)  # ... to 1.7 m
    # Contact exactly at touching (margin + gap = 0), never force (margin < 0).
    assert g.margin[0] + g.gap[0] == 0.0 and g.margin[0] < 0
