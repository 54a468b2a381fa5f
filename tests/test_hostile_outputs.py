"""Outputs under faults: a run that fails leaves the previous recording and metrics as they
were and keeps its own recording under a name that says so; a full disk or a read-only file
system is one error line and a non-zero exit, never a silent 0 (docs/design.md, output
atomicity). The disk cases mount a small tmpfs in a private mount namespace (`unshare -rm`)
and are skipped where that is not allowed."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import assert_rrd_verifies, toml_text

from snod_mujoco import cli
from snod_mujoco.errors import OutputError, SimulationError
from snod_mujoco.outputs import OutputSet, partial_path, rrd_problem, write_json_atomic
from snod_mujoco.recording import read_scalars
from snod_mujoco.scenario import load_scenario
from snod_mujoco.sim import Episode

ROBOT = {"start": [0.0, 0.0], "heading": 0.0, "goal": [8.0, 0.0]}
# Opinion noise so large that the first increment overflows: the opinions are infinite after
# the first control period, detected when that period's commands are checked.
FIRST_PERIOD = {"world": "open", "duration": 5.0, "controller_params": {"noise": 1e308},
                "robots": [ROBOT]}  # fmt: skip


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, list[str]]:
    code = cli.main(argv)
    return code, capsys.readouterr().err.strip().splitlines()


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".partial" in p.name or p.name[0] == ".")


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> tuple[Path, Path]:
    """A good recording and metrics file from an earlier, successful run."""
    folder = tmp_path_factory.mktemp("earlier")
    rrd, metrics = folder / "a.rrd", folder / "a.json"
    assert cli.main(["run", "head_on", "--duration", "1", "--save", str(rrd),
                     "--metrics", str(metrics)]) in (0, 3)  # fmt: skip
    return rrd, metrics


def _copy_earlier(earlier: tuple[Path, Path], folder: Path) -> tuple[Path, Path, str, str]:
    rrd, metrics = (Path(shutil.copy(p, folder)) for p in earlier)
    return rrd, metrics, _digest(rrd), _digest(metrics)


def test_a_blow_up_leaves_earlier_outputs_and_keeps_its_own_recording(
    tmp_path, earlier, capsys
) -> None:
    rrd, metrics, d_rrd, d_metrics = _copy_earlier(earlier, tmp_path)
    scenario = tmp_path / "first.toml"
    scenario.write_text(toml_text(FIRST_PERIOD))
    code, err = _run(["run", str(scenario), "--save", str(rrd), "--metrics", str(metrics)],
                     capsys)  # fmt: skip
    assert code == 1 and len(err) == 1
    # Time advanced by one period before the blow-up was seen: not t = 0.000.
    assert err[0].startswith("error: simulation failed: t=0.100 s, robot0: controller blew up")
    failed = partial_path(rrd, "failed")
    assert f"(recording of the run so far: {failed})" in err[0]
    assert_rrd_verifies(failed)
    assert _digest(rrd) == d_rrd and _digest(metrics) == d_metrics
    assert _leftovers(tmp_path) == []


def test_the_library_keeps_the_same_promise(tmp_path, earlier) -> None:
    rrd, _, d_rrd, _ = _copy_earlier(earlier, tmp_path)
    scenario = tmp_path / "first.toml"
    scenario.write_text(toml_text(FIRST_PERIOD))
    with pytest.raises(SimulationError) as caught:
        Episode(load_scenario(str(scenario))).run(save=rrd)
    assert caught.value.time == pytest.approx(0.1) and caught.value.partial is not None
    assert _digest(rrd) == d_rrd and rrd_problem(Path(caught.value.partial)) is None
    # A good run replaces the file only once the new one is complete and verified.
    result = Episode(load_scenario("head_on")).run(duration=0.5, save=rrd)
    t, _ = read_scalars(rrd, "opinion/z")
    assert len(t) == len(result.t) == 5 and _digest(rrd) != d_rrd


def test_new_files_follow_the_umask_and_replaced_files_keep_their_mode(tmp_path) -> None:
    old = os.umask(0o027)
    try:
        write_json_atomic(tmp_path / "new.json", {"a": 1})
        assert (tmp_path / "new.json").stat().st_mode & 0o777 == 0o640
        kept = tmp_path / "kept.json"
        kept.write_text("{}")
        kept.chmod(0o604)
        write_json_atomic(kept, {"b": 2})
        assert kept.stat().st_mode & 0o777 == 0o604 and '"b": 2' in kept.read_text()
    finally:
        os.umask(old)


def test_a_set_that_fails_verification_replaces_nothing(tmp_path) -> None:
    first, second = tmp_path / "one.json", tmp_path / "two.rrd"
    first.write_text("old")
    with pytest.raises(OutputError) as caught, OutputSet() as outs:
        outs.write_json(first, "--metrics", {"new": True})
        tmp = outs.reserve(second, "--save", verify=rrd_problem)
        tmp.write_bytes(b"RRF2 not a recording")  # no footer: incomplete
    assert caught.value.field == "--save" and "incomplete" in caught.value.what
    assert first.read_text() == "old" and not second.exists() and _leftovers(tmp_path) == []


def _namespace(tmp_path: Path, script: str) -> subprocess.CompletedProcess:
    """Run `script` (sh) in a private mount namespace with a tmpfs at $MNT; skip if the
    system does not allow it."""
    unshare = shutil.which("unshare")
    if unshare is None:
        pytest.skip("no unshare(1)")
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    env = {**os.environ, "MNT": str(mnt), "PY": sys.executable, "OUT": str(tmp_path)}
    probe = subprocess.run([unshare, "-rm", "sh", "-c", 'mount -t tmpfs -o size=64k tmpfs "$MNT"'],
                           env=env, capture_output=True)  # fmt: skip
    if probe.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {probe.stderr.decode().strip()}")
    return subprocess.run([unshare, "-rm", "sh", "-c", script], env=env, capture_output=True,
                          text=True, timeout=300)  # fmt: skip


def test_a_full_disk_is_an_error_and_the_earlier_files_survive(tmp_path, earlier) -> None:
    for p in earlier:
        shutil.copy(p, tmp_path / p.name)
    script = """
