"""The grade's memory, counted as it is used: the resident memory of the grading child and of
every process it starts (the tangent test's V8 child, glslang), sampled by the parent.

Why not a resource limit: RLIMIT_DATA counts address space a driver *reserves* (llvmpipe's
per-thread arenas and mappings grow with the cores it sees; V8 reserves a cage), not memory a
grade uses, so on a machine with more cores correct work stopped "out of memory". What is
counted here is each process's private resident memory (``RssAnon + RssShmem`` in
``/proc/PID/status``): what the grade wrote and cannot give back; shared libraries' pages are
left out (they are the same for every grade and the kernel can drop them). The processes are
the child's session (it leads its own; what it starts inherits it), found by a scan of
``/proc`` a few times a second and read every ``interval`` in between.

Whose stop it is, is the child's to say: it writes its phase to a small file
(:class:`PhaseMark`): ``student: WHAT`` while the GL driver compiles or draws the student's own
code, else vc10's. A stop is the student's only when it comes in such a phase *and* the
student's code had a fair share: the grade used at most ``limit - student_mb`` when that phase
began (:meth:`Exceeded.students`). Anything else (vc10's harness, its renders, the V8 page run
beside them) is the grader's fault, never a student's 0.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass, field
from pathlib import Path

STUDENT = "student: "
"""How a phase that runs the student's code begins (the rest says what it runs)."""

RESCAN_S = 0.25
"""How often the whole of ``/proc`` is scanned for the session's new processes."""


def _status_kb(pid: int) -> tuple[int, int, str] | None:
    """(private resident kB, data segment kB, the process's name) of ``pid``, or None once it has gone."""
    try:
        with open(f"/proc/{pid}/status", "rb") as f:
            text = f.read().decode("ascii", "replace")
    except OSError:
        return None
    kb, data, name = 0, 0, ""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key in ("RssAnon", "RssShmem"):
            kb += int(value.split()[0])
        elif key == "VmData":
            data = int(value.split()[0])
        elif key == "Name":
            name = value.strip()
    return kb, data, name


def _session_of(pid: int) -> int | None:
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            stat = f.read()
    except OSError:
        return None
    # pid (comm) state ppid pgrp session ...: comm may hold spaces and parentheses
    fields = stat[stat.rfind(b")") + 2 :].split()
    return int(fields[3]) if len(fields) > 3 else None


def session_pids(leader: int) -> set[int]:
    """The processes of the session ``leader`` leads (``leader`` itself whatever its session:
    a forked child is watched from before its ``setsid``)."""
    found = {leader}
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) != leader and _session_of(int(entry)) == leader:
            found.add(int(entry))
    return found


@dataclass(frozen=True)
class Usage:
    """The grade's private resident memory at one moment, in MB, by process."""

    by_process: dict[str, float] = field(default_factory=dict)

    @property
    def total_mb(self) -> float:
        return sum(self.by_process.values())

    def said(self) -> str:
        """``"812 MB (the grading process 700 MB, glslangValidator 112 MB)"``."""
        big = sorted(((who, mb) for who, mb in self.by_process.items() if mb >= 0.5), key=lambda kv: -kv[1])
        parts = ", ".join(f"{who} {mb:.0f} MB" for who, mb in big)
        return f"{self.total_mb:.0f} MB ({parts})" if parts else f"{self.total_mb:.0f} MB"


@dataclass(frozen=True)
class Exceeded:
    """The moment the grade went over its limit."""

    usage: Usage
    limit_mb: int
    phase: str  # the child's phase then: "student: ..." or what vc10 was doing
    phase_start_mb: float  # what the grade used when that phase began
    student_mb: int  # the share the student's code is owed

    def students(self) -> bool:
        """The student's code went over: in its own phase, with at least its share left to it."""
        return self.phase.startswith(STUDENT) and self.phase_start_mb <= self.limit_mb - self.student_mb

    def message(self) -> str:
        used = f"the grade's processes used {self.usage.said()} of their {self.limit_mb} MB limit"
        if self.students():
            what = self.phase.removeprefix(STUDENT)
            grew = self.usage.total_mb - self.phase_start_mb
            return (
                f"your shader made the graphics driver use {grew:.0f} MB more memory while {what}, past the "
                f"{self.student_mb} MB a student's shader is given ({used})"
            )
        doing = self.phase or "starting"
        return (
            f"grading ran out of memory while {doing} ({used}): vc10's own work, not the student's; "
            "raise memory_mb in the rubric, or grade with fewer --jobs, and grade this submission again"
        )


