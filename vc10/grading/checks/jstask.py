"""Task 3a's JavaScript half: the student's tangent and bitangent, run per triangle in V8.

The course's main JavaScript file (``ex11.js``, ``ex10.js``, ...) computes the per-triangle
tangent frame between ``// ==== TASK 3a) ====`` markers (EXERCISE.md, "The JavaScript tangent
task"). vc10 runs that region, and nothing else of the student's JavaScript, in an embedded V8
isolate (``mini-racer``: no file system, no network, no module loader; a time and a heap limit)
inside the grading child, with gl-matrix 2.8.1's globals loaded from its npm package and the
framework's own preamble (``v0``..``M_inv``, zero ``tang``/``bitang``) rebuilt with gl-matrix,
so every value is the Float32Array the page would have. What it writes is compared with the
float64 formula ``T = normalize(M_inv[0] a + M_inv[1] b)``, ``B = normalize(M_inv[2] a + M_inv[3] b)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vc10.browser.glmatrix import GL_MATRIX_HINT, GL_MATRIX_SHA256, gl_matrix_path  # noqa: F401  (jstask's names stay)
from vc10.exercise import formulas
from vc10.grading import feedback
from vc10.grading.handin.javascript import (  # noqa: F401  (jstask's names stay)
    JS_LABEL,
    MAIN_JS_NAMES,
    MAX_JS_BYTES,
    JSRegion,
    JSTaskError,
    find_main_js,
    js_region,
)


def run_region(
    region: JSRegion,
    positions: np.ndarray,
    uvs: np.ndarray,
    faces: np.ndarray,
    gl_matrix: Path,
    timeout_s: float = 10.0,
    memory_mb: int = 128,
) -> tuple[np.ndarray, np.ndarray]:
    """(tangents, bitangents), (F, 3) float64, NaN where the page added nothing for a triangle;
    run as the page runs it (``vc10.grading.sandbox.pageloop``): the student's whole file when
    ``region`` comes from one, else the course's loop around it."""
    return run_loop(region, positions, uvs, faces, gl_matrix, timeout_s, memory_mb).pair


@dataclass(frozen=True)
class RegionRun:
    pair: tuple[np.ndarray, np.ndarray]
    recorded: np.ndarray
    page: Any = None  # the whole file's ``pageloop.LoopRun`` (what it uploads); None: a region alone


def run_loop(
    region: JSRegion,
    positions: np.ndarray,
    uvs: np.ndarray,
    faces: np.ndarray,
    gl_matrix: Path,
    timeout_s: float = 10.0,
    memory_mb: int = 128,
    modules: tuple[tuple[str, str], ...] | None = None,
) -> RegionRun:
    """Run the page around ``region`` in a child of its own (``modules``: what the file's imports
    load, ``modulepage.page_modules``; vc10's copies of the course's shaders where None)."""
    from vc10.grading.sandbox import modulepage, pageloop

    child = modulepage.page_child(gl_matrix) if region.text else pageloop.V8Child(gl_matrix)  # a region alone: a loop
    try:
        prog = program(region, len(faces), len(positions), child, modules)
        ran = pageloop.run(prog, positions, uvs, faces, gl_matrix, timeout_s, memory_mb, child=child)
    except pageloop.LoopFailure as exc:
        raise loop_error(region, exc, timeout_s, memory_mb) from None
    finally:
        child.close()
    return region_run(region, ran)


def program(
    region: JSRegion, triangles: int, vertices: int, child: Any, modules: tuple[tuple[str, str], ...] | None = None
) -> Any:
    """The ``vc10.grading.sandbox.pagescript.Program`` the page runs ``region`` in, for ``child``
    (a ``pageloop.V8Child``): the student's whole file when the region comes from one (a module
    importing ``modules`` where the child runs modules), else the course's loop around it."""
    from vc10.grading.sandbox import modulepage, pagescript

    if region.text and child.modules:
        return pagescript.module_program(
            region.text,
            region.start,
            region.end,
            (triangles, vertices),
            (child.mesh_name, child.page_name),
            modules if modules is not None else modulepage.page_modules(),
        )
    if region.text:
        return pagescript.page_program(
            region.text, region.start, region.end, triangles, vertices, child.mesh_name, child.page_name
        )
    return pagescript.loop_program(pagescript.template_loop(region.body, region.first_line), triangles, child.mesh_name)


