"""A grade's outcome as results.json: each test's entry, the overall output, ``extra_data``, and
what it says first (:class:`Said`, the class book's columns), from the outcome's fields.

:mod:`vc10.grading.platforms.autograde` writes it; a batch's rows read :func:`said` of a fresh grade
and :func:`recorded` of a kept one, never a line of the output back.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise
from vc10.grading import feedback
from vc10.grading.feedback import overall
from vc10.grading.outcome import NOT_GRADED, PAGE_REFUSED, Cause, Outcome, TaskOutcome
from vc10.grading.platforms import gradescope


def _task_lines(task: TaskOutcome) -> list[str]:
    """A plain sentence first, then what the student can act on, then how it was graded and
    the figures for the instructor."""
    lines = ([task.summary] if task.summary else []) + list(task.output)
    if task.region:
        lines.append(f"Region: {task.region}.")
    if task.method:
        lines.append(f"Graded by: {task.method}.")
    return lines + [f"Details: {d}" for d in task.details]


def _lead(outcome: Outcome, task: TaskOutcome) -> str:
    """What a graded test's output in results.json says first: the page's refusal where that is
    its verdict, else the test's own first line."""
    if outcome.refused(task):
        return feedback.page_refused_task(outcome.webgl.judge, task.passed)
    lines = _task_lines(task)
    return lines[0] if lines else ""


def _not_graded(message: str) -> str:
    """results.json's output, and each test's, where the grade did not end graded (``message``: why)."""
    return overall.not_graded(message or "grading failed")


def first_line(text: str) -> str:
    """A grade's problem as summary.csv's cell: the first line of its output as it is (untrimmed,
    as the summary always wrote it)."""
    return text.split("\n", 1)[0]


def one_line(text: str) -> str:
    """A sentence as a one-line cell (summary.csv's, the worksheet's): its first line, trimmed (a
    message of several lines, a crash's, shows its first)."""
    return text.split("\n", 1)[0].strip()


@dataclass(frozen=True)
class Said:
    """What a grade's results.json says first, as fields (the class book's columns): ``tests``,
    each test's first line where it earns nothing; ``problem``, the grade's own first line where
    its exit code is not 0 (a bad hand-in, the grader's set-up, a stop). Neither holds the line
    that names the student (:func:`vc10.grading.feedback.overall.graded_for`)."""

    tests: dict[str, str] = field(default_factory=dict)
    problem: str = ""


def said(outcome: Outcome, exercise: Exercise = LIGHTING) -> Said:
    """What ``outcome``'s results.json (:func:`to_results`) says first, from the outcome's fields."""
    if outcome.graded:
        return Said({t.name: one_line(_lead(outcome, t)) for t in outcome.tasks if not outcome.counts(t)})
    words = _not_graded(outcome.message)
    return Said(dict.fromkeys(exercise.test_names, one_line(words)), first_line(words) if outcome.exit_code else "")


def recorded(causes: dict[str, Cause], judge: str) -> Said:
    """What results.json said first of each test, as a batch recorded its causes (causes.json,
    :func:`vc10.grading.outcome.read_causes`): a cause's sentence, a grade not made and the page's
    refusal (``judge``: results.json's ``extra_data.webgl_judge``) said as :func:`said` says them,
    but a refusal never says that the region itself was right (not recorded)."""
    out = {}
    for name, cause in causes.items():
        if cause.kind == PAGE_REFUSED:
            out[name] = feedback.page_refused_task(judge, False)
        elif cause.kind.startswith(NOT_GRADED + ":"):
            out[name] = one_line(_not_graded(cause.text))
        else:
            out[name] = one_line(cause.text)
    return Said(out)


def extra_data(outcome: Outcome, tests: dict[str, Any] | None = None) -> dict[str, Any]:
    """results.json's ``extra_data``: what the staff filter on (the status, whose fault, who
    judged the page, the memory), and each test's details (``tests``) where it was graded."""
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
    text = "\n".join(_task_lines(t))
    if outcome.refused(t):
        text = _lead(outcome, t) + "\n" + text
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
        res["extra_data"] = extra_data(outcome, {t.name: t.details for t in outcome.tasks})
        look = {t.name: t.human_look for t in outcome.tasks if t.human_look}
        if look:
            res["extra_data"]["human_look"] = look
        return res, 0
    words = _not_graded(outcome.message)
    tests = [
        gradescope.test_entry(
            name,
            0.0,
            rubric_weights.get(name, 0.0),
            False,
            words,
            tags=[exercise.test_tags[name]],
            visibility=vis.get(name, "visible"),
        )
        for name in exercise.test_names
    ]
    res = gradescope.results(tests, words, elapsed, visibility=vis.get("overall", "visible"))
    res["extra_data"] = extra_data(outcome)
    return res, outcome.exit_code
