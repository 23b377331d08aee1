"""The grade's memory counted as it is used (vc10.grading.sandbox.memory), on real processes:
what a session's processes hold resident is summed, a stop over the limit kills the session,
and whose stop it is comes from the phase the child said it was in."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from vc10.grading.sandbox.memory import STUDENT, Exceeded, MemoryWatch, PhaseMark, Usage, read_phase, session_pids

# A child that leads its own session, starts a grandchild holding HOLD_MB, writes its phase and
# then allocates STEP_MB at a time (touched, so resident) up to TOTAL_MB, waiting between steps.
CHILD = textwrap.dedent(
    """
    import os, subprocess, sys, time
    from pathlib import Path
    from vc10.grading.sandbox.memory import PhaseMark
    hold, total, step, phase = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    grandchild = subprocess.Popen([sys.executable, "-c",
        f"b = bytearray({hold} * 2**20)\\nfor i in range(0, len(b), 4096): b[i] = 1\\n"
        "print('ready', flush=True)\\nimport time; time.sleep(60)"], stdout=subprocess.PIPE)
    grandchild.stdout.readline()  # it holds its memory now
    mark = PhaseMark(Path(sys.argv[5]))
    time.sleep(0.1)
    with mark.phase(phase):
        blocks = []
        while len(blocks) * step < total:
            b = bytearray(step * 2**20)
            for i in range(0, len(b), 4096):
                b[i] = 1
            blocks.append(b)
            time.sleep(0.05)
        time.sleep(1)
    grandchild.kill()
    """
)


def _start(tmp_path: Path, hold: int, total: int, phase: str, step: int = 16) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", CHILD, str(hold), str(total), str(step), phase, str(tmp_path / "phase")],
        start_new_session=True,
    )


def _watch(proc: subprocess.Popen, tmp_path: Path, limit: int, student: int) -> MemoryWatch:
    def stop() -> None:
        import os
        import signal

        os.killpg(proc.pid, signal.SIGKILL)

    with MemoryWatch(proc.pid, limit, student, tmp_path / "phase", stop) as watch:
        proc.wait(timeout=60)
    return watch


def test_the_sessions_processes_are_summed_and_the_peak_kept(tmp_path):
    """A grandchild's memory counts with the child's: 60 MB held beside 48 MB allocated."""
    proc = _start(tmp_path, hold=60, total=48, phase="vc10's work")
    watch = _watch(proc, tmp_path, limit=0, student=0)
    assert watch.exceeded is None
    peak = watch.peak
    assert len(peak.by_process) >= 2, peak  # the child and its grandchild, apart
    assert peak.by_process["the grading process"] >= 48
    assert peak.total_mb >= 60 + 48, peak.said()
    assert peak.total_mb < 60 + 48 + 80, peak.said()  # two interpreters' own few MB, not address space


def test_a_student_phase_over_the_limit_is_the_students(tmp_path):
    proc = _start(tmp_path, hold=10, total=400, phase=STUDENT + "drawing your shader at t = 0")
    watch = _watch(proc, tmp_path, limit=150, student=100)
    over = watch.exceeded
    assert over is not None and proc.returncode == -9  # killed at the limit, long before 400 MB
    assert 150 < over.usage.total_mb < 250
    assert over.phase.startswith(STUDENT) and over.phase_start_mb < 50
    assert over.students()
    msg = over.message()
    assert msg.startswith("your shader made the graphics driver use") and "while drawing your shader at t = 0" in msg
    assert "past the 100 MB a student's shader is given" in msg and "of their 150 MB limit" in msg


def test_vc10s_own_phase_over_the_limit_is_never_the_students(tmp_path):
    proc = _start(tmp_path, hold=10, total=400, phase="rendering the reference")
    over = _watch(proc, tmp_path, limit=150, student=100).exceeded
    assert over is not None and not over.students()
    assert "vc10's own work, not the student's" in over.message() and "raise memory_mb" in over.message()


def test_a_student_phase_that_began_with_too_little_left_is_the_graders(tmp_path):
    """The student's code is owed its share: 100 MB held by vc10 before the phase began, 150 MB
    limit, 100 MB owed: the student's code had only 50 MB, so the stop is vc10's."""
    proc = _start(tmp_path, hold=100, total=400, phase=STUDENT + "compiling your shader")
    over = _watch(proc, tmp_path, limit=150, student=100).exceeded
    assert over is not None and over.phase_start_mb >= 100
    assert not over.students(), over


def test_the_phase_file_says_the_phase_and_the_memory_it_began_with(tmp_path):
    mark = PhaseMark(tmp_path / "phase")
    assert read_phase(tmp_path / "phase")[0] == "starting the grader"
    with mark.student("compiling your shader"):
        text, mb = read_phase(tmp_path / "phase")
        assert text == STUDENT + "compiling your shader" and 1 < mb < 500
        with mark.phase("reading a frame"):
            assert read_phase(tmp_path / "phase")[0] == "reading a frame"
        assert read_phase(tmp_path / "phase")[0] == STUDENT + "compiling your shader"
    assert read_phase(tmp_path / "phase")[0] == "starting the grader"
    mark.close()
    assert read_phase(tmp_path / "nothing") == ("", 0.0)


def test_session_pids_finds_what_the_leader_started_and_nothing_else(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-c", "import subprocess, sys, time; subprocess.Popen(['sleep', '30']); time.sleep(30)"],
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 10
        while len(session_pids(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        pids = session_pids(proc.pid)
        assert proc.pid in pids and len(pids) == 2
        import os

        assert os.getpid() not in pids
    finally:
        import os
        import signal

        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def test_usage_is_said_largest_first_without_processes_under_half_a_megabyte():
    u = Usage({"the grading process": 300.2, "the tangent test's V8 process": 80.0, "glslangValidator": 0.2})
    assert u.said() == "380 MB (the grading process 300 MB, the tangent test's V8 process 80 MB)"
    assert not Exceeded(u, 350, STUDENT + "x", 340.0, 100).students()
    assert Exceeded(u, 350, STUDENT + "x", 250.0, 100).students()


@pytest.mark.parametrize("phase", ["", "grading (vc10's harness and reference renders)"])
def test_a_backstop_memory_error_outside_the_students_code_is_the_graders(phase):
    from vc10.grading.sandbox.process import memory_error

    out = memory_error(phase)
    assert out["status"] == "infrastructure" and "not the student's" in out["message"]
    assert memory_error(STUDENT + "compiling your shader")["status"] == "memory"


@pytest.mark.parametrize(
    "text, key",
    [
        ("memory_mb = 300\nstudent_memory_mb = 400\n", "student_memory_mb"),  # more than the whole grade's
        ("llvmpipe_threads = 64\n", "llvmpipe_threads"),  # Mesa's maximum is 32
        ("llvmpipe_threads = -1\n", "llvmpipe_threads"),
    ],
)
def test_the_rubrics_memory_and_thread_keys_are_checked(tmp_path, text, key):
    from vc10.errors import ShaderError
    from vc10.grading.rubric import load_rubric

    path = tmp_path / "r.toml"
    path.write_text(text)
    with pytest.raises(ShaderError, match=f"rubric key '{key}'"):
        load_rubric(path)


def test_the_default_rubric_leaves_the_javascript_child_its_own_limit_beside_the_grade():
    """The V8 child's own resident limit ([javascript] memory_mb + 192 MB) must be reached before
    the whole grade's, beside what the grading process holds at its peak (370 MB at 16 threads on
    the course's assets, measured): else a student's JavaScript that allocates without bound
    would stop the grade as vc10's fault instead of costing the tangent test alone."""
    from vc10.grading.rubric import load_rubric
    from vc10.grading.sandbox.pageloop import BASE_RSS_MB

    r = load_rubric()
    assert r.js_memory_mb + BASE_RSS_MB + 370 < r.memory_mb
    assert r.student_memory_mb <= r.memory_mb - 370  # a shader bomb's stop, at the grade's peak, is still the student's
