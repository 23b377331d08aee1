"""A set-up problem is never a student's zero: gl-matrix found or fetched, and a preflight.

The fresh-install test is the README's first command as a user meets it: the wheel in a new
virtual environment, no source tree, no npm packages; then a whole exercise folder graded with
npm on the PATH (vc10 fetches gl-matrix itself) and with npm hidden (exit 3, the fix, no score).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from vc10.exercise.lighting import LIGHTING
from vc10.grading.outcome import Outcome, Status
from vc10.grading.rubric import load_rubric
from vc10.grading.sandbox import preflight

REPO = Path(__file__).resolve().parents[1]
SOLUTION = REPO / "tests" / "submissions" / "ok_solution"


def _vc10(*args: object, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """The command line as a user runs it, in a new process of this interpreter."""
    return subprocess.run(
        [sys.executable, "-m", "vc10.cli", *map(str, args)], capture_output=True, text=True, env=env, timeout=300
    )


def _bin_with(tmp: Path, *tools: str) -> str:
    """A PATH holding only ``tools`` (links to the real ones): a machine without the rest."""
    d = tmp / "bin"
    d.mkdir(exist_ok=True)
    for tool in tools:
        real = subprocess.run(["which", tool], capture_output=True, text=True).stdout.strip()
        assert real, f"{tool} is not on this machine's PATH"
        (d / tool).symlink_to(real)
    return str(d)


def test_the_preflight_names_each_missing_part_with_its_fix(tmp_path, monkeypatch):
    rubric_file = tmp_path / "rubric.toml"
    rubric_file.write_text('webgl = "fail"\nverify_in_browser = true\n')
    rubric = load_rubric(rubric_file)
    monkeypatch.setenv("PATH", _bin_with(tmp_path))  # no npm, chromium or glslang here
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("VC10_GL_MATRIX", str(tmp_path / "nowhere.js"))
    monkeypatch.chdir(tmp_path)
    found = preflight.check(rubric, LIGHTING, log=None)
    parts = {p.part: p.message for p in found.problems}
    # webgl = "page" needs no part: without Chromium vc10's own rules judge (and say so)
    assert set(parts) == {"Chromium"} | ({"gl-matrix 2.8.1"} if found.gl_matrix is None else set())
    assert not found.browser
    assert "apt-get install chromium" in parts["Chromium"]
    # the source tree's node_modules (npm ci) still serves gl-matrix; the rest is missing either way
    assert found.gl_matrix is not None or "install npm" in parts["gl-matrix 2.8.1"]


def test_a_rubric_that_needs_nothing_optional_passes_the_preflight_without_npm(tmp_path, monkeypatch):
    rubric_file = tmp_path / "rubric.toml"
    rubric_file.write_text('[weights]\n"Task 3: Tangents (JavaScript)" = 0\n')
    monkeypatch.setenv("PATH", _bin_with(tmp_path))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert preflight.check(load_rubric(rubric_file), LIGHTING, log=None).problems == []


@pytest.fixture(scope="module")
def fresh_venv(tmp_path_factory):
    """vc10's wheel in a new virtual environment, outside the source tree. Its dependencies
    come from this interpreter's site-packages (a .pth line, after the venv's own), so no
    download is needed; the wheel's vc10 is the one imported (checked)."""
    if os.environ.get("VC10_SKIP_WHEEL") == "1":
        pytest.skip("VC10_SKIP_WHEEL=1")
    root = tmp_path_factory.mktemp("fresh")
    wheels = root / "wheels"
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(REPO)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    py = venv / "bin" / "python"
    site = Path(
        subprocess.run(
            [py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], capture_output=True, text=True
        ).stdout.strip()
    )
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "-q",
            "--no-deps",
            "--target",
            str(site),
            str(next(wheels.glob("*.whl"))),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    (site / "zz_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    r = subprocess.run([py, "-c", "import vc10; print(vc10.__file__)"], capture_output=True, text=True, cwd=root)
    assert str(site) in r.stdout, (r.stdout, r.stderr)
    return root, py


def _env(root: Path, path: str, cache: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("VC10_GL_MATRIX", "PYTHONPATH", "VIRTUAL_ENV")}
    return {**env, "PATH": path, "XDG_CACHE_HOME": str(root / cache), "HOME": str(root)}


@pytest.mark.gl
def test_a_fresh_install_fetches_gl_matrix_with_npm_and_grades_all_five_tests(fresh_venv):
    root, py = fresh_venv
    env = _env(root, _bin_with(root, "node", "npm"), "cache-npm")
    r = subprocess.run(
        [py, "-m", "vc10.cli", "grade", str(SOLUTION), "--out", "res.json"],
        capture_output=True,
        text=True,
        cwd=root,
        env=env,
        timeout=600,
    )
    assert r.returncode == 0, (r.stdout, r.stderr)
    assert "installing it with npm" in r.stderr
    res = json.loads((root / "res.json").read_text())
    assert [t["status"] for t in res["tests"]] == ["passed"] * 5, res["tests"]
    assert "graders_fault" not in res["extra_data"]
    assert (root / "cache-npm" / "vc10" / "js" / "node_modules" / "gl-matrix" / "dist" / "gl-matrix-min.js").is_file()


@pytest.mark.gl
def test_a_fresh_install_without_npm_exits_3_with_the_fix_and_scores_nobody(fresh_venv):
    root, py = fresh_venv
    env = _env(root, str(root / "empty-bin"), "cache-none")
    (root / "empty-bin").mkdir(exist_ok=True)
    r = subprocess.run(
        [py, "-m", "vc10.cli", "grade", str(SOLUTION), "--out", "none.json"],
        capture_output=True,
        text=True,
        cwd=root,
        env=env,
        timeout=300,
    )
    assert r.returncode == 3, (r.stdout, r.stderr)
    res = json.loads((root / "none.json").read_text())
    assert res["score"] == 0 and all(t["score"] == 0 for t in res["tests"]) and len(res["tests"]) == 5
    assert res["extra_data"]["graders_fault"] is True and res["extra_data"]["status"] == "setup"
    assert "install npm" in res["output"] and "not yours" in res["output"]
    # A batch grades nobody: no results folder, exit 3, the fix on stderr.
    out = root / "batch"
    r = subprocess.run(
        [py, "-m", "vc10.cli", "grade-batch", str(REPO / "tests" / "submissions" / "ok_solution"), "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=root,
        env=env,
        timeout=300,
    )
    assert r.returncode == 3, (r.stdout, r.stderr)
    assert "install npm" in r.stderr and "no submission was graded" in r.stderr
    assert not out.exists() or not any(out.rglob("results.json"))


def test_no_gl_context_is_the_graders_fault_in_grade_and_refused_before_anyone_in_a_batch(tmp_path):
    env = {**os.environ, "__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent.json"}
    r = _vc10("grade", SOLUTION, "--out", tmp_path / "r.json", env=env)
    assert r.returncode == 3, (r.stdout, r.stderr)
    res = json.loads((tmp_path / "r.json").read_text())
    assert res["score"] == 0 and res["extra_data"]["graders_fault"] is True
    assert res["extra_data"]["status"] == "infrastructure"
    r = _vc10("grade-batch", SOLUTION, "--out", tmp_path / "batch", env=env)
    assert r.returncode == 3, (r.stdout, r.stderr)
    assert "GL context" in r.stderr and "no submission was graded" in r.stderr
    assert not (tmp_path / "batch").exists()


def test_the_graders_own_failures_are_flagged_and_the_students_are_not():
    from vc10.grading.platforms.results_json import to_results

    for status in ("setup", "infrastructure", "error", "stopped"):
        res, code = to_results(Outcome.from_json({"status": status, "message": "x", "signal": 15}), {}, 0.0)
        assert res["extra_data"]["graders_fault"] is True and code != 0
    for status in ("input", "timeout", "crash", "memory"):  # the student's file: no flag
        res, _ = to_results(Outcome.from_json({"status": status, "message": "x"}), {}, 0.0)
        assert "graders_fault" not in res["extra_data"]


@pytest.mark.gl
def test_a_batch_grades_again_what_failed_by_the_graders_fault(tmp_path):
    """A results.json left by a set-up problem is no grade: the next batch grades it again."""
    from vc10.grading.classroom.batch import BatchOptions, grade_batch
    from vc10.grading.platforms.gradescope import write_json_atomic
    from vc10.grading.platforms.results_json import to_results

    subs = tmp_path / "subs"
    subs.mkdir()
    for name in ("alice.js", "bob.js"):
        (subs / name).write_bytes((SOLUTION / "shaders" / "fragmentShader.js").read_bytes())
    out = tmp_path / "out"
    res, _ = to_results(Outcome(Status.SETUP, "no gl-matrix"), {}, 0.0)
    write_json_atomic(out / "bob" / "results.json", res)
    graded, _ = to_results(Outcome(Status.ERROR, "vc10 bug"), {}, 0.0)
    graded["extra_data"].pop("graders_fault")  # an ordinary earlier grade: kept
    graded["extra_data"]["status"] = "graded"
    write_json_atomic(out / "alice" / "results.json", graded)
    rows, code = grade_batch([subs], out, BatchOptions(jobs=1), progress=None)
    by = {r["submission"]: r for r in rows}
    assert by["alice"]["exit"] == "skipped (already graded)"
    assert by["bob"]["exit"] == 0 and by["bob"]["score"] > 0 and by["bob"]["graders_fault"] == ""
    assert code == 0
    # graded again, now right: nothing left flagged
    write_json_atomic(out / "alice" / "results.json", res)
    (out / "bob" / "results.json").unlink()
    import csv

    rows, code = grade_batch([subs], out, BatchOptions(jobs=1), progress=None)
    assert code == 0 and all(not r["graders_fault"] for r in rows)
    header = next(csv.reader((out / "summary.csv").open()))
    assert header[:9] == [
        "submission",
        "folder",
        "student",
        "identifier",
        "score",
        "max_score",
        "exit",
        "graders_fault",
        "human_look",
    ]


# --- a full disk is the grader's, never a student's zero ------------------------------------------

NO_SPACE = (
    "Traceback (most recent call last):\n"
    '  File "/venv/lib/vc10/core/atomic.py", line 25, in write_atomic\n'
    "    fh.write(content.encode(\"utf-8\"))\n"
    "OSError: [Errno 28] No space left on device\n"
)


@pytest.mark.parametrize(
    "tail, code, status, words",
    [
        # result.json could not be written: it was "crash", the student's 0
        (
            NO_SPACE,
            1,
            "infrastructure",
            "no space left on the grader's disk at {tmp} (a grade needs",
        ),
        (NO_SPACE.replace("No space left on device", "Disk quota exceeded"), 1, "infrastructure", "at {tmp} "),
        (NO_SPACE.replace("OSError: [Errno 28] No space left on device", "KeyError: 'tasks'"), 1, "error", "KeyError"),
        ("", -11, "crash", "killed by SIGSEGV while compiling or rendering"),  # the driver, on this shader
        ("", -9, "infrastructure", "SIGKILL from outside vc10"),  # the out-of-memory killer: too many --jobs
        ("", -15, "infrastructure", "SIGTERM from outside vc10"),  # a SIGTERM to the child alone
        ("LLVM ERROR: something\n", 1, "crash", "exited with code 1"),  # a driver's own exit: no Python traceback
        # the backstop (RLIMIT_DATA) outside a phase of the student's code: vc10's, never a student's 0
        ("MemoryError\n", 1, "infrastructure", "its 512 MB memory backstop while starting: vc10's own work"),
    ],
)
def test_a_child_without_result_json_is_classed_by_what_it_said(tail, code, status, words, tmp_path):
    from vc10.grading.platforms.results_json import to_results
    from vc10.grading.sandbox.faults import failed_outcome

    work = tmp_path / "vc10-grade-x"
    out = failed_outcome(tail, code, 512, work, 1.0)
    assert out.status.value == status and words.format(tmp=tmp_path) in out.message, out
    assert (out.elapsed, out.stderr) == (1.0, tail)
    res, _ = to_results(out, {}, 0.0)
    assert ("graders_fault" in res["extra_data"]) == (status in ("infrastructure", "error"))


@pytest.mark.gl
def test_a_full_scratch_disk_before_the_child_starts_is_the_graders(tmp_path, monkeypatch):
    import errno

    from vc10.grading.platforms import autograde

    def full(*_a, **_k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(autograde.shutil, "copyfile", full)  # gl-matrix's copy into the scratch folder
    graded = autograde.grade_submission(SOLUTION, tmp_path / "results.json")
    code, res = graded.code, graded.results
    assert code == 3 and res["extra_data"]["status"] == "infrastructure" and res["extra_data"]["graders_fault"]
    assert "no space left on the grader's disk" in res["output"]
    assert json.loads((tmp_path / "results.json").read_text())["extra_data"]["graders_fault"] is True


def _small_tmpfs(where: Path, kb: int) -> bool:
    where.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={kb}k", "tmpfs", str(where)], capture_output=True)
    return done.returncode == 0


@pytest.mark.gl
@pytest.mark.parametrize("free_kb", [100, 300, 600])
def test_a_full_scratch_disk_is_the_graders_not_the_students(tmp_path, free_kb):
    """TMPDIR on a disk with too little room (a small tmpfs, filled but ``free_kb``): whichever
    write fails first (the request, an evidence picture, result.json), results.json says the
    grader's disk is full and scores nobody (it was status "crash", the student's 0)."""
    disk = tmp_path / "disk"
    if not _small_tmpfs(disk, 2048):
        pytest.skip("mounting a small tmpfs needs root (CAP_SYS_ADMIN); the classing is tested above")
    try:
        (disk / "fill").write_bytes(bytes((2048 - free_kb) * 1024))
        env = {**os.environ, "TMPDIR": str(disk)}
        sub = REPO / "tests" / "submissions" / "bad_r_sign"
        r = _vc10("grade", sub, "--out", tmp_path / "r.json", env=env)
        data = json.loads((tmp_path / "r.json").read_text())
        assert r.returncode == 3, (r.stdout, r.stderr)
        assert data["extra_data"]["status"] == "infrastructure" and data["extra_data"]["graders_fault"] is True
        assert f"no space left on the grader's disk at {disk} " in data["output"]
        assert sorted(p.name for p in disk.iterdir()) == ["fill"]  # no scratch folder left behind
    finally:
        subprocess.run(["umount", "--lazy", str(disk)], capture_output=True)  # detached now, freed once idle


# --- the sandbox's account must be able to run the grading child -----------------------------------


def test_the_first_folder_an_account_cannot_enter_is_found_by_its_bits():
    import shutil
    import tempfile

    other = os.getuid() + 12345  # an account that owns nothing here and is in none of its groups
    top = Path(tempfile.mkdtemp(dir="/tmp"))  # pytest's own folders are open to their owner only
    inner = top / "a" / "b"
    inner.mkdir(parents=True)
    for p in (top, top / "a", inner):
        p.chmod(0o755)
    assert preflight.first_closed(inner, other, other) is None
    (top / "a").chmod(0o750)  # the group may, others may not
    assert preflight.first_closed(inner, other, other) == top / "a"
    assert preflight.first_closed(inner, other, (top / "a").stat().st_gid) is None
    (top / "a").chmod(0o700)
    assert preflight.first_closed(inner, (top / "a").stat().st_uid, other) is None  # the owner may
    (top / "a").chmod(0o755)
    shutil.rmtree(top)


@pytest.mark.gl
@pytest.mark.skipif(os.geteuid() != 0, reason="--user needs root (it is how Gradescope's run_autograder runs)")
def test_a_sandbox_account_that_cannot_read_vc10_is_a_setup_problem_not_a_crash(tmp_path):
    """`vc10 grade --user nobody` where nobody cannot read this interpreter or vc10 (a Python
    under /root, as this machine's pyenv): it was "the grading process failed
    (ModuleNotFoundError ...)" after starting the child; now the preflight says which folder is
    closed and how to fix it. Where nobody can run it, the grade is graded."""
    probe = subprocess.run(
        ["runuser", "-u", "nobody", "--", sys.executable, "-c", "import vc10.grading.child"],
        capture_output=True,
        text=True,
        cwd="/",
    )
    out = tmp_path / "r.json"
    r = _vc10("grade", SOLUTION, "--user", "nobody", "--out", out)
    data = json.loads(out.read_text())
    if probe.returncode != 0:  # this machine: nobody cannot import vc10
        assert r.returncode == 3 and data["extra_data"]["status"] == "setup", data["output"]
        assert "the sandbox account nobody: cannot read " in data["output"] and "without --user" in data["output"]
    else:
        assert r.returncode == 0 and data["score"] == 100, data["output"]


# --- the exercise's own files are the grader's ----------------------------------------------------


def _own_exercise_folder(folder: Path) -> Path:
    """vc10's generated assets in the course's layout (a folder `--assets` accepts)."""
    import shutil

    assets = REPO / "assets"
    (folder / "textures").mkdir(parents=True)
    shutil.copyfile(assets / "baubles.obj", folder / "decorations.obj")
    shutil.copyfile(assets / "textures" / "base_color.png", folder / "textures" / "bauble_BaseColor.png")
    shutil.copyfile(assets / "textures" / "normal.png", folder / "textures" / "bauble__normal.png")
    shutil.copytree(assets / "cubemap", folder / "cubemaps" / "christmas_polyhaven")
    return folder


@pytest.mark.gl
@pytest.mark.parametrize("broken", ["no such folder", "no normal map", "a truncated base colour"])
def test_an_unusable_exercise_folder_is_the_graders_not_the_students(tmp_path, broken):
    """`--assets` wrong or damaged (a set-up of the course staff's): it was status "input", the
    student's 0 with "Not graded: ..." above it."""
    folder = tmp_path / "exercise"
    if broken != "no such folder":
        _own_exercise_folder(folder)
    if broken == "no normal map":
        (folder / "textures" / "bauble__normal.png").unlink()
    if broken == "a truncated base colour":
        png = folder / "textures" / "bauble_BaseColor.png"
        png.write_bytes(png.read_bytes()[:200])
    out = tmp_path / "r.json"
    r = _vc10("grade", SOLUTION, "--assets", folder, "--out", out)
    data = json.loads(out.read_text())
    assert r.returncode == 3 and data["extra_data"]["status"] == "setup", data["output"]
    assert data["extra_data"]["graders_fault"] is True and "the exercise's assets" in data["output"]
    words = {"no such folder": "exercise: no such folder", "no normal map": "missing textures/bauble__normal.png"}
    assert words.get(broken, "bauble_BaseColor.png: damaged or truncated") in data["output"]


@pytest.mark.gl
def test_vc10s_own_assets_in_the_course_layout_grade_the_solution(tmp_path):
    """The folder the test above breaks is a working one: the course solution scores 100 on it."""
    folder = _own_exercise_folder(tmp_path / "exercise")
    out = tmp_path / "r.json"
    r = _vc10("grade", SOLUTION, "--assets", folder, "--out", out)
    assert r.returncode == 0 and json.loads(out.read_text())["score"] == 100, r.stderr
