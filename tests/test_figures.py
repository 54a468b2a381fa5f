"""`snod figures` writes the paper's Figs. 3-6 as real, non-blank PNG files."""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys

import numpy as np
import pytest

from snod_mujoco.cli import main
from snod_mujoco.errors import InputError

NAMES = ["fig3_bifurcation", "fig4_nod_vs_snod", "fig5_phase_portraits", "fig6_three_agents"]


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    """Run `snod figures --out DIR` once (about 5 s); returns DIR and what it printed."""
    out = tmp_path_factory.mktemp("figs") / "nested" / "dir"  # created by write_figures
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["figures", "--out", str(out)]) == 0
    return out, buf.getvalue()


@pytest.fixture(scope="module")
def out_dir(cli_run):
    return cli_run[0]


@pytest.mark.parametrize("name", NAMES)
def test_figure_is_a_legible_png(out_dir, name):
    import matplotlib.image

    path = out_dir / f"{name}.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = matplotlib.image.imread(path)
    h, w = img.shape[:2]
    assert w >= 1000 and h >= 450  # several panels at a readable size
    # Not blank: a good share of pixels differ from the white background.
    ink = np.any(img[..., :3] < 0.9, axis=-1).mean()
    assert ink > 0.03


def test_cli_prints_the_paths(cli_run):
    out, printed = cli_run
    assert printed.split() == [str(out / f"{n}.png") for n in NAMES]


def test_import_is_cheap_and_missing_matplotlib_is_an_input_error():
    code = (
        "import sys, snod_mujoco.figures as f\n"
        "assert 'matplotlib' not in sys.modules, 'imported eagerly'\n"
        "sys.modules['matplotlib'] = None\n"  # makes `import matplotlib` raise ImportError
        "from snod_mujoco.errors import InputError\n"
        "try:\n    f.write_figures('unused_dir')\nexcept InputError as e:\n    print(e)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "matplotlib: figures: install the 'figures' extra" in res.stdout
    assert issubclass(InputError, ValueError)
