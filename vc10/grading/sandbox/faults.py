"""Whose a stop is: a grading child past its time, out of memory, or ended
without a result.json. The student's code is at fault only where it was running then (the
child's phase, :mod:`vc10.grading.sandbox.phase`) and had its fair part of the limit; anything
else is the grader's (status ``infrastructure``, ``graders_fault``: a batch grades it again),
never a correct hand-in's 0. The words are :mod:`vc10.grading.feedback.setup`'s."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from vc10.errors import killed_from_outside
from vc10.grading.feedback import setup as words
from vc10.grading.outcome import Outcome, Status
from vc10.grading.sandbox.phase import Phase, read_phase

PHASE_FILE = "phase"
"""The file in the child's scratch folder where it says what it is doing."""

STUDENT_TIME_SHARE = 1 / 3
"""A time-out is the student's where the phase of their code it came in had run for at least
this share of the limit: a correct hand-in's slowest draw takes about a second of a 60 s limit
(4-5 s on softpipe), and on a machine too slow for the limit most of a grade's time is still spent
drawing the student's file, one draw at a time."""


def timed_out(phase: Phase, timeout_s: float) -> Outcome:
    """A child past its time limit in ``phase``: the student's where one piece of their code ran
    for a good part of it (a shader too slow to draw, a JavaScript file that never ends), else the
    grader's (a machine too slow or too busy for the limit)."""
    ran = time.monotonic() - phase.started if phase.started else 0.0
    if phase.students and ran >= STUDENT_TIME_SHARE * timeout_s:
        return Outcome(Status.TIMEOUT, words.timed_out_students(timeout_s, phase.what, ran))
    return Outcome(Status.INFRASTRUCTURE, words.timed_out_graders(timeout_s, phase.what))


def memory_error(phase: Phase | str, limit: str = "its memory backstop") -> Outcome:
    """A child that raised MemoryError (or died of its allocator) in ``phase``: RLIMIT_DATA, far
    above the limit the parent watches, so only a burst the samples missed."""
    phase = phase if isinstance(phase, Phase) else Phase(phase)
    if phase.students:
        return Outcome(Status.MEMORY, words.out_of_memory_students(limit, phase.what))
    return Outcome(Status.INFRASTRUCTURE, words.out_of_memory_graders(limit, phase.what))


def failed_outcome(tail: str, code: int, data_mb: int, work: Path, elapsed: float) -> Outcome:
    """What a child that wrote no result.json ran into, from its exit code and the end of its
    stderr: its memory backstop (``data_mb``, whose by the phase it was in), a full disk, a
    signal (a driver's crash on this shader), Python's own failure (vc10's), or an exit code of its own."""
    status, message = _failure(tail, code, data_mb, work)
    return Outcome(status, message, elapsed=elapsed, stderr=tail)


def _failure(tail: str, code: int, data_mb: int, work: Path) -> tuple[Status, str]:
    if code != 0 and (
        "Fatal JavaScript" in tail
        or "OOM" in tail
        or "Cannot allocate" in tail
        or "MemoryError" in tail
        or "std::bad_alloc" in tail
        or "out of memory" in tail.lower()
    ):
        out = memory_error(read_phase(work / PHASE_FILE), f"its {data_mb} MB memory backstop")
        return out.status, out.message
    from vc10.grading.sandbox.preflight import DISK_FULL_WORDS, disk_full

    if code != 0 and any(w in tail for w in DISK_FULL_WORDS):  # result.json itself could not be written
        return Status.INFRASTRUCTURE, disk_full(work.parent)
    killed = killed_from_outside(code)
    if killed:
        return Status.INFRASTRUCTURE, words.killed_from_outside(killed)
    if code < 0:
        name = signal.Signals(-code).name
        return Status.CRASH, words.killed_by(name)
    if "Traceback (most recent call last)" in tail:  # Python's own failure, outside the grading's try
        last = [ln for ln in tail.strip().splitlines() if ln.strip()][-1].strip()
        return Status.ERROR, words.python_failed(last)
    return Status.CRASH, words.exited_with(code)
