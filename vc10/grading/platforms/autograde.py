"""One submission graded in a sandboxed child: its results.json (and report), whatever happens.

``vc10 grade`` grades one; ``grade-batch`` (:mod:`vc10.grading.classroom.batch`) each of a class's.
Whatever happens (bad input, a timeout, a crash, a GL failure), a valid Gradescope results.json
is written, atomically (its text: :mod:`vc10.grading.platforms.results_json`); the exit code
says what happened: 0 graded (whatever the score), 2 bad input, 3 the grader's failure, 128 + the
signal where stopped.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vc10.browser.verdicts import hand_in_digest
from vc10.core.console import readable
from vc10.core.diskcache import default_root
from vc10.errors import InputError
from vc10.exercise.load import load_exercise
from vc10.exercise.model import Exercise
from vc10.grading import pagejudge
from vc10.grading.feedback import overall
from vc10.grading.handin.submission import SubmissionError
from vc10.grading.options import GradingOptions
from vc10.grading.outcome import CAUSES_FILE, Outcome, Status, write_causes
from vc10.grading.platforms import gradescope
from vc10.grading.platforms.results_json import Said, extra_data, first_line, said, to_results
from vc10.grading.rubric import Rubric, load_rubric
from vc10.grading.sandbox import preflight
from vc10.grading.sandbox.preflight import Setup
from vc10.grading.sandbox.process import ChildLimits, Forker, Prestart, run_child
from vc10.grading.sandbox.stopping import Children, Stopped, stopped_outcome


@dataclass(frozen=True)
class Graded:
    """One grade as :func:`grade_submission` hands it back: the exit code, results.json as
    written, and what it says first (:class:`vc10.grading.platforms.results_json.Said`)."""

    code: int
    results: dict[str, Any]
    said: Said


GL_MATRIX = "gl-matrix-min.js"  # the copy in the child's scratch folder


def _check_out(out: Path) -> str | None:
    """Why results.json cannot be written at ``out`` (None when it can)."""
    if out.is_dir():
        return f"{out}: is a folder; --out names the results.json file to write"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return f"{out}: cannot be written (its folder cannot be made: {exc.strerror or exc})"
    if not os.access(out.parent, os.W_OK | os.X_OK) or (out.exists() and not os.access(out, os.W_OK)):
        return f"{out}: cannot be written (permission denied)"
    return None


@dataclass(frozen=True)
class Grading:
    """A run's options with what they name loaded, once per process: the exercise and the rubric,
    or why one cannot be read (``problem``: every grade's results.json says so, exit 2)."""

    options: GradingOptions
    exercise: Exercise | None
    rubric: Rubric | None
    problem: str = ""


def prepare(options: GradingOptions) -> Grading:
    """The exercise (the staff's own module) and the rubric the options name, loaded."""
    try:
        exercise = load_exercise(options.exercise)
    except InputError as exc:
        return Grading(options, None, None, preflight.not_set_up([preflight.SetupProblem("the exercise", str(exc))]))
    try:
        rubric = load_rubric(options.rubric, exercise)
        if options.webgl is not None:
            rubric = dataclasses.replace(rubric, webgl=options.webgl)
    except Exception as exc:  # the staff's bad input: a rubric that cannot be read
        return Grading(options, exercise, None, preflight.not_set_up([preflight.SetupProblem("the rubric", str(exc))]))
    return Grading(options, exercise, rubric)


@dataclass
class ChildRun:
    """How a grade's child runs, shared by a batch's grades: ``setup`` is the preflight's finding
    (``grade-batch`` makes it once; without it, each grade checks the rubric's parts itself);
    ``children`` the running children a stop kills; ``forker`` forks them from a warm server;
    ``prestart`` is a child already importing the grader (``vc10 grade`` starts it first: the grade
    runs in its scratch folder, which its owner removes); ``page`` the browser that judges what the
    course page compiles (``grade-batch`` keeps one; without it, one is started beside the child
    where the preflight found Chromium, unless these bytes were judged before)."""

    setup: Setup | None = None
    children: Children | None = None
    forker: Forker | None = None
    prestart: Prestart | None = None
    page: pagejudge.BrowserJudge | None = None


@dataclass(frozen=True)
class Wanted:
    """What one grade writes: results.json at ``out``, the report, the overview's thumbnails, the
    name the platform gives the student (an export, Gradescope's submission_metadata.json), and
    the folder of a batch's record of the causes (:func:`vc10.grading.outcome.write_causes`)."""

    out: Path
    report: Path | None = None
    thumbnails: Path | None = None
    student: str = ""
    causes: Path | None = None


def grade_submission(
    submission: Path,
    out: Path,
    grading: Grading | None = None,
    run: ChildRun | None = None,
    report: Path | None = None,
    thumbnails: Path | None = None,
    student: str = "",
    causes: Path | None = None,
) -> Graded:
    """Grade one submission in a sandboxed child and write its results.json, whatever happens.

    A set-up problem grades nobody: results.json says so, every test 0 and
    ``extra_data.graders_fault``, exit 3 (2 for an exercise or rubric that cannot be read).
    A stop (SIGTERM, SIGINT, SIGHUP, or ``run.children.stop``) kills the child and writes a
    results.json saying "stopped"; a later run grades it again."""
    start = time.monotonic()
    problem = _check_out(Path(out))
    if problem:
        raise SubmissionError(problem)
    grading = grading or prepare(GradingOptions())
    run = run or ChildRun()
    wanted = Wanted(Path(out), report, thumbnails, student, causes)
    if causes is not None:  # an earlier run's record must not group this grade, whatever ends it
        (causes / CAUSES_FILE).unlink(missing_ok=True)
    ready = _ready(grading, run.setup, start)
    if not isinstance(ready, Setup):
        gradescope.write_json_atomic(wanted.out, ready.results)
        return ready
    assert grading.exercise is not None and grading.rubric is not None
    root = default_root() if grading.options.cache else None
    own = run.prestart is None  # a prestarted child's scratch folder is its owner's to remove
    work = run.prestart.work if run.prestart is not None else Path(tempfile.mkdtemp(prefix="vc10-grade-"))
    try:
        with _page_judge(run.page, ready, Path(submission), root) as (page, digest):
            request = _request(Path(submission), work, grading.options, ready, root, wanted)
            outcome = _run(request, work, grading, ready, run, start)
            if page is not None:
                pagejudge.judge_in_browser(outcome, page, digest)
            elif grading.rubric.webgl == "page" and outcome.graded:
                outcome.webgl.checks.append(pagejudge.NO_BROWSER)
        return _write(outcome, grading, wanted, Path(submission), time.monotonic() - start)
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)