def loop_error(region: JSRegion, exc: Any, timeout_s: float, memory_mb: int) -> JSTaskError:
    """The student's words for a ``vc10.grading.sandbox.pageloop.LoopFailure``: where the page
    stops, and that it then draws no bauble."""
    where = f"{region.label}:{region.first_line}"
    if exc.kind == "timeout":
        return JSTaskError(
            f"{where}: the page did not finish within {timeout_s:g} s (an endless loop? a `for (var i ...)` "
            f"inside the page's loop over the triangles reuses its counter i); a browser tab would hang too"
        )
    if exc.kind == "memory":
        return JSTaskError(
            f"{where}: the page used more than {memory_mb} MB of JavaScript memory running your file "
            "(allocating without bound?)"
        )
    if exc.kind != "throws":
        return JSTaskError(f"{where}: your JavaScript could not be run ({exc.message})")
    at = f"{region.label}:{exc.line}" if exc.line else region.label
    end = region.first_line + region.body.count("\n")
    inside = exc.line is not None and region.first_line <= exc.line <= end
    if exc.parse:
        return JSTaskError(
            f"{at}: the page cannot load {region.label} as a module (module code is strict, `await` reserved, "
            f"no top-level `return`): {exc.message}; "
            f"the browser shows \"Uncaught {exc.message}\" in its console and draws nothing"
        )
    what = f"your TASK {JS_LABEL}) region throws" if inside else "the page's JavaScript stops here"
    return JSTaskError(
        f"{at}: {what}, run as the page runs it (strict module code): {exc.message}; "
        f"the browser shows \"Uncaught {exc.message}\" in its console and draws no bauble"
    )


def region_run(region: JSRegion, ran: Any) -> RegionRun:
    """The tangents of a finished ``vc10.grading.sandbox.pageloop.LoopRun`` (a loop left early is an error)."""
    if not ran.finished and region.text and not ran.recorded.any() and not ran.drawn:
        raise JSTaskError(
            f"{region.label}:{region.first_line}: the page never reaches its loop over the triangles (is `main()` "
            "called? does the file wait before it, on a top-level `await` that never settles?): it uploads no "
            "tangents, and draws nothing"
        )
    if not ran.finished:
        raise JSTaskError(
            f"{region.label}:{region.first_line}: the page's loop over the triangles stops early (a `return` "
            "or `throw` out of it): the page never uploads the tangents, and draws nothing"
        )
    if region.text and not ran.drawn:
        raise JSTaskError(
            f"{region.label}: the page never draws the bauble: your file runs to its end without an error, "
            "but no `gl.drawElements` is reached (the page's `render`, called by `requestAnimationFrame`)"
        )
    return RegionRun((ran.tang, ran.bitang), ran.recorded, ran if region.text else None)


# --- the formula, in float64 ------------------------------------------------------------------


@dataclass(frozen=True)
class TangentInputs:
    """What the framework hands region 3a, per triangle, as the page's Float32Arrays hold it."""

    a: np.ndarray
    b: np.ndarray
    n: np.ndarray
    m_inv: np.ndarray  # (M, 4) column-major mat2, identity where M is singular
    tang: np.ndarray  # the course's formula, float64
    bitang: np.ndarray
    scale_t: np.ndarray  # (|m0| |a| + |m1| |b|) / |T|: how much float32 rounding can grow
    scale_b: np.ndarray
    singular: np.ndarray  # (M,) bool: degenerate UVs, where gl-matrix's invert leaves identity
    flat: np.ndarray  # (M,) bool: zero area (a x b = 0): T is float32 rounding's, not the formula's


