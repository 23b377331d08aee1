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

from vc10.grading.outcome import Status
from vc10.grading.sandbox.memory import Exceeded, MemoryWatch, Usage, grade_processes
from vc10.grading.sandbox.phase import STUDENT, Phase, PhaseMark, private_kb, read_phase

# A child that leads its own session, starts a grandchild holding HOLD_MB, writes its phase and
# then allocates STEP_MB at a time (touched, so resident) up to TOTAL_MB, waiting between steps.
CHILD = textwrap.dedent(
    """
    import os, subprocess, sys, time
    from pathlib import Path
    from vc10.grading.sandbox.phase import PhaseMark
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
    assert over.phase.students and over.phase.own_start_mb < 50 and over.grew_mb >= 100
    assert over.students()
    msg = over.message()
    assert msg.startswith("your code made the grade use") and "while drawing your shader at t = 0" in msg
    assert "past the 100 MB a student's code is given" in msg and "of their 150 MB limit" in msg


def test_vc10s_own_phase_over_the_limit_is_never_the_students(tmp_path):
    proc = _start(tmp_path, hold=10, total=400, phase="rendering the reference")
    over = _watch(proc, tmp_path, limit=150, student=100).exceeded
    assert over is not None and not over.students()
    assert "vc10's own work, not the student's" in over.message() and "raise memory_mb" in over.message()


def test_a_student_phase_that_grew_by_less_than_its_share_is_the_graders(tmp_path):
    """The student's code is owed its share: 100 MB held elsewhere in the grade, a 150 MB limit,
    100 MB owed: the student's code had made its process grow by only some 40 MB, so the stop is vc10's."""
    proc = _start(tmp_path, hold=100, total=400, phase=STUDENT + "compiling your shader")
    over = _watch(proc, tmp_path, limit=150, student=100).exceeded
    assert over is not None and over.phase.students and over.grew_mb < 100
    assert not over.students(), over


def test_the_phase_file_says_the_phase_when_it_began_and_the_memory_it_began_with(tmp_path):
    mark = PhaseMark(tmp_path / "phase")
    assert read_phase(tmp_path / "phase").text == "starting the grader"
    before = time.monotonic()
    with mark.student("compiling your shader"):
        ph = read_phase(tmp_path / "phase")
        assert ph.text == STUDENT + "compiling your shader" and ph.students and ph.what == "compiling your shader"
        assert abs(ph.own_start_mb - private_kb() / 1024) < 50 and before <= ph.started <= time.monotonic()
        with mark.phase("reading a frame"):
            assert read_phase(tmp_path / "phase").text == "reading a frame"
        assert read_phase(tmp_path / "phase").text == STUDENT + "compiling your shader"
    assert read_phase(tmp_path / "phase").text == "starting the grader"
    assert (tmp_path / "phase").stat().st_size == 512  # one record, written whole, never truncated
    mark.close()
    assert read_phase(tmp_path / "nothing") == Phase()


def test_an_exception_keeps_the_phase_it_was_raised_in():
    """The child's ``except MemoryError`` runs after the phase has ended: it reads ``raised_in``."""
    mark = PhaseMark(None)
    with pytest.raises(MemoryError):
        with mark.phase("grading"):
            with mark.student("drawing your shader at t = 3"):
                raise MemoryError
    assert mark.now == "starting the grader" and mark.raised_in == STUDENT + "drawing your shader at t = 3"


def test_the_grade_is_every_process_of_the_session_and_their_descendants_outside_it(tmp_path):
    """A grandchild that leaves the session (as Playwright starts Chromium, detached) is still
    the grade's, by its parent; this test's own process is not."""
    code = (
        "import subprocess, sys, time\n"
        "subprocess.Popen(['sleep', '30'])\n"
        "subprocess.Popen([sys.executable, '-c', 'import os, time; os.setsid(); time.sleep(30)'])\n"
        "time.sleep(30)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], start_new_session=True)
    try:
        import os

        def sessions(found: set) -> set[int]:
            return {os.getsid(p) for p, _ in found}

        deadline = time.monotonic() + 60  # a generous deadline: the condition ends the wait
        found: set = set()
        while (len(found) < 3 or len(sessions(found)) < 2) and time.monotonic() < deadline:
            time.sleep(0.1)
            found = grade_processes(proc.pid, set())
        pids = {p for p, _ in found}
        assert proc.pid in pids and len(pids) == 3, found
        assert os.getpid() not in pids
        assert len(sessions(found)) == 2  # one of them left the leader's session, and is still found
    finally:
        import os
        import signal

        for p in {p for p, _ in grade_processes(proc.pid, set())}:
            os.kill(p, signal.SIGKILL)
        proc.wait()


def test_a_process_without_a_command_line_is_named_by_the_kernel_and_asked_again(tmp_path):
    """A process caught inside exec has no command line yet (nor has a zombie): it is named by
    its comm for that sample, never kept under a number; a readable one is named and kept.
    (CI once reported the reference upload's Node child as "process 25790" for the whole grade.)"""
    zombie = subprocess.Popen(["sleep", "0"])  # not waited for: a zombie, its cmdline empty
    deadline = time.monotonic() + 60  # a generous deadline: the condition ends the wait
    while time.monotonic() < deadline and Path(f"/proc/{zombie.pid}/stat").read_text().split(") ")[1][0] != "Z":
        time.sleep(0.01)
    start = int(Path(f"/proc/{zombie.pid}/stat").read_text().rsplit(")", 1)[1].split()[19])
    watch = MemoryWatch(zombie.pid + 10**7, 0, 0, tmp_path / "phase", lambda: None)
    assert Path(f"/proc/{zombie.pid}/cmdline").read_bytes() == b""
    assert watch._role((zombie.pid, start)) == "sleep" and (zombie.pid, start) not in watch._roles
    zombie.wait()
    me = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)", "webgl_vc10_page_x"])
    try:
        deadline = time.monotonic() + 60  # a generous deadline: the condition ends the wait
        while time.monotonic() < deadline and b"webgl_vc10_page_x" not in Path(f"/proc/{me.pid}/cmdline").read_bytes():
            time.sleep(0.01)
        start = int(Path(f"/proc/{me.pid}/stat").read_text().rsplit(")", 1)[1].split()[19])
        assert watch._role((me.pid, start)) == "the tangent test's V8 process" and (me.pid, start) in watch._roles
    finally:
        me.kill()
        me.wait()


def test_usage_is_said_largest_first_without_processes_under_half_a_megabyte():
    u = Usage({"the grading process": 300.2, "the tangent test's V8 process": 80.0, "glslangValidator": 0.2})
    assert u.said() == "380 MB (the grading process 300 MB, the tangent test's V8 process 80 MB)"
    assert not Exceeded(u, 350, Phase(STUDENT + "x", own_start_mb=250.0), 100).students()  # grew 50
    assert Exceeded(u, 350, Phase(STUDENT + "x", own_start_mb=150.0), 100).students()  # grew 150
    assert not Exceeded(u, 350, Phase("vc10's", own_start_mb=0.0), 100).students()


def test_a_time_out_is_the_students_only_where_their_code_ran_for_a_good_part_of_the_limit():
    from vc10.grading.sandbox.faults import timed_out

    now = time.monotonic()
    long = timed_out(Phase(STUDENT + "drawing your shader at t = 3", started=now - 30), 60)
    assert long.status is Status.TIMEOUT and "while drawing your shader at t = 3 (30 s of it)" in long.message
    # a slow machine: the limit came during one of many short draws of a correct file
    short = timed_out(Phase(STUDENT + "drawing your shader at t = 3", started=now - 2), 60)
    assert short.status is Status.INFRASTRUCTURE and "raise timeout_s" in short.message
    assert timed_out(Phase("grading (vc10's harness and reference renders)", started=now - 50), 60).status is (
        Status.INFRASTRUCTURE
    )


@pytest.mark.parametrize("phase", ["", "grading (vc10's harness and reference renders)"])
def test_a_backstop_memory_error_outside_the_students_code_is_the_graders(phase):
    from vc10.grading.sandbox.faults import memory_error

    out = memory_error(phase)
    assert out.status is Status.INFRASTRUCTURE and "not the student's" in out.message
    assert memory_error(STUDENT + "compiling your shader").status is Status.MEMORY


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
    """The JavaScript child's own resident limit ([javascript] memory_mb + 256 MB for Node) must be reached before
    the whole grade's, beside what the grading process holds at its peak (360 MB at the rubric's
    2 threads on the course's assets, measured over the corpus by scripts/grade_matrix.py): else a student's JavaScript that allocates without bound
    would stop the grade as vc10's fault instead of costing the tangent test alone."""
    from vc10.grading.rubric import load_rubric
    from vc10.grading.sandbox.modulepage import NodeChild
    from vc10.grading.sandbox.pageloop import BASE_RSS_MB

    r = load_rubric()
    assert r.js_memory_mb + max(BASE_RSS_MB, NodeChild.base_rss_mb) + 360 < r.memory_mb
    # a shader that allocates without bound can grow by its whole share before the limit, even at the grade's peak
    assert r.student_memory_mb <= r.memory_mb - 360


def test_a_rescan_with_its_table_finds_what_a_fresh_scan_finds():
    """The watch keeps what its last scan read (``grade_processes``'s table) and reads only the
    processes new to /proc: a child started after the first scan is found by a later one, as a
    scan without a table finds it."""
    import os
    import signal

    code = "import subprocess, sys, time; input(); subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)']); time.sleep(30)"
    proc = subprocess.Popen([sys.executable, "-c", code], start_new_session=True, stdin=subprocess.PIPE, text=True)
    try:
        table: dict = {}
        first = grade_processes(proc.pid, set(), table)
        assert {p for p, _ in first} == {proc.pid} and proc.pid in table
        assert proc.stdin is not None
        proc.stdin.write("\n")
        proc.stdin.flush()
        found = first
        deadline = time.monotonic() + 60  # a generous deadline: the condition ends the wait
        while len(found) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
            found = grade_processes(proc.pid, found, table)
        assert len(found) == 2, found
        assert found == grade_processes(proc.pid, set())  # what a scan without the table finds
    finally:
        for p in {p for p, _ in grade_processes(proc.pid, set())}:
            os.kill(p, signal.SIGKILL)
        proc.wait()
