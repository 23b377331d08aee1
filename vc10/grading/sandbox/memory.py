"""The grade's memory, counted as it is used: the private resident memory of the grading child
and of every process it starts (the tangent test's V8 child, a shader module's V8 evaluation,
glslang, a browser), sampled by the parent.

Why not a resource limit: RLIMIT_DATA counts address space a driver *reserves* (llvmpipe's
per-thread arenas and mappings grow with the cores it sees; V8 reserves a cage), not memory a
grade uses, so on a machine with more cores correct work stopped "out of memory". What is
counted here is each process's ``RssAnon + RssShmem`` (``/proc/PID/status``): pages it holds
that only swap could take back; shared libraries' pages are left out (the same for every grade,
and the kernel can drop them). A forked child's count includes the fork server's pages it still
shares (copy-on-write: numpy's and vc10's imports, some 60 MB), so it is what the grade holds,
not only what it wrote. The processes are the child's session (it leads its own; what it starts
inherits it) and every descendant of one of them (a browser that leaves the session, as
Playwright starts Chromium, is still found), by a scan of ``/proc`` every :data:`RESCAN_S`;
their memory is read every ``interval`` in between, each process known by its pid and start
time (a pid used again is another process).

Whose stop it is comes from the child's phase (:mod:`vc10.grading.sandbox.phase`): the
student's only in a phase of their code in which the grading process itself grew by at least
``student_mb`` (:meth:`Exceeded.students`): their code made the driver allocate it. Anything else
(vc10's harness, its renders, a grade with too little room for a share) is the grader's fault,
never a student's 0. The JavaScript's V8 child is held to its own limits (the student's) by
:mod:`vc10.grading.sandbox.pageloop`, inside this one.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from vc10.grading.feedback import setup as words
from vc10.grading.sandbox.phase import Phase, private_kb, read_phase

RESCAN_S = 0.25
"""How often the whole of ``/proc`` is scanned for the grade's new processes."""

LEADER = "the grading process"

Proc = tuple[int, int]
"""A process: (pid, start time in clock ticks since boot)."""