def tangent_inputs(positions: np.ndarray, uvs: np.ndarray, faces: np.ndarray) -> TangentInputs:
    p, uv = positions.astype(np.float32), uvs.astype(np.float32)
    a = (p[faces[:, 1]] - p[faces[:, 0]]).astype(np.float64)  # float32 differences, as vec3.subtract
    b = (p[faces[:, 2]] - p[faces[:, 0]]).astype(np.float64)
    ta = uv[faces[:, 1]] - uv[faces[:, 0]]
    tb = uv[faces[:, 2]] - uv[faces[:, 0]]
    # gl-matrix's mat2.invert in float32: det = a0 a3 - a2 a1; null (identity stays) when det == 0
    det = ta[:, 0] * tb[:, 1] - tb[:, 0] * ta[:, 1]
    singular = det == 0
    inv = np.divide(np.float32(1), det, out=np.zeros_like(det), where=~singular)
    m_inv = np.stack([tb[:, 1] * inv, -ta[:, 1] * inv, -tb[:, 0] * inv, ta[:, 0] * inv], 1).astype(np.float64)
    m_inv[singular] = (1.0, 0.0, 0.0, 1.0)
    raw_t = m_inv[:, :1] * a + m_inv[:, 1:2] * b
    raw_b = m_inv[:, 2:3] * a + m_inv[:, 3:4] * b
    la, lb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale_t = (np.abs(m_inv[:, 0]) * la + np.abs(m_inv[:, 1]) * lb) / np.linalg.norm(raw_t, axis=1)
        scale_b = (np.abs(m_inv[:, 2]) * la + np.abs(m_inv[:, 3]) * lb) / np.linalg.norm(raw_b, axis=1)
    cross = np.cross(a, b)
    return TangentInputs(
        a,
        b,
        formulas.unit_or_zero(cross),
        m_inv,
        formulas.unit_or_zero(raw_t),
        formulas.unit_or_zero(raw_b),
        np.nan_to_num(scale_t, nan=1.0, posinf=1e9),
        np.nan_to_num(scale_b, nan=1.0, posinf=1e9),
        singular,
        np.logical_not(cross.any(axis=1)),
    )


@dataclass(frozen=True)
class TangentVerdict:
    passed: bool
    share_ok: float
    nonfinite: int
    worst: int | None  # triangle index of the clearest counterexample
    cause: str | None


TOLERANCE = 1e-5
"""Per component, times :attr:`TangentInputs.scale_t`: float32 rounding of the course formula
(each gl-matrix store rounds; cancellation in ``m0 a + m1 b`` grows it by that factor)."""
MIN_SHARE = 0.999


def judge(
    tang: np.ndarray, bitang: np.ndarray, inp: TangentInputs, recorded: np.ndarray | None = None
) -> TangentVerdict:
    """``recorded``: the triangles for which the page reached the end of the region (a ``continue``
    skips the others: fine where the UVs are degenerate and no tangent exists, wrong elsewhere)."""
    tol_t = TOLERANCE * (1.0 + inp.scale_t)[:, None]
    tol_b = TOLERANCE * (1.0 + inp.scale_b)[:, None]
    seen = np.ones(len(tang), bool) if recorded is None else recorded
    with np.errstate(invalid="ignore"):
        ok_t = (np.abs(tang - inp.tang) <= tol_t).all(axis=1) | (~seen & inp.singular)
        ok_b = (np.abs(bitang - inp.bitang) <= tol_b).all(axis=1) | (~seen & inp.singular)
    ok = ok_t & ok_b
    nonfinite = int((~np.isfinite(tang[seen])).any(axis=1).sum() + (~np.isfinite(bitang[seen])).any(axis=1).sum())
    share = float(ok.mean()) if len(ok) else 1.0
    passed = share >= MIN_SHARE and nonfinite == 0
    worst = None
    if not ok.all():
        err = np.nan_to_num(np.abs(tang - inp.tang).max(axis=1) + np.abs(bitang - inp.bitang).max(axis=1), nan=9.0)
        # the clearest counterexample: a failing triangle whose UV matrix is well conditioned
        failing = np.where(~ok)[0]
        decided = failing[~(inp.singular | inp.flat)[failing]]  # a triangle with a tangent to show
        failing = decided if len(decided) else failing
        conditioning = np.abs(inp.m_inv[failing]).max(axis=1) * (1 + inp.scale_t[failing] + inp.scale_b[failing])
        worst = int(failing[np.argmin(conditioning - 1e-9 * err[failing])])
    return TangentVerdict(
        passed, share, nonfinite, worst, None if passed else likely_cause(tang, bitang, inp, ok_t, ok_b, seen)
    )


