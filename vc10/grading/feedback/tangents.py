"""Task 3a's words (the JavaScript tangent task, ``vc10.grading.checks.tangents``): what was run,
how it was judged, and what is wrong with the tangents."""

from __future__ import annotations

from typing import Any

from vc10.grading.feedback import JS_DIFFERS, sentence
from vc10.grading.outcome import Counterexample


def js_not_submitted(files: list[str]) -> str:
    return (
        f"Not submitted: no exercise JavaScript file ({', '.join(files)}, ...) was found. Hand in the whole "
        "exercise folder (or a zip of it) to have the tangent task graded."
    )


JS_NO_GL_MATRIX = "Not graded: the grader has no gl-matrix 2.8.1 (a set-up problem, not yours)."
JS_RIGHT = "Your tangents and bitangents are right."
JS_NAN_TANGENTS = "In the browser, your NaN tangents would leave the normal-mapped normals undefined."


def js_too_large(label: str, size: int, limit: int) -> str:
    return (
        f"{label}: {size / 2**20:.1f} MiB, more than the {limit // 2**20} MiB vc10 reads of the main JavaScript "
        "file (the course's is about 25 kB): hand in the exercise's own file."
    )


def js_unreadable(label: str, exc: Exception) -> str:
    return f"{label}: cannot be read as UTF-8 text ({exc})."


def js_wrong(cause: str | None) -> str:
    if cause:
        return sentence(f"Your tangent frame is wrong: {cause}")
    return f"{JS_DIFFERS} T = normalize(M_inv[0] a + M_inv[1] b), B = normalize(M_inv[2] a + M_inv[3] b)."


_LIKELY = {
    "skips triangles": "the page adds nothing for {triangles} triangles whose UVs are not degenerate (a `continue` "
    "or `break` before the end of the region?)",
    "zero": "tang and bitang stay zero: the region does not write them (is it empty?)",
    "nan": "the tangents are NaN: a division by a zero length, or an index past the end of a vector?",
    "swapped": "tangent and bitangent are swapped: T uses M_inv[0] and M_inv[1], B uses M_inv[2] and M_inv[3]",
    "not normalised": "{vector} points the right way but is not unit length: normalise it "
    "(vec3.normalize({vector}, {vector}))",
    "normalised into the wrong vector": "bitang holds the tangent: normalised into the wrong vector? "
    "vec3.normalize(out, v) writes v's direction into out, so normalise each into itself "
    "(vec3.normalize(bitang, bitang))",
    "plus for times": "{vector} adds where it should multiply: `+` for `*` (M_inv[k] * a[i] + M_inv[k + 1] * b[i])",
    "bitangent from the tangent": "the bitangent is built from the tangent: compute it from a and b with M_inv[2] "
    "and M_inv[3]",
    "one component": "{vector}[{component}] is wrong while its other components are right: a mistyped index or "
    "operator there?",
    "bitangent wrong": "the tangent is right, the bitangent is not",
    "tangent wrong": "the bitangent is right, the tangent is not",
}
"""The likely causes of a wrong tangent frame (``vc10.grading.checks.jstask``), by kind."""


def js_likely(kind: str, params: dict[str, str]) -> str:
    """A likely cause's words (after "Your tangent frame is wrong:"), from its kind and parameters;
    ``combination``: the expression each wrong vector is normalised from (``tang``, ``bitang``)."""
    if kind == "combination":
        return "; ".join(
            f"your {name} is normalize({params[name]}); the course's is "
            f"normalize(M_inv[{first}] * a + M_inv[{first + 1}] * b)"
            for name, first in (("tang", 0), ("bitang", 2))
            if name in params
        )
    return _LIKELY[kind].format(**params)


def js_upload_wrong(region_right: bool, has_buffer: bool) -> str:
    """The page's upload differs from the solution's: said from what the region computed."""
    if not has_buffer:
        return (
            "The page draws the bauble without your tangents: when `gl.drawElements` draws, no buffer holds "
            "aVertexTangent and aVertexBitangent (the framework's upload in setup_bauble was changed?)."
        )
    if region_right:
        return (
            "Your TASK 3a) region computes the right tangent and bitangent for every triangle, but the page does "
            "not draw with them: something in your file changes what the page sums or uploads after the region "
            "(a replaced global such as Math.sqrt or Float32Array, a prototype, the mesh's arrays)."
        )
    return (
        "The tangents the page uploads differ from the course solution's, and your region leaves no "
        "per-triangle tang and bitang the page's loop could add up."
    )


def js_upload_counterexample(vertex: int, tang: Any, bitang: Any, exp_t: Any, exp_b: Any) -> Counterexample:
    """The page's upload at ``vertex`` beside the solution's, in the student's terms."""
    v = lambda x: "(" + ", ".join(f"{float(c):.4g}" for c in x) + ")"  # noqa: E731
    return Counterexample(
        f"vertex {vertex} of the mesh, as the page uploads it",
        f"tangent {v(tang)}, bitangent {v(bitang)}",
        f"tangent {v(exp_t)}, bitangent {v(exp_b)} (the solution's page)",
    )


def js_effect(visible: bool, t: float) -> str:
    return (
        "With your tangents the course solution's normal mapping looks different"
        if visible
        else "With your tangents the picture changes little (within the render tolerance), but the vectors are wrong"
    ) + f" (the report shows it at t = {t:g})."


