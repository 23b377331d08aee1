"""Text for people: names from the file system made readable, and writing to a console that
may have gone (a pipe whose reader ended, ``vc10 grade-batch | head``; a closed terminal; a log
on a full disk). What vc10 prints there is a report of work whose results are files; losing the
report must not lose the work."""

from __future__ import annotations

import os
from typing import Any, TextIO

SIGPIPE_EXIT = 141
"""The exit code of a command whose output's reader left (128 + SIGPIPE, as a shell reports a
writer that SIGPIPE ended: ``yes | head``)."""


def readable(name: str) -> str:
    """A file-system name as a reader sees it: bytes that are not UTF-8 (a Latin-1 ``müller``
    from an old zip tool) as U+FFFD. Python keeps them as lone surrogates, which no UTF-8 file
    (a report, a CSV, a results.json read by Gradescope) can hold."""
    return os.fsencode(name).decode("utf-8", errors="replace") if _has_surrogate(name) else name


def _has_surrogate(text: str) -> bool:
    return any("\udc80" <= c <= "\udcff" for c in text)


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
