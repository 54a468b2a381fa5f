"""`RrdSink`: a recording's encoded stream kept in memory, written to its file by Python.

Rerun's own file sink (`RecordingStream.save`) writes from a Rust thread. When that write fails
(a full disk) the thread logs coloured lines to stderr and stops, the Python side sees no error,
and a later `disconnect()` can wait on it forever (issue 20: every thread on a futex, SIGINT
ignored). So the recording streams into Rerun's in-memory binary sink (`binary_stream`, which
cannot fail on I/O), and `close()` writes the bytes with Python's file I/O: a full disk is an
`OSError` raised where it happens, naming the file, and every wait on Rerun is bounded.

The bytes are the same .rrd as `save()` makes (stream header, chunks, footer with its
manifest); the default blueprint is sent as `save(default_blueprint=...)` sends it (make
default, not active). A recording is a few hundred KB (30 s of `snod run`) to a few MB, so
holding it until `close()` is cheap; a process killed outright leaves an empty file instead of
a truncated one (neither is ever renamed into place: `outputs.OutputSet`).
"""

from __future__ import annotations

import os
from pathlib import Path

import rerun as rr

# Longest wait on Rerun's batcher and encoder at close [s]: they only encode in memory (a 30 s
# run takes a few ms), so reaching it means Rerun is stuck, which is reported, not waited out.
FLUSH_TIMEOUT = 60.0


class RrdSink:
    """The sink of `rec`: its stream kept in memory until `close()` writes it to `path`.

    Args:
        rec: the recording stream, before anything is logged to it.
        path: the file written by `close()` [.rrd] (created or truncated then).
        blueprint: the default blueprint, or None.
        timeout: longest wait on Rerun at close [s].
    """

    def __init__(
        self,
        rec: rr.RecordingStream,
        path: str | os.PathLike,
        blueprint: rr.blueprint.BlueprintLike | None = None,
        *,
        timeout: float = FLUSH_TIMEOUT,
    ) -> None:
        self.path = Path(path)
        self._rec = rec
        self._timeout = timeout
        self._stream = rec.binary_stream()
        if blueprint is not None:  # what save(default_blueprint=...) sends
            rec.send_blueprint(blueprint, make_active=False, make_default=True)

    def close(self) -> None:
        """Finish the stream (footer included) and write it to `path`.

        Raises:
            OSError: the file could not be written (e.g. ENOSPC); it may be left partly written.
            RuntimeError: Rerun did not finish encoding within the timeout.
        """
        # Bounded: a stuck batcher raises here instead of hanging disconnect() below.
        self._rec.flush(timeout_sec=self._timeout)
        self._rec.disconnect()  # ends the stream: the footer is encoded (in memory)
        data = self._stream.read(flush=True, flush_timeout_sec=self._timeout) or b""
        with self.path.open("wb") as fh:
            fh.write(data)
