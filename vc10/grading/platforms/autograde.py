"""One submission graded in a sandboxed child: its results.json (and report), whatever happens.

``vc10 grade`` grades one; ``grade-batch`` (:mod:`vc10.grading.classroom.batch`) each of a class's.
Whatever happens (bad input, a timeout, a crash, a GL failure), a valid Gradescope results.json
is written, atomically; the exit code says what happened: 0 graded (whatever the score), 2 bad
input, 3 infrastructure failure.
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
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.load import load_exercise
from vc10.exercise.model import Exercise
from vc10.grading import feedback, pagejudge
from vc10.grading.feedback import overall
from vc10.grading.handin.submission import SubmissionError
from vc10.grading.options import GradingOptions
from vc10.grading.outcome import CAUSES_FILE, Outcome, Status, TaskOutcome, write_causes
from vc10.grading.platforms import gradescope
from vc10.grading.rubric import Rubric, load_rubric
from vc10.grading.sandbox import preflight
from vc10.grading.sandbox.preflight import Setup
from vc10.grading.sandbox.process import ChildLimits, Forker, Prestart, run_child
from vc10.grading.sandbox.stopping import Children, Stopped, stopped_outcome


def _task_output(task: TaskOutcome) -> str:
    """A plain sentence first, then what the student can act on, then how it was graded and
    the figures for the instructor."""
    lines = ([task.summary] if task.summary else []) + list(task.output)
    if task.region:
        lines.append(f"Region: {task.region}.")
    if task.method:
        lines.append(f"Graded by: {task.method}.")
    lines += [f"Details: {d}" for d in task.details]
    return "\n".join(lines)


GL_MATRIX = "gl-matrix-min.js"  # the copy in the child's scratch folder


def _extra(outcome: Outcome, tests: dict[str, Any] | None = None) -> dict[str, Any]:
    from vc10 import __version__

    web = outcome.webgl
    extra: dict[str, Any] = {
        "vc10_version": __version__,
        "status": outcome.status.value,
        "renderer": outcome.renderer,
        "gl_version": outcome.gl_version,
        "webgl_judge": web.judge or None,  # who decided what the page compiles
    }
    if web.own_findings is not None:  # the browser judged: vc10's rules, beside
        extra["webgl_rules_findings"] = [str(f) for f in web.own_findings]
    if tests:
        extra["tests"] = tests
    # The grader's own failures are never the student's score: a field an instructor filters on.
    if outcome.graders_fault:
        extra["graders_fault"] = True
        extra["graders_fault_reason"] = outcome.message or overall.graders_fault_tasks(outcome.faulty_tasks())
    if outcome.setup_problems:
        extra["setup_problems"] = outcome.setup_problems
    if outcome.memory:  # the grade's peak resident memory, by process, and llvmpipe's threads
        extra["memory"] = outcome.memory
    return {k: v for k, v in extra.items() if v is not None}


def _test_entry(outcome: Outcome, t: TaskOutcome, visibility: dict[str, str]) -> dict[str, Any]:
    """One graded test of results.json."""
    counts = outcome.counts(t)
    text = _task_output(t)
    if outcome.refused(t):
        text = feedback.page_refused_task(outcome.webgl.judge, t.passed) + "\n" + text
    entry = gradescope.test_entry(
        t.name,
        t.max_score if counts else 0.0,
        t.max_score,
        counts,
        text,
        tags=[t.tag],
        visibility=visibility.get(t.name, "visible"),
    )
    entry["extra_data"] = {"region": t.region, "method": t.method, "details": t.details}
    if t.graders_fault:
        entry["extra_data"]["graders_fault"] = True
    if t.human_look:  # the probe and the render disagree: for the course staff
        entry["extra_data"]["human_look"] = t.human_look
    return entry


def _graded_output(outcome: Outcome) -> str:
    """results.json's overall output of a graded submission."""
    web = outcome.webgl
    out = [overall.graded(outcome.source, outcome.javascript)]
    if web.refusals:
        out.append(feedback.page_refused(web.judge, web.alert))
        out += [f"  {f}" for f in web.refusals]
    if outcome.compile_errors:
        out.append(overall.DOES_NOT_COMPILE)
        out += [f"  {d}" for d in outcome.compile_errors]
    out += outcome.notes
    if web.loops:
        out.append(overall.WOULD_HANG)
        out += [f"  {f}" for f in web.loops]
    if web.notes:
        out.append(overall.BROWSER_READS_OTHERWISE)
        out += [f"  {f}" for f in web.notes]
    if web.checks:
        out.append(overall.judged_by(web.judge, web.checks))
    return "\n".join(out)