set -u
mount -t tmpfs -o size=320k tmpfs "$MNT"
cp "$OUT/a.rrd" "$OUT/a.json" "$MNT"/
cd "$MNT"
run() { "$PY" -m snod_mujoco "$@" >/dev/null 2>>"$OUT/err"; echo $? >>"$OUT/rc"; }
run run sharp_turn --save a.rrd
run run sharp_turn --save a.rrd --metrics a.json
head -c 400000 /dev/zero >fill 2>/dev/null
run run head_on --duration 1 --save a.rrd
run run head_on --duration 1 --no-record --metrics a.json
sha256sum a.rrd a.json >"$OUT/sums"
ls -a >"$OUT/listing"
"""
    done = _namespace(tmp_path, script)
    assert done.returncode == 0, done.stderr
    codes = (tmp_path / "rc").read_text().split()
    err = (tmp_path / "err").read_text().splitlines()
    ours = [line for line in err if line.startswith("error: ")]  # Rerun logs its own lines
    assert codes == ["1"] * 4 and len(ours) == 4, (codes, err)
    # The disk fills up while the run records (a recording left without footer is caught when
    # it is verified), while the metrics are written, or before the recording can start.
    # Which of the two a full disk gives while recording depends on when Rerun's writer thread
    # meets it (a loaded machine flushes later): either is one line naming the file and flag.
    for line in (ours[0], ours[2]):
        assert line.startswith("error: a.rrd: --save: "), ours
        assert "the recording is incomplete" in line or "write failed: " in line, ours
    assert ours[1].startswith("error: a.json: --metrics: write failed: No space left"), ours
    assert ours[3].startswith("error: a.json: --metrics: write failed: No space left"), ours
    sums = dict(line.split()[::-1] for line in (tmp_path / "sums").read_text().splitlines())
    assert sums == {p.name: _digest(p) for p in earlier}  # the earlier files, unchanged
    listing = (tmp_path / "listing").read_text().split()
    assert sorted(listing) == [".", "..", "a.json", "a.rrd", "fill"]  # no temporary file left


def test_a_read_only_file_system_is_refused_before_the_run(tmp_path) -> None:
    script = """
set -u
mount -t tmpfs -o size=64k tmpfs "$MNT"
mount -o remount,ro "$MNT"
cd "$MNT"
for args in "run head_on --save a.rrd" "run head_on --no-record --metrics a.json" \
            "run head_on" "figures --out figs" "campaign head_on --out camp" "map --out m"; do
  "$PY" -m snod_mujoco $args >/dev/null 2>>"$OUT/err"
  echo $? >>"$OUT/rc"
done
"""
    done = _namespace(tmp_path, script)
    assert done.returncode == 0, done.stderr
    codes = (tmp_path / "rc").read_text().split()
    lines = (tmp_path / "err").read_text().splitlines()
    assert codes == ["2"] * 6 and len(lines) == 6, (codes, lines)
    assert all(line.startswith("error: ") and "Read-only file system" in line for line in lines)