def _ready(grading: Grading, setup: Setup | None, start: float) -> Setup | Graded:
    """The preflight's finding where every part is here, else the grade (results.json) that says
    what is missing."""
    if grading.exercise is None:  # no exercise to name the tests by
        words = overall.not_graded(grading.problem)
        res = gradescope.results([], words, 0.0)
        res["extra_data"] = extra_data(Outcome(Status.SETUP, grading.problem))
        return Graded(2, res, Said(problem=first_line(words)))
    if grading.rubric is None:
        failed = Outcome(Status.SETUP, grading.problem)
        res, _ = to_results(failed, {}, 0.0, exercise=grading.exercise)
        return Graded(2, res, said(failed, grading.exercise))
    rubric, options = grading.rubric, grading.options
    try:
        root = default_root() if options.cache else None
        setup = setup or preflight.check(
            rubric, grading.exercise, user=options.user, assets=options.assets, cache_root=root
        )
    except InputError as exc:  # --user names no account here
        failed = Outcome(Status.SETUP, str(exc))
        res, code = to_results(failed, rubric.weights, 0.0, exercise=grading.exercise)
        return Graded(code, res, said(failed, grading.exercise))
    if not setup.problems:
        return setup
    outcome = Outcome(
        Status.SETUP,
        preflight.not_set_up(setup.problems),
        setup_problems=[str(p) for p in setup.problems],
    )
    res, code = to_results(
        outcome, rubric.weights, time.monotonic() - start, visibility=rubric.visibility, exercise=grading.exercise
    )
    return Graded(code, res, said(outcome, grading.exercise))


