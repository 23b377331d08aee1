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

from dataclasses import replace

import numpy as np

from vc10.core.shaders import ShaderSource
from vc10.errors import ShaderCompileError
from vc10.exercise import formulas
from vc10.exercise.model import Task
from vc10.grading import feedback
from vc10.grading.behaviour import phong as behaviour
from vc10.grading.behaviour.phong import agree
from vc10.grading.checks import rendered
from vc10.grading.feedback import phong as phong_words
from vc10.grading.handin.regions import RegionMap
from vc10.grading.handin.tokens import region_tokens
from vc10.grading.outcome import DIFFERS, Cause
from vc10.grading.probes import function as probe
from vc10.grading.probes import sphere
from vc10.grading.probes.function import PhongCases
from vc10.grading.results import Evidence, TaskResult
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


def cause(
    out: np.ndarray,
    c: PhongCases,
    right: np.ndarray,
    exponent: float,
    tol: float,
    rel: float,
    known: set[str],
    min_share: float = 0.95,
) -> tuple[str | None, float]:
    """The mistake of the catalogue (``known``: its names) that explains the student's outputs,
    and the share of cases it explains; (None, 0) where none explains ``min_share``."""
    ok = agree(out, right, tol, rel)
    N, L, V = formulas.unit(c.normal), formulas.unit(c.light - c.position), formulas.unit(c.camera - c.position)
    R = 2 * formulas.dot(N, L)[:, None] * N - L
    negative = formulas.dot(R, V) < 0
    if NEGATIVE_BASE in known and negative.any() and ok[~negative].mean() >= 0.995 and (~ok[negative]).mean() > 0.5:
        return NEGATIVE_BASE, 1.0
    best, share = None, float(ok.mean())
    for name, pred in predictions(c, exponent).items():
        s = float(agree(out, pred, tol, rel).mean())
        if name in known and s >= min_share and s > share:
            best, share = name, s
    return best, (share if best else 0.0)


def read_off(out: np.ndarray) -> list[tuple[str, str]]:
    """Facts (kind, words) read off the student's outputs where no description explains them
    (values out of range, no highlight): never a cause the outputs do not show."""
    facts = []
    d, s = out[:, 0].astype(np.float64), out[:, 1].astype(np.float64)
    if np.nanmin(d) < -1e-3:
        facts.append(("negative diffuse", phong_words.phong_fact_negative(int(np.sum(d < -1e-3)))))
    if np.nanmax(d) > 1 + 1e-3 or np.nanmax(s) > 1 + 1e-3:
        facts.append(("above one", phong_words.PHONG_FACT_ABOVE_ONE))
    if np.nanmax(np.abs(s)) < 1e-6:
        facts.append(("no highlight", phong_words.PHONG_FACT_NO_HIGHLIGHT))
    return facts


