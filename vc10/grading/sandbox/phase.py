"""What the grading child is doing now, for the parent that holds it to its limits: whose a stop
is (the student's code, or vc10's own work) depends on it.

The child (:class:`PhaseMark`) writes one fixed-size record per change to a file in its scratch
folder: the phase's words, a sequence number, when it began (``time.monotonic()``, the system's
clock, which the parent reads too) and the child's own private resident memory then. A phase of
the student's code begins with :data:`STUDENT` and says what runs (``student: drawing your
shader at t = 3``): the GL driver compiling or drawing a program of theirs, or the grade waiting
for their JavaScript. Everything else is vc10's. The parent reads it with :func:`read_phase`.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from pathlib import Path

STUDENT = "student: "
"""How a phase that runs the student's code begins (the rest says what it runs)."""

RECORD = 512
"""Bytes of one record: written whole with one ``pwrite``, never truncated, so a reader sees
the last record or the one before, padded with spaces."""


def private_kb(pid: int | str = "self") -> int:
    """Private resident memory of a process (``RssAnon + RssShmem``), kB; 0 once it has gone."""
    try:
        with open(f"/proc/{pid}/status", "rb") as f:
            text = f.read().decode("ascii", "replace")
    except OSError:
        return 0
    kb = 0
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key in ("RssAnon", "RssShmem"):
            kb += int(value.split()[0])
    return kb


@dataclass(frozen=True)
class Phase:
    """One record: ``text`` (empty before the first), when it began, and the child's own
    private resident MB then."""

    text: str = ""
    seq: int = 0
    started: float = 0.0
    own_start_mb: float = 0.0

    @property
    def students(self) -> bool:
        return self.text.startswith(STUDENT)

    @property
    def what(self) -> str:
        """The words after the prefix: "drawing your shader at t = 3", "starting"."""
        return self.text.removeprefix(STUDENT) or "starting"


class PhaseMark:
    """The child's side: ``phase(text)`` around vc10's steps, ``student(what)`` around the
    student's code. ``raised_in`` keeps the phase an exception left (the ``except`` that classes
    a MemoryError runs after the phase has ended)."""

    def __init__(self, path: Path | None) -> None:
        self.fd: int | None = None
        if path is not None:
            try:
                self.fd = os.open(str(path), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            except OSError:  # a full scratch disk: no record, and every stop is then the grader's
                self.fd = None
        self.now = ""
        self.raised_in = ""
        self._seq = 0
        self.set("starting the grader")

    def set(self, text: str) -> None:
        self.now = text
        self._seq += 1
        if self.fd is None:
            return
        rec = {"seq": self._seq, "t": time.monotonic(), "kb": private_kb(), "text": text[:300]}
        data = json.dumps(rec).encode()[: RECORD - 1]
        try:
            os.pwrite(self.fd, data.ljust(RECORD - 1) + b"\n", 0)
        except OSError:  # a full scratch disk: the grade goes on (and says so); the phase stays the last one written
            pass

    @contextmanager
    def phase(self, text: str) -> Iterator[None]:
        """Inside, the phase is ``text``; after, it is what it was."""
        before = self.now
        self.set(text)
        try:
            yield
        except BaseException:
            self.raised_in = self.raised_in or text
            raise
        finally:
            self.set(before)

    def student(self, what: str) -> AbstractContextManager[None]:
        """The student's code runs: ``what`` as "compiling your shader"."""
        return self.phase(STUDENT + what)

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def read_phase(path: Path) -> Phase:
    """The child's last record (an empty :class:`Phase` where there is none yet). The file is in
    a folder the sandbox's account owns: no link is followed, at most one record is read."""
    for _ in range(3):  # a record read while it was written: read again
        try:
            fd = os.open(str(path), os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:
            return Phase()
        try:
            data = os.pread(fd, RECORD, 0)
        except OSError:
            return Phase()
        finally:
            os.close(fd)
        try:
            rec = json.loads(data)
            return Phase(str(rec["text"]), int(rec["seq"]), float(rec["t"]), int(rec["kb"]) / 1024)
        except (ValueError, KeyError, TypeError):
            continue
    return Phase()