def likely_cause(
    tang: np.ndarray,
    bitang: np.ndarray,
    inp: TangentInputs,
    ok_t: np.ndarray,
    ok_b: np.ndarray,
    seen: np.ndarray | None = None,
) -> str | None:
    """A mistake EXERCISE.md lists, read off what the region wrote on most triangles."""
    skipped = (np.zeros(len(tang), bool) if seen is None else ~seen) & ~inp.singular
    if skipped.sum() and float(np.mean(skipped | (ok_t & ok_b))) > 0.99:
        return (
            f"the page adds nothing for {int(skipped.sum())} triangles whose UVs are not degenerate (a `continue` "
            "or `break` before the end of the region?)"
        )
    near = lambda x, y: np.nan_to_num(np.abs(x - y), nan=9.0).max(axis=1) < 1e-3  # noqa: E731
    most = lambda m: float(np.mean(m)) > 0.9  # noqa: E731
    with np.errstate(invalid="ignore"):  # NaN is not zero: a region that writes NaN wrote something
        zero = (np.abs(tang).max(axis=1) == 0) & (np.abs(bitang).max(axis=1) == 0)
    if most(zero):
        return "tang and bitang stay zero: the region does not write them (is it empty?)"
    if most(~np.isfinite(tang).all(axis=1) | ~np.isfinite(bitang).all(axis=1)):
        return "the tangents are NaN: a division by a zero length, or an index past the end of a vector?"
    if most(near(tang, inp.bitang) & near(bitang, inp.tang)):
        return "tangent and bitangent are swapped: T uses M_inv[0] and M_inv[1], B uses M_inv[2] and M_inv[3]"
    for got, ref, name in ((tang, inp.tang, "tang"), (bitang, inp.bitang, "bitang")):
        with np.errstate(invalid="ignore", divide="ignore"):
            length = np.linalg.norm(got, axis=1)
            direction = np.einsum("ij,ij->i", got, ref) / length
        if most((np.abs(length - 1) > 1e-3) & (direction > 1 - 1e-6)):
            return f"{name} points the right way but is not unit length: normalise it (vec3.normalize({name}, {name}))"
    if most(ok_t) and most(near(bitang, inp.tang)):
        return (
            "bitang holds the tangent: normalised into the wrong vector? vec3.normalize(out, v) writes "
            "v's direction into out, so normalise each into itself (vec3.normalize(bitang, bitang))"
        )
    unit = formulas.unit_or_zero
    m0, m1, m2, m3 = (inp.m_inv[:, k : k + 1] for k in range(4))
    plus = {
        "tang": [unit(m0 + inp.a + m1 * inp.b), unit(m0 * inp.a + m1 + inp.b), unit(m0 + inp.a + m1 + inp.b)],
        "bitang": [unit(m2 + inp.a + m3 * inp.b), unit(m2 * inp.a + m3 + inp.b), unit(m2 + inp.a + m3 + inp.b)],
    }
    for got, name in ((tang, "tang"), (bitang, "bitang")):
        if any(most(near(got, p)) for p in plus[name]):
            return f"{name} adds where it should multiply: `+` for `*` (M_inv[k] * a[i] + M_inv[k + 1] * b[i])"
    if most(ok_t) and most(
        near(bitang, inp.tang) | near(np.abs(bitang), np.abs(formulas.unit_or_zero(np.cross(inp.n, inp.tang))))
    ):
        return "the bitangent is built from the tangent: compute it from a and b with M_inv[2] and M_inv[3]"
    for got, ref, name in ((tang, inp.tang, "tang"), (bitang, inp.bitang, "bitang")):
        failing = ~(ok_t if name == "tang" else ok_b) & np.isfinite(got).all(axis=1)
        if not failing.any():
            continue
        g, r = got[failing], ref[failing]
        scale = np.linalg.norm(g, axis=1) * np.linalg.norm(r, axis=1) + 1e-30
        parallel = np.linalg.norm(np.cross(g, r), axis=1) <= 1e-4 * scale
        for k in range(3):
            # a wrong component before normalising: the other two stay parallel to the formula's
            j1, j2 = (j for j in range(3) if j != k)
            sub = np.abs(g[:, j1] * r[:, j2] - g[:, j2] * r[:, j1]) <= 1e-4 * scale
            if float(np.mean(sub & ~parallel)) > 0.9:
                return f"{name}[{k}] is wrong while its other components are right: a mistyped index or operator there?"
    said = [w for w in (_combination(tang, inp, "tang", 0), _combination(bitang, inp, "bitang", 2)) if w]
    if said:
        return "; ".join(said)
    if most(ok_t) and not most(ok_b):
        return "the tangent is right, the bitangent is not"
    if most(ok_b) and not most(ok_t):
        return "the bitangent is right, the tangent is not"
    return None


