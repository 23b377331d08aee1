"""Grading: per-task verdicts for a student's fragment shader, independent of the other tasks.

- Task 1 (Phong) is a **function-level** test: the student's ``computeDiffuseSpecIntens`` is run
  over a grid of inputs (``vc10.probe``) and compared with float64 numpy for every accepted
  variant; if it cannot be isolated (signature changed), the spliced render decides.
- Tasks 2-4 are graded by **region splicing** (``vc10.tasks``): the student's ``TASK n`` region
  inside the course solution, rendered at several times (back-lit, skybox turned, front-lit) and
  compared with the solution's render; task 2 also with a **substituted** coded texture (u, v as
  red and green), so a flip shows even on symmetric art. Without markers, or when the splice does
  not compile for reasons outside the student's region, the whole shader is graded instead (and
  the output says so).
- A failing task is matched against known mistakes (``vc10.tasks.MISTAKES``) to name a likely cause.

Everything here runs inside the sandboxed child (``vc10.sandbox``); it never executes a
submission, it only compiles it as GLSL.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import moderngl
import numpy as np

from . import probe
from .compare import Comparison, Tolerance, compare
from .errors import ShaderCompileError, ShaderError
from .render import RenderOptions, Renderer
from .scene import Scene, shader_path
from .shaders import ShaderSource, check_interface, compile_program, load_shader
from .tasks import MISTAKES, TASKS, SpliceError, regions, replace_region, splice

DEFAULT_RUBRIC = Path(__file__).with_name("rubric_default.toml")


@dataclass(frozen=True)
class Rubric:
    """What counts, how much, and how strictly (``rubric_default.toml`` documents each key)."""

    reference: Path
    weights: dict[str, float]
    times: tuple[float, ...] = (0.0, 3.0, 6.3)
    size: tuple[int, int] = (480, 360)
    antialiasing: str = "none"
    webgl: str = "warn"
    timeout_s: float = 60.0
    memory_mb: int = 4096
    exponents: tuple[float, ...] = (50.0,)
    accept_gated: bool = True
    phong_tolerance: float = 2e-3
    phong_relative: float = 5e-3
    phong_min_share: float = 0.995
    tolerance: Tolerance = field(default_factory=lambda: Tolerance(max_failing=0.001, max_rms=2.0,
                                                                   max_mean_shift=0.5, max_local_shift=2.0))


def load_rubric(path: str | Path | None = None) -> Rubric:
    """Read a rubric TOML (the default when ``path`` is None), merged over the defaults."""
    path = Path(path) if path else DEFAULT_RUBRIC
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ShaderError(f"{path}: no such rubric file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ShaderError(f"{path}: not valid TOML ({exc})") from None
    base = tomllib.loads(DEFAULT_RUBRIC.read_text(encoding="utf-8")) if path != DEFAULT_RUBRIC else {}
    merged = {**base, **data}
    for table in ("weights", "phong", "tolerance"):
        merged[table] = {**base.get(table, {}), **data.get(table, {})}
    ref = str(merged.get("reference", "solution.frag"))
    ref_path = (path.parent / ref) if (path.parent / ref).is_file() else shader_path(ref)
    unknown = set(merged["weights"]) - set(TASKS.values())
    if unknown:
        raise ShaderError(f"{path}: unknown tasks in [weights]: {sorted(unknown)}; use {list(TASKS.values())}")
    ph = merged["phong"]
    return Rubric(
        reference=ref_path, weights={k: float(v) for k, v in merged["weights"].items()},
        times=tuple(float(t) for t in merged.get("times", (0.0, 3.0, 6.3))),
        size=tuple(int(v) for v in merged.get("size", (480, 360))),  # type: ignore[arg-type]
        antialiasing=str(merged.get("antialiasing", "none")), webgl=str(merged.get("webgl", "warn")),
        timeout_s=float(merged.get("timeout_s", 60)), memory_mb=int(merged.get("memory_mb", 4096)),
        exponents=tuple(float(e) for e in ph.get("exponents", (50,))),
        accept_gated=bool(ph.get("accept_gated", True)), phong_tolerance=float(ph.get("tolerance", 2e-3)),
        phong_relative=float(ph.get("relative", 5e-3)), phong_min_share=float(ph.get("min_share", 0.995)),
        tolerance=replace(Tolerance(), **merged["tolerance"]),
    )


@dataclass
class Evidence:
    """An image triple for the report: where the student's frame differs most."""

    label: str
    expected: np.ndarray
    obtained: np.ndarray