LEADER = "the grading process"


def _role(pid: int, leader: int, name: str) -> str:
    if pid == leader:
        return LEADER
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            argv = f.read().split(b"\0")
    except OSError:
        argv = []
    if any(b"webgl_vc10_page_" in a for a in argv):
        return "the tangent test's V8 process"
    if any(b"MiniRacer" in a for a in argv):
        return "the shader module's V8 process"
    return os.path.basename(argv[0].decode("utf-8", "replace")) if argv and argv[0] else name or f"process {pid}"


class PhaseMark:
    """The child's side: what it is doing now, in a file the parent reads when the grade goes
    over its limit: the phase on the first line, this process's private resident kB when it
    began on the second (so the parent knows what the phase found, however fast it grew).
    One write per change, none while drawing."""

    def __init__(self, path: Path | None) -> None:
        self.fd = os.open(str(path), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600) if path is not None else None
        self.now = ""
        self.set("starting the grader")

    def set(self, text: str) -> None:
        self.now = text
        if self.fd is not None:
            own = _status_kb(os.getpid())
            data = f"{text[:300]}\n{own[0] if own else 0}".encode("utf-8", "replace")
            os.ftruncate(self.fd, 0)
            os.pwrite(self.fd, data, 0)

    @contextmanager
    def phase(self, text: str) -> Iterator[None]:
        """Inside, the phase is ``text`` (``STUDENT + what`` for the student's code); after, it
        is what it was."""
        before = self.now
        self.set(text)
        try:
            yield
        finally:
            self.set(before)

    def student(self, what: str) -> AbstractContextManager[None]:
        """The GL driver compiles or draws the student's code: ``what`` as "compiling your shader"."""
        return self.phase(STUDENT + what)

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def read_phase(path: Path) -> tuple[str, float]:
    """The child's phase and its own private resident MB when that phase began."""
    try:
        text, _, kb = path.read_text(encoding="utf-8", errors="replace").partition("\n")
    except OSError:
        return "", 0.0
    try:
        return text.strip(), int(kb) / 1024
    except ValueError:
        return text.strip(), 0.0


class MemoryWatch:
    """The parent's side: samples the session of ``leader`` every ``interval`` seconds, keeps
    the peak, and on the first sample over ``limit_mb`` records :class:`Exceeded` and calls
    ``stop`` (which kills the session). ``limit_mb`` 0 watches without a limit."""

    def __init__(
        self,
        leader: int,
        limit_mb: int,
        student_mb: int,
        phase_file: Path,
        stop: Callable[[], None],
        interval: float = 0.02,
    ) -> None:
        self.leader, self.limit_mb, self.student_mb = leader, limit_mb, student_mb
        self.phase_file, self.stop_child, self.interval = phase_file, stop, interval
        self.peak = Usage()
        self.data_peak_mb = 0.0  # the grading process's data segment (what RLIMIT_DATA counts), for comparison
        self.process_peaks: dict[str, float] = {}  # each process's own peak, whenever it came
        self.exceeded: Exceeded | None = None
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._watch, name="vc10-memory-watch", daemon=True)

    def __enter__(self) -> MemoryWatch:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._done.set()
        self._thread.join()

    def sample(self, pids: set[int]) -> Usage:
        seen: dict[str, float] = {}
        for pid in sorted(pids):
            got = _status_kb(pid)
            if got is None:
                pids.discard(pid)
                continue
            role = _role(pid, self.leader, got[2])
            seen[role] = seen.get(role, 0.0) + got[0] / 1024
            if pid == self.leader:
                self.data_peak_mb = max(self.data_peak_mb, got[1] / 1024)
        return Usage(seen)

    def _watch(self) -> None:
        pids: set[int] = {self.leader}
        rescan = 0.0
        while not self._done.is_set():
            now = time.monotonic()
            if now >= rescan:
                pids |= session_pids(self.leader)
                rescan = now + RESCAN_S
            usage = self.sample(pids)
            if usage.total_mb > self.peak.total_mb:
                self.peak = usage
            for who, mb in usage.by_process.items():
                self.process_peaks[who] = max(mb, self.process_peaks.get(who, 0.0))
            if self.limit_mb > 0 and usage.total_mb > self.limit_mb:
                phase, own_start = read_phase(self.phase_file)
                others = usage.total_mb - usage.by_process.get(LEADER, 0.0)
                self.exceeded = Exceeded(usage, self.limit_mb, phase, own_start + others, self.student_mb)
                self.stop_child()
                return
            self._done.wait(self.interval)
