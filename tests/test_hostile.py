"""Hostile and broken input against `vc10 grade`, `grade-batch`, `render` and `compare`.

The submissions are written by scripts/make_hostile.py (tests/hostile/, with the outcome each must
get); what needs the file system or a process at run time (links, signals) is made here. Every
case must end with exit 0 or 2, a valid results.json where grading was asked for, a message that
names the student's file and the problem, no traceback, and nothing left behind.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from vc10.grading.platforms import gradescope
from vc10.grading.sandbox.faults import PHASE_FILE
from vc10.grading.sandbox.phase import read_phase

from .conftest import eventually, looping_javascript

HERE = Path(__file__).resolve().parent
HOSTILE = HERE / "hostile"
CASES = json.loads((HOSTILE / "expected.json").read_text())
CORPUS = HERE / "submissions"
SHADER_TAGS = ("task1", "task2", "task3", "task4")


def vc10(*args, timeout=300, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "vc10.cli", *map(str, args)], capture_output=True, text=True, timeout=timeout, **kw
    )


def private_tmp(folder: Path) -> dict[str, str]:
    """An environment whose temporary folder is ``folder``: what vc10 leaves there is its own."""
    folder.mkdir(parents=True, exist_ok=True)
    return {**os.environ, "TMPDIR": str(folder)}


def _scratch(folder: Path) -> set[str]:
    return {p.name for p in folder.glob("vc10-grade-*")}


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    """Every hostile submission graded by one `grade-batch` (which is itself under test)."""
    root = tmp_path_factory.mktemp("hostile")
    out = root / "graded"
    r = vc10("grade-batch", HOSTILE, "--out", out, "--jobs", "2", timeout=900, env=private_tmp(root / "tmp"))
    rows = {row["submission"]: row for row in json.loads((out / "summary.json").read_text())["submissions"]}
    return r, out, rows, _scratch(root / "tmp")


@pytest.mark.gl
def test_batch_grades_every_hostile_submission_without_a_traceback(batch):
    r, _, rows, leftover = batch
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    assert sorted(rows) == sorted(CASES)
    assert not leftover  # no scratch folder left behind


@pytest.mark.gl
@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_outcome(batch, name):
    _, out, rows, _ = batch
    case = CASES[name]
    assert rows[name]["exit"] == case["exit"], rows[name]
    data = json.loads((out / name / "results.json").read_text())
    assert gradescope.validate(data) == []
    status = {t["tags"][0]: t["status"] == "passed" for t in data["tests"]}
    text = data["output"] + "\n" + "\n".join(t["output"] for t in data["tests"])
    if "score" in case:
        assert data["score"] == case["score"], text
    if case.get("shader_tasks_pass") is False:
        assert not any(status[t] for t in SHADER_TAGS), text
    for tag in case.get("fails", []):
        assert not status[tag], (tag, text)
    for tag in case.get("passes", []):
        assert status[tag], (tag, text)
    for words in case.get("words", []):
        assert words in text, (words, text)
    assert "Traceback" not in text and "vc10-grade-" not in text and "unzipped" not in text


def test_symlinked_shader_is_not_followed(tmp_path):
    sub = tmp_path / "student"
    shutil.copytree(CORPUS / "ok_solution", sub)
    secret = tmp_path / "outside.js"
    shutil.copy(sub / "shaders" / "fragmentShader.js", secret)
    (sub / "shaders" / "fragmentShader.js").unlink()
    (sub / "shaders" / "fragmentShader.js").symlink_to(secret)
    r = vc10("grade", sub, "--out", tmp_path / "r.json", "--webgl", "rules")  # refused before any judge
    assert r.returncode == 2 and "symbolic link" in r.stderr and "Traceback" not in r.stderr
    assert gradescope.validate(json.loads((tmp_path / "r.json").read_text())) == []
    shutil.rmtree(sub / "shaders")
    (sub / "shaders").symlink_to(tmp_path / "elsewhere", target_is_directory=True)
    (tmp_path / "elsewhere").mkdir()
    shutil.copy(secret, tmp_path / "elsewhere" / "fragmentShader.js")
    r = vc10("grade", sub, "--out", tmp_path / "r.json", "--webgl", "rules")
    assert r.returncode == 2 and "symbolic link" in r.stderr


@pytest.mark.parametrize("out, words", [("folder", "is a folder"), ("/proc/vc10/results.json", "cannot be written")])
def test_out_that_cannot_be_written(tmp_path, out, words):
    target = tmp_path if out == "folder" else Path(out)
    r = vc10("grade", CORPUS / "ok_solution", "--out", target)
    assert r.returncode == 2 and words in r.stderr and "Traceback" not in r.stderr
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("how", ["rubric", "out", "submission", "--help", "a bad argument"])
def test_a_grade_that_ends_before_its_child_runs_leaves_no_child_and_no_scratch(tmp_path, how):
    """`vc10 grade` starts its child first, before it parses its arguments; where the grade ends
    early (a broken rubric, an --out it cannot write, no submission, --help, an argument it does
    not know) that child is ended and its scratch folder removed."""
    rubric = tmp_path / "rubric.toml"
    rubric.write_text('times = "soon"\n' if how == "rubric" else "")
    out = tmp_path if how == "out" else tmp_path / "r.json"
    sub = tmp_path / "missing.js" if how == "submission" else CORPUS / "ok_solution"
    extra = {"--help": ["--help"], "a bad argument": ["--colour", "red"]}.get(how, [])
    r = vc10("grade", sub, "--rubric", rubric, "--out", out, *extra, env=private_tmp(tmp_path / "tmp"))
    assert r.returncode == (0 if how == "--help" else 2) and "Traceback" not in r.stderr, r.stderr
    assert ("usage: vc10 grade" in r.stdout) == (how == "--help")
    assert _none_left(tmp_path / "tmp"), (_sandboxes(tmp_path / "tmp"), _scratch(tmp_path / "tmp"))


@pytest.mark.gl
@pytest.mark.parametrize("broken", ["a zip without a shader", "a shader that does not compile"])
def test_the_early_v8_child_ends_with_its_grade(tmp_path, broken):
    """`vc10 grade`'s child starts the tangent test's V8 child as soon as its order comes, before
    it has read the hand-in; where the hand-in is unreadable (no test takes the V8 child) or the
    grade goes on without it, no V8 process outlives the grade."""
    import zipfile

    if broken == "a zip without a shader":
        sub = tmp_path / "student.zip"
        with zipfile.ZipFile(sub, "w") as z:
            z.writestr("ex11.js", (CORPUS / "ok_solution" / "ex11.js").read_text())
    else:
        sub = tmp_path / "student"
        shutil.copytree(CORPUS / "ok_solution", sub)
        frag = sub / "shaders" / "fragmentShader.js"
        frag.write_text(frag.read_text().replace("void main()", "void main() { undeclared_name; }", 1))
    tmp = tmp_path / "tmp"
    # the rules judge: the page's verdict is not what is tested, and its browser is no V8 child
    r = vc10("grade", sub, "--out", tmp_path / "r.json", "--webgl", "rules", env=private_tmp(tmp))
    assert r.returncode in (0, 2) and "Traceback" not in r.stderr, r.stderr

    def v8() -> list[Path]:
        return [
            p
            for p in Path("/proc").glob("[0-9]*/cmdline")
            if b"py_mini_racer" in _read(p) and str(tmp).encode() in _read(p)
        ]

    assert eventually(lambda: v8() == [] and _scratch(tmp) == set()), (v8(), _scratch(tmp))


def test_rubric_value_of_the_wrong_type_names_file_and_key(tmp_path):
    rubric = tmp_path / "rubric.toml"
    rubric.write_text('times = "soon"\n')
    r = vc10("grade", CORPUS / "ok_solution", "--rubric", rubric, "--out", tmp_path / "r.json")
    assert r.returncode == 2  # the staff's bad input
    data = json.loads((tmp_path / "r.json").read_text())
    assert str(rubric) in data["output"] and "'times'" in data["output"]
    # and for the student, not their zero: it was status "input" with no flag
    assert data["extra_data"]["status"] == "setup" and data["extra_data"]["graders_fault"] is True


def test_missing_submission_says_so(tmp_path):
    r = vc10("grade", tmp_path / "missing.js", "--out", tmp_path / "r.json")
    assert r.returncode == 2 and "no such file" in r.stderr


@pytest.mark.gl
def test_batch_keeps_same_named_submissions_apart_and_regrades_truncated_results(tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    shader = CORPUS / "ok_solution" / "shaders" / "fragmentShader.js"
    shutil.copy(shader, subs / "alice.js")
    shutil.copy(shader, subs / "alice.frag")
    shutil.make_archive(str(subs / "alice"), "zip", CORPUS / "ok_solution")
    out = tmp_path / "out"
    r = vc10("grade-batch", subs, "--out", out)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in out.iterdir() if p.is_dir() and p.name != "_similar")  # the pair pages
    assert names == ["alice.frag", "alice.js", "alice.zip"]
    (out / "alice.zip" / "results.json").write_text('{"score": 10')  # a run stopped mid-write
    r = vc10("grade-batch", subs, "--out", out)
    rows = {row["submission"]: row for row in json.loads((out / "summary.json").read_text())["submissions"]}
    assert rows["alice.zip"]["exit"] == 0 and str(rows["alice.js"]["exit"]).startswith("skipped")
    assert json.loads((out / "alice.zip" / "results.json").read_text())["score"] == 100
    assert vc10("grade-batch", tmp_path / "nothing", "--out", out).returncode == 2


def _sandboxes(under: Path) -> list[int]:
    """Live sandboxed children of this test: a spawned one names its request (under ``under``)
    on its command line, a prestarted one (`vc10 grade`'s) runs in its scratch folder there, a
    forked one (grade-batch's warm children) holds its stderr.txt there open; and any fork
    server left running."""
    found = []
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            cmd = (proc / "cmdline").read_bytes().decode(errors="replace")
            cwd = os.readlink(proc / "cwd")
        except OSError:
            continue
        fds = _open_paths(proc)
        mine = str(under) in cmd or cwd.startswith(str(under))
        if ("vc10.grading.child" in cmd and mine) or any(f.startswith(str(under)) for f in fds):
            found.append(int(proc.name))
    return found


def _open_paths(proc: Path) -> list[str]:
    """What the process ``proc`` holds open, fd by fd: a file it closes between the listing and
    the look is skipped, not taken as the process gone (a loading child opens and closes many)."""
    paths = []
    try:
        fds = list((proc / "fd").iterdir())
    except OSError:
        return paths
    for fd in fds:
        try:
            paths.append(os.readlink(fd))
        except OSError:
            continue
    return paths


def _none_left(under: Path) -> bool:
    """No sandboxed child and no scratch folder of this test is left under ``under``: polled until
    the ending processes are gone (a fixed pause before looking is outlasted on a loaded machine)."""
    return eventually(lambda: _sandboxes(under) == [] and _scratch(under) == set())


def _in_students_code(work: Path) -> bool:
    """The grading child whose scratch folder is ``work`` runs the student's code now (its phase
    file says so: compiling or drawing their shader, or waiting for their JavaScript)."""
    return read_phase(work / PHASE_FILE).students


def _fork_servers() -> set[int]:
    return {
        int(p.parent.name) for p in Path("/proc").glob("[0-9]*/cmdline") if b"multiprocessing.forkserver" in _read(p)
    }


def _ppid(pid: int) -> int:
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return -1


def _request_of(request: Path) -> str:
    """The submission a child's request.json names ("" while it is being written)."""
    try:
        return str(json.loads(_read(request)).get("submission", ""))
    except ValueError:
        return ""


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError:
        return b""


def _slow_submission(tmp_path: Path) -> tuple[Path, Path]:
    """A grading that outlasts any test on any CPU: its JavaScript never ends, V8 may run 10 min."""
    sub, rubric = looping_javascript(tmp_path, "timeout_s = 600\n[javascript]\ntimeout_s = 600\n")
    return sub.rename(tmp_path / "slow"), rubric


@pytest.mark.gl
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_a_stopped_grade_writes_results_and_leaves_no_process(tmp_path, sig):
    sub, rubric = _slow_submission(tmp_path)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vc10.cli",
            "grade",
            str(sub),
            "--rubric",
            str(rubric),
            "--out",
            str(tmp_path / "r.json"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=private_tmp(tmp_path / "tmp"),
    )
    scratch = tmp_path / "tmp"
    # the child is compiling or drawing the student's shader, or waiting for their JavaScript
    assert eventually(lambda: any(_in_students_code(w) for w in scratch.glob("vc10-grade-*")), 300)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)  # waited on: a loaded machine took over 60 s to stop
    assert proc.returncode == 128 + sig, err
    data = json.loads((tmp_path / "r.json").read_text())
    assert gradescope.validate(data) == [] and data["extra_data"]["status"] == "stopped"
    assert "stopped" in data["output"] and "Traceback" not in err
    assert eventually(lambda: _sandboxes(tmp_path) == [] and _scratch(scratch) == set()), (
        _sandboxes(tmp_path),
        _scratch(scratch),
    )


