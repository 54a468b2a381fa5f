"""Output files: checked before a run spends time on them, written whole or not at all.

Every output (recording, metrics, campaign results, figures) is first written to a temporary
file in its own folder, `.<name>.<random>.partial<suffix>`, and renamed onto its path
(`os.replace`, atomic on one file system) only once it is complete and, for a recording,
verified. So a run that fails, is interrupted or is killed leaves the previous file at that path
as it was; a kill (SIGKILL) can leave a `.*.partial.*` file beside it, which is safe to delete.

- `output_path_problem(path, suffix)`: what is wrong with a path before anything is written
  (empty, wrong suffix, a directory, a name too long, a folder that cannot be created or
  written: the probe creates and removes a temporary file there).
- `OutputSet`: a group of outputs of one run, renamed into place together by `commit()` (each
  verified first; a problem is an `OutputError` and nothing is renamed), or removed by
  `abort(err)`, which keeps a recording of a failed or interrupted run as
  `<stem>.failed<suffix>` / `<stem>.interrupted<suffix>` beside the path.
- `write_json_atomic`, `atomic_path`: one file, the same way.
- `rrd_problem(path)`: a recording's footer is present and `rerun rrd verify` accepts it.

New files get mode 0666 minus the umask (a file they replace keeps its mode), not the 0600 of
`tempfile.mkstemp`. Write errors after the work are `OutputError` (exit status 1).
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from snod_mujoco.core.errors import InputError, Interrupted, OutputError, SimulationError, one_line
from snod_mujoco.io import interrupt

# The end of a complete .rrd (rerun-sdk 0.41): the stream footer's magic, then its version.
RRD_FOOTER = b"RRF2FOOT"
# Room kept in a file name for the partial / temporary names made from it [bytes].
_NAME_ROOM = len(".interrupted")
_TEMP_STEM = 60  # characters of the name kept in a temporary file's name


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def _existing_ancestor(path: Path) -> Path:
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    return parent


def _probe(folder: Path) -> str | None:
    """Why a file cannot be created in `folder`, or None (creates and removes one)."""
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".snod-probe.", suffix=".tmp")
    except OSError as err:
        return f"cannot write in {folder}: {err.strerror or err}"
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)
    return None


def _utf8(path: str | os.PathLike) -> bool:
    try:
        os.fspath(path).encode("utf-8")
    except UnicodeEncodeError:  # undecodable bytes from the command line (surrogateescape)
        return False
    return True


def _too_long(path: Path) -> str | None:
    """A part of `path` longer than the file system takes (checked before any stat)."""
    ancestor = path.parent
    with contextlib.suppress(OSError):
        ancestor = _existing_ancestor(path)
    limit = _name_max(ancestor if ancestor.is_dir() else Path("."))
    for part in path.parts:
        if len(os.fsencode(part)) > limit - _NAME_ROOM:
            return f"the name {one_line(part, 40)} is too long (at most {limit - _NAME_ROOM} bytes)"
    return None


def output_path_problem(path: str | os.PathLike, suffix: str) -> str | None:
    """What is wrong with `path` as an output file ending in `suffix`, or None when it can be
    written (its folder exists and takes a new file, or can be created)."""
    if str(path) == "":
        return "is empty"
    if not _utf8(path):
        return "is not valid UTF-8 (outputs need names that can be printed and recorded)"
    path = Path(path)
    if path.suffix != suffix:
        return f"the file name must end in {suffix}"
    try:
        problem = _too_long(path)
        if problem is not None:
            return problem
        if path.is_dir():
            return "is a directory"
        if path.exists() and not path.is_file():
            return "exists and is not a regular file"
        ancestor = _existing_ancestor(path)
    except OSError as err:
        return f"cannot use it: {err.strerror or err}"
    if not ancestor.is_dir():
        return f"{ancestor} is not a directory"
    return _probe(ancestor)


def _file_mode(target: Path) -> int:
    """Mode for a new file at `target`: the mode of the file it replaces, else 0666 - umask."""
    with contextlib.suppress(OSError):
        return target.stat().st_mode & 0o7777
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def partial_path(target: str | os.PathLike, kind: str) -> Path:
    """Where a recording of a run that did not finish is kept: `<stem>.<kind><suffix>`
    beside `target` (kind "interrupted" or "failed")."""
    target = Path(target)
    return target.with_name(f"{target.stem}.{kind}{target.suffix}")


def _rerun_cli() -> str | None:
    spec = importlib.util.find_spec("rerun_cli")
    if spec is not None and spec.origin:
        exe = Path(spec.origin).parent / "rerun"
        if exe.is_file() and os.access(exe, os.X_OK):
            return str(exe)
    return shutil.which("rerun")


def rrd_problem(path: str | os.PathLike, full: bool = True) -> str | None:
    """What is wrong with a written recording, or None: it must end with Rerun's stream footer
    (a recording whose last write failed or never happened has none) and, when `full`, pass
    `rerun rrd verify` (skipped where the Rerun CLI is not installed). The footer check reads 20
    bytes; the full one decodes the file in a subprocess (about 35 ms for a 30 s run)."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            fh.seek(0, os.SEEK_END)
            if fh.tell() < 2 * len(RRD_FOOTER):
                return "the recording is empty or truncated"
            fh.seek(-(len(RRD_FOOTER) + 4), os.SEEK_END)
            if fh.read(len(RRD_FOOTER)) != RRD_FOOTER:
                return "the recording is incomplete: no footer (a write failed: a full disk?)"
    except OSError as err:
        return f"cannot read the recording back: {err.strerror or err}"
    exe = _rerun_cli() if full else None
    if exe is None:
        return None
    try:
        done = subprocess.run(
            [exe, "rrd", "verify", str(path)], capture_output=True, text=True, timeout=300
        )
    except (OSError, subprocess.SubprocessError) as err:
        return f"cannot run `rerun rrd verify`: {err}"
    if done.returncode != 0:
        lines = (done.stderr + done.stdout).strip().splitlines() or ["no output"]
        return f"`rerun rrd verify` rejects the recording: {lines[-1]}"
    return None


