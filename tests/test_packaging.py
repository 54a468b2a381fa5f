"""Packaging: a wheel carries every file of models/ and scenarios/, and resources finds them.

The wheel is built offline from a copy of the checkout (`pip wheel --no-build-isolation`, with
the setuptools of the test extra), so no build/ folder lands in the checkout and no stale
build/lib can stand in for a missing file. `.ci/run` also installs that wheel in a fresh venv.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from snod_mujoco.io import resources

CHECKOUT = Path(__file__).resolve().parent.parent
DATA = ("models", "scenarios")  # shipped as snod_mujoco/models/, snod_mujoco/scenarios/
SOURCES = ("pyproject.toml", "README.md", "snod_mujoco", *DATA)  # what the build reads
NO_CACHES = shutil.ignore_patterns("__pycache__")


def _files(folder: Path) -> list[str]:
    """The files under `folder`, relative and /-separated; no hidden files, no caches."""
    found = (p.relative_to(folder) for p in folder.rglob("*") if p.is_file())
    return sorted(
        p.as_posix()
        for p in found
        if not any(part.startswith(".") or part == "__pycache__" for part in p.parts)
    )


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in SOURCES:
        if (CHECKOUT / name).is_dir():
            shutil.copytree(CHECKOUT / name, src / name, ignore=NO_CACHES)
        else:
            shutil.copy2(CHECKOUT / name, src / name)
    build = [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation"]
    build += ["--no-index", "-w", str(tmp / "dist"), str(src)]
    done = subprocess.run(build, capture_output=True, text=True, timeout=120)
    hint = "(it needs setuptools>=70.1, from the test extra)"
    assert done.returncode == 0, f"{' '.join(build)} failed {hint}:\n{done.stdout}{done.stderr}"
    (built,) = (tmp / "dist").glob("*.whl")
    return built


def test_the_wheel_carries_every_file_of_models_and_scenarios(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    for folder in DATA:
        expected = {f"snod_mujoco/{folder}/{f}" for f in _files(CHECKOUT / folder)}
        assert expected, f"no files under {folder}/"
        assert sorted(expected - names) == [], f"{wheel.name} lacks files of {folder}/"
    assert not [n for n in names if n.split("/")[0] in DATA], "data outside the package"


def test_the_wheel_carries_every_python_module(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    modules = {f"snod_mujoco/{f}" for f in _files(CHECKOUT / "snod_mujoco") if f.endswith(".py")}
    missing = {m.rpartition("/")[0].replace("/", ".") for m in modules - names}
    assert not missing, f"add {sorted(missing)} to [tool.setuptools] packages in pyproject.toml"


def test_resources_point_at_the_models_and_scenarios() -> None:
    models, scenarios = resources.models_dir(), resources.scenarios_dir()
    assert isinstance(models, Path) and isinstance(scenarios, Path)
    assert (models / "diffdrive" / "diffdrive.xml").is_file()
    assert (scenarios / "sharp_turn.toml").is_file()


def test_resources_of_an_installed_wheel_are_its_package_data(wheel: Path, tmp_path: Path) -> None:
    """A pure wheel installs by unpacking: import it from there, not from the checkout."""
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    probe = (
        "import json, snod_mujoco; from snod_mujoco.io import resources as r; print(json.dumps("
        "[snod_mujoco.__file__, str(r.models_dir()), str(r.scenarios_dir())]))"
    )
    env = {"PYTHONPATH": str(site), "PATH": ""}
    done = subprocess.run(
        [sys.executable, "-c", probe], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    package, models, scenarios = map(Path, json.loads(done.stdout))
    assert package.parent == site / "snod_mujoco"
    assert models == site / "snod_mujoco" / "models"
    assert scenarios == site / "snod_mujoco" / "scenarios"
    assert (models / "diffdrive" / "diffdrive.xml").is_file()
    assert (scenarios / "sharp_turn.toml").is_file()


def test_an_installed_wheel_finds_campaigns_by_name_and_hints_at_the_wheel(
    wheel: Path, tmp_path: Path
) -> None:
    """Outside any checkout: `snod campaign export NAME` finds the wheel's campaign file, and an
    install hint is the wheel's command alone (no checkout to `pip install -e`)."""
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    probe = (
        "import json; from snod_mujoco.campaign import load_campaign, campaign_names\n"
        "from snod_mujoco.core.errors import install_hint\n"
        "c = load_campaign('sharp_turn')\n"
        "print(json.dumps([c.source, campaign_names(), install_hint('ray')]))"
    )
    env = {"PYTHONPATH": str(site), "PATH": ""}
    done = subprocess.run(
        [sys.executable, "-c", probe], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    source, names, hint = json.loads(done.stdout)
    assert Path(source) == site / "snod_mujoco" / "scenarios" / "campaigns" / "sharp_turn.toml"
    shipped = sorted(p.stem for p in (CHECKOUT / "scenarios" / "campaigns").glob("*.toml"))
    assert names == shipped
    assert hint == "pip install 'snod-mujoco[ray]'"
    # And it runs one by name there (one episode; no git checkout to name in the summary).
    argv = ["campaign", "sharp_turn", "--samples", "1", "--variants", "goal", "--out", "res",
            "--no-progress"]  # fmt: skip
    done = subprocess.run([sys.executable, "-m", "snod_mujoco", *argv], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    summary = (tmp_path / "res" / "sharp_turn" / "summary.md").read_text()
    assert "| sharp_turn | goal | goal | 1 | 0 |" in summary and "Made with: " in summary
    assert " at commit " not in summary