def _data_limit(pid: int) -> int | None:
    """The soft RLIMIT_DATA of a process, in bytes (None: unlimited or gone)."""
    try:
        for line in Path(f"/proc/{pid}/limits").read_text().splitlines():
            if line.startswith("Max data size"):
                soft = line.split()[3]
                return None if soft == "unlimited" else int(soft)
    except OSError:
        pass
    return None


@pytest.mark.gl
def test_the_prestarted_child_grades_under_its_limit_in_its_own_session(tmp_path):
    """`vc10 grade`'s child starts before the rubric is read and applies the rubric's memory
    backstop itself (RLIMIT_DATA at 4x the watched limit), before the student's files; it leads
    its own session (a stop kills its group)."""
    sub, rubric = looping_javascript(tmp_path, "memory_mb = 700\ntimeout_s = 600\n[javascript]\ntimeout_s = 600\n")
    cmd = [
        sys.executable,
        "-m",
        "vc10.cli",
        "grade",
        str(sub),
        "--rubric",
        str(rubric),
        "--out",
        str(tmp_path / "r.json"),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=private_tmp(tmp_path / "tmp"))
    try:
        found = None
        deadline = time.monotonic() + 60
        while found is None and time.monotonic() < deadline:
            found = next((p for p in _sandboxes(tmp_path / "tmp") if _data_limit(p) == 4 * 700 * 2**20), None)
            time.sleep(0.1)
        assert found is not None, "no sandboxed child under the backstop of the rubric's 700 MB limit"
        assert os.getsid(found) == found
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=300)


