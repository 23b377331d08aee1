"""Task 1's test: the student's ``computeDiffuseSpecIntens`` run over the probe's inputs
(``vc10.grading.probes.function``) against float64 for every variant the rubric accepts, and
which known Phong mistake explains the outputs where it fails; the words are
``vc10.grading.feedback``'s. Where the function cannot be run on its own, its renders decide
(``vc10.grading.checks.rendered``).

Each known mistake (the exercise's, by name) is predicted in float64 on the same cases and
judged with the probe's own agreement rule; ``pow`` of a negative base has no single prediction
(GLSL leaves it undefined) and is recognised by where the outputs go wrong: only where R.V < 0.
"""

from __future__ import annotations

import numpy as np

from vc10.core.shaders import ShaderSource
from vc10.errors import ShaderCompileError
from vc10.exercise import formulas
from vc10.exercise.model import Task
from vc10.grading import feedback
from vc10.grading.checks import rendered
from vc10.grading.handin.regions import RegionMap
from vc10.grading.probes import function as probe
from vc10.grading.probes.function import PhongCases, ProbeVerdict, phong_reference
from vc10.grading.results import Evidence, TaskResult
from vc10.grading.rubric import Rubric
from vc10.grading.workbench import Workbench

NEGATIVE_BASE = "pow of a negative base"


def predictions(c: PhongCases, exponent: float) -> dict[str, np.ndarray]:
    """(N, 2) (diffuse, specular) of each known mistake."""
    unit, dot, clip = formulas.unit, formulas.dot, np.clip
    N = unit(c.normal)
    L, V = unit(c.light - c.position), unit(c.camera - c.position)
    raw_L = c.light - c.position
    ndl = dot(N, L)
    R = 2 * ndl[:, None] * N - L
    R_raw = 2 * dot(N, raw_L)[:, None] * N - raw_L
    with np.errstate(invalid="ignore", over="ignore"):
        spec = lambda rv: np.power(clip(rv, 0, 1), exponent)  # noqa: E731
        return {
            "specular mirrored (R or V reversed)": np.stack([clip(ndl, 0, 1), spec(-dot(R, V))], -1),
            "light vector not normalised": np.stack([clip(dot(N, raw_L), 0, 1), spec(dot(R_raw, V))], -1),
            "light vector reversed": formulas.phong(N, -L, V, exponent),
            "camera position ignored": formulas.phong(N, L, unit(-c.position), exponent),
            "diffuse not clamped": np.stack([ndl, spec(dot(R, V))], -1),
        }


def _agree(out: np.ndarray, ref: np.ndarray, tol: float, rel: float) -> np.ndarray:
    diff = np.nan_to_num(np.abs(out.astype(np.float64) - ref), nan=np.inf)
    return (diff[:, 0] <= tol) & (diff[:, 1] <= tol + rel * np.abs(ref[:, 1]))


def cause(
    out: np.ndarray, c: PhongCases, right: np.ndarray, exponent: float, tol: float, rel: float, min_share: float = 0.95
) -> str | None:
    """The known mistake that explains the student's outputs, or None."""
    ok = _agree(out, right, tol, rel)
    N, L, V = formulas.unit(c.normal), formulas.unit(c.light - c.position), formulas.unit(c.camera - c.position)
    R = 2 * formulas.dot(N, L)[:, None] * N - L
    negative = formulas.dot(R, V) < 0
    if negative.any() and ok[~negative].mean() >= 0.995 and (~ok[negative]).mean() > 0.5:
        return NEGATIVE_BASE
    best, share = None, float(ok.mean())
    for name, pred in predictions(c, exponent).items():
        s = float(_agree(out, pred, tol, rel).mean())
        if s >= min_share and s > share:
            best, share = name, s
    return best


def read_off(out: np.ndarray, cases: PhongCases, v: ProbeVerdict, rb: Rubric, hint_of: dict[str, str]) -> list[str]:
    """Likely causes read off the student's outputs where no single known mistake explains
    them all (mistakes combined, an exponent of their own), most telling first; ``hint_of``: the
    exercise's Phong mistakes by name."""
    hints = []
    ref = phong_reference(cases, rb.exponents[0])
    d, s = out[:, 0].astype(np.float64), out[:, 1].astype(np.float64)
    if np.nanmin(d) < -1e-3:
        hints.append(hint_of.get("diffuse not clamped", "diffuse goes negative: clamp N.L to [0, 1]"))
    if np.nanmax(d) > 1 + 1e-3 or np.nanmax(s) > 1 + 1e-3:
        hints.append("values above 1: are L, V and N normalised?")
    if np.allclose(d, ref[:, 1], atol=1e-2) and np.allclose(s, ref[:, 0], atol=1e-2):
        hints.append("diffuse and specular are swapped: return vec2(diffuse, specular)")
    corr = np.corrcoef(np.nan_to_num(d), ref[:, 0])[0, 1] if np.std(d) > 0 else 0.0
    if corr < -0.5:
        hints.append(hint_of.get("light vector reversed", "diffuse is high where it should be low: is L reversed?"))
    e = v.exponent_estimate
    if e is not None and all(abs(e - x) > 2 for x in rb.exponents) and np.abs(d - ref[:, 0]).max() < 1e-2:
        broad = "broader" if e < rb.exponents[0] else "narrower"
        hints.append(
            f"the highlight is {broad} than expected: your specular behaves like (R.V)^{e:.0f}, "
            f"the exercise uses {rb.exponents[0]:g}"
        )
    if e is None and np.nanmax(np.abs(s)) < 1e-6 and ref[:, 1].max() > 0.5:
        hints.append("there is no specular highlight at all")
    return hints