@contextmanager
def _page_judge(
    page: pagejudge.BrowserJudge | None, setup: Setup, submission: Path, root: Path | None
) -> Iterator[tuple[pagejudge.BrowserJudge | None, str | None]]:
    """The browser that judges the page (``page``, or one of this grade's own, started beside the
    child unless these bytes were judged before) and the hand-in's digest."""
    digest = hand_in_digest(submission) if setup.browser else None
    own = page is None and setup.browser
    if own:
        page = pagejudge.BrowserJudge(cache=root, start=False)
        if not page.knows(digest):
            page.start()  # beside the child
    try:
        yield page, digest
    finally:
        if own and page is not None:
            page.close()


def _request(
    submission: Path, work: Path, options: GradingOptions, setup: Setup, root: Path | None, wanted: Wanted
) -> dict[str, Any]:
    """The child's request: what it grades, against what, and what it saves."""
    handed_in = submission.resolve()
    if options.user is not None and handed_in.exists():  # the sandbox's account reads a copy it can read
        from vc10.grading.sandbox.accounts import readable_copy

        try:
            handed_in = readable_copy(handed_in, work / "handed-in")
        except OSError:  # unreadable even here: the child says which file, as without --user
            pass
    return {
        "submission": str(handed_in),
        **options.request(root),
        # a copy in the scratch folder: readable by the sandbox's account
        "gl_matrix": str(work / GL_MATRIX) if setup.gl_matrix is not None else None,
        "report": wanted.report is not None,
        "thumbnail": wanted.thumbnails is not None,
    }


def _run(request: dict[str, Any], work: Path, grading: Grading, setup: Setup, run: ChildRun, start: float) -> Outcome:
    """The child's outcome, or the one a stop or a full disk before it ran makes."""
    assert grading.rubric is not None
    rubric, user, children = grading.rubric, grading.options.user, run.children
    try:
        if setup.gl_matrix is not None:
            work.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(setup.gl_matrix, work / GL_MATRIX)
        limit = ChildLimits(rubric.timeout_s, rubric.memory_mb, rubric.student_memory_mb, rubric.llvmpipe_threads)
        outcome = run_child(request, work, limit, children, user, run.forker, run.prestart)
    except Stopped as stop:
        outcome = stopped_outcome(stop.signum, time.monotonic() - start)
    except OSError as exc:  # gl-matrix's copy or the request could not be written: the grader's disk
        if exc.errno not in preflight.DISK_FULL_ERRNOS:
            raise
        outcome = Outcome(Status.INFRASTRUCTURE, preflight.disk_full(work.parent))
    if outcome.status is Status.STOPPED and outcome.signal is None and children and children.stopped:
        outcome.signal = children.stopped
    return outcome


def _write(outcome: Outcome, grading: Grading, wanted: Wanted, submission: Path, elapsed: float) -> Graded:
    """results.json, the overview's pictures and the report, from the outcome."""
    assert grading.exercise is not None and grading.rubric is not None
    rubric = grading.rubric
    res, code = to_results(outcome, rubric.weights, elapsed, rubric.visibility, grading.exercise)
    if wanted.student:
        res["output"] = overall.graded_for(wanted.student) + "\n" + res["output"]
        res.setdefault("extra_data", {})["student"] = wanted.student
    if wanted.thumbnails is not None:  # the class overview's pictures, at the last rubric time
        for name in ("student.png", "solution.png"):
            if outcome.thumbnails.get(name) and Path(outcome.thumbnails[name]).is_file():
                wanted.thumbnails.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(outcome.thumbnails[name], wanted.thumbnails / name)
    problems = gradescope.validate(res)
    assert not problems, problems
    gradescope.write_json_atomic(wanted.out, res)
    if wanted.causes is not None and outcome.status is not Status.STOPPED:
        wanted.causes.mkdir(parents=True, exist_ok=True)
        write_causes(wanted.causes, outcome.causes(list(grading.exercise.test_names)))
    if wanted.report and outcome.status is not Status.STOPPED:
        from vc10.grading.report import student as student_report

        who = wanted.student or readable(submission.name)
        student_report.write(wanted.report, outcome, res, who)
    return Graded(code, res, said(outcome, grading.exercise))