@pytest.mark.gl
def test_a_stopped_batch_leaves_results_for_every_started_submission_and_a_rerun_finishes(tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    _, rubric = _slow_submission(subs)
    rubric = rubric.rename(tmp_path / "slow.toml")  # not a submission of the batch
    for name in ("a_ok", "b_ok"):
        shutil.copytree(CORPUS / "ok_solution", subs / name)
    out = tmp_path / "out"
    # a short temporary folder: under a deep one (pytest's, numbered past 99, in an xdist worker)
    # the fork server's socket path passes AF_UNIX's 108 bytes and the batch runs cold
    # (test_batch_without_a_fork_server_runs_cold), with no fork server to look for here
    scratch = Path(tempfile.mkdtemp(prefix="vc10-t-", dir="/tmp"))
    servers = _fork_servers()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vc10.cli",
            "grade-batch",
            str(subs),
            "--out",
            str(out),
            "--jobs",
            "2",
            "--rubric",
            str(rubric),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=private_tmp(scratch),
    )

    def slow_runs() -> bool:  # its child runs the student's code (a fixed sleep after the quick ones raced a busy CI)
        try:
            return any(
                _request_of(r).endswith("/slow") and _in_students_code(r.parent) for r in scratch.rglob("request.json")
            )
        except OSError:  # a quick one's scratch folder removed while it was walked: asked again
            return False

    # the two quick ones are done, the slow one runs on
    assert eventually(
        lambda: (out / "a_ok" / "results.json").exists() and (out / "b_ok" / "results.json").exists() and slow_runs(),
        300,
    )
    ours = {pid for pid in _fork_servers() - servers if _ppid(pid) == proc.pid}  # not another test's batch
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 128 + signal.SIGINT, err
    assert "Traceback" not in err
    assert _none_left(scratch), (_sandboxes(scratch), _scratch(scratch))
    # the warm children's fork server went with the batch
    assert ours and eventually(lambda: not (ours & _fork_servers())), ours & _fork_servers()
    for name in ("a_ok", "b_ok", "slow"):
        path = out / name / "results.json"
        if path.exists():  # started: graded or "stopped"
            assert gradescope.validate(json.loads(path.read_text())) == []
    assert json.loads((out / "slow" / "results.json").read_text())["extra_data"]["status"] == "stopped"
    js = subs / "slow" / "ex11.js"  # fixed by the student: a re-run grades what is left
    js.write_text((CORPUS / "ok_solution" / "ex11.js").read_text())
    r = vc10("grade-batch", subs, "--out", out)
    assert r.returncode == 0
    rows = {row["submission"]: row for row in json.loads((out / "summary.json").read_text())["submissions"]}
    assert str(rows["a_ok"]["exit"]).startswith("skipped") and rows["slow"]["exit"] == 0
    assert json.loads((out / "slow" / "results.json").read_text())["score"] == 100
    shutil.rmtree(scratch, ignore_errors=True)


