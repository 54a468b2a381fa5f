"""What made an output: the versions and the machine, recorded in every output of the project.

The same scenario, seed and versions give bit-identical trajectories; a new MuJoCo patch
release, another numpy or another CPU may not. So every metrics file, campaign row, manifest,
summary, map and recording says what made it (`provenance()`), and `snod campaign summary`
warns when the rows of one folder were made by different versions (`mismatch`).

    snod_mujoco   the package version           git_commit  HEAD of the checkout it runs from,
    mujoco        the versions of the libraries                 with "+dirty" when tracked files
    numpy, scipy  that compute results                          differ from it; None from a wheel
    python        CPython's version             platform    OS, kernel and C library
    machine       e.g. x86_64                   cpu         the processor's model name

Reading a version does not import its library (importlib.metadata), so loading a scenario still
imports no MuJoCo.
"""

from __future__ import annotations

import functools
import importlib.metadata
import platform
import subprocess
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import snod_mujoco

# The libraries whose versions can move a number; `mismatch` compares these and the package's.
LIBRARIES = ("mujoco", "numpy", "scipy")
# The keys that decide whether two outputs should be bit-identical (not the commit: a commit
# that touches only docs changes no number, and a result made from a dirty tree is still one).
VERSION_KEYS = ("snod_mujoco", *LIBRARIES, "python", "machine")


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def _git_commit(root: Path) -> str | None:
    """HEAD of the git checkout at `root` (+"+dirty" with tracked changes); None when `root` is
    not a checkout of this project (an installed wheel) or git is missing."""
    if not (root / ".git").exists() or not (root / "pyproject.toml").is_file():
        return None
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "-s", "-uno"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{head}+dirty" if dirty else head or None


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


@functools.cache
def provenance() -> dict[str, str | None]:
    """The versions and machine that make this process's outputs (computed once a process)."""
    return {
        "snod_mujoco": snod_mujoco.__version__,
        "git_commit": _git_commit(Path(snod_mujoco.__file__).resolve().parent.parent),
        **{lib: _version(lib) for lib in LIBRARIES},
        "python": platform.python_version(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu": _cpu(),
    }


def versions_line(prov: Mapping[str, Any]) -> str:
    """One line naming the versions, e.g. 'snod-mujoco 0.1.0, mujoco 4.0.1, numpy 2.4.6, ...'."""
    parts = [f"snod-mujoco {prov.get('snod_mujoco')}"]
    parts += [f"{k} {prov.get(k)}" for k in (*LIBRARIES, "python", "machine")]
    return ", ".join(parts)


def mismatch(records: Iterable[Mapping[str, Any] | None]) -> dict[str, list[str]]:
    """The version keys on which `records` (provenance dicts; None for an output that has none)
    disagree, each with its distinct values in first-seen order; {} when they all agree."""
    seen: dict[str, list[str]] = {}
    for rec in records:
        for key in VERSION_KEYS:
            value = "unrecorded" if rec is None else str(rec.get(key))
            values = seen.setdefault(key, [])
            if value not in values:
                values.append(value)
    return {k: v for k, v in seen.items() if len(v) > 1}


def differs_from_here(prov: Mapping[str, Any] | None) -> dict[str, tuple[str, str]]:
    """Version keys on which `prov` (an output's provenance) differs from this process:
    key -> (theirs, ours)."""
    here = provenance()
    theirs = prov or {}
    return {
        k: (str(theirs.get(k, "unrecorded")), str(here[k]))
        for k in VERSION_KEYS
        if str(theirs.get(k, "unrecorded")) != str(here[k])
    }


__all__ = ["LIBRARIES", "VERSION_KEYS", "differs_from_here", "mismatch", "provenance"]
