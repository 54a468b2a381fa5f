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
from snod_mujoco.core.errors import OutputError, SimulationError
from snod_mujoco.io.outputs import OutputSet, partial_path, rrd_problem, write_json_atomic
from snod_mujoco.recording import read_scalars, record
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

ROBOT = {"start": [0.0, 0.0], "heading": 0.0, "goal": [8.0, 0.0]}
# Opinion noise so large that the first increment overflows: the opinions are infinite after
# the first control period, detected when that period's commands are checked.
FIRST_PERIOD = {"world": "open", "duration": 5.0, "controller_params": {"noise": 1e308},
                "robots": [ROBOT]}  # fmt: skip


FULL = "write failed: No space left on device"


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
        record(Episode(load_scenario(str(scenario))), rrd)
    assert caught.value.time == pytest.approx(0.1) and caught.value.partial is not None
    assert _digest(rrd) == d_rrd and rrd_problem(Path(caught.value.partial)) is None
    # A good run replaces the file only once the new one is complete and verified.
    result = record(Episode(load_scenario("head_on")), rrd, duration=0.5)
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
run() {  # a hang is killed (137), not waited on
  timeout -s KILL 60 "$PY" -m snod_mujoco "$@" >/dev/null 2>>"$OUT/err"; echo $? >>"$OUT/rc"
}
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
    assert codes == ["1"] * 4 and len(err) == 4, (codes, err)  # one line each, none of Rerun's
    # The recording does not fit (it is written, by Python, when the run ends): it is named,
    # not the metrics written after it; the metrics alone do not fit on the full disk.
    rrd, metrics = "error: a.rrd: --save: ", "error: a.json: --metrics: "
    assert err == [f"{rrd}{FULL}"] * 3 + [f"{metrics}{FULL}"], err
    sums = dict(line.split()[::-1] for line in (tmp_path / "sums").read_text().splitlines())
    assert sums == {p.name: _digest(p) for p in earlier}  # the earlier files, unchanged
    listing = (tmp_path / "listing").read_text().split()
    assert sorted(listing) == [".", "..", "a.json", "a.rrd", "fill"]  # no temporary file left


def test_a_disk_filling_during_the_recording_never_hangs(tmp_path, earlier) -> None:
    """Issue 20: with a little less room than the recording needs, Rerun's own file writer
    thread stopped on ENOSPC and the process could wait on it forever. Each run here has a
    hard 60 s limit (SIGKILL: rc 137), so a hang fails the test; every size gives exit 1 and
    one line naming the recording, never the metrics written after it."""
    size = tmp_path / "size.rrd"  # the recording's size on a roomy disk [KiB]
    assert cli.main(["run", "sharp_turn", "--save", str(size)]) in (0, 3)
    kib = -(-size.stat().st_size // 1024)
    free = [kib // 2, kib - 24, kib - 12, kib - 4]  # tmpfs counts whole 4 KiB pages
    for p in earlier:
        shutil.copy(p, tmp_path / p.name)
    script = f"""
set -u
for free in {" ".join(map(str, free))}; do
  mount -t tmpfs -o size={kib + 512}k tmpfs "$MNT"
  cp "$OUT/a.rrd" "$MNT/r.rrd"; cp "$OUT/a.json" "$MNT/m.json"
  cd "$MNT"
  avail=$(df -k --output=avail . | tail -1)
  head -c $(( (avail - free) * 1024 )) /dev/zero >fill
  echo "$free $(df -k --output=avail . | tail -1)" >>"$OUT/free"
  timeout -s KILL 60 "$PY" -m snod_mujoco run sharp_turn --save r.rrd --metrics m.json \
    >/dev/null 2>>"$OUT/err"
  echo $? >>"$OUT/rc"
  sha256sum r.rrd m.json >>"$OUT/sums"
  ls -a | tr '\n' ' ' >>"$OUT/listing"; echo >>"$OUT/listing"
  cd /; umount "$MNT"
done
"""
    done = _namespace(tmp_path, script)
    assert done.returncode == 0, done.stderr
    rows = [line.split() for line in (tmp_path / "free").read_text().splitlines()]
    room = [int(a) for _, a in rows]  # what each run had [KiB]: the fill takes a page more
    assert all(f - 8 <= r <= f for f, r in zip(free, room, strict=True)), (free, room, kib)
    codes = (tmp_path / "rc").read_text().split()
    err = (tmp_path / "err").read_text().splitlines()
    assert codes == ["1"] * len(free), (codes, err)  # 137 would be a hang, killed
    assert err == [f"error: r.rrd: --save: {FULL}"] * len(free), err
    sums = [line.split() for line in (tmp_path / "sums").read_text().splitlines()]
    want = {"r.rrd": _digest(earlier[0]), "m.json": _digest(earlier[1])}
    assert sums == [[want[name], name] for name in ("r.rrd", "m.json")] * len(free), sums
    for listing in (tmp_path / "listing").read_text().splitlines():
        assert sorted(listing.split()) == [".", "..", "fill", "m.json", "r.rrd"], listing


def test_a_video_to_a_full_disk_is_one_line_and_leaves_nothing(tmp_path) -> None:
    """The GIF is written at the end, the MP4 by ffmpeg as it goes: a full disk is exit 1, one
    line of ours naming --video (ffmpeg may print its own), the earlier file unchanged."""
    pytest.importorskip("imageio_ffmpeg", reason="the `video` extra")
    earlier = tmp_path / "v.gif"
    earlier.write_bytes(b"GIF89a earlier")
    script = """
set -u
mount -t tmpfs -o size=64k tmpfs "$MNT"
cp "$OUT/v.gif" "$MNT"/
cd "$MNT"
head -c 100000 /dev/zero >fill 2>/dev/null
for v in v.gif v.mp4; do
  timeout -s KILL 120 "$PY" -m snod_mujoco run head_on --duration 1 --no-record --video $v \
    --video-size 96x64 >/dev/null 2>>"$OUT/err"
  echo $? >>"$OUT/rc"
done
sha256sum v.gif >"$OUT/sums"
ls -a >"$OUT/listing"
"""
    done = _namespace(tmp_path, script)
    assert done.returncode == 0, done.stderr
    codes = (tmp_path / "rc").read_text().split()
    err = (tmp_path / "err").read_text().splitlines()
    if any("no OpenGL backend" in line for line in err):
        pytest.skip("no offscreen OpenGL here")
    ours = [line for line in err if line.startswith("error: ")]
    assert codes == ["1", "1"] and not any("Traceback" in line for line in err), (codes, err)
    assert ours == [f"error: v.gif: --video: {FULL}",
                    "error: v.mp4: --video: write failed: the encoder (ffmpeg) stopped "
                    "(a full disk?)"], err  # fmt: skip
    assert (tmp_path / "sums").read_text().split()[0] == _digest(earlier)
    assert sorted((tmp_path / "listing").read_text().split()) == [".", "..", "fill", "v.gif"]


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
