"""Function-level tests: run a student's ``computeDiffuseSpecIntens`` over a grid of inputs.

The student's whole fragment shader is compiled into a harness (their ``main`` renamed, so their
helper functions and globals come along), which evaluates the function once per pixel of a
float framebuffer, reading (position, normal, cameraPos, lightPos) from float textures. The
result is compared with a float64 numpy implementation of the same contract, for every variant
the rubric accepts, and the worst disagreement becomes a counterexample a student can read.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import moderngl
import numpy as np

from vc10.core.shaders import ShaderSource, compile_program
from vc10.exercise import formulas
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise
from vc10.grading.outcome import Counterexample

SIDE = 48  # SIDE x SIDE cases
_VERSION_LINE = re.compile(r"\A(?:\s|//[^\n]*\n|/\*.*?\*/)*#\s*version\b[^\n]*\n", re.S)


# What the page's vertex shader can hand a fragment (ex11's: a point of the scene in eye space,
# w = 1; directions with w = 0; a vertex colour; UVs in [0, 1]), for varyings the probe's function
# does not take as arguments: a region that looks at them finds values a page could produce.
_PAGE_LIKE = {
    "world_pos": "vec4(2.0, -3.0, -58.0, 1.0)",
    "world_light": "vec4(20.0, 15.0, -40.0, 1.0)",
    "world_normal": "vec4(0.0, 0.0, 1.0, 0.0)",
    "world_tang": "vec4(1.0, 0.0, 0.0, 0.0)",
    "world_bitang": "vec4(0.0, 1.0, 0.0, 0.0)",
    "color": "vec4(0.25, 1.0, 0.25, 1.0)",
    "texCoord": "vec2(0.4, 0.6)",
}


def _vertex_shader(varyings: dict[str, str]) -> str:
    """The harness's vertex shader: the exercise's varyings (the fragment shader under test
    declares them, so they must link), each a value the page could give it (:data:`_PAGE_LIKE`;
    a varying of another exercise: a zero with w = 1)."""
    decls = "".join(f"varying {typ} {name};\n" for name, typ in varyings.items())
    zeros = "".join(f"    {name} = {_PAGE_LIKE.get(name, _zero(typ))};\n" for name, typ in varyings.items())
    return (
        f"#version 100\nattribute vec2 vc10_p;\n{decls}void main() {{\n{zeros}"
        "    gl_Position = vec4(vc10_p, 0.0, 1.0);\n}\n"
    )


def _zero(typ: str) -> str:
    return "vec4(0.0, 0.0, 0.0, 1.0)" if typ == "vec4" else f"{typ}(0.0)"


# The harness's own names begin with ``webgl_``, which WebGL reserves: a shader the browser
# accepts cannot declare one, so no student's name can clash with them.
PREFIX = "webgl_vc10_"
_HARNESS_MAIN = """
#undef main
#undef a
#undef b
#undef c
#undef d
// highp samplers: the default sampler precision (lowp) makes Mesa return rounded inputs
uniform highp sampler2D webgl_vc10_a;
uniform highp sampler2D webgl_vc10_b;
uniform highp sampler2D webgl_vc10_c;
uniform highp sampler2D webgl_vc10_d;
void main() {
    vec2 webgl_vc10_uv = gl_FragCoord.xy / %(side).1f;
    vec3 a = texture2D(webgl_vc10_a, webgl_vc10_uv).xyz;
    vec3 b = texture2D(webgl_vc10_b, webgl_vc10_uv).xyz;
    vec3 c = texture2D(webgl_vc10_c, webgl_vc10_uv).xyz;
    vec3 d = texture2D(webgl_vc10_d, webgl_vc10_uv).xyz;
    gl_FragColor = %(expr)s;
}
"""


@dataclass(frozen=True)
class PhongCases:
    """float64 inputs, (N, 3) each, and what kind of case each row is."""

    position: np.ndarray
    normal: np.ndarray
    camera: np.ndarray
    light: np.ndarray
    kind: np.ndarray  # strings: random, back-lit, grazing, highlight, exercise


def phong_cases(n: int = SIDE * SIDE, seed: int = 10) -> PhongCases:
    """Random and structured cases: back-lit, grazing light, highlight peaks, the exercise's
    eye-space set-up (camera at the origin). Normals are unit length (as the exercise's are)."""
    rng = np.random.default_rng(seed)
    p = rng.uniform(-10, 10, (n, 3))
    nrm = formulas.unit(rng.normal(size=(n, 3)))
    cam = rng.uniform(-20, 20, (n, 3))
    light = rng.uniform(-40, 40, (n, 3))
    kind = np.array(["random"] * n, dtype=object)
    q = n // 5
    # exercise: camera at the eye-space origin, scene about 60 units in front
    sl = slice(0, q)
    cam[sl] = 0.0
    p[sl] = rng.uniform([-15, -15, -70], [15, 15, -50], (q, 3))
    kind[sl] = "exercise"
    # back-lit: light behind the surface
    sl = slice(q, 2 * q)
    light[sl] = p[sl] - nrm[sl] * rng.uniform(5, 30, (q, 1)) + rng.normal(size=(q, 3))
    kind[sl] = "back-lit"
    # grazing: light nearly in the tangent plane (N.L within +-0.05)
    sl = slice(2 * q, 3 * q)
    t = formulas.unit(np.cross(nrm[sl], rng.normal(size=(q, 3))))
    light[sl] = p[sl] + 20 * formulas.unit(t + nrm[sl] * rng.uniform(-0.05, 0.05, (q, 1)))
    kind[sl] = "grazing"
    # highlight: the camera near the mirror direction of the light (R.V close to 1)
    sl = slice(3 * q, 4 * q)
    L = formulas.unit(light[sl] - p[sl])
    R = 2 * np.einsum("ij,ij->i", nrm[sl], L)[:, None] * nrm[sl] - L
    cam[sl] = p[sl] + 15 * formulas.unit(R + rng.normal(scale=0.08, size=(q, 3)))
    kind[sl] = "highlight"
    return PhongCases(position=p, normal=nrm, camera=cam, light=light, kind=kind)


def phong_reference(c: PhongCases, exponent: float = 50.0, gated: bool = False) -> np.ndarray:
    """(N, 2) float64: the course solution's (diffuse, specular); ``gated`` zeroes specular where N.L <= 0."""
    return formulas.phong_at(c.position, c.normal, c.camera, c.light, exponent, gated)


def harness_source(
    student: ShaderSource, expr: str = "vec4(computeDiffuseSpecIntens(a, b, c, d), 0.0, 1.0)", side: int = SIDE
) -> ShaderSource:
    """The student's shader with its ``main`` renamed and the harness's ``main`` appended.

    ``#define`` acts on the token ``main`` only (the preprocessor never touches substrings),
    and the ``#line`` keeps the student's line numbers for any compile error. A ``#version``
    line of the student's stays first, where GLSL requires it: the harness goes after it.
    """
    head, body, first = "", student.text, student.first_line
    version = _VERSION_LINE.match(body)
    if version:
        head, body = body[: version.end()], body[version.end() :]
        first += head.count("\n")
    text = f"{head}#define main {PREFIX}student_main\n#line {first}\n{body}\n" + _HARNESS_MAIN % {
        "side": side,
        "expr": expr,
    }
    if version:  # the #version line must be the text's first: number it as the student's own
        return replace(student, text=text, map_first=student.map_first or student.first_line)
    return replace(
        student, text=text, first_line=student.first_line - 1, map_first=student.map_first or student.first_line
    )


def evaluate(
    ctx: moderngl.Context,
    source: ShaderSource,
    inputs: dict[str, np.ndarray],
    expr: str = "vec4(computeDiffuseSpecIntens(a, b, c, d), 0.0, 1.0)",
    samplers: dict[str, int] | None = None,
    exercise: Exercise = LIGHTING,
    side: int = SIDE,
) -> np.ndarray:
    """(N, 4) float32: ``expr`` evaluated once per row of the (N, 3) inputs ``a``..``d``
    (missing ones are zero), with ``source``'s functions and globals in scope; N <= side**2.
    ``samplers`` points extra sampler uniforms of ``source`` at texture units (4 and up)."""
    n = len(next(iter(inputs.values())))
    if n > side * side:
        raise ValueError(f"the harness evaluates at most {side * side} cases, not {n}")
    vertex = _vertex_shader(exercise.fragment_interface.varyings)
    prog = compile_program(ctx, ShaderSource(vertex, "vc10-harness.vert"), harness_source(source, expr, side))
    objects: list = [prog]
    with ctx:
        try:
            for unit, name in enumerate("abcd"):
                data = np.zeros((side * side, 4), np.float32)
                if name in inputs:
                    data[:n, :3] = inputs[name]
                tex = ctx.texture((side, side), 4, data.tobytes(), dtype="f4")
                tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
                objects.append(tex)
                tex.use(unit)
                set_sampler(prog, f"{PREFIX}{name}", unit)
            for name, unit in (samplers or {}).items():
                set_sampler(prog, name, unit)
            vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
            vao = ctx.vertex_array(prog, [(vbo, "2f", "vc10_p")])
            color = ctx.renderbuffer((side, side), 4, dtype="f4")
            fbo = ctx.framebuffer(color_attachments=[color])
            objects += [vbo, vao, color, fbo]
            fbo.use()
            ctx.disable(moderngl.DEPTH_TEST)
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            vao.render(moderngl.TRIANGLES)
            out = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(side * side, 4)
        finally:
            ctx.detect_framebuffer(0).use()
            for obj in reversed(objects):
                obj.release()
    # Row r of the framebuffer is gl_FragCoord.y = r + 0.5, i.e. texture row r: no flip here.
    return out[:n].copy()


def set_sampler(prog: moderngl.Program, name: str, unit: int) -> None:
    """Point sampler ``name`` at texture ``unit``, if the linked program still has it."""
    member = prog.get(name, None)
    if isinstance(member, moderngl.Uniform):
        member.value = unit


def run_probe(
    ctx: moderngl.Context,
    student: ShaderSource,
    cases: PhongCases,
    function: str = "computeDiffuseSpecIntens",
    side: int = SIDE,
) -> np.ndarray:
    """(N, 2) float32 outputs of the student's ``function(position, normal, cameraPos, lightPos)``
    (raises ShaderCompileError)."""
    out = evaluate(
        ctx,
        student,
        {"a": cases.position, "b": cases.normal, "c": cases.camera, "d": cases.light},
        expr=f"vec4({function}(a, b, c, d), 0.0, 1.0)",
        side=side,
    )
    return out[:, :2].copy()


@dataclass(frozen=True)
class ProbeVerdict:
    passed: bool
    variant: str  # which accepted variant it matches best
    share_ok: float
    worst: Counterexample | None  # the worst disagreement, None when none
    nonfinite: int


def judge(
    out: np.ndarray,
    cases: PhongCases,
    variants: dict[str, np.ndarray],
    tol: float = 2e-3,
    rel: float = 5e-3,
    min_share: float = 0.995,
) -> ProbeVerdict:
    """Compare the student's outputs with each accepted variant; pick the best.

    A case agrees when |d - d'| <= tol and |s - s'| <= tol + rel * s'. On llvmpipe the course
    solution is within 2e-7 (diffuse) and 3e-5 (specular) of float64; the limits leave room for
    other GPUs' float32 (pow(x, 50) multiplies an error in x by up to 50) and still fail an
    exponent of 45 instead of 50 on the highlight cases.
    """
    nonfinite = int((~np.isfinite(out)).any(axis=1).sum())
    best = None
    for name, ref in variants.items():
        diff = np.abs(out.astype(np.float64) - ref)
        diff[~np.isfinite(diff)] = np.inf
        allowed = np.stack([np.full(len(ref), tol), tol + rel * ref[:, 1]], -1)
        err = (diff / allowed).max(axis=1)  # <= 1: agrees
        ok = err <= 1.0
        share = float(ok.mean())
        if best is None or share > best[1]:
            best = (name, share, err, ref)
    assert best is not None
    name, share, err, ref = best
    worst = None
    if share < 1.0:
        i = int(np.argmax(err))
        p, nrm, cam, li = (getattr(cases, k)[i] for k in ("position", "normal", "camera", "light"))
        N, L, V = nrm, formulas.unit(li - p), formulas.unit(cam - p)
        worst = Counterexample(
            f"N = ({_v(N)}), L = ({_v(L)}), V = ({_v(V)}), from position ({_v(p)}), lightPos ({_v(li)}), "
            f"cameraPos ({_v(cam)}) ({cases.kind[i]} case)",
            f"(diffuse, specular) = ({out[i, 0]:.4g}, {out[i, 1]:.4g})",
            f"({ref[i, 0]:.4g}, {ref[i, 1]:.4g})",
        )
    return ProbeVerdict(
        passed=share >= min_share and nonfinite == 0,
        variant=name,
        share_ok=share,
        worst=worst,
        nonfinite=nonfinite,
    )


def _v(x: np.ndarray) -> str:
    return ", ".join(f"{float(c):.3g}" for c in x)


def median(x: np.ndarray) -> float:
    """The median of a non-empty 1-D array (``np.median`` imports ``numpy.ma``: 10 ms of a child's start)."""
    x = np.sort(x)
    n = len(x)
    return float((x[(n - 1) // 2] + x[n // 2]) / 2)
