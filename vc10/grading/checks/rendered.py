"""The render technique, shared by the shader tasks graded by their picture (tasks 2-4 of the
course's exercise): the student's own file with the other tasks' regions replaced by the course
solution's, rendered at every rubric time (and on a coded texture where the task asks for it)
against the solution's render. The verdict is the renders'; the task's function-level probe (a
test module's ``probe``), where it has one, says why, and where probe and render disagree the
test is flagged for a human look. A task without a probe is explained by rendering the
exercise's known mistakes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import moderngl
import numpy as np

from vc10.compare.general import Comparison
from vc10.compare.metrics import compare
from vc10.compare.tolerance import closeness
from vc10.core.shaders import ShaderSource
from vc10.errors import ShaderCompileError
from vc10.exercise.model import Exercise, Task
from vc10.grading import feedback
from vc10.grading.behaviour import Behaviour
from vc10.grading.checks.browser import verify_in_browser
from vc10.grading.handin.regions import RegionMap
from vc10.grading.handin.splicing import replace_region, splice_into_reference, splice_own_file
from vc10.grading.outcome import DIFFERS, Cause
from vc10.grading.probes import harness
from vc10.grading.probes.function import median
from vc10.grading.probes.harness import Finding
from vc10.grading.results import Evidence, TaskResult
from vc10.grading.workbench import Workbench


@dataclass(frozen=True)
class Probe:
    """A task's function-level probe: the expression its harness captures from the region, and
    ``run(ctx, source, exercise) -> Finding`` on the region spliced with that capture."""

    capture: str
    run: Callable[[moderngl.Context, ShaderSource, Exercise], Finding]


def grade(bench: Workbench, regions: RegionMap, task: Task, probe: Probe | None = None) -> TaskResult:
    """``task`` graded by its renders (the test of a task with no probe of its own)."""
    tr = bench.task_result(task, regions)
    with bench.compile_errors_in(tr, task):
        fill(bench, regions, tr, probe)
    return tr


def fill(bench: Workbench, regions: RegionMap, tr: TaskResult, probe: Probe | None = None) -> None:
    """The verdict of ``tr``'s task from its renders, explained by ``probe`` where there is one."""
    task = tr.task
    rubric = bench.rubric
    source, how = bench.subject(regions, task)
    bench.subjects[task] = source
    tr.method = f"rendered {how}"
    whole = source is regions.source
    spec = bench.exercise.task(task)
    renders, failures, nearness = render_all(bench, source, spec.coded_texture)
    tr.passed = not failures
    if rubric.verify_in_browser:
        verify_in_browser(bench, source, nearness, tr, failures)
    finding = None if whole or probe is None else explain(bench, regions, task, tr, probe)
    checked = checked_words(bench, renders)
    what = spec.topic or spec.name
    if tr.passed:
        tr.summary = feedback.render_passed(what, checked)
        if finding is not None and not finding.passed:
            found = hints(bench.exercise, task, finding)
            hint = found[0][1] if found else (finding.behaviour.does if finding.behaviour else "")
            tr.output.append(feedback.probe_wrong_render_right(hint))
            if finding.counterexample is not None:
                tr.show(finding.counterexample)
            tr.human_look = feedback.HUMAN_LOOK_PROBE_STRICTER
        return
    times = sorted({f"{t:g}" for t, *_ in failures})
    t, inp, c, exp, got = max(failures, key=lambda f: f[2].rms)
    found = hints(bench.exercise, task, finding) if finding is not None else []
    if finding is None and not whole:  # no probe for this task: the known mistakes, rendered
        diagnosed = diagnose(bench, task, failures)
        found = [diagnosed] if diagnosed else []
    nan = bench.nonfinite(source, t, inp)
    said = finding.behaviour if finding is not None and not finding.passed else None
    if found:
        tr.summary = feedback.sentence(found[0][1])
        tr.cause = Cause(f"mistake:{found[0][0]}", text=tr.summary)
    elif said is not None and (said.share > 0 or not nan):  # a NaN says more than "nothing fits"
        tr.summary, tr.change, tr.formulas = said.does, said.change, list(said.formulas)
        tr.cause = behaviour_cause(said)
        tr.output.append(said.change)
        tr.details.append(f"described: {100 * said.share:.1f} % of the function-level cases")
    elif nan:
        tr.summary = feedback.render_nan(what, nan, t)
        tr.cause = Cause("nan", text=tr.summary)
    elif spec.later_only_hint and "0" not in times:
        tr.summary = spec.later_only_hint
        tr.cause = Cause("later only", text=tr.summary)
    else:
        tr.summary = feedback.render_differs(what, times, where(exp, got))
        tr.cause = Cause(DIFFERS, text=tr.summary)
        if finding is not None and finding.passed:
            tr.output.append(feedback.probe_right_render_wrong(what, spec.defines))
            tr.human_look = feedback.HUMAN_LOOK_RENDER_STRICTER
    if finding is not None and finding.counterexample is not None:
        tr.show(finding.counterexample)
    tr.output += [feedback.also(h) for _, h in found[1:]]
    tr.output.append(feedback.picture_pointer(t, inp == "coded"))
    tr.details.append(f"differs in {len(failures)} of {checked}; worst at t = {t:g}{which(inp)}: {c.summary()}")
    label = f"{tr.name}, t = {t:g}{which(inp)}"
    tr.evidence.append(Evidence(label, exp, got))


