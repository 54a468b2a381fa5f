"""Matplotlib for every figure of the package: `pyplot()` and `figure()`, the one place that
imports it (an optional extra: `InputError` with the install hint when it is missing), and its
configuration and cache folder, quietly a temporary one when the default cannot be written.

Matplotlib keeps its font cache in `$MPLCONFIGDIR`, else (Linux) `$XDG_CONFIG_HOME/matplotlib`
and `$XDG_CACHE_HOME/matplotlib` (`~/.config`, `~/.cache`). When one of them cannot be created
or written (a read-only or missing HOME, a container's), Matplotlib makes a temporary folder
itself but logs two warning lines about it on every import. `use_writable_config_dir()`, called
before the first `import matplotlib` (`pyplot`, `figure`), sees that case first
and sets `MPLCONFIGDIR` to a temporary folder of its own, removed at exit, without a word. A
`MPLCONFIGDIR` the user set is left alone (Matplotlib's own warning then says what is wrong).
"""

from __future__ import annotations

import atexit
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from snod_mujoco.core.errors import InputError, install_hint


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return folder.is_dir() and os.access(folder, os.W_OK)


def _defaults() -> list[Path] | None:
    """The folders Matplotlib would use by default (as `matplotlib._get_config_or_cache_dir`
    finds them); None when the home directory cannot be resolved."""
    try:
        home = Path.home()
    except RuntimeError:
        return None
    if not sys.platform.startswith(("linux", "freebsd")):
        return [home / ".matplotlib"] if sys.platform != "win32" else []
    config = os.environ.get("XDG_CONFIG_HOME") or home / ".config"
    cache = os.environ.get("XDG_CACHE_HOME") or home / ".cache"
    return [Path(config) / "matplotlib", Path(cache) / "matplotlib"]


def use_writable_config_dir() -> None:
    """Set `MPLCONFIGDIR` to a temporary folder (removed at exit) when Matplotlib's default
    folders cannot be written and neither it nor the user has chosen one; else nothing."""
    if os.environ.get("MPLCONFIGDIR") or "matplotlib" in sys.modules:
        return
    defaults = _defaults()
    if defaults is not None and all(_writable(d.resolve()) for d in defaults):
        return
    try:
        folder = tempfile.mkdtemp(prefix="snod-matplotlib-")
    except OSError:  # no writable temporary folder either: Matplotlib's own error says so
        return
    os.environ["MPLCONFIGDIR"] = folder
    atexit.register(shutil.rmtree, folder, ignore_errors=True)


def _matplotlib() -> Any:
    """The matplotlib module, configured quietly; InputError when the extra is missing."""
    use_writable_config_dir()  # before the import: a read-only HOME gets no warning lines
    try:
        import matplotlib
    except ImportError as err:
        raise InputError(
            "matplotlib", "figures", f"install the 'figures' extra: {install_hint('figures')}"
        ) from err
    return matplotlib


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend, with the package's style (grid, 10 pt)."""
    matplotlib = _matplotlib()
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3})
    return plt


def figure(**kwargs: Any) -> Any:
    """A `matplotlib.figure.Figure` (constrained layout), without pyplot's global state."""
    _matplotlib()
    from matplotlib.figure import Figure

    return Figure(layout="constrained", **kwargs)