@dataclass
class TaskResult:
    task: int
    name: str
    max_score: float
    passed: bool = False
    method: str = ""
    output: list[str] = field(default_factory=list)
    evidence: list[Evidence] = field(default_factory=list)

    @property
    def score(self) -> float:
        return self.max_score if self.passed else 0.0


@dataclass
class GradeResult:
    tasks: list[TaskResult]
    notes: list[str] = field(default_factory=list)
    compile_errors: list[str] = field(default_factory=list)

    @property
    def score(self) -> float:
        return sum(t.score for t in self.tasks)


# --- the grader -------------------------------------------------------------------------------

class Grader:
    """Grades fragment shaders on one context; reference renders are cached across submissions."""

    def __init__(self, ctx: moderngl.Context, scene: Scene, rubric: Rubric, work: Path) -> None:
        self.ctx = ctx
        self.rubric = rubric
        self.scene = scene.with_(size=rubric.size, skybox=True)
        self.work = work
        self.renderer = Renderer(ctx)
        self.reference = load_shader(rubric.reference)
        self.vertex = load_shader(self.scene.vertex_shader)
        # Graded as the canvas shows it (RGBA8, clamped); NaN/Inf are looked for in float frames.
        self.options = RenderOptions(aa=rubric.antialiasing, format="rgba8")  # type: ignore[arg-type]
        self.float_options = RenderOptions(aa=rubric.antialiasing, format="rgba32f")  # type: ignore[arg-type]
        self._fixed_frames: dict[tuple, np.ndarray] = {}
        self.cases = probe.phong_cases()
        self.coded = self._coded_texture()

    def _coded_texture(self) -> Path:
        """Substituted base colour: red = u, green = v, so any flip or swap changes the picture."""
        from .images import save_png
        n = 256
        v, u = np.mgrid[0:n, 0:n] / (n - 1)
        img = np.stack([u, v, 0.5 + 0 * u, 1 + 0 * u], -1)
        return save_png(self.work / "coded_uv.png", np.round(img * 255).astype(np.uint8))

    def _frame(self, source: ShaderSource, t: float, inputs: str, options: RenderOptions | None = None) -> np.ndarray:
        path = self.work / f"src-{source.digest[:16]}.frag"
        if not path.exists():
            path.write_text(source.glsl_body(), encoding="utf-8")
        scene = self.scene.with_(fragment_shader=path)
        if inputs == "coded":
            scene = scene.with_(base_color=self.coded)
        return self.renderer.render(scene, t, options or self.options)

    def _fixed_frame(self, source: ShaderSource, t: float, inputs: str) -> np.ndarray:
        """Frames of sources that do not change between submissions (the reference, the known
        mistakes), rendered once per grader."""
        key = (source.digest, t, inputs)
        if key not in self._fixed_frames:
            self._fixed_frames[key] = self._frame(source, t, inputs)
        return self._fixed_frames[key]

    def grade(self, student: ShaderSource) -> GradeResult:
        result = GradeResult(tasks=[])
        try:
            result.notes += check_interface(student, "bauble.frag")
        except ShaderError as exc:
            result.notes.append(str(exc))
        try:
            compile_program(self.ctx, self.vertex, student).release()
            whole_ok = True
        except ShaderCompileError as exc:
            whole_ok = False
            result.compile_errors = exc.diagnostics or [str(exc)]
        if whole_ok:
            result.notes += self._nan_check(student)
        outside = [] if whole_ok else errors_outside_tasks(student, result.compile_errors)
        for n, name in TASKS.items():
            weight = self.rubric.weights.get(name, 0.0)
            tr = TaskResult(task=n, name=name, max_score=weight)
            if outside:  # an error outside every task region blocks them all
                tr.output.append("Your shader does not compile, and the error is outside the task regions, "
                                 "so no task could be graded:")
                tr.output += [f"  {d}" for d in outside]
                result.tasks.append(tr)
                continue
            try:
                if n == 1:
                    self._grade_phong(student, tr, whole_ok)
                else:
                    self._grade_render(student, n, tr, whole_ok)
            except ShaderCompileError as exc:
                tr.passed = False
                tr.output.append("Your shader does not compile, so this task could not be graded:")
                tr.output += [f"  {d}" for d in (exc.diagnostics or [str(exc)])]
            result.tasks.append(tr)
        return result

    def _nan_check(self, student: ShaderSource) -> list[str]:
        notes = []
        for t in self.rubric.times:
            frame = self._frame(student, t, "real", self.float_options)
            bad = int((~np.isfinite(frame)).any(axis=-1).sum())
            if bad:
                notes.append(f"at t = {t:g} your shader writes NaN or Inf at {bad} pixels "
                             f"({100 * bad / frame[..., 0].size:.2f} % of the frame); a browser shows them as "
                             "black or undefined colours. Typical causes: normalize() of a zero vector, "
                             "pow() of a negative base, division by zero.")
        return notes

    # -- task 1 ----------------------------------------------------------------------------
    def _grade_phong(self, student: ShaderSource, tr: TaskResult, whole_ok: bool) -> None:
        rb = self.rubric
        variants = {}
        for e in rb.exponents:
            variants[f"exponent {e:g}, specular not gated"] = probe.phong_reference(self.cases, e)
            if rb.accept_gated:
                variants[f"exponent {e:g}, specular gated by N.L > 0"] = probe.phong_reference(self.cases, e, gated=True)
        subject = student
        if not whole_ok:  # an error elsewhere need not block task 1: probe its region alone
            try:
                subject = splice(self.reference, student, 1)
            except SpliceError:
                pass
        try:
            out = probe.run_probe(self.ctx, subject, self.cases)
        except ShaderCompileError as exc:
            if not whole_ok:
                raise
            tr.output.append("computeDiffuseSpecIntens could not be tested on its own "
                             f"({exc.diagnostics[0] if exc.diagnostics else exc}); graded by rendering instead.")
            self._grade_render(student, 1, tr, whole_ok)
            return
        v = probe.judge(out, self.cases, variants, rb.phong_tolerance, rb.phong_relative, rb.phong_min_share)
        tr.method = "function-level test of computeDiffuseSpecIntens"
        tr.passed = v.passed
        n = len(self.cases.position)
        if v.passed:
            tr.output.append(f"computeDiffuseSpecIntens agrees with the reference on {100 * v.share_ok:.1f} % "
                             f"of {n} inputs (matches: {v.variant}).")
            return
        tr.output.append(f"computeDiffuseSpecIntens agrees on only {100 * v.share_ok:.1f} % of {n} inputs "
                         f"(closest accepted answer: {v.variant}).")
        if v.worst:
            tr.output.append(f"Counterexample: {v.worst}.")
        if v.nonfinite:
            tr.output.append(f"It returns NaN or Inf for {v.nonfinite} inputs.")
        tr.output += phong_hints(out, self.cases, v, rb)

    # -- tasks 2-4 ---------------------------------------------------------------------------
    def _grade_render(self, student: ShaderSource, task: int, tr: TaskResult, whole_ok: bool) -> None:
        try:
            source = splice(self.reference, student, task)
            compile_program(self.ctx, self.vertex, source).release()
            how = f"your TASK {task} region inside the course solution"
        except SpliceError as exc:
            if not whole_ok:
                raise ShaderCompileError(str(exc), []) from None
            source, how = student, f"your whole shader ({exc}; other tasks' mistakes may show here too)"
        except ShaderCompileError as exc:
            in_student = [d for d in exc.diagnostics if d.startswith(student.label + ":")]
            if in_student or not whole_ok:
                raise
            source, how = student, "your whole shader (your region did not compile inside the solution)"
        tr.method = f"rendered {how}"
        inputs = ["real"] + (["coded"] if task == 2 else [])
        failures: list[tuple[float, str, Comparison, np.ndarray, np.ndarray]] = []
        for t in self.rubric.times:
            for inp in inputs:
                exp, got = self._fixed_frame(self.reference, t, inp), self._frame(source, t, inp)
                c = compare(exp, got, self.rubric.tolerance)
                if not c.passed:
                    failures.append((t, inp, c, exp, got))
        tr.passed = not failures
        checked = f"{len(self.rubric.times) * len(inputs)} renders (t = {', '.join(f'{t:g}' for t in self.rubric.times)}"
        checked += ", with the real and a coded texture)" if task == 2 else ")"
        if tr.passed:
            tr.output.append(f"Matches the course solution in all {checked}.")
            return
        times = sorted({f"{t:g}" for t, *_ in failures})
        tr.output.append(f"Differs from the course solution at t = {', '.join(times)} (of {checked}).")
        t, inp, c, exp, got = max(failures, key=lambda f: f[2].rms)
        tr.output.append(f"Worst at t = {t:g}{' with the coded texture' if inp == 'coded' else ''}: {c.summary()}.")
        bad = int((~np.isfinite(self._frame(source, t, inp, self.float_options))).any(axis=-1).sum())
        if bad:
            tr.output.append(f"It writes NaN or Inf at {bad} pixels there (the canvas shows them as 0): "
                             "normalize() of a zero vector, pow() or sqrt() of a negative number, 0/0?")
        tr.evidence.append(Evidence(f"t = {t:g}{' (coded texture)' if inp == 'coded' else ''}", exp, got))
        hint = self._diagnose(task, failures, source is student)
        if hint:
            tr.output.append(f"Likely cause: {hint}.")
        elif task == 4 and "0" not in times:
            tr.output.append("Likely cause: it is right at t = 0 but not once the skybox turns.")

    def _diagnose(self, task: int, failures, whole: bool) -> str | None:
        if whole:
            return None
        for m in MISTAKES:
            if m.task != task:
                continue
            wrong = replace_region(self.reference, task, m.body, f"mistake: {m.name}")
            if all(compare(self._fixed_frame(wrong, t, inp), got, self.rubric.tolerance).passed
                   for t, inp, _, _, got in failures):
                return m.hint
        return None