def _combination(got: np.ndarray, inp: TangentInputs, name: str, first: int) -> str | None:
    """Which of M_inv's entries (or 1, or none) ``got`` takes a and b with, where that explains
    95 % of the triangles and is not the course's (M_inv[first] a + M_inv[first + 1] b)."""
    coef = {f"M_inv[{k}]": inp.m_inv[:, k : k + 1] for k in range(4)}
    coef |= {f"-M_inv[{k}]": -inp.m_inv[:, k : k + 1] for k in range(4)}
    coef |= {"1": np.ones((len(got), 1)), "0": np.zeros((len(got), 1))}
    use = ~(inp.singular | inp.flat) & np.isfinite(got).all(axis=1)
    if use.sum() < 10:
        return None
    best, share = None, 0.0
    for x, cx in coef.items():
        for y, cy in coef.items():
            pred = formulas.unit_or_zero(cx * inp.a + cy * inp.b)
            s = float(np.mean(np.abs(got - pred).max(axis=1)[use] < 1e-3))
            if s > share:
                best, share = (x, y), s
    if best is None or share < 0.95 or best == (f"M_inv[{first}]", f"M_inv[{first + 1}]"):
        return None
    terms = [f"{c} * a" if c != "1" else "a" for c in best[:1] if c != "0"]
    terms += [f"{c} * b" if c != "1" else "b" for c in best[1:] if c != "0"]
    expr = " + ".join(terms).replace("+ -", "- ") if terms else "0"
    return f"your {name} is normalize({expr}); the course's is normalize(M_inv[{first}] * a + M_inv[{first + 1}] * b)"


def counterexample(i: int, tang: np.ndarray, bitang: np.ndarray, inp: TangentInputs) -> str:
    v = lambda x: "(" + ", ".join(f"{float(c):.4g}" for c in x) + ")"  # noqa: E731
    return feedback.example(
        f"triangle {i}: a = {v(inp.a[i])}, b = {v(inp.b[i])}, M_inv = {v(inp.m_inv[i])}",
        f"tang = {v(tang[i])}, bitang = {v(bitang[i])}",
        f"tang = {v(inp.tang[i])}, bitang = {v(inp.bitang[i])}",
    )


# --- what the page uploads --------------------------------------------------------------------


def _normalize(v: np.ndarray) -> np.ndarray:
    """gl-matrix 2.8.1's vec3.normalize in place: a zero (or NaN) vector is left as it is."""
    with np.errstate(invalid="ignore", divide="ignore"):
        length2 = np.einsum("ij,ij->i", v, v)
        return np.where((length2 > 0)[:, None], v / np.sqrt(np.where(length2 > 0, length2, 1.0))[:, None], v)


@dataclass(frozen=True)
class PageUpload:
    """What the course solution's page uploads for aVertexTangent / aVertexBitangent, and the
    vertices where that is decided (:func:`upload_of`)."""

    tang: np.ndarray  # (V, 3)
    bitang: np.ndarray
    decided: np.ndarray  # (V,) bool