def js_no_gl_matrix_detail(hint: str) -> str:
    return f"gl-matrix-min.js of gl-matrix 2.8.1 was not found: {hint}"


def js_cannot_load(label: str, why: str) -> str:
    """The file is not text the page could load (``why``: UTF-16, say)."""
    return f"{label}: {why}."


def js_error(message: str) -> str:
    """Where the page stops, or its region cannot be found, as the verdict's sentence."""
    return message + "."


def js_region_found(how: str, first_line: int) -> str:
    if how == "markers":
        return f"found by its markers (from line {first_line})"
    return f"found by {how} (from line {first_line})"


JS_RUNNING = "running your JavaScript file in V8 (the tangent test)"
JS_REFERENCE_SOLUTION = "the course solution's region in your page"
JS_REFERENCE_TEMPLATE = "the course template's page with the solution's tangents (float64)"


def js_method_page(label: str, as_module: bool, triangles: int, reference: str) -> str:
    """How a whole file was run and judged (``as_module``: in Node with jsdom, else in mini-racer's V8)."""
    how = (
        "as the ES module the page loads (its imports, jsdom's browser globals from the course's index.html) in Node"
        if as_module
        else "as the body of a strict async function (vc10's own browser globals) in V8"
    )
    return (
        f"your {label} run as the page runs it, {how}, with gl-matrix 2.8.1 and the mesh's "
        f"{triangles} triangles: the tangents the page uploads, against those of {reference}, "
        "and your region's per triangle against the float64 formula"
    )


def _nonfinite(count: int) -> str:
    return f"; {count} tangents or bitangents are NaN or Inf" if count else ""


def js_upload_details(share_ok: float, vertices: int, tolerance: float, triangle_share: float, nonfinite: int) -> str:
    return (
        f"{100 * share_ok:.2f} % of the {vertices} vertices the page draws with your tangents "
        f"within {tolerance:g} of the solution's; {100 * triangle_share:.2f} % of triangles within "
        "float32 rounding of the formula" + _nonfinite(nonfinite)
    )


def js_throws_later(message: str) -> str:
    """The file threw where the page still draws its first frame (after ``main()``, or in a
    frame callback of its own): the grade is the upload's. (The console's own words for it are
    V8's for an Error, jsdom's are not Chromium's for a DOM exception: not quoted.)"""
    return (
        f"your file throws ({message}), yet the page still draws its first frame;"
        " the browser's console reports it as an uncaught error"
    )


def js_method_region(triangles: int) -> str:
    """How a region handed in without its file was run and judged."""
    return (
        f"your TASK 3a) region in the course's loop over the mesh's {triangles} triangles, run as the page runs "
        "it (strict module code, the page's helpers, gl-matrix 2.8.1) in V8, against the float64 formula"
    )


def js_region_details(share_ok: float, nonfinite: int) -> str:
    return f"{100 * share_ok:.2f} % of triangles within float32 rounding of the formula" + _nonfinite(nonfinite)


def js_effect_evidence(test: str, t: float) -> str:
    """The label of the picture of the solution's shader drawn on the student's tangents."""
    return f"{test}: the solution's shader with your tangents, t = {t:g}"


def js_effect_detail(summary: str) -> str:
    return f"the solution's shader on your tangents against its own: {summary}"


# --- where the page stops (vc10.grading.checks.jsrun): ``where``/``at``, the file and line --------


def page_timeout(where: str, timeout_s: float) -> str:
    return (
        f"{where}: the page did not finish within {timeout_s:g} s (an endless loop? a `for (var i ...)` "
        f"inside the page's loop over the triangles reuses its counter i); a browser tab would hang too"
    )


def page_memory(where: str, memory_mb: int) -> str:
    return (
        f"{where}: the page used more than {memory_mb} MB of JavaScript memory running your file "
        "(allocating without bound?)"
    )


def page_not_run(where: str, message: str) -> str:
    return f"{where}: your JavaScript could not be run ({message})"


def page_not_a_module(at: str, label: str, message: str) -> str:
    return (
        f"{at}: the page cannot load {label} as a module (module code is strict, `await` reserved, "
        f"no top-level `return`): {message}; "
        f"the browser shows \"Uncaught {message}\" in its console and draws nothing"
    )


def page_throws(at: str, region_label: str | None, message: str) -> str:
    """The page throws (``region_label``: inside the task's region, else elsewhere in the file)."""
    what = f"your TASK {region_label}) region throws" if region_label else "the page's JavaScript stops here"
    return (
        f"{at}: {what}, run as the page runs it (strict module code): {message}; "
        f"the browser shows \"Uncaught {message}\" in its console and draws no bauble"
    )


def page_never_loops(where: str) -> str:
    return (
        f"{where}: the page never reaches its loop over the triangles (is `main()` "
        "called? does the file wait before it, on a top-level `await` that never settles?): it uploads no "
        "tangents, and draws nothing"
    )


def page_loop_left(where: str) -> str:
    return (
        f"{where}: the page's loop over the triangles stops early (a `return` "
        "or `throw` out of it): the page never uploads the tangents, and draws nothing"
    )


def page_never_draws(label: str) -> str:
    return (
        f"{label}: the page never draws the bauble: your file runs to its end without an error, "
        "but no `gl.drawElements` is reached (the page's `render`, called by `requestAnimationFrame`)"
    )