def _constant(out: np.ndarray) -> str | None:
    """``(diffuse, specular)`` as written where the function returns the same on every case (the
    cases move every argument, so such a function uses none of them), else None."""
    if not np.isfinite(out).all() or np.abs(out - out[0]).max() > 1e-6:
        return None
    return f"({out[0, 0]:.4g}, {out[0, 1]:.4g})"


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
        tr.summary = phong_words.phong_passed(function, variant)
        return
    tr.passed = False
    t, inp, c, exp, got = max(failures, key=lambda f: f[2].rms)
    times = sorted({f"{ft:g}" for ft, *_ in failures})
    tr.summary = feedback.render_differs("Phong lighting", times, rendered.where(exp, got))
    tr.cause = Cause(DIFFERS, text=tr.summary)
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
        runs = _run_all(bench, subject, function)
    except ShaderCompileError as exc:
        # ``subject`` compiles as the render draws it: the harness is what failed, not the student
        tr.details.append(f"function-level harness: {exc.diagnostics[0] if exc.diagnostics else exc}")
        rendered.fill(bench, regions, tr)
        tr.output.insert(0, feedback.probe_could_not_run(function))
        tr.human_look = feedback.HUMAN_LOOK_PROBE_FAILED
        return
    out, moved, sphere_out = runs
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
            tr.summary = phong_words.phong_passed(function, v.variant)
            tr.details.append(f"not rendered: {v.variant} draws otherwise than the course solution, which is accepted")
        return
    ref = probe.phong_reference(cases, rb.exponents[0])
    by_name = {m.name: m.hint for m in bench.exercise.mistakes if m.task == tr.task}
    known, known_share = cause(out, cases, ref, rb.exponents[0], rb.phong_tolerance, rb.phong_relative, set(by_name))
    constant = _constant(out)
    said = None
    if constant is None:
        said = behaviour.describe(out, cases, rb.exponents[0], rb.phong_tolerance, rb.phong_relative, function, moved)
    facts = read_off(out)
    if constant is not None:  # the course template's own region first: it is where every student starts
        template = region_tokens(regions, tr.task) == region_tokens(bench.template, tr.task)
        tr.summary = (phong_words.phong_template if template else phong_words.phong_constant)(function, constant)
        tr.cause = Cause("template" if template else "constant", text=tr.summary)
        tr.change = phong_words.phong_change(True, True, rb.exponents[0])
        tr.output.append(tr.change)
    elif known in by_name and not (said and said.share > known_share + 0.02):
        tr.summary = phong_words.phong_cause(by_name[known])
        tr.cause = Cause(f"mistake:{known}", text=tr.summary)
    elif said is not None:
        tr.summary, tr.change, tr.formulas = said.does, said.change, list(said.formulas)
        tr.cause = rendered.behaviour_cause(said)
        tr.output.append(said.change)
        tr.details.append(f"described: {100 * said.share:.1f} % of the inputs")
    elif facts:
        kind, fact = facts.pop(0)
        tr.summary = phong_words.phong_cause(fact)
        tr.cause = Cause(f"fact:{kind}", text=tr.summary)
    else:  # nothing describes it: the counterexample itself speaks
        tr.summary = phong_words.phong_unexplained(function)
        tr.cause = Cause("unexplained", text=tr.summary)
    if v.worst is not None:
        tr.show(v.worst)
    if v.nonfinite:
        tr.output.append(phong_words.phong_nonfinite(v.nonfinite))
    tr.output += [feedback.also(h) for _, h in facts]
    tr.details.append(f"agrees on only {100 * v.share_ok:.1f} % of {n} inputs (closest accepted answer: {v.variant})")
    _picture(bench, tr, function, out, cases, sphere_out, None if said is None else said.predicted)


def _picture(
    bench: Workbench,
    tr: TaskResult,
    function: str,
    out: np.ndarray,
    cases: PhongCases,
    sphere_out: np.ndarray,
    found: np.ndarray | None,
) -> None:
    """The report's picture of a failing Phong function: a sphere shaded by theirs and by the
    solution's, and the specular against the angle between R and V (with the found formula's)."""
    e = bench.rubric.exponents[0]
    expected, obtained = sphere.pictures(sphere_out, e)
    tr.evidence.append(
        Evidence(
            f"{tr.name}: a sphere lit by your {function} and by the course solution's",
            expected,
            obtained,
            kind="sphere",
            curve=sphere.specular_curve(out, cases, e, found),
        )
    )


def _all_cases(bench: Workbench) -> tuple[PhongCases, int]:
    """The probe's cases, then the same with cameraPos moved, with lightPos moved (to tell an
    ignored argument), then the sphere's pixels: one program, one draw for all (compiling is most
    of a probe's time)."""

    def make() -> tuple[PhongCases, int]:
        c = bench.kept("phong cases", probe.phong_cases)
        rng = np.random.default_rng(11)
        cam = replace(c, camera=c.camera + rng.uniform(-15, 15, c.position.shape))
        light = replace(c, light=c.light + rng.uniform(-15, 15, c.position.shape))
        sph, _ = sphere.sphere_cases()
        parts = (c, cam, light, sph)
        joined = PhongCases(
            *(np.concatenate([getattr(x, f) for x in parts]) for f in ("position", "normal", "camera", "light", "kind"))
        )
        return joined, len(c.position)

    return bench.kept("phong cases, moved and sphere", make)


def _run_all(bench: Workbench, subject: ShaderSource, function: str) -> tuple[np.ndarray, behaviour.Moved, np.ndarray]:
    """(the probe's outputs, the outputs with an argument moved, the sphere's); raises ShaderCompileError."""
    joined, n = _all_cases(bench)
    side = int(np.ceil(np.sqrt(len(joined.position))))
    with bench.student_code(f"running your {function} on the probe's inputs"):
        out = probe.run_probe(bench.ctx, subject, joined, function, side=side)
    moved = behaviour.Moved(camera=out[n : 2 * n], light=out[2 * n : 3 * n])
    return out[:n], moved, out[3 * n :]