def upload_of(tang: np.ndarray, bitang: np.ndarray, faces: np.ndarray, inp: TangentInputs) -> PageUpload:
    """A page's uploaded tangents as the reference (the solution's region run in the student's
    page). Undecided: the vertices of triangles with degenerate UVs (no tangent exists) or with
    zero area (v1 = v2, a pole of a sphere: the formula's m0 a + m1 b cancels, and what is left
    is float32 rounding, which another order of the same operations, `vec3.scaleAndAdd`, rounds
    to another unit vector)."""
    decided = np.isfinite(tang).all(axis=1) & np.isfinite(bitang).all(axis=1)
    decided[faces[inp.singular | inp.flat].ravel()] = False
    return PageUpload(tang, bitang, decided)


def with_solution(region: JSRegion, js: Any) -> JSRegion | None:
    """The student's file with the course solution's region (``js.solution``) in place of theirs:
    the page whose upload is the reference (None for a region alone, or an exercise without one)."""
    if not region.text or not js.solution:
        return None
    text = region.text[: region.start] + js.solution + region.text[region.end :]
    return JSRegion(
        js.solution, region.first_line, region.how, region.label, text, region.start, region.start + len(js.solution)
    )


def page_upload(positions: np.ndarray, faces: np.ndarray, inp: TangentInputs) -> PageUpload:
    """The course template's sums over each vertex's triangles (normals weighted by its
    ``acos(dot(a, b))``), normalised and made orthogonal to the vertex normal (EXERCISE.md, "Mesh
    and per-vertex data"), of the formula's tangents, in float64: the reference where the
    solution's region cannot be run in the student's page, and the tests' independent one."""
    v = len(positions)
    with np.errstate(invalid="ignore"):
        weight = np.arccos(np.einsum("ij,ij->i", inp.a, inp.b))  # the page's Math.acos(vec3.dot(a, b))
    sums = [np.zeros((v, 3)) for _ in range(3)]
    for k in range(3):
        for total, per in zip(sums, (inp.n * weight[:, None], inp.tang, inp.bitang), strict=True):
            np.add.at(total, faces[:, k], per)
    n, t, b = (_normalize(x) for x in sums)
    t = _normalize(t - n * np.einsum("ij,ij->i", n, t)[:, None])
    b = _normalize(b - n * np.einsum("ij,ij->i", n, b)[:, None])
    return upload_of(t, b, faces, inp)


UPLOAD_TOLERANCE = 1e-4
"""Per component of the uploaded unit vectors: float32 sums of up to a vertex's triangles'
unit tangents, three normalisations and a projection, against float64."""


@dataclass(frozen=True)
class UploadVerdict:
    passed: bool
    share_ok: float  # of the decided vertices
    worst: int | None  # a vertex where the upload differs most


def judge_upload(tang: np.ndarray | None, bitang: np.ndarray | None, expected: PageUpload) -> UploadVerdict:
    """Whether the page draws with the solution's tangents: every decided vertex within
    :data:`UPLOAD_TOLERANCE` (a buffer missing or of the wrong length draws nothing right)."""
    if tang is None or bitang is None or tang.shape != expected.tang.shape or bitang.shape != expected.bitang.shape:
        return UploadVerdict(False, 0.0, None)
    with np.errstate(invalid="ignore"):
        err = np.maximum(np.abs(tang - expected.tang).max(axis=1), np.abs(bitang - expected.bitang).max(axis=1))
    err = np.where(np.isnan(err), np.inf, err)[expected.decided]
    ok = err <= UPLOAD_TOLERANCE
    share = float(ok.mean()) if len(ok) else 1.0
    worst = None if ok.all() else int(np.flatnonzero(expected.decided)[int(np.argmax(err))])
    return UploadVerdict(bool(ok.all()), share, worst)


@dataclass(frozen=True)
class PageVerdict:
    """The tangent task's verdict: a whole file's by what its page uploads (the region's own
    tangents explain a failure); a region alone's by its tangents per triangle."""

    passed: bool
    triangles: TangentVerdict
    upload: UploadVerdict | None  # None: a region alone


def page_verdict(run: RegionRun, inp: TangentInputs, expected: PageUpload | None) -> PageVerdict:
    v = judge(*run.pair, inp, run.recorded)
    if run.page is None or expected is None:
        return PageVerdict(v.passed, v, None)
    up = judge_upload(run.page.uploaded_tang, run.page.uploaded_bitang, expected)
    return PageVerdict(up.passed, v, up)