def rrd_footer_problem(path: str | os.PathLike) -> str | None:
    """`rrd_problem` without `rerun rrd verify`: is the recording complete (its footer written)?"""
    return rrd_problem(path, full=False)


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _what(err: OSError) -> str:
    return f"write failed: {err.strerror or err}"


@dataclass
class _Output:
    target: Path
    temp: Path
    field: str
    keep_partial: bool
    verify: Callable[[Path], str | None] | None


class OutputSet:
    """The outputs of one run: temporary files beside their paths, renamed into place together.

    Use as a context manager: on a normal exit `commit()`, on an exception `abort(err)`.

        with OutputSet() as outs:
            rec = outs.reserve("runs/a.rrd", "--save", keep_partial=True, verify=rrd_problem)
            ...  # write rec
            outs.write_json("runs/a.json", "--metrics", metrics)

    Attributes:
        kept: paths of the partial recordings `abort` kept.
    """

    def __init__(self) -> None:
        self._outputs: list[_Output] = []
        self._made: list[Path] = []  # folders created here, innermost first
        self.kept: list[Path] = []

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, kind: type | None, err: BaseException | None, tb: Any) -> None:
        if err is None:
            self.commit()
        else:
            self.abort(err)

    def reserve(
        self,
        target: str | os.PathLike,
        field: str,
        *,
        keep_partial: bool = False,
        verify: Callable[[Path], str | None] | None = None,
    ) -> Path:
        """A new temporary file beside `target` (its folders created) for the caller to write;
        `field` names the output in errors. `keep_partial`: `abort` keeps it (a recording) as
        `partial_path(target, ...)` after a failed or interrupted run."""
        target = Path(target)
        made = [p for p in (target.parent, *target.parent.parents) if not p.exists()]
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(
                dir=target.parent,
                prefix=f".{target.name[:_TEMP_STEM]}.",
                suffix=f".partial{target.suffix}",
            )
        except OSError as err:
            self._made.extend(p for p in made if p.exists())
            raise OutputError(str(target), field, _what(err)) from None
        os.close(fd)
        self._made.extend(made)
        out = _Output(target, Path(tmp), field, keep_partial, verify)
        self._outputs.append(out)
        return out.temp

    def write_json(self, target: str | os.PathLike, field: str, obj: Any) -> None:
        """Write `obj` as JSON (indented, one trailing newline) to a reserved temporary file."""
        tmp = self.reserve(target, field)
        try:
            with tmp.open("w", encoding="utf-8") as fh:
                json.dump(obj, fh, indent=2)
                fh.write("\n")
        except OSError as err:
            raise OutputError(str(target), field, _what(err)) from None

    def commit(self) -> None:
        """Verify every output, then rename each onto its path; on any problem remove them
        all (no path is replaced) and raise `OutputError`. A signal during the renames is
        raised after them (`interrupt.deferred`), so they are never split."""
        try:
            for out in self._outputs:
                problem = out.verify(out.temp) if out.verify is not None else None
                if problem is not None:
                    raise OutputError(str(out.target), out.field, problem)
                try:
                    _fsync(out.temp)
                    os.chmod(out.temp, _file_mode(out.target))
                except OSError as err:
                    raise OutputError(str(out.target), out.field, _what(err)) from None
        except BaseException as err:
            self.abort(err)
            raise
        with interrupt.deferred():
            for out in self._outputs:
                try:
                    os.replace(out.temp, out.target)
                except OSError as err:
                    self.abort()
                    raise OutputError(str(out.target), out.field, _what(err)) from None
            self._outputs = []

    def abort(self, err: BaseException | None = None) -> list[Path]:
        """Remove every temporary file; a recording of a run stopped by `err` (an interrupt or
        a `SimulationError`) that verifies is kept at its partial path, and the path recorded in
        `err.partial`. Folders this set created and left empty are removed. Returns `kept`."""
        kind = None
        if isinstance(err, KeyboardInterrupt):
            kind = "interrupted"
        elif isinstance(err, SimulationError):
            kind = "failed"
        for out in self._outputs:
            if kind and out.keep_partial and out.temp.is_file():
                problem = out.verify(out.temp) if out.verify is not None else None
                if problem is None:
                    keep = partial_path(out.target, kind)
                    try:
                        os.chmod(out.temp, _file_mode(keep))
                        os.replace(out.temp, keep)
                        self.kept.append(keep)
                        if isinstance(err, Interrupted | SimulationError):
                            err.partial = str(keep)
                        continue
                    except OSError:
                        pass
            with contextlib.suppress(OSError):
                out.temp.unlink()
        self._outputs = []
        if not self.kept:
            for folder in self._made:  # innermost first; only folders left empty
                try:
                    folder.rmdir()
                except OSError:
                    break
        return self.kept


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike, field: str = "path") -> Iterator[Path]:
    """A temporary path beside `target` to write; renamed onto `target` when the block ends
    normally, removed when it raises (`OutputError` for a write error, naming `field`)."""
    with OutputSet() as outs:
        tmp = outs.reserve(target, field)
        try:
            yield tmp
        except OSError as err:
            raise OutputError(str(target), field, _what(err)) from None


