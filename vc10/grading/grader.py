"""Grading: per-task verdicts for a student's submission, independent of the other tasks.

- Regions are found by the course's markers, or by what they define
  (``vc10.grading.handin.regions``); the output says which way each was found.
- Each task is graded by the test its exercise names (``Task.test``: a module of
  ``vc10.grading.checks``, or a module of the exercise's own), on a shared
  :class:`~vc10.grading.workbench.Workbench`; this module only combines their results.
- The exercise (``vc10.exercise``, the scene's) names the tasks, their markers, how each is
  graded and the known mistakes; nothing here spells a name of its own.
- Task 1 (Phong) is a **function-level** test: the student's ``computeDiffuseSpecIntens`` is run
  over a grid of inputs (``vc10.grading.probes.function``) and compared with float64 numpy for every accepted
  variant; if it cannot be isolated (signature changed), a render decides.
- Tasks 2-4 are graded by rendering **the student's own file** with the other tasks' regions
  replaced by the course solution's, at several times (back-lit, skybox turned, front-lit),
  against the solution's render; task 2 also with a **substituted** coded texture (u, v as red
  and green), so a flip shows even on symmetric art. Fallbacks, said in the output: the
  student's region inside the course's template structure, then the whole shader.
- Code outside the regions is checked on its own (``vc10.grading.checks.outside``): the student's
  file with all four regions the solution's must draw the solution's picture; where it does not,
  every task loses its credit and the lines that differ from the template are named.
- Task 3's JavaScript half (the tangent frame) runs sandboxed in V8 (``vc10.grading.checks.tangents``, ``vc10.grading.checks.jstask``).
- Why a task failed is said by its test's function-level probe (``vc10.grading.probes`` runs it):
  the student's region on controlled inputs, matched against the exercise's known mistakes;
  where probe and render disagree, the test is flagged for a human look. The words are
  ``vc10.grading.feedback``'s.

Everything here runs inside the sandboxed child (``vc10.grading.child``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import moderngl

from vc10.core.diskcache import AssetCache
from vc10.core.scene import Scene
from vc10.core.shaders import ShaderSource, check_interface
from vc10.errors import Diagnostic, ShaderCompileError, ShaderError
from vc10.exercise.model import Exercise
from vc10.grading import feedback
from vc10.grading.checks import outside as outside_test
from vc10.grading.checks.outside import errors_outside_tasks
from vc10.grading.feedback import overall
from vc10.grading.handin.regions import RegionMap, find_regions
from vc10.grading.handin.submission import Submission
from vc10.grading.outcome import Cause
from vc10.grading.results import GradeResult, TaskResult
from vc10.grading.rubric import Rubric
from vc10.grading.sandbox.phase import PhaseMark
from vc10.grading.webgl import GlslangRun, check_webgl1, start_glslang
from vc10.grading.workbench import Workbench

CHECKS = "vc10.grading.checks"


def test_module(name: str) -> ModuleType:
    """The test a task names (``Task.test``, ``JSTask.test``): a module of ``vc10.grading.checks``
    by its short name, or any module by its dotted path (an exercise's own test)."""
    return importlib.import_module(name if "." in name else f"{CHECKS}.{name}")


def tests_of(exercise: Exercise) -> dict[str, ModuleType]:
    """Every test the exercise names, by the name of the test in results.json."""
    found = {t.name: test_module(t.test) for t in exercise.tasks}
    if exercise.javascript is not None:
        found[exercise.javascript.name] = test_module(exercise.javascript.test)
    return found


class Grader:
    """Grades submissions on one workbench; reference renders are kept across submissions."""

    def __init__(
        self,
        ctx: moderngl.Context,
        scene: Scene,
        rubric: Rubric,
        work: Path,
        disk: AssetCache | None = None,
        gl_matrix: Path | None = None,
        v8: Any = None,
        phase: PhaseMark | None = None,
    ) -> None:
        """``v8``: a :class:`vc10.grading.sandbox.pageloop.V8Child` started already (the
        prestarted child starts one before its imports), for the tangent test to take;
        ``phase``: where the child says when the student's code runs (the workbench's)."""
        self.bench = Workbench(ctx, scene, rubric, work, disk, gl_matrix=gl_matrix, v8=v8, phase=phase)
        self.rubric = rubric
        self.exercise = self.bench.exercise
        self.tests = tests_of(self.exercise)

    def close(self) -> None:
        """What the workbench started (a browser, a V8 child no test took)."""
        self.bench.close()

    def grade(self, submission: Submission | ShaderSource) -> GradeResult:
        sub = submission if isinstance(submission, Submission) else Submission(submission)
        bench = self.bench
        bench.begin_grade()
        # The tangent test's loop starts now in V8, so it runs beside the shader tasks' renders.
        js = self.exercise.javascript
        pending = self.tests[js.name].begin(bench, sub, js) if js is not None else None
        glslang: GlslangRun | None = None
        try:
            glslang = start_glslang(sub.fragment)  # beside the renders: read at the end
            return self._grade(sub, glslang, pending)
        finally:
            if pending is not None:
                pending.close()
            if glslang is not None:  # waited for, its folder removed, whatever happened
                glslang.output()

    def _grade(self, sub: Submission, glslang: GlslangRun | None, pending: Any) -> GradeResult:
        bench = self.bench
        student = sub.fragment
        exercise = self.exercise
        regions = find_regions(student, exercise)
        result = GradeResult(tasks=[], regions={t.name: regions.describe(t.number) for t in exercise.tasks})
        result.notes += list(sub.notes)
        try:
            result.notes += check_interface(student, exercise.fragment_role, exercise)
        except ShaderError as exc:
            result.notes.append(str(exc))
        try:
            bench.compiles(student)
            whole_ok = True
        except ShaderCompileError as exc:
            whole_ok = False
            result.compile_errors = exc.diagnostics or [Diagnostic("", None, str(exc))]
        outside_errors = [] if whole_ok else errors_outside_tasks(regions, result.compile_errors)
        outside = outside_test.check(bench, regions, bool(outside_errors))
        if outside.lines:
            result.notes.append(
                feedback.outside_note(overall.lines(outside.lines), student.label, outside.harmful, outside.checked)
            )
        for task in exercise.tasks:  # the JavaScript task last, below: V8 keeps a large reservation
            if outside_errors:
                tr = bench.task_result(task, regions)
                tr.summary = feedback.COMPILE_OUTSIDE
                tr.output += [f"  {d}" for d in outside_errors]
                result.tasks.append(tr)
                continue
            grade: Callable[[Workbench, RegionMap, Any], TaskResult] = self.tests[task.name].grade
            tr = grade(bench, regions, task)
            if outside.harmful:
                msg = feedback.outside_harmful(overall.lines(outside.lines), student.label)
                if tr.human_look == feedback.HUMAN_LOOK_RENDER_STRICTER:  # the outside code explains the render
                    tr.human_look, tr.passed = "", True
                    tr.output = [o for o in tr.output if not o.startswith(feedback.PROBE_RIGHT_PREFIX)]
                tr.output.insert(0, feedback.REGION_RIGHT if tr.passed else feedback.render_said(tr.summary))
                tr.passed, tr.summary = False, msg
                tr.cause = Cause("outside harmful", text=msg)
                if outside.comparison is not None:
                    tr.details.append(f"outside-code check: {outside.comparison.summary()}")
            result.tasks.append(tr)
        result.notes += self._nan_note(bench.subjects)
        result.webgl = check_webgl1(student, run=glslang)
        if not whole_ok:  # without the browser, Mesa's compile of the whole file stands for the page's
            mesa = [d for d in result.compile_errors if ": error" in str(d)] or result.compile_errors
            result.webgl.findings += mesa
        self._endless_loops(regions, result)
        bench.close()  # a verification's browser: V8 refuses to run beside its event loop
        if exercise.javascript is not None:
            js = self.tests[exercise.javascript.name].grade(bench, pending)
            result.tasks.insert(exercise.test_names.index(exercise.javascript.name), js)
        return result

    def _endless_loops(self, regions: RegionMap, result: GradeResult) -> None:
        """A loop that never ends hangs the student's browser (llvmpipe cuts it short and draws
        on): the task whose region holds it gets no credit, every shader task if it is outside."""
        student = regions.source
        for loop in result.webgl.loops:
            line = loop.line if loop.file == student.label else None
            inside = [
                n
                for n, r in regions.regions.items()
                if line is not None
                and student.file_line(r.first_line) <= line <= student.file_line(r.last_line(student))
            ]
            for tr in result.tasks:
                if tr.javascript or (inside and tr.task not in inside):
                    continue
                label = self.exercise.task(tr.task).label if inside else None
                tr.output.insert(0, feedback.LOOP_MASKED if tr.passed else feedback.render_said(tr.summary))
                tr.passed = False
                tr.summary = feedback.endless_loop(label, loop.place)
                tr.cause = Cause("endless loop", text=tr.summary)

    def _nan_note(self, subjects: dict[int, ShaderSource]) -> list[str]:
        """NaN or Inf in the renders of the student's code (each task's subject) at the front-lit
        time: the render each task's verdict is made from, counted as it was drawn."""
        t = self.rubric.times[-1]
        counts = {n: self.bench.nonfinite(src, t, "real") for n, src in subjects.items()}
        bad = {n: c for n, c in counts.items() if c}
        if not bad:
            return []
        size = self.rubric.size[0] * self.rubric.size[1]
        every = len(bad) == len(counts) and len(counts) > 1
        labels = [] if every else [self.exercise.task(n).label for n in sorted(bad)]
        return [overall.nan_note(t, max(bad.values()), size, labels)]