def grade(bench: Workbench, regions: RegionMap, task: Task) -> TaskResult:
    """The test's entry point: the student's Phong function on the probe's cases."""
    tr = bench.task_result(task, regions)
    with bench.compile_errors_in(tr, task):
        _grade(bench, regions, tr)
    return tr


def _rendered_too(
    bench: Workbench, regions: RegionMap, tr: TaskResult, subject: ShaderSource, function: str, variant: str
) -> None:
    """A function the probe finds right must draw right too, as tasks 2-4 are graded: the
    student's region with the solution's others, at every rubric time and at the page's canvas
    size (so no function can tell the probe's inputs or framebuffer from the page's)."""
    renders, failures, _ = rendered.render_all(bench, subject, coded=False)
    tr.method += f", and {rendered.checked_words(bench, renders)}"
    if not failures:
        tr.summary = feedback.phong_passed(function, variant)
        return
    tr.passed = False
    t, inp, c, exp, got = max(failures, key=lambda f: f[2].rms)
    times = sorted({f"{ft:g}" for ft, *_ in failures})
    tr.summary = feedback.render_differs("Phong lighting", times, rendered.where(exp, got))
    tr.output.append(feedback.probe_right_render_wrong("Phong lighting", function))
    tr.output.append(feedback.picture_pointer(t, False))
    tr.human_look = feedback.HUMAN_LOOK_RENDER_STRICTER
    tr.details.append(f"differs in {len(failures)} of {len(renders)} renders; worst: {c.summary()}")
    tr.evidence.append(Evidence(f"{tr.name}, t = {t:g}{rendered.which(inp)}", exp, got))


def _grade(bench: Workbench, regions: RegionMap, tr: TaskResult) -> None:
    """Task 1: the student's Phong function on the probe's cases, against every accepted variant."""
    cases = bench.kept("phong cases", probe.phong_cases)
    rb = bench.rubric
    variants = {}
    for e in rb.exponents:
        variants[f"exponent {e:g}, specular not gated"] = probe.phong_reference(cases, e)
        if rb.accept_gated:
            variants[f"exponent {e:g}, specular gated by N.L > 0"] = probe.phong_reference(cases, e, gated=True)
    function = bench.exercise.task(tr.task).defines
    subject, how = bench.subject(regions, tr.task)
    try:
        out = probe.run_probe(bench.ctx, subject, cases, function)
    except ShaderCompileError as exc:
        # ``subject`` compiles as the render draws it: the harness is what failed, not the student
        tr.details.append(f"function-level harness: {exc.diagnostics[0] if exc.diagnostics else exc}")
        rendered.fill(bench, regions, tr)
        tr.output.insert(0, feedback.probe_could_not_run(function))
        tr.human_look = feedback.HUMAN_LOOK_PROBE_FAILED
        return
    v = probe.judge(out, cases, variants, rb.phong_tolerance, rb.phong_relative, rb.phong_min_share)
    tr.method = f"function-level test of {function}, from {how}"
    tr.passed = v.passed
    n = len(cases.position)
    if v.passed:
        tr.details.append(f"agrees with the float64 reference on {100 * v.share_ok:.1f} % of {n} inputs")
        default = f"exponent {rb.exponents[0]:g}, specular not gated"
        if v.variant == default:  # the solution's own picture: the render must match it
            _rendered_too(bench, regions, tr, subject, function, v.variant)
        else:  # another accepted variant draws another picture than the solution's: the probe decides
            tr.summary = feedback.phong_passed(function, v.variant)
            tr.details.append(f"not rendered: {v.variant} draws otherwise than the course solution, which is accepted")
        return
    hints = []
    known = cause(
        out,
        cases,
        probe.phong_reference(cases, rb.exponents[0]),
        rb.exponents[0],
        rb.phong_tolerance,
        rb.phong_relative,
    )
    by_name = {m.name: m.hint for m in bench.exercise.mistakes if m.task == tr.task}
    if known in by_name:
        hints.append(by_name[known])
    hints += [h for h in read_off(out, cases, v, rb, by_name) if h not in hints]
    if hints:
        tr.summary = feedback.phong_cause(hints[0])
        if v.worst:
            tr.output.append(feedback.counterexample(v.worst))
    else:  # no known cause fits: the counterexample itself leads
        tr.summary = feedback.phong_counterexample(
            function, v.worst or "it returns other values than the course's Phong model"
        )
    if v.nonfinite:
        tr.output.append(feedback.phong_nonfinite(v.nonfinite))
    tr.output += [feedback.also(h) for h in hints[1:]]
    tr.details.append(f"agrees on only {100 * v.share_ok:.1f} % of {n} inputs (closest accepted answer: {v.variant})")