@pytest.fixture(scope="module")
def warm_solution(tmp_path_factory, grade_seconds) -> tuple[Path, int]:
    """A rubric whose time limit is a few grades of the course solution (this worker's caches
    warm: a grade then takes two to four seconds on an idle machine, its renders at the page's
    canvas size included): 9 s, or twice the worker's first grade where the machine is busier (a
    fixed 9 s timed out under a loaded ``-n auto``). The pauses below last longer than the limit."""
    limit = max(9, round(2 * grade_seconds))
    rubric = tmp_path_factory.mktemp("warm") / "short.toml"
    rubric.write_text(f"timeout_s = {limit}\n")
    return rubric, limit


def _waiting_for_its_child(scratch: Path, *args: object) -> subprocess.Popen:
    """``vc10 *args`` started with ``scratch`` as its temporary folder, returned once its child
    has its request (the grader waits for the child from then on)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "vc10.cli", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=private_tmp(scratch),
    )

    def requested() -> bool:
        try:
            return any(scratch.rglob("request.json"))
        except OSError:  # a folder removed while it was walked
            return False

    assert eventually(requested, 120, 0.02), "no request written"
    return proc


def _running(pids: list[int]) -> list[int]:
    """Those of ``pids`` still running (a zombie has ended: only its parent's wait is missing)."""
    alive = []
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (OSError, IndexError):
            continue
        if state != "Z":
            alive.append(pid)
    return alive


def _signal_groups(pids: list[int], sig: int) -> None:
    for pid in pids:
        try:
            os.killpg(pid, sig)  # a sandboxed child leads its session: V8 and glslang with it
        except (ProcessLookupError, PermissionError):
            pass


@pytest.mark.gl
@pytest.mark.parametrize(
    "command, paused", [("grade", "grader"), ("grade", "everything"), ("grade-batch", "everything")]
)
def test_a_grade_paused_past_the_time_limit_gives_no_timeout(tmp_path, warm_solution, command, paused):
    """Paused for longer than the child's time limit: the grader alone (Ctrl-Z and `fg`; its
    child, in a session of its own, runs on and finishes meanwhile) or everything (a frozen
    container). Either way the child's time is what it ran, not how long it was away: it was
    "the shader is too slow to render", a student's 0."""
    rubric, limit = warm_solution
    scratch = Path(tempfile.mkdtemp(prefix="vc10-t-", dir="/tmp"))  # short: the fork server's socket
    out = tmp_path / ("r.json" if command == "grade" else "out")
    args = [CORPUS / "ok_solution", "--out", out, "--rubric", rubric]
    proc = _waiting_for_its_child(scratch, command, *args)

    def its_children() -> list[int]:
        return [pid for pid in _sandboxes(scratch) if pid != proc.pid]

    assert eventually(lambda: its_children() != []), "no grading child started"  # a batch forks it after the request
    children = its_children()
    proc.send_signal(signal.SIGSTOP)
    stopped = time.monotonic()
    if paused == "everything":
        _signal_groups(children, signal.SIGSTOP)
    else:  # its child grades on and ends meanwhile (waited for, not assumed)
        assert eventually(lambda: not _running(children), 600), "the child did not end while its grader was stopped"
    time.sleep(max(0.0, stopped + limit + 3 - time.monotonic()))  # the pause: past the child's limit
    if paused == "everything":
        _signal_groups(children, signal.SIGCONT)
    proc.send_signal(signal.SIGCONT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    data = json.loads((out if command == "grade" else out / "ok_solution" / "results.json").read_text())
    assert data["extra_data"]["status"] == "graded" and data["score"] == 100, data.get("output")
    shutil.rmtree(scratch, ignore_errors=True)


@pytest.mark.gl
def test_a_child_killed_from_outside_is_the_graders_not_the_students(tmp_path):
    """SIGKILL to the grading child alone, as the out-of-memory killer sends it when too many
    jobs share a machine's memory: it was "killed by SIGKILL while compiling or rendering this
    shader", the student's 0."""
    scratch = Path(tempfile.mkdtemp(prefix="vc10-t-", dir="/tmp"))
    out = tmp_path / "r.json"
    proc = _waiting_for_its_child(scratch, "grade", CORPUS / "ok_solution", "--out", out)

    children: list[int] = []

    def grading_child() -> bool:  # the child alone: not its V8 or glslang, nor the grader
        children[:] = [
            p
            for p in _sandboxes(scratch)
            if p != proc.pid and b"vc10.grading.child" in _read(Path(f"/proc/{p}/cmdline"))
        ]
        return children != []

    assert eventually(grading_child), "no grading child found"
    for pid in children:
        os.kill(pid, signal.SIGKILL)
    _, err = proc.communicate(timeout=300)
    data = json.loads(out.read_text())
    assert proc.returncode == 3, err
    assert data["extra_data"]["status"] == "infrastructure" and data["extra_data"]["graders_fault"] is True
    assert "killed by SIGKILL from outside vc10" in data["output"]
    shutil.rmtree(scratch, ignore_errors=True)


def test_a_step_the_watcher_was_stopped_for_counts_one_step(monkeypatch):
    from vc10.grading.sandbox import stopping

    clock = [100.0]
    monkeypatch.setattr(stopping.time, "monotonic", lambda: clock[0])
    budget = stopping.RunningTime(3.0, step=1.0)
    clock[0] += 1.0
    assert not budget.spent() and budget.left == 2.0  # a step as asked counts in full
    clock[0] += 500.0  # stopped for minutes
    assert not budget.spent() and budget.left == 2.0 - 1.0 - stopping.RunningTime.SLACK_S
    clock[0] += 1.0
    assert budget.spent()  # and the limit still ends it
    assert budget.next_wait() == 0.0


@pytest.mark.gl
def test_a_batch_whose_console_goes_away_still_writes_every_result_and_the_summary(tmp_path):
    subs = tmp_path / "subs"
    for name in ("a_ok", "b_ok"):
        shutil.copytree(CORPUS / "ok_solution", subs / name)
    out = tmp_path / "out"
    scratch = Path(tempfile.mkdtemp(prefix="vc10-t-", dir="/tmp"))  # short: the fork server's socket
    cmd = [sys.executable, "-m", "vc10.cli", "grade-batch", str(subs), "--out", str(out), "--jobs", "1"]
    # `vc10 grade-batch ... 2>&1 | head -1`: the reader leaves after the first progress line
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=private_tmp(scratch))
    first = proc.stdout.readline()
    proc.stdout.close()
    assert proc.wait(timeout=300) == 141  # as a shell reports a writer whose reader left (128 + SIGPIPE)
    assert first.startswith(("1/2 ", "vc10: WARNING: no --assets"))  # the first line the batch writes

    def graded() -> dict:
        rows = json.loads((out / "summary.json").read_text())["submissions"]
        return {row["submission"]: row["score"] for row in rows}

    assert graded() == {"a_ok": 100, "b_ok": 100} and (out / "overview.html").is_file()  # it was: no summary
    # a log on a full disk (its progress lines fail with ENOSPC): the same batch, graded again
    with open("/dev/full", "w") as full:
        r = subprocess.run([*cmd, "--force"], stdout=subprocess.PIPE, stderr=full, text=True, env=private_tmp(scratch))
    assert r.returncode == 0 and "2 submissions" in r.stdout and graded() == {"a_ok": 100, "b_ok": 100}
    shutil.rmtree(scratch, ignore_errors=True)


@pytest.mark.gl
def test_a_submission_named_in_latin_1_is_graded_and_named_readably(tmp_path):
    """A folder name that is not UTF-8 (``müller`` in Latin-1, as an old zip tool extracts it):
    the batch said "Not graded: UnicodeEncodeError" (its report could not be written)."""
    subs = tmp_path / "subs"
    shutil.copytree(CORPUS / "ok_solution", subs / os.fsdecode(b"m\xfcller"))
    out = tmp_path / "out"
    scratch = Path(tempfile.mkdtemp(prefix="vc10-t-", dir="/tmp"))  # short: the fork server's socket
    r = vc10("grade-batch", subs, "--out", out, env=private_tmp(scratch))
    assert r.returncode == 0, r.stderr
    (row,) = json.loads((out / "summary.json").read_text())["submissions"]
    data = json.loads((out / row["folder"] / "results.json").read_text())
    assert data["score"] == 100 and "m\ufffdller/shaders/fragmentShader.js" in data["output"]
    assert row["submission"] == "m\ufffdller"  # as written, readably
    report = (out / row["folder"] / "report.html").read_text(encoding="utf-8")
    assert "Your grade: 100 / 100" in report and "<strong>m\ufffdller</strong>" in report
    shutil.rmtree(scratch, ignore_errors=True)


# --- render and compare ---------------------------------------------------------------------------


def test_sixteen_bit_grey_texture_is_not_white(tmp_path):
    from PIL import Image

    from vc10.core.images import load_rgba

    grey = np.full((16, 16), 0x8000, np.uint16)
    Image.fromarray(grey).save(tmp_path / "g16.png")
    assert Image.open(tmp_path / "g16.png").mode.startswith("I;16")
    assert tuple(load_rgba(tmp_path / "g16.png")[0, 0]) == (128, 128, 128, 255)  # 32768 / 257 = 127.5


@pytest.mark.gl
def test_compare_reads_float_frames_and_sees_their_nan(tmp_path):
    r = vc10("render", "--size", "64x48", "--format", "rgba32f", "--out", tmp_path / "f.png")
    assert r.returncode == 0, r.stderr
    frame = np.load(tmp_path / "f.npy")
    assert vc10("compare", tmp_path / "f.npy", tmp_path / "f.npy").returncode == 0
    frame[10, 10, 0] = np.nan
    np.save(tmp_path / "nan.npy", frame)
    r = vc10("compare", tmp_path / "f.npy", tmp_path / "nan.npy")
    assert r.returncode == 1 and "NaN" in r.stdout
    from PIL import Image

    a = np.full((8, 8), 0.5, np.float32)
    b = a.copy()
    b[2, 3] = np.nan
    Image.fromarray(a).save(tmp_path / "a.tif")
    Image.fromarray(b).save(tmp_path / "b.tif")
    r = vc10("compare", tmp_path / "a.tif", tmp_path / "b.tif")
    assert r.returncode == 1 and "NaN" in r.stdout
    assert vc10("compare", tmp_path / "a.tif", tmp_path / "a.tif").returncode == 0


@pytest.mark.gl
def test_batch_without_a_fork_server_runs_cold(tmp_path):
    # A TMPDIR too long for the fork server's Unix socket (108 bytes): the batch says so and
    # starts an interpreter per submission instead (found as a non-root user, whose pytest
    # temporary folders are longer).
    long_tmp = tmp_path / ("t" * 120)
    subs = tmp_path / "subs"
    subs.mkdir()
    for name in ("ok_solution", "bad_exponent_40"):
        shutil.copytree(CORPUS / name, subs / name)
    r = vc10("grade-batch", subs, "--out", tmp_path / "out", env=private_tmp(long_tmp))
    assert r.returncode == 0, r.stderr
    assert "no warm children" in r.stderr and "Traceback" not in r.stderr
    rows = {
        row["submission"]: row for row in json.loads((tmp_path / "out" / "summary.json").read_text())["submissions"]
    }
    assert rows["ok_solution"]["score"] == 100 and rows["bad_exponent_40"]["score"] == 75