def _stat(pid: int) -> tuple[int, int, int] | None:
    """(parent pid, session, start time) of ``pid``, or None once it has gone."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            stat = f.read()
    except OSError:
        return None
    # pid (comm) state ppid pgrp session tty tpgid flags minflt cminflt majflt cmajflt utime
    # stime cutime cstime priority nice threads itrealvalue starttime: comm may hold anything
    fields = stat[stat.rfind(b")") + 2 :].split()
    try:
        return int(fields[1]), int(fields[3]), int(fields[19])
    except (IndexError, ValueError):
        return None


def grade_processes(leader: int, known: set[Proc], table: dict[int, tuple[int, int, int]] | None = None) -> set[Proc]:
    """``leader``, the processes of its session and every descendant of one of those (or of a
    process in ``known``), as (pid, start time). ``table``, kept by the caller from one scan to
    the next, holds what the last scan read of each process then listed: only processes new to
    ``/proc`` since are read (a process listed then and now is the same one: a freed pid is given
    again only once the kernel's counter has gone round ``pid_max``, 32768 pids and threads here,
    not within one rescan's 0.25 s; one that was not the grade's cannot become it; what a rescan
    read of 110 processes was most of the watch's CPU)."""
    found = set(known)
    me = _stat(leader)
    if me is not None:
        found.add((leader, me[2]))
    table = {} if table is None else table
    listed = {int(e) for e in os.listdir("/proc") if e.isdigit()}
    for pid in set(table) - listed:
        del table[pid]
    for pid in listed - set(table):
        st = _stat(pid)
        if st is not None:
            table[pid] = st
    pids = {p for p, _ in found}
    for _ in range(4):  # a descendant of a descendant: children are usually listed after parents
        more = {(p, st[2]) for p, st in table.items() if p not in pids and (st[1] == leader or st[0] in pids)}
        if not more:
            break
        found |= more
        pids |= {p for p, _ in more}
    return found


def _comm(pid: int) -> str:
    """A process's name as the kernel keeps it (readable while its command line is not)."""
    try:
        with open(f"/proc/{pid}/comm", "rb") as f:
            return f.read().strip().decode("utf-8", "replace") or f"process {pid}"
    except OSError:
        return f"process {pid}"


def _alive(proc: Proc) -> bool:
    st = _stat(proc[0])
    return st is not None and st[2] == proc[1]


def llvmpipe_threads(pid: int) -> int:
    """How many rasterizer threads llvmpipe runs in ``pid`` now (0 for another driver)."""
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return 0
    n = 0
    for tid in tasks:
        try:
            with open(f"/proc/{pid}/task/{tid}/comm", "rb") as f:
                n += f.read().startswith(b"llvmpipe-")
        except OSError:
            pass
    return n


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
    phase: Phase  # the child's phase then
    student_mb: int  # the share the student's code is owed

    @property
    def grew_mb(self) -> float:
        """What the grading process grew by since the phase began."""
        return self.usage.by_process.get(LEADER, 0.0) - self.phase.own_start_mb

    def students(self) -> bool:
        """The student's code went over: in its own phase, having made the grading process grow
        by at least its share."""
        return self.phase.students and self.grew_mb >= self.student_mb

    def message(self) -> str:
        used = words.memory_used(self.usage.said(), self.limit_mb)
        if self.students():
            return words.over_memory_students(self.grew_mb, self.phase.what, self.student_mb, used)
        return words.over_memory_graders(self.phase.what, used)


class MemoryWatch:
    """The parent's side: samples the grade's processes every ``interval`` seconds, keeps the
    peaks, and on the first sample over ``limit_mb`` records :class:`Exceeded` and calls
    ``stop`` (which kills the child's session), then kills any process of the grade outside it.
    ``limit_mb`` 0 watches without a limit. A watch that fails says so (``failed``) and stops
    watching: the grade goes on under the RLIMIT_DATA backstop."""

    def __init__(self, leader: int, limit_mb: int, student_mb: int, phase_file: Path, stop: Callable[[], None]) -> None:
        self.leader, self.limit_mb, self.student_mb = leader, limit_mb, student_mb
        self.phase_file, self.stop_child, self.interval = phase_file, stop, 0.02
        self.peak = Usage()
        self.data_peak_mb = 0.0  # the grading process's data segment (what RLIMIT_DATA counts), for comparison
        self.process_peaks: dict[str, float] = {}  # each process's own peak, whenever it came
        self.threads = 0  # llvmpipe's rasterizer threads seen in the grading process, at most
        self.student_growth_mb = 0.0  # the most the grading process grew by within one phase of the student's code
        self.exceeded: Exceeded | None = None
        self.failed = ""
        self.procs: set[Proc] = set()
        self._roles: dict[Proc, str] = {}
        self._table: dict[int, tuple[int, int, int]] = {}  # what the last scan of /proc read (grade_processes)
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run, name="vc10-memory-watch", daemon=True)

    def __enter__(self) -> MemoryWatch:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._done.set()
        self._thread.join()

    def kill_all(self) -> None:
        """SIGKILL every process of the grade still running (those outside the session too)."""
        for proc in list(self.procs):
            if _alive(proc):
                try:
                    os.kill(proc[0], signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass

    def _role(self, proc: Proc) -> str:
        """What a process is, by its command line. A process caught inside ``exec`` has none yet
        (the kernel sets it up after the new image is mapped): it is named by its ``comm`` for this
        sample and asked again at the next, never kept under a number."""
        if proc in self._roles:
            return self._roles[proc]
        try:
            with open(f"/proc/{proc[0]}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            argv = []
        if proc[0] == self.leader:
            role = LEADER
        elif any(b"webgl_vc10_page_" in a for a in argv):
            role = "the tangent test's V8 process"
        elif any(b"MiniRacer" in a for a in argv):
            role = "the shader module's V8 process"
        elif argv and argv[0]:
            role = os.path.basename(argv[0].decode("utf-8", "replace"))
        else:
            return _comm(proc[0])
        self._roles[proc] = role
        return role

    def sample(self) -> Usage:
        seen: dict[str, float] = {}
        for proc in sorted(self.procs):
            kb = private_kb(proc[0])
            if not kb or not _alive(proc):
                continue
            role = self._role(proc)
            seen[role] = seen.get(role, 0.0) + kb / 1024
        return Usage(seen)

    def _data_mb(self) -> float:
        try:
            with open(f"/proc/{self.leader}/status", "rb") as f:
                line = next((ln for ln in f if ln.startswith(b"VmData:")), b"VmData: 0 kB")
            return int(line.split()[1]) / 1024
        except (OSError, ValueError, IndexError):
            return 0.0

    def _run(self) -> None:
        try:
            self._watch()
        except Exception as exc:  # never the grade's end: its backstop still holds
            self.failed = f"{type(exc).__name__}: {exc}"

    def _watch(self) -> None:
        rescan = 0.0
        while not self._done.is_set():
            now = time.monotonic()
            if now >= rescan:
                self.procs = grade_processes(self.leader, self.procs, self._table)
                self.threads = max(self.threads, llvmpipe_threads(self.leader))
                self.data_peak_mb = max(self.data_peak_mb, self._data_mb())
                rescan = now + RESCAN_S
            usage = self.sample()
            if usage.total_mb > self.peak.total_mb:
                self.peak = usage
            for who, mb in usage.by_process.items():
                self.process_peaks[who] = max(mb, self.process_peaks.get(who, 0.0))
            phase = read_phase(self.phase_file)
            if phase.students:
                grew = usage.by_process.get(LEADER, 0.0) - phase.own_start_mb
                self.student_growth_mb = max(self.student_growth_mb, grew)
            if self.limit_mb > 0 and usage.total_mb > self.limit_mb:
                self.exceeded = Exceeded(usage, self.limit_mb, phase, self.student_mb)
                self.stop_child()
                self.kill_all()
                return
            self._done.wait(self.interval)
