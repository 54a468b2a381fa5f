"""SIGINT and SIGTERM: stop at a safe point, say so in one line, exit 130 / 143.

`install()` (called once by `snod_mujoco.cli.main`, which `restore`s afterwards) installs a
handler for both signals. By default a signal raises `errors.Interrupted` (a KeyboardInterrupt)
at once, wherever the main thread is, as Ctrl-C does. Inside `deferred()` (a simulation loop:
`sim.Episode.run`) it is only noted: the loop calls `check()` once per control period, which
raises `Interrupted` there, so a run stops within one control period and its observers (the
recording) are closed normally. A second signal while one is still pending raises at once.
Leaving `deferred()` with a signal still pending raises it.

`Interrupted.exit_status` is 128 + the signal's number: 130 for SIGINT, 143 for SIGTERM.
Outside `install()` (the library used from Python) nothing is installed and `check()` only
raises for a signal noted by a handler someone else installed through this module.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType

from snod_mujoco.core.errors import Interrupted

SIGNALS = (signal.SIGINT, signal.SIGTERM)

_pending: int | None = None  # signal noted inside deferred(), not raised yet
_deferring = 0  # depth of nested deferred() blocks


def _handler(signum: int, frame: FrameType | None) -> None:
    global _pending
    if _deferring and _pending is None:
        _pending = signum
        return
    _pending = None
    raise Interrupted(signum)


def install() -> dict[int, object] | None:
    """Install the SIGINT / SIGTERM handler (main thread only: elsewhere nothing is done and
    None returned); returns the previous handlers, for `restore`."""
    global _pending
    if threading.current_thread() is not threading.main_thread():
        return None
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    _pending = None
    for s in SIGNALS:
        signal.signal(s, _handler)
    return previous


def restore(previous: dict[int, object] | None) -> None:
    """Put back the handlers `install` replaced (None: nothing to do)."""
    global _pending
    if previous is None:
        return
    for s, h in previous.items():
        signal.signal(s, h)  # type: ignore[arg-type]
    _pending = None


@contextlib.contextmanager
def handling() -> Iterator[None]:
    """`install` for the block, `restore` after it."""
    previous = install()
    try:
        yield
    finally:
        restore(previous)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Note signals instead of raising them, for a loop that calls `check()` at safe points;
    a signal still pending at the end of the block is raised then."""
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1
    if not _deferring:
        check()


def pending() -> int | None:
    """The signal noted and not raised yet, or None."""
    return _pending


def check(time: float | None = None) -> None:
    """Raise `Interrupted` (with the simulated `time` [s] it stopped at) if a signal is pending."""
    global _pending
    if _pending is not None:
        signum, _pending = _pending, None
        raise Interrupted(signum, time)


def message(err: BaseException) -> str:
    """The one line the command prints for an interrupt (`errors.Interrupted`, or a plain
    KeyboardInterrupt from before the handler was installed)."""
    name = getattr(err, "signal_name", "SIGINT")
    t = getattr(err, "time", None)
    at = f" at t={t:.3f} s" if t is not None else ""
    partial = getattr(err, "partial", None)
    kept = f" (partial recording: {partial})" if partial else ""
    return f"interrupted: {name}{at}{kept}; no output was left half-written"