Failure = tuple[float, str, Comparison, np.ndarray, np.ndarray]


def render_all(
    bench: Workbench, source: ShaderSource, coded: bool
) -> tuple[list[tuple[float, str]], list[Failure], dict[tuple[float, str], float]]:
    """``source`` against the reference: the real texture at every rubric time; the coded one
    at the front-lit time only (a texture lookup does not change with time, and that frame
    shows the most of every bauble; on the corpus every task-2 failure fails all six renders of
    both textures); and once at the page's canvas size (1200 x 900: so no region can do one thing
    inside the grading frame's pixels and another in the rest of the page's), at that time too."""
    rubric = bench.rubric
    renders = [(t, "real") for t in rubric.times]
    renders += [(rubric.times[-1], "coded")] if coded else []
    renders += [(rubric.times[-1], "page")] if tuple(bench.page_size) != tuple(rubric.size) else []
    failures: list[Failure] = []
    nearness: dict[tuple[float, str], float] = {}
    for t, inp in renders:
        exp, got = bench.reference_frame(t, inp), bench.frame(source, t, inp)
        c = compare(exp, got, rubric.tolerance)
        nearness[(t, inp)] = closeness(c, rubric.tolerance)
        if not c.passed:
            failures.append((t, inp, c, exp, got))
    return renders, failures, nearness


def which(inp: str) -> str:
    return {"coded": " (coded texture)", "page": " (the page's canvas size)"}.get(inp, "")


def checked_words(bench: Workbench, renders: list[tuple[float, str]]) -> str:
    times = bench.rubric.times
    out = f"{len(renders)} renders (t = {', '.join(f'{t:g}' for t in times)}"
    if any(inp == "coded" for _, inp in renders):
        out += f"; a coded texture at t = {times[-1]:g}"
    if any(inp == "page" for _, inp in renders):
        w, h = bench.page_size
        out += f"; the page's {w}x{h} canvas at t = {times[-1]:g}"
    return out + ")"


def explain(bench: Workbench, regions: RegionMap, task: int, tr: TaskResult, probe: Probe) -> Finding | None:
    """``probe`` run on the student's region (their own file with the solution's other regions,
    else their region in the course's structure); None where it cannot run (said in the details)."""
    capture = harness.capture_line(probe.capture)
    sources = [
        splice_own_file(regions, bench.ref_regions, task, capture),
        splice_into_reference(regions, bench.ref_regions, task, capture),
    ]
    for source in sources:
        if source is None:
            continue
        try:
            with bench.student_code(f"running your TASK {bench.exercise.task(task).label}) code on the probe's inputs"):
                finding = probe.run(bench.ctx, source, bench.exercise)
        except ShaderCompileError:
            continue
        tr.details.append(feedback.probe_said(finding.passed, finding.share_ok, finding.cause))
        return finding
    tr.details.append(feedback.PROBE_COULD_NOT_RUN_HERE)
    return None


def behaviour_cause(said: Behaviour) -> Cause:
    """What a region computes as a cause: its description's kind, with its parameters and the
    formulas it found (what tells one such description from another)."""
    params = dict(said.params) | {what: found for what, found, _ in said.formulas}
    return Cause(f"behaviour:{said.kind}", params, said.does)


def hints(exercise: Exercise, task: int, finding: Finding) -> list[tuple[str, str]]:
    """The known mistakes (name, hint) the probe recognised, in its order."""
    by_name = {m.name: m.hint for m in exercise.mistakes if m.task == task}
    return [(c, by_name[c]) for c in (finding.cause, *finding.also) if c and c in by_name]


def diagnose(bench: Workbench, task: int, failures: list) -> tuple[str, str] | None:
    """The first known mistake (name, hint) whose render matches the student's in every failing render."""
    for m in bench.exercise.mistakes:
        if m.task != task:
            continue
        wrong = replace_region(bench.ref_regions, task, m.body, f"mistake: {m.name}")
        if all(
            compare(bench.fixed_frame(wrong, t, inp), got, bench.rubric.tolerance).passed
            for t, inp, _, _, got in failures
        ):
            return m.name, m.hint
    return None


def where(expected: np.ndarray, obtained: np.ndarray) -> str:
    """Which part of the frame differs most, in words (top left, centre, ...)."""
    d = np.abs(expected[..., :3].astype(np.int16) - obtained[..., :3].astype(np.int16)).max(axis=-1)
    if not d.any():
        return "everywhere"
    ys, xs = np.nonzero(d > 8) if (d > 8).any() else np.nonzero(d)
    h, w = d.shape
    row = ("top", "middle", "bottom")[min(2, int(3 * median(ys) / h))]
    col = ("left", "centre", "right")[min(2, int(3 * median(xs) / w))]
    return "in the centre" if (row, col) == ("middle", "centre") else f"in the {row} {col}"
