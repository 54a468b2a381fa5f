"""The package's errors: one root, and the two kinds of failure a user sees.

    SnodError
      InputError       bad input (a scenario file, an argument), located by file and field
        FieldError     a dataclass field that rejects its value, before the file is known
      OutputError      an output that could not be written (disk full, I/O error), after a run
      SimulationError  a run that cannot go on (NaN, a MuJoCo warning), located in time
    KeyboardInterrupt
      Interrupted      SIGINT or SIGTERM: the run stopped at a control period

The command line prints `InputError` as one line `error: <file>: <field>: <what is wrong>` and
exits with status 2, `OutputError` the same way with status 1, `SimulationError` as
`error: simulation failed: t=... s, robotN: ...` with status 1, and `Interrupted` as one line
`interrupted: ...` with status 128 + the signal's number (130 SIGINT, 143 SIGTERM). Inner layers
name their own fields (`controller`, `path`); only the command line knows its flags and relabels
(`--controller`, `--save`). `install_hint(extra)` is the one wording of how to install an
optional extra (figures, video, ray, navground), for a wheel and for a checkout.
"""

from __future__ import annotations

from pathlib import Path

_MAX_PART = 300  # characters of a file, field or message kept in the one error line
# The repository, when run from a checkout: core/ -> snod_mujoco/ -> the checkout.
_CHECKOUT = Path(__file__).resolve().parents[2]


def _in_checkout() -> bool:
    """Whether the package runs from its repository (beside its pyproject.toml), not from an
    installed wheel (in site-packages)."""
    try:
        text = (_CHECKOUT / "pyproject.toml").read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    return 'name = "snod-mujoco"' in text


def install_hint(extra: str) -> str:
    """How to install an optional extra, for error lines: the wheel's command, and when this
    package runs from a checkout (an editable install, or PYTHONPATH) the checkout's command,
    pinned by the lock file, e.g. `pip install 'snod-mujoco[video]' (in a checkout: pip
    install -e '.[video]' -c requirements-lock.txt)`."""
    hint = f"pip install 'snod-mujoco[{extra}]'"
    if _in_checkout():
        lock = " -c requirements-lock.txt" * (_CHECKOUT / "requirements-lock.txt").is_file()
        hint += f" (in a checkout: pip install -e '.[{extra}]'{lock})"
    return hint


def one_line(text: object, limit: int = _MAX_PART) -> str:
    """`text` fit for a one-line message: characters that are not printable (newlines, other
    control and format characters) escaped as in a Python literal, cut to `limit` characters."""
    s = str(text)
    if not s.isprintable():
        s = "".join(c if c.isprintable() else repr(c)[1:-1] for c in s)
    return s if len(s) <= limit else s[: limit - 3] + "..."


class SnodError(Exception):
    """Root of every error this package raises on purpose."""


class InputError(SnodError, ValueError):
    """Bad user input, located by file and field.

    Args:
        file: the file (or argument) the input came from; "" when not known yet.
        field: dotted path of the field, e.g. "robots[1].goal".
        what: what is wrong with it.
    """

    def __init__(self, file: str, field: str, what: str) -> None:
        self.file = str(file)
        self.field = field
        self.what = what
        place, where, msg = one_line(self.file), one_line(field), one_line(what, 3 * _MAX_PART)
        super().__init__(f"{place}: {where}: {msg}" if self.file else f"{where}: {msg}")

    def located(self, file: str, prefix: str = "") -> InputError:
        """This error placed in `file`, its field under `prefix` (e.g. "humans[0].")."""
        return InputError(file, prefix + self.field, self.what)


class FieldError(InputError):
    """A field of a parameter dataclass rejects its value (raised by the dataclass itself).

    The scenario loader catches it and re-raises it located in the file (`InputError.located`).
    """

    def __init__(self, field: str, what: str) -> None:
        super().__init__("", field, what)


class OutputError(SnodError):
    """An output file that could not be written completely (the previous file, if any, is left
    as it was). Raised after the work, so it is not bad input: the command line exits with 1.

    Args:
        file: the output's path.
        field: what the output is ("--metrics", "path", "results", ...).
        what: what went wrong, e.g. "write failed: No space left on device".
    """

    def __init__(self, file: str, field: str, what: str) -> None:
        self.file = str(file)
        self.field = field
        self.what = what
        super().__init__(f"{one_line(self.file)}: {one_line(field)}: {one_line(what)}")


class SimulationError(SnodError, RuntimeError):
    """A run that cannot go on: numerical blow-up or a MuJoCo warning.

    Args:
        time: simulated time of the failure [s].
        robot: name of the robot concerned ("" when the failure is not tied to one).
        what: what went wrong.
    """

    def __init__(self, time: float, robot: str, what: str) -> None:
        self.time = float(time)
        self.robot = robot
        self.what = what
        self.partial: str | None = None  # the failed run's recording, where one was kept
        where = f"t={self.time:.3f} s" + (f", {robot}" if robot else "")
        super().__init__(f"{where}: {one_line(what, 3 * _MAX_PART)}")


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM received (`snod_mujoco.io.interrupt`): the work stopped at a safe point.

    A subclass of KeyboardInterrupt, so that code catching `Exception` (a campaign's retry
    loop) lets it through, as it lets Ctrl-C through.

    Args:
        signum: the signal's number (2 SIGINT, 15 SIGTERM).
        time: simulated time at which the run stopped [s], None outside a run.

    Attributes:
        partial: where the run's partial recording was kept (set by whoever kept it), or None.
    """

    def __init__(self, signum: int, time: float | None = None) -> None:
        self.signum = int(signum)
        self.time = time
        self.partial: str | None = None
        super().__init__(self.signal_name)

    @property
    def signal_name(self) -> str:
        """ "SIGINT", "SIGTERM", ... (or "signal N")."""
        import signal

        try:
            return signal.Signals(self.signum).name
        except ValueError:
            return f"signal {self.signum}"

    @property
    def exit_status(self) -> int:
        """The shell's convention: 128 + the signal's number (130 SIGINT, 143 SIGTERM)."""
        return 128 + self.signum
