"""The frequency map's plumbing (snod_mujoco/maps): backends, batches, Parquet, `snod map`."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

from snod_mujoco import cli
from snod_mujoco.core.errors import InputError
from snod_mujoco.maps import MapSpec, frequency_map, read_map, write_map

# 6 x 5 points straddling the analytic curve, short runs: about 0.1 s in one process.
TINY = MapSpec(u0_range=(0.75, 1.05), b_range=(0.0, 0.06), n_u0=6, n_b=5, t_end=300.0,
               dt=0.25, t_transient=100.0, chunk=7)  # fmt: skip


@pytest.fixture(scope="module")
def reference():
    return frequency_map(TINY, workers=1, progress=False)


def _same(a, b) -> None:
    assert np.array_equal(a.spikes, b.spikes)
    assert np.array_equal(a.frequency, b.frequency)
    assert np.array_equal(a.t_first, b.t_first, equal_nan=True)
    assert np.array_equal(a.t_last, b.t_last, equal_nan=True)


def test_the_map_spikes_above_the_curve_and_not_below(reference) -> None:
    assert reference.spikes.shape == (6, 5) and reference.u0[0] == 0.75
    spiking = reference.spikes >= 2
    assert spiking.any() and not spiking.all()
    assert np.all(reference.frequency[~spiking] == 0.0)
    assert np.all((reference.frequency[spiking] > 1e-3) & (reference.frequency[spiking] < 0.1))


def test_batches_and_a_process_pool_give_the_same_map(reference) -> None:
    _same(frequency_map(TINY.replace(chunk=4096), workers=1, progress=False), reference)
    _same(frequency_map(TINY, workers=2, progress=False), reference)


def test_the_ray_backend_gives_the_map_of_the_local_one(reference) -> None:
    pytest.importorskip("ray")
    _same(frequency_map(TINY, workers=2, backend="ray", progress=False), reference)


def test_bad_backend_and_workers_are_input_errors() -> None:
    with pytest.raises(InputError, match="backend: 'mpi' is not one of local, ray"):
        frequency_map(TINY, backend="mpi")
    with pytest.raises(InputError, match="workers"):
        frequency_map(TINY, workers=0)
    with pytest.raises(ValueError, match="multiple of dt"):
        MapSpec(t_end=10.0, dt=0.3)


def test_parquet_round_trip(reference, tmp_path) -> None:
    path = write_map(reference, tmp_path / "sub" / "freqmap.parquet")
    back = read_map(path)
    _same(back, reference)
    assert back.spec == TINY and np.array_equal(back.u0, reference.u0)
    assert np.array_equal(back.b, reference.b)
    assert np.array_equal(back.onset.b_star, reference.onset.b_star)
    table = pq.read_table(path)
    assert table.column_names == ["u0", "b", "frequency", "spikes", "t_first", "t_last",
                                  "b_star", "onset"]  # fmt: skip
    assert table.num_rows == 30
    assert set(table.column("onset").to_pylist()) == {"hopf", "saddle-node", "unstable-rest"}
    assert table.column("t_first").null_count == int(np.sum(reference.spikes == 0))
    assert not list(path.parent.glob(".*.tmp"))


def test_snod_map_writes_the_table_and_the_figure(tmp_path, capsys) -> None:
    argv = ["map", "--grid", "6", "--t-end", "200", "--dt", "0.5", "--workers", "1",
            "--out", str(tmp_path), "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "map: 6 x 6 points" in out and "onset within one cell" in out
    assert read_map(tmp_path / "freqmap.parquet").spikes.shape == (6, 6)
    assert (tmp_path / "freqmap.png").stat().st_size > 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--grid", "1"], "snod map: --grid: 1 must be >= 2"),
        (["--workers", "0"], "snod map: --workers: 0 must be >= 1"),
        (["--t-end", "10", "--dt", "0.3"], "snod map: --t-end: 10 must be a multiple of --dt"),
        (["--u0", "1", "0.5"], "snod map: --u0: LO=1 must be below HI=0.5"),
        (["--address", "x:1"], "snod map: --address: needs --backend ray"),
        (["--b", "0", "5e-324"], "snod map: --b: [0, 4.94066e-324] is too narrow for 500 "
         "distinct points (--grid)"),
        (["--u0", "-1e-3", "-inf"], "snod map: --u0: LO=-0.001 must be below HI=-inf"),
    ],
)  # fmt: skip
def test_bad_values_are_one_line_errors(argv, message, capsys) -> None:
    assert cli.main(["map", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


@pytest.mark.parametrize("argv", [["--grid", "x"], ["--bogus"], ["--backend", "mpi"]])
def test_bad_flags_are_one_line_errors_with_status_2(argv, capsys) -> None:
    with pytest.raises(SystemExit) as exit_:
        cli.main(["map", *argv])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: snod")


def test_the_parser_imports_no_pyarrow_scipy_matplotlib_or_ray() -> None:
    code = (
        "import sys\nfrom snod_mujoco import cli\ncli._parser()\n"
        "import snod_mujoco.model, snod_mujoco.maps, snod_mujoco.model.threshold\n"
        "print(sorted({'pyarrow', 'scipy', 'ray', 'matplotlib'} & set(sys.modules)))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert res.stdout.strip() == "[]", res.stdout + res.stderr


def test_negative_numbers_in_any_notation_are_values(tmp_path, capsys) -> None:
    """`--u0 -1e-3 1` is a range, not an unknown flag `-1e-3` (argparse's own pattern takes
    only `-1` and `-.5` as numbers)."""
    argv = ["map", "--u0", "-1e-3", "1", "--b", "-.5E-1", "0.1", "--grid", "3", "--t-end",
            "10", "--workers", "1", "--out", str(tmp_path), "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    fmap = read_map(tmp_path / "freqmap.parquet")
    assert (fmap.u0[0], fmap.u0[-1], fmap.b[0], fmap.b[-1]) == (-1e-3, 1.0, -0.05, 0.1)


def test_a_map_too_short_to_spike_says_there_was_no_onset(tmp_path, capsys) -> None:
    """No column spikes in 20 s: one line saying so, no numpy warning, no "+nan" (issue 20)."""
    import warnings

    argv = ["map", "--grid", "4", "--t-end", "20", "--workers", "1", "--out", str(tmp_path),
            "--no-progress"]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's "All-NaN slice encountered" included
        assert cli.main(argv) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("onset within one cell"))
    assert "nan" not in line and line.endswith(
        "hopf 0/2 (2 column(s) with no onset on the grid); saddle-node 0/1 (1 column(s) with "
        "no onset on the grid)"
    )
