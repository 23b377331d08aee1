"""Writing to a console that may have gone: a pipe whose reader ended (``vc10 grade-batch | head``),
a closed terminal, a log on a full disk. What vc10 prints there is a report of work whose
results are files; losing the report must not lose the work."""

from __future__ import annotations

import os
from typing import Any, TextIO

SIGPIPE_EXIT = 141
"""The exit code of a command whose output's reader left (128 + SIGPIPE, as a shell reports a
writer that SIGPIPE ended: ``yes | head``)."""


def discard(stream: TextIO) -> None:
    """From now on ``stream`` writes to /dev/null: what its buffer holds and every later write go
    nowhere, and the interpreter's flush at exit raises nothing (it would set exit code 120)."""
    try:
        fd = stream.fileno()
    except (OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def say(stream: TextIO | None, *args: Any, **kw: Any) -> TextIO | None:
    """``print`` to ``stream``, flushed; the stream, or None where it has gone (then discarded)."""
    if stream is None:
        return None
    try:
        print(*args, file=stream, flush=True, **kw)
    except OSError:  # BrokenPipeError among them
        discard(stream)
        return None
    return stream
