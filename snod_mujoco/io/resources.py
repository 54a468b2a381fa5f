"""Where the shipped data lives: the MJCF models and the scenario files.

`models/` and `scenarios/` sit at the top of the repository. A wheel or a plain `pip install .`
carries them as package data, `snod_mujoco/models/` and `snod_mujoco/scenarios/` (see
`[tool.setuptools.package-dir]` in pyproject.toml); an editable install reads them from the
checkout, next to the package. These functions return the folder that is in use.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def _data_dir(name: str) -> Path:
    package = resources.files("snod_mujoco")
    if not isinstance(package, Path):
        raise FileNotFoundError(f"snod_mujoco is not installed as plain files: {package!r}")
    for folder in (package / name, package.parent / name):  # installed, then checkout
        if folder.is_dir():
            return folder
    raise FileNotFoundError(
        f"no {name}/ folder in {package} or {package.parent}: reinstall snod-mujoco"
    )


def models_dir() -> Path:
    """The folder of the MJCF models (`diffdrive/`, `human/`, `worlds/`)."""
    return _data_dir("models")


def scenarios_dir() -> Path:
    """The folder of the shipped scenario files (`*.toml`)."""
    return _data_dir("scenarios")