def errors_outside_tasks(student: ShaderSource, diagnostics: list[str]) -> list[str]:
    """The compile errors that lie in none of the student's task regions (all of them if the
    student's file has no markers, or the line cannot be read)."""
    spans = []
    for r in regions(student).values():
        last = r.first_line + student.text.count("\n", r.start, r.end)
        spans.append((r.first_line, last))
    out = []
    prefix = student.label + ":"
    for d in diagnostics:
        if ": error" not in d:
            continue
        try:
            line = int(d[len(prefix):].split(":", 1)[0]) if d.startswith(prefix) else -1
        except ValueError:
            line = -1
        if not any(a <= line <= b for a, b in spans):
            out.append(d)
    return out


def phong_hints(out: np.ndarray, cases: probe.PhongCases, v: probe.ProbeVerdict, rb: Rubric) -> list[str]:
    """Likely causes read off the student's outputs."""
    hints = []
    ref = probe.phong_reference(cases, rb.exponents[0])
    d, s = out[:, 0].astype(np.float64), out[:, 1].astype(np.float64)
    if np.nanmin(d) < -1e-3:
        hints.append("diffuse goes negative for surfaces facing away from the light: clamp N.L to [0, 1]")
    if np.nanmax(d) > 1 + 1e-3 or np.nanmax(s) > 1 + 1e-3:
        hints.append("values above 1: are L, V and N normalised?")
    if np.allclose(d, ref[:, 1], atol=1e-2) and np.allclose(s, ref[:, 0], atol=1e-2):
        hints.append("diffuse and specular are swapped: return vec2(diffuse, specular)")
    corr = np.corrcoef(np.nan_to_num(d), ref[:, 0])[0, 1] if np.std(d) > 0 else 0.0
    if corr < -0.5:
        hints.append("diffuse is high where it should be low: is L pointing from the light to the surface? "
                     "It should be normalize(lightPos - position)")
    e = v.exponent_estimate
    if e is not None and all(abs(e - x) > 2 for x in rb.exponents) and np.abs(d - ref[:, 0]).max() < 1e-2:
        broad = "broader" if e < rb.exponents[0] else "narrower"
        hints.append(f"the highlight is {broad} than expected: your specular behaves like (R.V)^{e:.0f}, "
                     f"the exercise uses {rb.exponents[0]:g}")
    if e is None and np.nanmax(np.abs(s)) < 1e-6 and ref[:, 1].max() > 0.5:
        hints.append("there is no specular highlight at all")
    return [f"Likely cause: {h}." for h in hints]
