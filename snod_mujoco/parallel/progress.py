"""Progress of a long command on stderr: done/total, rate [episodes/s] and the time left
(campaigns, maps, and, on a terminal only, `snod compare` and `snod figures`).

On a terminal one line rewrites itself (carriage return, at most every 0.2 s); into a file or a
pipe a plain line is printed every `every_s` seconds or every 10 % of the work, whichever comes
first, so a log holds a few dozen lines, not thousands. `enabled=False` prints nothing.

    bar = Progress(total=1600, done=400)     # 400 already in the results: resumed
    bar.update(8)                            # 8 more episodes finished
    bar.close()                              # the final line
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from typing import TextIO


def _duration(seconds: float) -> str:
    """`1h02m`, `3m07s`, `12s`; `?` when not known."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = round(seconds)
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


class Progress:
    """A progress display for `total` episodes, `done` of which were finished before it started.

    Args:
        total: episodes in the campaign run (resumed ones included).
        done: episodes already finished (found in the results); they do not count in the rate.
        enabled: False prints nothing at all.
        stream: where to write (default sys.stderr); a TTY gets the self-updating line.
        label: printed before the counts, e.g. the campaign name.
        every_s: seconds between two plain lines when not on a TTY.
        unit: what is counted ("episodes", "runs", "figures").
    """

    def __init__(
        self,
        total: int,
        *,
        done: int = 0,
        enabled: bool = True,
        stream: TextIO | None = None,
        label: str = "",
        every_s: float = 10.0,
        unit: str = "episodes",
    ) -> None:
        self.total = int(total)
        self.done = int(done)
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.label = f"{label}: " if label else ""
        self.every_s = every_s
        self.unit = unit
        self._start_done = self.done
        self._t0 = time.perf_counter()
        self._last_print = -math.inf
        self._last_decile = self._decile()
        self._width = 0
        self._printed = -1
        self._closed = False

    def _decile(self) -> int:
        return 10 * self.done // self.total if self.total else 10

    def line(self) -> str:
        """The current progress text (no line end)."""
        elapsed = time.perf_counter() - self._t0
        new = self.done - self._start_done
        rate = new / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else math.inf
        pct = 100.0 * self.done / self.total if self.total else 100.0
        return (
            f"{self.label}{self.done}/{self.total} {self.unit} ({pct:.0f}%), "
            f"{rate:.2f} {self.unit}/s, elapsed {_duration(elapsed)}, ETA {_duration(left)}"
        )

    def _write(self, final: bool = False) -> None:
        text = self.line()
        if self.tty:
            pad = " " * max(0, self._width - len(text))
            self._width = len(text)
            self.stream.write("\r" + text + pad + ("\n" if final else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
        self._last_print = time.perf_counter()
        self._printed = self.done

    def start(self) -> None:
        """Show the first line (0 new episodes)."""
        if self.enabled:
            self._write()

    def update(self, n: int = 1) -> None:
        """`n` more episodes finished."""
        self.done += n
        if not self.enabled or self._closed:
            return
        now = time.perf_counter()
        if self.tty:
            if now - self._last_print >= 0.2:
                self._write()
            return
        decile = self._decile()
        if decile > self._last_decile or now - self._last_print >= self.every_s:
            self._last_decile = decile
            self._write()

    def close(self) -> None:
        """The final line (idempotent)."""
        if self.enabled and not self._closed and (self._printed != self.done or self.tty):
            self._write(final=True)
        self._closed = True


def terminal_progress(
    label: str, unit: str, stream: TextIO | None = None
) -> Callable[[int, int], None] | None:
    """`progress(done, total)` for a command that counts its work as it goes (`snod compare`,
    `snod figures`): a `Progress` line on `stream` (default stderr) when it is a terminal; None,
    i.e. silence, when it is a pipe or a file."""
    out = sys.stderr if stream is None else stream
    if not getattr(out, "isatty", lambda: False)():
        return None
    bars: list[Progress] = []

    def update(done: int, total: int) -> None:
        if not bars:
            bars.append(Progress(total, stream=out, label=label, unit=unit))
            bars[0].start()
        bar = bars[0]
        bar.update(done - bar.done)
        if done >= total:
            bar.close()

    return update
