"""Grading: per-task verdicts for a student's submission, independent of the other tasks.

- Regions are found by the course's markers, or by what they define (``vc10.grading.tasks``); the
  output says which way each was found.
- The exercise (``vc10.exercise``, the scene's) names the tasks, their markers, how each is
  graded and the known mistakes; nothing here spells a name of its own.
- Task 1 (Phong) is a **function-level** test: the student's ``computeDiffuseSpecIntens`` is run
  over a grid of inputs (``vc10.grading.probe``) and compared with float64 numpy for every accepted
  variant; if it cannot be isolated (signature changed), a render decides.
- Tasks 2-4 are graded by rendering **the student's own file** with the other tasks' regions
  replaced by the course solution's, at several times (back-lit, skybox turned, front-lit),
  against the solution's render; task 2 also with a **substituted** coded texture (u, v as red
  and green), so a flip shows even on symmetric art. Fallbacks, said in the output: the
  student's region inside the course's template structure, then the whole shader.
- Code outside the regions is checked on its own (``vc10.grading.outside_test``): the student's
  file with all four regions the solution's must draw the solution's picture; where it does not,
  every task loses its credit and the lines that differ from the template are named.
- Task 3's JavaScript half (the tangent frame) runs sandboxed in V8 (``vc10.grading.tangent_test``,
  ``vc10.grading.jstask``).
- Why a task failed is said by its function-level probe (``vc10.grading.probes``): the student's
  region on controlled inputs, matched against the exercise's known mistakes; where probe and
  render disagree, the test is flagged for a human look. The words are ``vc10.grading.feedback``'s.

Everything here runs inside the sandboxed child (``vc10.grading.sandbox``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import moderngl
import numpy as np

from vc10.compare.metrics import Comparison, compare
from vc10.compare.tolerance import closeness
from vc10.core.diskcache import AssetCache
from vc10.core.framecache import cached_arrays
from vc10.core.images import nonfinite_pixels, save_png, to_rgba8
from vc10.core.render import Renderer, RenderOptions
from vc10.core.scene import Scene
from vc10.core.shaders import ShaderSource, check_interface, compile_program, load_shader
from vc10.errors import ShaderCompileError, ShaderError, Vc10Error
from vc10.grading import feedback, jstask, probe, tangent_test
from vc10.grading.outside_test import check_outside, errors_outside_tasks, line_of
from vc10.grading.probes.harness import Finding
from vc10.grading.results import Evidence, GradeResult, TaskResult  # noqa: F401  (vc10.grading.grader's names stay)
from vc10.grading.rubric import DEFAULT_RUBRIC, Rubric, load_rubric  # noqa: F401  (vc10.grading.grader's names stay)
from vc10.grading.submission import Submission
from vc10.grading.tasks import (
    RegionMap,
    find_regions,
    replace_region,
    splice_into_reference,
    splice_own_file,
)
from vc10.grading.webgl import ENDLESS, GlslangRun, check_webgl1, start_glslang

# --- the grader -------------------------------------------------------------------------------


class Grader:
    """Grades submissions on one context; reference renders are cached across submissions."""

    def __init__(
        self,
        ctx: moderngl.Context,
        scene: Scene,
        rubric: Rubric,
        work: Path,
        disk: AssetCache | None = None,
        gl_matrix: Path | None = None,
        v8: Any = None,
    ) -> None:
        """``v8``: a :class:`vc10.grading.pageloop.V8Child` started already (the prestarted
        child starts one before its imports), for the tangent test to take."""
        self.ctx = ctx
        self.gl_matrix = gl_matrix or jstask.gl_matrix_path()  # the preflight's copy; else where npm put it
        self.rubric = rubric
        # The sky is the same for the student and the reference (no student writes the skybox
        # shader), and without antialiasing no bauble pixel blends with it: skipping the pass
        # leaves every compared difference as it was (the corpus' verdicts are the proof).
        self.scene = scene.with_(size=rubric.size, skybox=rubric.antialiasing != "none")
        self.exercise = scene.exercise
        self.work = work
        self.renderer = Renderer(ctx, disk=disk)
        self.reference = load_shader(rubric.reference)
        self.ref_regions = find_regions(self.reference, self.exercise)
        missing = [
            t.label
            for t in self.exercise.tasks
            if not (t.number in self.ref_regions.regions and self.ref_regions.regions[t.number].by_markers)
        ]
        if missing:
            raise ShaderError(
                f"{rubric.reference}: the reference shader needs the course's markers for "
                f"every task; missing or damaged: {', '.join(missing)}"
            )
        self.template = find_regions(load_shader(rubric.template), self.exercise)
        self.vertex = load_shader(self.scene.vertex_shader)
        # Rendered in float and stored as the canvas stores it (RGBA8: vc10.core.images.to_rgba8),
        # so one render of each subject gives its pixels and its NaN/Inf count, and every program
        # is compiled for one framebuffer format only.
        self.options = RenderOptions(aa=rubric.antialiasing, format="rgba32f")  # type: ignore[arg-type]
        self._fixed_frames: dict[tuple, np.ndarray] = {}
        self._nonfinite: dict[tuple, int] = {}  # (source digest, t, inputs) -> NaN/Inf pixels of its render
        self._frames: dict[tuple, np.ndarray] = {}  # this grade's frames of the student's sources
        self.cases = probe.phong_cases()
        self.coded = self._coded_texture()
        self._tangent_inputs: jstask.TangentInputs | None = None
        self._browser_renderer: Any = None  # vc10.browser.chromium.BrowserRenderer, started on demand
        self._tangents: Any = None  # the tangent test under way (vc10.grading.tangent_test.Pending)
        self._v8 = v8

    def _coded_texture(self) -> Path:
        """Substituted base colour: red = u, green = v, so any flip or swap changes the picture.

        Kept in the disk cache's folder and used again while it decodes to exactly this array
        (a PNG encode is most of a Grader's set-up); written again where it does not."""
        n = 256
        v, u = np.mgrid[0:n, 0:n] / (n - 1)
        img = np.round(np.stack([u, v, 0.5 + 0 * u, 1 + 0 * u], -1) * 255).astype(np.uint8)
        disk = self.renderer.cache.disk
        path = (disk.root if disk is not None else self.work) / f"coded_uv_{n}.png"
        try:
            if path.is_file() and np.array_equal(self.renderer.cache.decoded(path), img):
                return path
        except Vc10Error:
            pass  # damaged: written again below
        try:
            return save_png(path, img)
        except OSError:  # a read-only cache folder
            return save_png(self.work / path.name, img)

    def _scene(self, source: ShaderSource, inputs: str) -> Scene:
        """The grading scene drawn with ``source``, on the real or the coded texture."""
        scene = self.scene.with_(fragment_shader=self._source_file(source))
        return scene.with_(base_color=self.coded) if inputs == "coded" else scene

    def _frame(self, source: ShaderSource, t: float, inputs: str) -> np.ndarray:
        """The RGBA8 frame of ``source``; its NaN/Inf pixels are counted in ``_nonfinite``. One
        text draws one picture: a source drawn already in this grade (two tasks' subjects are
        one file where the student's regions are the solution's), or the reference's own, is
        not drawn again."""
        key = (source.digest, t, inputs)
        if source.digest == self.reference.digest:
            return self._fixed_frame(source, t, inputs)
        if key not in self._frames:
            drawn = self._draw(self._scene(source, inputs), t)
            self._frames[key], self._nonfinite[key] = drawn["rgba8"], int(drawn["nonfinite"])
        return self._frames[key]

    def _draw(self, scene: Scene, t: float) -> dict[str, np.ndarray]:
        """One float render: the canvas' RGBA8 pixels and how many pixels are NaN or Inf."""
        frame = self.renderer.render(scene, t, self.options)
        return {"rgba8": to_rgba8(frame), "nonfinite": np.array(nonfinite_pixels(frame))}

    def _fixed_frame(self, source: ShaderSource, t: float, inputs: str) -> np.ndarray:
        """Frames of sources that do not change between submissions (the reference, the known
        mistakes), rendered once per grader and kept on disk (``vc10.core.framecache``)."""
        key = (source.digest, t, inputs)
        if key not in self._fixed_frames:  # and across processes, in the disk cache
            disk, scene = self.renderer.cache.disk, self._scene(source, inputs)
            found = cached_arrays(
                self.renderer, disk, scene, t, self.options, lambda: self._draw(scene, t), "rgba8 (to_rgba8), nonfinite"
            )
            self._fixed_frames[key] = found["rgba8"]
            self._nonfinite[key] = int(found["nonfinite"])
        return self._fixed_frames[key]

    def close(self) -> None:
        """The browser, if a verification started one, and a V8 child no test took (the GL
        objects go with the context)."""
        if self._browser_renderer is not None:
            self._browser_renderer.close()
            self._browser_renderer = None
        if self._v8 is not None:
            self._v8.close()
            self._v8 = None

    def take_v8(self) -> Any:
        """The V8 child started for this grade, if any, with this grader's gl-matrix and alive."""
        v8, self._v8 = self._v8, None
        if v8 is not None and (v8.gl_matrix != self.gl_matrix or v8.proc.poll() is not None):
            v8.close()
            return None
        return v8

    def _compiles(self, source: ShaderSource) -> None:
        compile_program(self.ctx, self.vertex, source).release()

    def grade(self, submission: Submission | ShaderSource) -> GradeResult:
        sub = submission if isinstance(submission, Submission) else Submission(submission)
        # The tangent test's loop starts now in V8, so it runs beside the shader tasks' renders.
        js = self.exercise.javascript
        self._tangents = (
            tangent_test.begin_tangents(self, sub, self.rubric.weights.get(js.name, 0.0)) if js is not None else None
        )
        self._glslang: GlslangRun | None = None
        try:
            return self._grade(sub)
        finally:
            if self._tangents is not None:
                self._tangents.close()
            if self._glslang is not None:  # waited for, its folder removed, whatever happened
                self._glslang.output()
            self._tangents = self._glslang = None

    def _grade(self, sub: Submission) -> GradeResult:
        student = sub.fragment
        exercise = self.exercise
        regions = find_regions(student, exercise)
        self._subjects: dict[int, ShaderSource] = {}  # what each render task's verdict was drawn from
        self._frames = {}
        self._glslang = glslang = start_glslang(student)  # beside the renders: read at the end
        result = GradeResult(tasks=[], regions={t.name: regions.describe(t.number) for t in exercise.tasks})
        result.notes += list(sub.notes)
        try:
            result.notes += check_interface(student, "bauble.frag", exercise)
        except ShaderError as exc:
            result.notes.append(str(exc))
        try:
            self._compiles(student)
            whole_ok = True
        except ShaderCompileError as exc:
            whole_ok = False
            result.compile_errors = exc.diagnostics or [str(exc)]
        outside_errors = [] if whole_ok else errors_outside_tasks(regions, result.compile_errors)
        outside = check_outside(self, regions, bool(outside_errors))
        if outside.lines:
            result.notes.append(
                feedback.outside_note(_lines(outside.lines), student.label, outside.harmful, outside.checked)
            )
        for task in exercise.tasks:  # the JavaScript task last, below: V8 keeps a large reservation
            n, name = task.number, task.name
            tr = TaskResult(
                task=n,
                name=name,
                max_score=self.rubric.weights.get(name, 0.0),
                tag=exercise.test_tags[name],
                region=regions.describe(n),
            )
            if outside_errors:
                tr.summary = feedback.COMPILE_OUTSIDE
                tr.output += [f"  {d}" for d in outside_errors]
                result.tasks.append(tr)
                continue
            try:
                if task.check == "probe":
                    self._grade_phong(regions, tr)
                else:
                    self._grade_render(regions, n, tr)
            except ShaderCompileError as exc:
                tr.passed = False
                tr.summary = feedback.compile_in_region(task.label)
                tr.output += [f"  {d}" for d in (exc.diagnostics or [str(exc)])]
            if outside.harmful:
                msg = feedback.outside_harmful(_lines(outside.lines), student.label)
                if tr.human_look == feedback.HUMAN_LOOK_RENDER_STRICTER:  # the outside code explains the render
                    tr.human_look, tr.passed = "", True
                    tr.output = [o for o in tr.output if not o.startswith(feedback.PROBE_RIGHT_PREFIX)]
                tr.output.insert(0, feedback.REGION_RIGHT if tr.passed else feedback.render_said(tr.summary))
                tr.passed, tr.summary = False, msg
                if outside.comparison is not None:
                    tr.details.append(f"outside-code check: {outside.comparison.summary()}")
            result.tasks.append(tr)
        result.notes += self._nan_note(self._subjects)
        result.webgl = check_webgl1(student, run=glslang)
        self._endless_loops(regions, result)
        self.close()  # a verification's browser: V8 refuses to run beside its event loop
        if exercise.javascript is not None:
            js = tangent_test.grade_tangents(self, self._tangents)
            result.tasks.insert(exercise.test_names.index(exercise.javascript.name), js)
        return result

    def _endless_loops(self, regions: RegionMap, result: GradeResult) -> None:
        """A loop that never ends hangs the student's browser (llvmpipe cuts it short and draws
        on): the task whose region holds it gets no credit, every shader task if it is outside."""
        student = regions.source
        for finding in result.webgl.findings:
            if ENDLESS not in finding:
                continue
            line = line_of(finding, student.label)
            inside = [
                n
                for n, r in regions.regions.items()
                if line is not None
                and student.file_line(r.first_line) <= line <= student.file_line(r.last_line(student))
            ]
            js = self.exercise.javascript
            for tr in result.tasks:
                if (js is not None and tr.name == js.name) or (inside and tr.task not in inside):
                    continue
                where = (
                    f"your TASK {self.exercise.task(tr.task).label}) code"
                    if inside
                    else "your code outside the task regions"
                )
                tr.output.insert(0, feedback.LOOP_MASKED if tr.passed else feedback.render_said(tr.summary))
                tr.passed = False
                tr.summary = feedback.endless_loop(where, finding.split(": ", 1)[0])

    def _subject(self, regions: RegionMap, task: int) -> tuple[ShaderSource, str]:
        """What to render for ``task``: the student's own file with the solution's other regions;
        else their region in the course's structure; else their whole shader (saying which)."""
        label = self.exercise.task(task).label
        student = regions.source
        candidates: list[tuple[ShaderSource | None, str]] = [
            (
                splice_own_file(regions, self.ref_regions, task),
                "your file, with the other tasks' regions replaced by the course solution's",
            ),
            (
                splice_into_reference(regions, self.ref_regions, task),
                f"your TASK {label}) region inside the course's template structure",
            ),
            (student, "your whole shader, so other tasks' mistakes may show here too"),
        ]
        why: list[str] = []
        region = regions.regions.get(task)
        span = (
            (student.file_line(region.first_line), student.file_line(region.last_line(student))) if region else (0, -1)
        )
        last_error: ShaderCompileError | None = None
        for source, how in candidates:
            if source is None:
                continue
            try:
                self._compiles(source)
                return source, how + (f" ({'; '.join(why)})" if why else "")
            except ShaderCompileError as exc:
                mine = [d for d in exc.diagnostics if span[0] <= (line_of(d, student.label) or -1) <= span[1]]
                if mine:
                    raise ShaderCompileError(str(exc), mine) from None
                why.append(f"{how.split(',')[0]} did not compile: {exc.diagnostics[0] if exc.diagnostics else exc}")
                last_error = exc
        if region is None:
            why.insert(0, f"its region was {regions.describe(task)}")
        assert last_error is not None
        raise ShaderCompileError(str(last_error), last_error.diagnostics or ["; ".join(why)])

    def _nan_note(self, subjects: dict[int, ShaderSource]) -> list[str]:
        """NaN or Inf in the renders of the student's code (each task's subject) at the front-lit
        time: the render each task's verdict is made from, counted as it was drawn."""
        t = self.rubric.times[-1]
        counts = {n: self._nonfinite.get((src.digest, t, "real"), 0) for n, src in subjects.items()}
        bad = {n: c for n, c in counts.items() if c}
        if not bad:
            return []
        size = self.rubric.size[0] * self.rubric.size[1]
        worst = max(bad.values())
        where = (
            ""
            if len(bad) == len(counts) and len(counts) > 1
            else f" (in the render of your TASK {', '.join(self.exercise.task(n).label + ')' for n in sorted(bad))} code)"
        )
        return [
            f"at t = {t:g} your shader writes NaN or Inf at {worst} pixels "
            f"({100 * worst / size:.2f} % of the frame){where}; a browser shows them as "
            "black or undefined colours. Typical causes: normalize() of a zero vector, "
            "pow() of a negative base, division by zero."
        ]

    # -- task 1 ----------------------------------------------------------------------------
    def _grade_phong(self, regions: RegionMap, tr: TaskResult) -> None:
        from vc10.grading.phong_test import grade_phong

        grade_phong(self, regions, tr)

    # -- tasks 2-4 ---------------------------------------------------------------------------
    def _grade_render(self, regions: RegionMap, task: int, tr: TaskResult) -> None:
        """The verdict is the renders'; the task's probe (if it has one) explains it."""
        source, how = self._subject(regions, task)
        self._subjects[task] = source
        tr.method = f"rendered {how}"
        whole = source is regions.source
        spec = self.exercise.task(task)
        # The real texture at every time; the coded one at the front-lit time only: a texture
        # lookup does not change with time, and that frame shows the most of every bauble (on
        # the corpus every task-2 failure fails all six renders of both textures; two renders of
        # the twelve a grade made are saved).
        renders = [(t, "real") for t in self.rubric.times]
        renders += [(self.rubric.times[-1], "coded")] if spec.coded_texture else []
        failures: list[tuple[float, str, Comparison, np.ndarray, np.ndarray]] = []
        nearness: dict[tuple[float, str], float] = {}
        for t, inp in renders:
            exp, got = self._fixed_frame(self.reference, t, inp), self._frame(source, t, inp)
            c = compare(exp, got, self.rubric.tolerance)
            nearness[(t, inp)] = closeness(c, self.rubric.tolerance)
            if not c.passed:
                failures.append((t, inp, c, exp, got))
        tr.passed = not failures
        if self.rubric.verify_in_browser:
            self._verify_in_browser(source, nearness, tr, failures)
        finding = None if whole else self._explain(regions, task, tr)
        checked = f"{len(renders)} renders (t = {', '.join(f'{t:g}' for t in self.rubric.times)}"
        checked += f"; a coded texture at t = {self.rubric.times[-1]:g})" if spec.coded_texture else ")"
        what = spec.topic or spec.name
        if tr.passed:
            tr.summary = feedback.render_passed(what, checked)
            if finding is not None and not finding.passed:
                hints = self._hints(task, finding)
                tr.output.append(feedback.probe_wrong_render_right(finding.counterexample, hints[0] if hints else ""))
                tr.human_look = feedback.HUMAN_LOOK_PROBE_STRICTER
            return
        times = sorted({f"{t:g}" for t, *_ in failures})
        t, inp, c, exp, got = max(failures, key=lambda f: f[2].rms)
        hints = self._hints(task, finding) if finding is not None else []
        if finding is None and not whole:  # no probe for this task: the known mistakes, rendered
            hint = self._diagnose(task, failures)
            hints = [hint] if hint else []
        nan = self._nonfinite.get((source.digest, t, inp), 0)
        example_led = False
        if hints:
            tr.summary = feedback.sentence(hints[0])
        elif nan:
            tr.summary = feedback.render_nan(what, nan, t)
        elif finding is not None and not finding.passed and finding.counterexample:
            tr.summary, example_led = feedback.sentence(finding.counterexample), True
        elif spec.later_only_hint and "0" not in times:
            tr.summary = spec.later_only_hint
        else:
            tr.summary = feedback.render_differs(what, times, _where(exp, got))
            if finding is not None and finding.passed:
                tr.output.append(feedback.probe_right_render_wrong(what, spec.defines))
                tr.human_look = feedback.HUMAN_LOOK_RENDER_STRICTER
        if finding is not None and finding.counterexample and not example_led:
            tr.output.append(feedback.counterexample(finding.counterexample))
        tr.output += [feedback.also(h) for h in hints[1:]]
        tr.output.append(feedback.picture_pointer(t, inp == "coded"))
        tr.details.append(
            f"differs in {len(failures)} of {checked}; worst at t = {t:g}"
            f"{' (coded texture)' if inp == 'coded' else ''}: {c.summary()}"
        )
        label = f"{tr.name}, t = {t:g}{' (coded texture)' if inp == 'coded' else ''}"
        tr.evidence.append(Evidence(label, exp, got, finding.counterexample if finding else ""))

    def _explain(self, regions: RegionMap, task: int, tr: TaskResult) -> Finding | None:
        from vc10.grading.probes.explain import explain

        return explain(self, regions, task, tr)

    def _hints(self, task: int, finding: Finding) -> list[str]:
        from vc10.grading.probes.explain import hints

        return hints(self.exercise, task, finding)

    def _verify_in_browser(
        self, source: ShaderSource, nearness: dict[tuple[float, str], float], tr: TaskResult, failures: list
    ) -> None:
        from vc10.grading.verify import verify_in_browser

        verify_in_browser(self, source, nearness, tr, failures)

    def _source_file(self, source: ShaderSource) -> Path:
        path = self.work / f"src-{source.digest[:16]}.frag"
        if not path.exists():
            path.write_text(source.glsl_body(), encoding="utf-8")
        return path

    def _diagnose(self, task: int, failures) -> str | None:
        for m in self.exercise.mistakes:
            if m.task != task:
                continue
            wrong = replace_region(self.ref_regions, task, m.body, f"mistake: {m.name}")
            if all(
                compare(self._fixed_frame(wrong, t, inp), got, self.rubric.tolerance).passed
                for t, inp, _, _, got in failures
            ):
                return m.hint
        return None


def _lines(ranges: str) -> str:
    return ("line " if "," not in ranges and "-" not in ranges else "lines ") + ranges if ranges else ""


def _where(expected: np.ndarray, obtained: np.ndarray) -> str:
    """Which part of the frame differs most, in words (top left, centre, ...)."""
    d = np.abs(expected[..., :3].astype(np.int16) - obtained[..., :3].astype(np.int16)).max(axis=-1)
    if not d.any():
        return "everywhere"
    ys, xs = np.nonzero(d > 8) if (d > 8).any() else np.nonzero(d)
    h, w = d.shape
    row = ("top", "middle", "bottom")[min(2, int(3 * probe.median(ys) / h))]
    col = ("left", "centre", "right")[min(2, int(3 * probe.median(xs) / w))]
    return "in the centre" if (row, col) == ("middle", "centre") else f"in the {row} {col}"
