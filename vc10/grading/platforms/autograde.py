"""``vc10 grade`` and ``vc10 grade-batch``: sandboxed grading, results.json, report, batches.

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
from vc10.grading.handin.submission import SubmissionError
from vc10.grading.platforms import gradescope
from vc10.grading.rubric import load_rubric
from vc10.grading.sandbox import preflight
from vc10.grading.sandbox.preflight import GRADERS_FAULT_STATUSES, Setup
from vc10.grading.sandbox.process import ChildLimits, Forker, Prestart, run_child
from vc10.grading.sandbox.stopping import Children, Stopped, stopped_outcome


def _task_output(task: dict[str, Any]) -> str:
    """A plain sentence first, then what the student can act on, then how it was graded and
    the figures for the instructor."""
    lines = ([task["summary"]] if task.get("summary") else []) + list(task["output"])
    if task.get("region"):
        lines.append(f"Region: {task['region']}.")
    if task.get("method"):
        lines.append(f"Graded by: {task['method']}.")
    lines += [f"Details: {d}" for d in task.get("details", [])]
    return "\n".join(lines)


EXIT_CODES = {
    "graded": 0,
    "timeout": 0,
    "crash": 0,
    "memory": 0,
    "input": 2,
    "infrastructure": 3,
    "error": 3,
    "setup": 3,
}
"""A stop by signal exits 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM)."""


def _extra(outcome: dict[str, Any], tests: dict[str, Any] | None = None) -> dict[str, Any]:
    from vc10 import __version__

    extra = {
        "vc10_version": __version__,
        "status": outcome.get("status", "?"),
        "renderer": outcome.get("renderer"),
        "gl_version": outcome.get("gl_version"),
        "webgl_judge": outcome.get("webgl", {}).get("judge") or None,  # who decided what the page compiles
    }
    if outcome.get("webgl", {}).get("own_findings") is not None:  # the browser judged: vc10's rules, beside
        extra["webgl_rules_findings"] = outcome["webgl"]["own_findings"]
    if tests:
        extra["tests"] = tests
    # The grader's own failures are never the student's score: a field an instructor filters on.
    faulty = [t["name"] for t in outcome.get("tasks", []) if t.get("graders_fault")]
    if outcome.get("status") in GRADERS_FAULT_STATUSES or faulty:
        extra["graders_fault"] = True
        extra["graders_fault_reason"] = (
            outcome.get("message") or f"not graded by the grader's fault: {', '.join(faulty)}"
        )
    if outcome.get("setup_problems"):
        extra["setup_problems"] = outcome["setup_problems"]
    if outcome.get("memory"):  # the grade's peak resident memory, by process, and llvmpipe's threads
        extra["memory"] = outcome["memory"]
    return {k: v for k, v in extra.items() if v is not None}


def to_results(
    outcome: dict[str, Any],
    rubric_weights: dict[str, float],
    elapsed: float,
    visibility: dict[str, str] | None = None,
    exercise: Exercise = LIGHTING,
) -> tuple[dict, int]:
    """Gradescope results and the exit code for a child's outcome (``exercise`` names the tests
    of an outcome that has none)."""
    status = str(outcome.get("status"))
    vis = visibility or {}
    if status == "graded":
        refusals = pagejudge.refused(outcome)
        web = outcome.get("webgl", {})
        js = exercise.javascript.name if exercise.javascript is not None else None
        tests = []
        for t in outcome["tasks"]:
            shut = bool(refusals) and t["name"] != js  # the page draws nothing: no shader task counts
            passed = t["passed"] and not shut
            text = _task_output(t)
            if shut:
                text = feedback.page_refused_task(web.get("judge", ""), t["passed"]) + "\n" + text
            entry = gradescope.test_entry(
                t["name"],
                t["max_score"] if passed else 0.0,
                t["max_score"],
                passed,
                text,
                tags=[t["tag"]],
                visibility=vis.get(t["name"], "visible"),
            )
            entry["extra_data"] = {k: t.get(k) for k in ("region", "method", "details")}
            if t.get("graders_fault"):
                entry["extra_data"]["graders_fault"] = True
            if t.get("human_look"):  # the probe and the render disagree: for the course staff
                entry["extra_data"]["human_look"] = t["human_look"]
            tests.append(entry)
        out = [f"Graded {outcome['source']}" + (f" and {outcome['javascript']}." if outcome.get("javascript") else ".")]
        if refusals:
            out.append(feedback.page_refused(web.get("judge", ""), web.get("alert", "")))
            out += [f"  {f}" for f in refusals]
        if outcome.get("compile_errors"):
            out.append("Your shader does not compile:")
            out += [f"  {d}" for d in outcome["compile_errors"]]
        out += outcome.get("notes", [])
        loops = [f for f in web.get("findings", []) if f not in refusals]
        if loops:
            out.append("A browser would hang on:")
            out += [f"  {f}" for f in loops]
        if web.get("notes"):
            out.append("The browser compiles, but may not read as vc10's renderer does:")
            out += [f"  {f}" for f in web["notes"]]
        if web.get("checks"):
            out.append(
                f"What the course page compiles was judged by {web.get('judge') or 'vc10'}: " + "; ".join(web["checks"])
            )
        res = gradescope.results(tests, "\n".join(out), elapsed, visibility=vis.get("overall", "visible"))
        res["extra_data"] = _extra(outcome, {t["name"]: t.get("details", []) for t in outcome["tasks"]})
        look = {t["name"]: t["human_look"] for t in outcome["tasks"] if t.get("human_look")}
        if look:
            res["extra_data"]["human_look"] = look
        return res, 0
    message = outcome.get("message", "grading failed")
    tests = [
        gradescope.test_entry(
            name,
            0.0,
            rubric_weights.get(name, 0.0),
            False,
            f"Not graded: {message}",
            tags=[exercise.test_tags[name]],
            visibility=vis.get(name, "visible"),
        )
        for name in exercise.test_names
    ]
    res = gradescope.results(tests, f"Not graded: {message}", elapsed, visibility=vis.get("overall", "visible"))
    res["extra_data"] = _extra(outcome)
    if status == "stopped":
        return res, 128 + int(outcome.get("signal", 15))
    return res, EXIT_CODES.get(status, 3)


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


def grade_submission(
    submission: Path,
    out: Path,
    report: Path | None = None,
    assets: Path | None = None,
    rubric_path: Path | None = None,
    work: Path | None = None,
    quality: str | None = None,
    children: Children | None = None,
    user: str | None = None,
    cache: bool = True,
    forker: Forker | None = None,
    exercise: str | None = None,
    setup: Setup | None = None,
    thumbnails: Path | None = None,
    student: str = "",
    prestart: Prestart | None = None,
    page: pagejudge.BrowserJudge | None = None,
    webgl: str | None = None,
) -> tuple[int, dict]:
    """Grade one submission in a sandboxed child and write its results.json, whatever happens.

    ``setup`` is the preflight's finding (``grade-batch`` makes it once); without it, this
    checks the rubric's parts itself. A missing part grades nobody: results.json says so, every
    test 0 and ``extra_data.graders_fault``, exit 3.
    A stop (SIGTERM, SIGINT, SIGHUP, or ``children.stop``) kills the child and writes a
    results.json saying "stopped"; a later run grades it again. ``prestart`` is a child already
    importing the grader (``vc10 grade`` starts it first): it grades in its scratch folder.
    ``page``: the browser that judges what the course page compiles (``grade-batch`` keeps one);
    without it, one is started beside the child where the preflight found Chromium (unless these
    bytes were judged before). ``webgl``: the judge of what the page compiles, over the rubric's."""
    start = time.monotonic()
    problem = _check_out(Path(out))
    if problem:
        raise SubmissionError(problem)
    try:
        defined = load_exercise(exercise)  # the staff's own module
    except InputError as exc:  # the staff's bad input (exit 2); the student's results.json: not set up
        problem = preflight.summary([preflight.SetupProblem("the exercise", str(exc))])
        res = gradescope.results([], problem, 0.0)
        res["extra_data"] = _extra({"status": "setup", "message": problem.removeprefix("Not graded: ")})
        gradescope.write_json_atomic(out, res)
        return 2, res
    try:
        rubric = load_rubric(rubric_path, defined)
        if webgl is not None:
            rubric = dataclasses.replace(rubric, webgl=webgl)
    except Exception as exc:  # the staff's bad input (exit 2); the student's results.json: not set up
        problem = preflight.summary([preflight.SetupProblem("the rubric", str(exc))]).removeprefix("Not graded: ")
        res, _ = to_results({"status": "setup", "message": problem}, {}, 0.0, exercise=defined)
        gradescope.write_json_atomic(out, res)
        return 2, res
    try:
        setup = setup or preflight.check(rubric, defined, user=user, assets=assets)
    except InputError as exc:  # --user names no account here
        res, code = to_results({"status": "setup", "message": str(exc)}, rubric.weights, 0.0, exercise=defined)
        gradescope.write_json_atomic(out, res)
        return code, res
    if setup.problems:
        outcome: dict[str, Any] = {
            "status": "setup",
            "message": preflight.summary(setup.problems).removeprefix("Not graded: "),
            "setup_problems": [str(p) for p in setup.problems],
        }
        res, code = to_results(
            outcome, rubric.weights, time.monotonic() - start, visibility=rubric.visibility, exercise=defined
        )
        gradescope.write_json_atomic(out, res)
        return code, res
    root = default_root() if cache else None
    own_page = page is None and setup.browser
    digest = hand_in_digest(Path(submission)) if setup.browser else None  # these bytes, judged before?
    if own_page:
        page = pagejudge.BrowserJudge(cache=root, start=False)
        if not page.knows(digest):
            page.start()  # beside the child
    own = work is None
    if work is None:
        work = prestart.work if prestart is not None else Path(tempfile.mkdtemp(prefix="vc10-grade-"))
    try:
        gl_matrix = work / "gl-matrix-min.js"  # a copy in the scratch folder: readable by the sandbox's account
        handed_in = Path(submission).resolve()
        if user is not None and handed_in.exists():  # the sandbox's account reads a copy it can read
            from vc10.grading.sandbox.accounts import readable_copy

            try:
                handed_in = readable_copy(handed_in, work / "handed-in")
            except OSError:  # unreadable even here: the child says which file, as without --user
                pass
        request = {
            "submission": str(handed_in),
            "assets": str(assets.resolve()) if assets else None,
            "rubric": str(rubric_path.resolve()) if rubric_path else None,
            "quality": quality,
            "cache": str(root) if root else None,
            "exercise": _absolute_spec(exercise),
            "gl_matrix": str(gl_matrix) if setup.gl_matrix is not None else None,
            "report": report is not None,
            "thumbnail": thumbnails is not None,
        }
        try:
            if setup.gl_matrix is not None:
                work.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(setup.gl_matrix, gl_matrix)
            limit = ChildLimits(rubric.timeout_s, rubric.memory_mb, rubric.student_memory_mb, rubric.llvmpipe_threads)
            outcome = run_child(request, work, limit, children, user, forker, prestart)
        except Stopped as stop:
            outcome = {**stopped_outcome(stop.signum, time.monotonic() - start), "signal": stop.signum}
        except OSError as exc:  # gl-matrix's copy or the request could not be written: the grader's disk
            if exc.errno not in preflight.DISK_FULL_ERRNOS:
                raise
            outcome = {"status": "infrastructure", "message": preflight.disk_full(work.parent)}
        if outcome.get("status") == "stopped" and "signal" not in outcome and children and children.stopped:
            outcome["signal"] = children.stopped
        if page is not None:
            js = defined.javascript.name if defined.javascript is not None else None
            pagejudge.judge_in_browser(outcome, page, js, digest)
        elif rubric.webgl == "page" and outcome.get("status") == "graded":
            outcome.setdefault("webgl", {}).setdefault("checks", []).append(pagejudge.NO_BROWSER)
        res, code = to_results(outcome, rubric.weights, time.monotonic() - start, rubric.visibility, defined)
        if student:  # the name the platform gives (an export, Gradescope's submission_metadata.json)
            res["output"] = f"Graded for {student}.\n" + res["output"]
            res.setdefault("extra_data", {})["student"] = student
        if thumbnails is not None:  # the class overview's pictures, at the last rubric time
            for name in ("student.png", "solution.png"):
                if outcome.get(name) and Path(outcome[name]).is_file():
                    thumbnails.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(outcome[name], thumbnails / name)
        problems = gradescope.validate(res)
        assert not problems, problems
        gradescope.write_json_atomic(out, res)
        if report and outcome.get("status") != "stopped":
            from vc10.grading.report import student as student_report

            who = student or readable(Path(submission).name)
            student_report.write(report, outcome, res, who)
        return code, res
    finally:
        if own_page and page is not None:
            page.close()
        if own:
            shutil.rmtree(work, ignore_errors=True)


def _absolute_spec(spec: str | None) -> str | None:
    """``file.py:NAME`` with the file made absolute: the child runs in its scratch folder."""
    if spec and ".py:" in spec:
        file, _, name = spec.rpartition(":")
        return f"{Path(file).resolve()}:{name}"
    return spec