def to_results(
    outcome: Outcome,
    rubric_weights: dict[str, float],
    elapsed: float,
    visibility: dict[str, str] | None = None,
    exercise: Exercise = LIGHTING,
) -> tuple[dict, int]:
    """Gradescope results and the exit code for a child's outcome (``exercise`` names the tests
    of an outcome that has none)."""
    vis = visibility or {}
    if outcome.graded:
        tests = [_test_entry(outcome, t, vis) for t in outcome.tasks]
        res = gradescope.results(tests, _graded_output(outcome), elapsed, visibility=vis.get("overall", "visible"))
        res["extra_data"] = _extra(outcome, {t.name: t.details for t in outcome.tasks})
        look = {t.name: t.human_look for t in outcome.tasks if t.human_look}
        if look:
            res["extra_data"]["human_look"] = look
        return res, 0
    said = overall.not_graded(outcome.message or "grading failed")
    tests = [
        gradescope.test_entry(
            name,
            0.0,
            rubric_weights.get(name, 0.0),
            False,
            said,
            tags=[exercise.test_tags[name]],
            visibility=vis.get(name, "visible"),
        )
        for name in exercise.test_names
    ]
    res = gradescope.results(tests, said, elapsed, visibility=vis.get("overall", "visible"))
    res["extra_data"] = _extra(outcome)
    return res, outcome.exit_code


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
        return Grading(options, None, None, preflight.summary([preflight.SetupProblem("the exercise", str(exc))]))
    try:
        rubric = load_rubric(options.rubric, exercise)
        if options.webgl is not None:
            rubric = dataclasses.replace(rubric, webgl=options.webgl)
    except Exception as exc:  # the staff's bad input: a rubric that cannot be read
        return Grading(options, exercise, None, preflight.summary([preflight.SetupProblem("the rubric", str(exc))]))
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
) -> tuple[int, dict]:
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
        gradescope.write_json_atomic(wanted.out, ready[1])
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


def _ready(grading: Grading, setup: Setup | None, start: float) -> Setup | tuple[int, dict]:
    """The preflight's finding where every part is here, else the results (exit code, results.json)
    that say what is missing."""
    if grading.exercise is None:  # no exercise to name the tests by
        res = gradescope.results([], grading.problem, 0.0)
        res["extra_data"] = _extra(Outcome(Status.SETUP, grading.problem.removeprefix("Not graded: ")))
        return 2, res
    if grading.rubric is None:
        res, _ = to_results(
            Outcome(Status.SETUP, grading.problem.removeprefix("Not graded: ")), {}, 0.0, exercise=grading.exercise
        )
        return 2, res
    rubric, options = grading.rubric, grading.options
    try:
        root = default_root() if options.cache else None
        setup = setup or preflight.check(
            rubric, grading.exercise, user=options.user, assets=options.assets, cache_root=root
        )
    except InputError as exc:  # --user names no account here
        res, code = to_results(Outcome(Status.SETUP, str(exc)), rubric.weights, 0.0, exercise=grading.exercise)
        return code, res
    if not setup.problems:
        return setup
    outcome = Outcome(
        Status.SETUP,
        preflight.summary(setup.problems).removeprefix("Not graded: "),
        setup_problems=[str(p) for p in setup.problems],
    )
    res, code = to_results(
        outcome, rubric.weights, time.monotonic() - start, visibility=rubric.visibility, exercise=grading.exercise
    )
    return code, res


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


def _write(outcome: Outcome, grading: Grading, wanted: Wanted, submission: Path, elapsed: float) -> tuple[int, dict]:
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
    return code, res