def folder_problem(folder: str | os.PathLike) -> str | None:
    """What is wrong with `folder` as an output folder, or None when files can be created in it
    (it exists, or can be created under its nearest existing parent)."""
    if str(folder) == "":
        return "is empty"
    if not _utf8(folder):
        return "is not valid UTF-8 (outputs need names that can be printed and recorded)"
    folder = Path(folder)
    try:
        problem = _too_long(folder / "x")
        if problem is not None:
            return problem
        if folder.exists() and not folder.is_dir():
            return "exists and is not a directory"
        base = folder if folder.is_dir() else _existing_ancestor(folder)
    except OSError as err:
        return f"cannot use it: {err.strerror or err}"
    if not base.is_dir():
        return f"{base} is not a directory"
    return _probe(base)


def check_folder(folder: str | os.PathLike, field: str = "folder") -> Path:
    """`folder` as a Path; InputError (naming `field`) if `folder_problem` finds a problem."""
    problem = folder_problem(folder)
    if problem is not None:
        raise InputError(str(folder), field, problem)
    return Path(folder)


def write_files(
    folder: str | os.PathLike,
    jobs: Sequence[tuple[Callable[[Path], Any], str]],
    progress: Callable[[int, int], Any] | None = None,
) -> list[Path]:
    """Make each file `folder/name` of `jobs` (`(write, name)`: `write(path)` writes the file at
    `path`) at a temporary path, renamed onto its name when written: a failure or an interrupt
    leaves the files not yet written as they were. Calls `progress(done, total)`; returns the
    paths. InputError (field "folder") for a folder that cannot take files."""
    out = check_folder(folder)
    paths: list[Path] = []
    tick = progress or (lambda done, total: None)
    for write, name in jobs:
        tick(len(paths), len(jobs))
        with atomic_path(out / name) as tmp:
            write(tmp)
        paths.append(out / name)
    tick(len(paths), len(jobs))
    return paths


def write_json_atomic(path: str | os.PathLike, obj: Any, field: str = "path") -> None:
    """Write JSON so that a reader never sees a half-written file (temporary file + rename)."""
    with OutputSet() as outs:
        outs.write_json(path, field, obj)
