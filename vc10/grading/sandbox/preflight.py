"""Before anyone is graded: does this grader have every part its rubric needs?

A missing part (gl-matrix for the JavaScript test, Chromium for ``verify_in_browser``, a GL
context) would otherwise show up as a student's zero. It also finds whether Chromium's WebGL can
judge what the course page compiles (``Setup.browser``; else vc10's own rules do). The preflight
names each one with its fix; ``vc10 grade`` then writes a results.json that gives no student a
score (every test 0, ``extra_data.graders_fault``) and exits 3, and ``grade-batch`` grades nobody.
"""

from __future__ import annotations

import errno
import importlib.util
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from vc10.exercise.model import Exercise
from vc10.grading.rubric import Rubric


@dataclass(frozen=True)
class SetupProblem:
    part: str  # what is missing: "gl-matrix 2.8.1", "Chromium", ...
    message: str  # why it is needed and the fix

    def __str__(self) -> str:
        return f"{self.part}: {self.message}"


@dataclass(frozen=True)
class Setup:
    """What the preflight found: the problems, and the parts it located for the child."""

    problems: list[SetupProblem]
    gl_matrix: Path | None = None
    browser: bool = False  # Chromium's WebGL judges what the page compiles (rubric webgl = "page")


def check(
    rubric: Rubric,
    exercise: Exercise,
    gl: bool = False,
    log: TextIO | None = sys.stderr,
    user: str | None = None,
    assets: Path | None = None,
    cache_root: Path | None = None,
) -> Setup:
    """Every part ``rubric`` needs; ``gl`` also tries a GL context (in a child process, so the
    caller stays free of GL; ``vc10 grade``'s sandboxed child makes that check itself); ``user``,
    the sandbox's account (``--user``), must be able to read this Python and vc10; ``assets``
    (``--assets``) must hold the exercise's files. With vc10's disk cache (``cache_root``) it also
    has jsdom's bundle for the tangent test's Node made once (``sandbox.jsdombundle``: never a
    problem, the child loads npm's jsdom without it)."""
    problems: list[SetupProblem] = []
    if assets is not None and not Path(assets).exists():
        problems.append(SetupProblem("the exercise's assets", f"--assets {assets}: no such folder"))
    elif assets is not None and exercise.layout is not None:
        missing = exercise.layout.missing(assets)
        if missing:
            problems.append(
                SetupProblem(
                    "the exercise's assets", f"{assets} is not the exercise's folder (missing {', '.join(missing)})"
                )
            )
    if user is not None:
        problem = sandbox_problem(user)
        if problem:
            problems.append(SetupProblem(f"the sandbox account {user}", problem))
    gl_matrix = None
    js = exercise.javascript
    needs_js = js is not None and rubric.weights.get(js.name, 0.0) > 0
    if needs_js or rubric.verify_in_browser:
        from vc10.browser.glmatrix import ensure_gl_matrix

        gl_matrix, why = ensure_gl_matrix(log)
        if gl_matrix is None:
            users = [js.name if needs_js and js else "", "verify_in_browser" if rubric.verify_in_browser else ""]
            problems.append(SetupProblem("gl-matrix 2.8.1", f"needed by {' and '.join(u for u in users if u)}; {why}"))
        elif needs_js and cache_root is not None:
            _page_bundle(cache_root, gl_matrix)
    if rubric.verify_in_browser:
        from vc10.browser.chromium import INSTALL_HINT, chromium_path

        if chromium_path() is None or importlib.util.find_spec("playwright") is None:
            problems.append(
                SetupProblem(
                    "Chromium",
                    f"the rubric sets verify_in_browser, which needs Chromium and Playwright: {INSTALL_HINT}",
                )
            )
    if gl:
        problem = gl_problem()
        if problem:
            problems.append(SetupProblem("GL context", problem))
    from vc10.grading.pagejudge import browser_available

    return Setup(problems, gl_matrix, browser=rubric.webgl == "page" and browser_available())


def _page_bundle(cache_root: Path, gl_matrix: Path) -> None:
    """jsdom's bundle for the Node that the tangent test's child will start, where there is one
    (mini-racer's child needs none); never a problem: without it the child loads npm's jsdom.
    Made before the child starts, once per machine (2-4 s): made in a thread beside the first
    grade instead, that grade took longer still (5.9 against 4.9 s: its own Node children loaded
    npm's jsdom, and the process waited for the thread at its end; docs/performance.md)."""
    from vc10.grading.sandbox.jsdombundle import ensure_bundle
    from vc10.grading.sandbox.modulepage import node_modules, node_path

    node, npm = node_path(), node_modules(gl_matrix)
    if node is not None and npm is not None:
        ensure_bundle(cache_root, node, npm)


def sandbox_problem(user: str) -> str:
    """Why ``user`` could not run the grading child ("" when it can): the first folder of this
    interpreter, its standard library, its site-packages or vc10 that the account cannot enter
    and list, by the permission bits (a Python under /root, a ``pip install --user`` as root).
    The child, started as that account, would fail at its first import."""
    import sysconfig

    from vc10.grading.sandbox.accounts import sandbox_user

    uid, gid = sandbox_user(user)
    if uid == 0:
        return ""
    get = sysconfig.get_paths()
    wanted = [Path(os.path.realpath(sys.executable)).parent, Path(get["stdlib"]), Path(get["purelib"])]
    wanted += [Path(get["platlib"]), Path(__file__).resolve().parents[1]]
    for folder in wanted:
        step = first_closed(folder, uid, gid)
        if step is not None:
            st = step.stat()
            return (
                f"cannot read {step} (mode {st.st_mode & 0o777:o}, owned by uid {st.st_uid}), which holds "
                f"{folder}: install vc10 and its Python where {user} can read them (Gradescope: setup.sh "
                "installs them under /opt/vc10), or grade without --user"
            )
    return ""


def first_closed(folder: Path, uid: int, gid: int) -> Path | None:
    """The first folder on the way to ``folder`` (itself included) that the account ``uid``:``gid``
    cannot read and search, by its permission bits; None where every one is open to it."""
    for step in [*reversed(folder.parents), folder]:
        try:
            st = step.stat()
        except OSError:
            return None  # not there: nothing to read
        bits = st.st_mode >> 6 if st.st_uid == uid else st.st_mode >> 3 if st.st_gid == gid else st.st_mode
        if bits & 0o5 != 0o5:
            return step
    return None


def gl_problem() -> str:
    """Why no EGL context can be made here ("" when one can), asked of a fresh interpreter."""
    code = "from vc10.core.context import create_context\ncreate_context().release()\n"
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"the GL check could not run ({exc})"
    if done.returncode == 0:
        return ""
    lines = [ln for ln in done.stderr.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else f"the GL check exited with {done.returncode}"


DISK_FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})
DISK_FULL_WORDS = ("No space left on device", "Disk quota exceeded")  # strerror of the two, in a child's traceback


def disk_full(where: str | Path) -> str:
    """What the course staff read when the grader's disk is full: a grade writes about 1 MB in its
    scratch folder (the request, the frames of the evidence, result.json)."""
    return (
        f"no space left on the grader's disk at {where} (a grade needs about 1 MB of scratch space): "
        "free some there, or point TMPDIR at a folder with room, and grade this submission again"
    )


def not_set_up(problems: list[SetupProblem]) -> str:
    """Why nobody can be graded, as the course staff read it (and the student, where Gradescope
    shows it, after "Not graded: ")."""
    return "the grader is not set up (the course staff's problem, not yours; nothing was scored): " + "; ".join(
        str(p) for p in problems
    )
