"""Whose a stop is, and its words: a grading child past its time, out of memory, or ended
without a result.json. The student's code is at fault only where it was running then (the
child's phase, :mod:`vc10.grading.sandbox.phase`) and had its fair part of the limit; anything
else is the grader's (status ``infrastructure``, ``graders_fault``: a batch grades it again),
never a correct hand-in's 0."""

from __future__ import annotations

import signal
import time
from pathlib import Path
from typing import Any

from vc10.errors import killed_from_outside
from vc10.grading.sandbox.memory import graders_fault
from vc10.grading.sandbox.phase import Phase, read_phase

PHASE_FILE = "phase"
"""The file in the child's scratch folder where it says what it is doing."""

STUDENT_TIME_SHARE = 1 / 3
"""A time-out is the student's where the phase of their code it came in had run for at least
this share of the limit: a correct hand-in's slowest draw takes about a second of a 60 s limit
(4-5 s on softpipe), and on a machine too slow for the limit most of a grade's time is still spent
drawing the student's file, one draw at a time."""


def timed_out(phase: Phase, timeout_s: float) -> dict[str, Any]:
    """A child past its time limit in ``phase``: the student's where one piece of their code ran
    for a good part of it (a shader too slow to draw, a JavaScript file that never ends), else the
    grader's (a machine too slow or too busy for the limit)."""
    ran = time.monotonic() - phase.started if phase.started else 0.0
    if phase.students and ran >= STUDENT_TIME_SHARE * timeout_s:
        return {
            "status": "timeout",
            "message": f"grading stopped after the {timeout_s:g} s limit while {phase.what} ({ran:.0f} s of it): "
            "your code is too slow to run (a very long loop?)",
        }
    return {
        "status": "infrastructure",
        "message": graders_fault(
            f"grading stopped after the {timeout_s:g} s limit while {phase.what}",
            "the machine is too slow or too busy for the limit (softpipe? too many --jobs?): raise timeout_s in the rubric",
        ),
    }


def memory_error(phase: Phase | str, limit: str = "its memory backstop") -> dict[str, Any]:
    """A child that raised MemoryError (or died of its allocator) in ``phase``: RLIMIT_DATA, far
    above the limit the parent watches, so only a burst the samples missed."""
    phase = phase if isinstance(phase, Phase) else Phase(phase)
    if phase.students:
        return {"status": "memory", "message": f"your code made the grade run out of {limit} while {phase.what}"}
    return {
        "status": "infrastructure",
        "message": graders_fault(f"grading ran out of {limit} while {phase.what}", "raise memory_mb in the rubric"),
    }


def failed_outcome(tail: str, code: int, data_mb: int, work: Path, elapsed: float) -> dict[str, Any]:
    """What a child that wrote no result.json ran into, from its exit code and the end of its
    stderr: its memory backstop (``data_mb``, whose by the phase it was in), a full disk, a
    signal (a driver's crash on this shader), Python's own failure (vc10's), or an exit code of its own."""
    if code != 0 and (
        "Fatal JavaScript" in tail
        or "OOM" in tail
        or "Cannot allocate" in tail
        or "MemoryError" in tail
        or "std::bad_alloc" in tail
        or "out of memory" in tail.lower()
    ):
        phase = read_phase(work / PHASE_FILE)
        return {**memory_error(phase, f"its {data_mb} MB memory backstop"), "elapsed": elapsed, "stderr": tail}
    from vc10.grading.sandbox.preflight import DISK_FULL_WORDS, disk_full

    if code != 0 and any(w in tail for w in DISK_FULL_WORDS):  # result.json itself could not be written
        return {"status": "infrastructure", "message": disk_full(work.parent), "elapsed": elapsed, "stderr": tail}
    killed = killed_from_outside(code)
    if killed:
        return {
            "status": "infrastructure",
            "message": f"the grading process was {killed} (the system's out-of-memory killer, with too many "
            "--jobs for this machine's memory? an administrator?); grade this submission again",
            "elapsed": elapsed,
            "stderr": tail,
        }
    if code < 0:
        name = signal.Signals(-code).name
        return {
            "status": "crash",
            "message": f"the grading process was killed by {name} while compiling or rendering this shader",
            "elapsed": elapsed,
            "stderr": tail,
        }
    if "Traceback (most recent call last)" in tail:  # Python's own failure, outside the grading's try
        last = [ln for ln in tail.strip().splitlines() if ln.strip()][-1].strip()
        return {
            "status": "error",
            "message": f"the grading process failed ({last}); this is vc10's fault, not the student's",
            "elapsed": elapsed,
            "stderr": tail,
        }
    return {
        "status": "crash",
        "message": f"the grading process exited with code {code}",
        "elapsed": elapsed,
        "stderr": tail,
    }
