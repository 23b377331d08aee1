"""The words students read: every sentence a verdict leads with, in one place.

The grading logic (``vc10.grading.grader``) decides what is wrong and hands the facts here; a
known mistake's own hint is the exercise's data (``vc10.exercise``, ``Mistake.hint``). Changing a
wording never changes how a verdict is reached.
"""

from __future__ import annotations

from typing import Any


def sentence(text: str) -> str:
    """A lead sentence: capital first, one full stop."""
    text = text.strip().rstrip(".")
    end = "" if text.endswith(("?", "!")) else "."
    return text[:1].upper() + text[1:] + end if text else ""


# --- render-graded tasks (2-4) ------------------------------------------------------------------


def render_passed(what: str, checked: str) -> str:
    return f"Your {what} matches the course solution in all {checked}."


def render_differs(what: str, times: list[str], where: str) -> str:
    return f"Your {what} differs from the course solution at t = {', '.join(times)}, most {where} of the frame."


def render_nan(what: str, pixels: int, t: float) -> str:
    return (
        f"Your {what} writes NaN or Inf at {pixels} pixels at t = {t:g} (the canvas shows them as black): "
        "normalize() of a zero vector, pow() or sqrt() of a negative number, 0/0?"
    )


def counterexample(example: str) -> str:
    """One counterexample, on lines of its own where it is :func:`example`'s."""
    return f"Counterexample:\n{example}" if "\nyours: " in example else f"Counterexample: {example}."


def also(hint: str) -> str:
    return f"Also: {hint}."


def probe_right_render_wrong(what: str, defines: str) -> str:
    return (
        f"{PROBE_RIGHT_PREFIX} {defines} on every input the function-level test tried, yet "
        f"the picture of your {what} differs from the solution's: the course staff will take a look."
    )


def probe_wrong_render_right(hint: str = "") -> str:
    hint = hint.rstrip(".")
    return (
        f"The pictures match, so this test is credited; on inputs the function-level test chose, your region "
        f"differs{f' ({hint[:1].lower() + hint[1:]})' if hint else ''}. The course staff will take a look."
    )


PICTURE_POINTER = "The report shows the course solution's picture beside yours"


def picture_pointer(t: float, coded: bool) -> str:
    return f"{PICTURE_POINTER} at t = {t:g}{' with the coded texture (red = u, green = v)' if coded else ''}."


# --- task 1 (Phong) -----------------------------------------------------------------------------


def phong_passed(function: str, variant: str) -> str:
    return f"Your {function} is right (it matches: {variant})."


def phong_cause(hint: str) -> str:
    return sentence(f"Your Phong is wrong: {hint}")


# --- human look ---------------------------------------------------------------------------------

HUMAN_LOOK_PROBE_STRICTER = "the render passed, the function-level probe found a difference"
HUMAN_LOOK_RENDER_STRICTER = "the render failed, the function-level probe found the region right"
HUMAN_LOOK_PROBE_FAILED = "vc10's function-level harness could not run on this file; the render decided alone"


def probe_could_not_run(function: str) -> str:
    return (
        f"vc10's function-level test of {function} could not run on your file (a limit of vc10's harness, "
        "not a mistake of yours), so the renders decided, whose camera is always at the origin; the course "
        "staff will take a look."
    )


# --- the whole shader: compile errors, code outside the regions, endless loops -----------------


def outside_note(lines: str, label: str, harmful: bool, checked: bool = True) -> str:
    head = f"Your code outside the task regions differs from the course's template at {lines} of {label} "
    if harmful:
        return head + "(comments and spacing ignored): it changes the picture, so every task loses its credit."
    if not checked:  # it does not compile with the solution's regions: no picture to tell by
        return (
            head
            + "(comments and spacing ignored); whether it changes the picture could not be checked, as it does not compile."
        )
    return head + "(comments and spacing ignored); it does not change the picture."


COMPILE_OUTSIDE = "Your shader does not compile, and the error is outside the task regions, so no task could be graded."


def compile_in_region(label: str) -> str:
    return f"Your TASK {label}) code does not compile, so this task could not be graded."


def outside_harmful(lines: str, label: str) -> str:
    return (
        f"Your code outside the task regions ({lines} of {label}) changes the picture, so this task cannot be "
        "credited: keep the template's code outside the TASK regions as it is."
    )


REGION_RIGHT = "Your region itself is right."
LOOP_MASKED = "Its picture is right on vc10's renderer, which silently stops such loops."
PROBE_RIGHT_PREFIX = "Your region computes the course's"


def render_said(summary: str) -> str:
    return f"This task's render: {summary}"


def endless_loop(where: str, at: str) -> str:
    return sentence(f"{where} has a loop that never ends ({at}): a browser would hang or lose the WebGL context")


def phong_nonfinite(count: int) -> str:
    return f"It returns NaN or Inf for {count} inputs."


def browser_verified(where: str, near: float, renderer: str, agrees: bool) -> str:
    return (
        f"Close to the tolerance at {where} ({near:.2f} of its limit): re-rendered in the browser ({renderer}), "
        f"which {'agrees with' if agrees else 'overrules'} vc10's renderer."
    )


# --- the JavaScript tangent task ----------------------------------------------------------------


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
    return (
        "Your tangents or bitangents differ from T = normalize(M_inv[0] a + M_inv[1] b), "
        "B = normalize(M_inv[2] a + M_inv[3] b)."
    )


def js_counterexample(text: str) -> str:
    return counterexample(text)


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


def js_upload_counterexample(vertex: int, tang: Any, bitang: Any, exp_t: Any, exp_b: Any) -> str:
    v = lambda x: "(" + ", ".join(f"{float(c):.4g}" for c in x) + ")"  # noqa: E731
    return counterexample(
        example(
            f"vertex {vertex} of the mesh, as the page uploads it",
            f"tangent {v(tang)}, bitangent {v(bitang)}",
            f"tangent {v(exp_t)}, bitangent {v(exp_b)} (the solution's page)",
        )
    )


def js_effect(visible: bool, t: float) -> str:
    return (
        "With your tangents the course solution's normal mapping looks different"
        if visible
        else "With your tangents the picture changes little (within the render tolerance), but the vectors are wrong"
    ) + f" (the report shows it at t = {t:g})."


# --- what the course page cannot compile (vc10.grading.pagejudge) ---------------------------------


def page_refused(judge: str, alert: str) -> str:
    """The overall output's line above the refusals: what the student sees in their browser."""
    what = "link" if alert.startswith("Unable to initialize") else "compile"
    shown = f' ("{alert.split(":")[0]}")' if alert else ""
    return (
        f"The course page cannot {what} your shader: in the browser it shows an alert{shown} and draws "
        f"nothing, so no shader task earns points. {judge or 'The judge'} says:"
    )


def page_refused_task(judge: str, passed: bool) -> str:
    """A shader task's first line where the page cannot compile the shader."""
    region = " (your region itself computes the right thing)" if passed else ""
    return (
        f"No points: the course page cannot compile your shader, so it draws nothing{region}; "
        f"see the errors at the top ({judge or 'the judge'})."
    )


RENDERER_STRICTER = (
    "The browser's WebGL compiles your shader, but vc10's renderer (Mesa) cannot: the failing tasks "
    "are marked for the course staff to grade by hand, and no points are taken for it."
)


# --- what a region computes (vc10.grading.behaviour): said where no known mistake explains it ----


def example(inputs: str, yours: str, expected: str) -> str:
    """A counterexample as a student reads it: the inputs, their value, the expected value."""
    return f"inputs: {inputs}\nyours: {yours}\nexpected: {expected}"


def change(text: str) -> str:
    """What to change, after the sentence that says what the code does."""
    return sentence(text)


_PHONG_QUANTITY = {
    "R.V": "(R.V)^{n}",
    "N.H": "(N.H)^{n}, with the half vector H = normalize(L + V) (Blinn-Phong's)",
    "reflect(L, N).V": "(reflect(L, N).V)^{n}: R or V points the other way",
    "N.V": "(N.V)^{n}, with no reflected vector",
    "N.L": "(N.L)^{n}, with no view vector",
    "L.V": "(L.V)^{n}, with no normal",
    "R.V with L not normalised": "(R.V)^{n} with R reflected from lightPos - position not normalised",
}


def _specular_words(quantity: str, n: float, factor: str) -> str:
    power = f"{n:g}"
    words = _PHONG_QUANTITY[quantity].format(n=power)
    if n == 1:
        words = "clamp" + words.replace("^1", "").replace(")", ", 0, 1)", 1) + " with no power"
    return f"{factor} times {words}" if factor else words


def phong_behaviour(
    diffuse: str | None, diffuse_right: bool, specular: tuple[str, float, str] | None, specular_right: bool
) -> str:
    """What a Phong function computes: the wrong part(s) by their formula, the right part said right."""
    d = f"your diffuse is {diffuse}" if diffuse else None
    s = f"your specular is {_specular_words(*specular)}" if specular else None
    if d and s:
        return sentence(f"{d}, and {s}")
    if d:
        rest = " (your specular term is right)" if specular_right else "; your specular is wrong too"
        return sentence(d + rest)
    lead = "your diffuse term is right, but " if diffuse_right else "your diffuse is wrong, and "
    return sentence(lead + (s or "so is your specular"))


def phong_change(diffuse_wrong: bool, specular_wrong: bool, e: float) -> str:
    parts = []
    if diffuse_wrong:
        parts.append("diffuse is clamp(dot(N, L), 0.0, 1.0) with L = normalize(lightPos - position)")
    if specular_wrong:
        parts.append(
            f"specular is pow(clamp(dot(R, V), 0.0, 1.0), {e:.1f}) with R = reflect(-L, N) and "
            "V = normalize(cameraPos - position)"
        )
    return sentence("The exercise's " + " and ".join(parts))


_PHONG_ARGUMENT = {
    "cameraPos": "V = normalize(cameraPos - position)",
    "lightPos": "L = normalize(lightPos - position)",
}


def phong_ignores(function: str, names: list[str]) -> str:
    which = " or ".join(f"`{n}`" for n in names)
    args = "arguments" if len(names) > 1 else "argument"
    return f"Your {function} returns the same values whatever {which} is: it never uses its {which} {args}."


def phong_ignores_change(names: list[str]) -> str:
    return sentence("Compute from the function's own arguments: " + " and ".join(_PHONG_ARGUMENT[n] for n in names))


PHONG_SWAPPED = "Your function returns (specular, diffuse): the two values are the wrong way round."
PHONG_SWAPPED_CHANGE = "Return vec2(diffuse, specular)."


def phong_wrong_where_negative() -> str:
    return (
        "Your diffuse term is right, and so is your specular wherever R.V >= 0; where R.V < 0 it is NaN or "
        "another value than 0."
    )


PHONG_NEGATIVE_CHANGE = (
    "Clamp R.V to [0, 1] before pow(): GLSL leaves pow() of a negative base undefined (NaN or garbage on many GPUs)."
)


def phong_fact_negative(count: int) -> str:
    return f"your diffuse goes below 0 (at {count} inputs): a light term is never negative"


PHONG_FACT_ABOVE_ONE = "your function returns values above 1: are L, V and N unit length?"
PHONG_FACT_NO_HIGHLIGHT = "your specular is 0 on every input: there is no highlight at all"


def phong_unexplained(function: str) -> str:
    return f"Your {function} returns other values than the course's Phong model, and no simple formula explains them."


def texture_behaviour(
    sampler: str, coordinates: str, at_texcoord: bool, how: str, order: str, lost: tuple[str, float] | None
) -> str:
    """What a txtColor is: which texture, where, and what was done to the texel."""
    where = "at texCoord" if at_texcoord else f"at {coordinates}, where texCoord = (u, v)"
    text = f"Your txtColor is {sampler} looked up {where}"
    if how:
        text += f", {how} the vertex colour `color`"
    if order != "rgb":
        text += f", with its channels in the order .{order}"
    if lost:
        text += f", with its {dict(r='red', g='green', b='blue')[lost[0]]} channel always {lost[1]:g}"
    return sentence(text)


TEXTURE_VERTEX_COLOUR = "Your txtColor is the vertex colour `color` on every input: no texture is looked up."
TEXTURE_GREY = "Your txtColor has equal red, green and blue on every input: a grey, not the texture's colour."
TEXTURE_CHANGE = "The exercise's txtColor is texture2D(uSamplerTexture, texCoord), as it is."


_NPRIME = "n' = normalize(2c - 1) from the normal-map texel c"
_FRAME_WORDS = {"T": "world_tang", "B": "world_bitang", "N": "world_normal"}


def normal_behaviour(formula: str) -> str:
    """What a task-3 normal is, from the formula that explains it (vc10.grading.behaviour.normalmap)."""
    x = "n'" if "n'" in formula else "c"
    with_x = _NPRIME if x == "n'" else "c the normal-map texel as it is (not mapped to 2c - 1)"
    if formula.endswith(" alone"):
        k = formula[0]
        return (
            f"Your normal is {_FRAME_WORDS[k]} normalised, whatever the normal-map texel is: the normal map "
            "has no effect."
        )
    if formula.endswith("in the world's axes"):
        texel = "n' = normalize(2c - 1), the remapped normal-map texel c," if x == "n'" else "the normal-map texel c"
        return (
            f"Your normal is {texel} as it is: its x, y and z are used as the world's, never turned into the "
            "surface's T, B, N frame."
        )
    if formula.startswith("transpose("):
        return (
            f"Your normal is {formula}, with {with_x}: the frame is transposed ({x} * mat3(T, B, N) multiplies by "
            "the transpose, which turns the other way)."
        )
    if formula.startswith("normalize(N + "):
        return f"Your normal is {formula}, with {with_x}: the texel is added to N, not turned into the T, B, N frame."
    if "uSamplerTexture" in formula:
        return "Your normal is built from a texel of uSamplerTexture (the base colour), not of the normal map."
    return sentence(f"Your normal is {formula}, with {with_x}")


def normal_depends(used: list[str], unused: list[str]) -> str:
    on = ", ".join(used) if used else "none of its inputs"
    return sentence(f"Your normal depends on {on} but not on {' or '.join(unused)}; the exercise's uses all four")


NORMAL_CHANGE = (
    "The exercise's normal is normalize(T * n'.x + B * n'.y + N * n'.z), with T, B, N the normalised world_tang, "
    f"world_bitang and world_normal and {_NPRIME}."
)


_LOOKUP = {
    "mirror": "the mirror direction reflect(I, normal)",
    "mirror reversed": "the mirror direction reversed, -reflect(I, normal) (the vector from the surface to the camera "
    "went into reflect())",
    "mirror about world_normal": "the mirror direction about world_normal, not about the normal-mapped `normal`",
    "normal": "the normal itself, not a reflected direction",
    "world_normal": "world_normal itself, not a reflected direction",
    "view": "the view direction I = normalize(world_pos - uCameraPos) itself, not reflected",
    "to camera": "the direction to the camera, -I, not reflected",
}
_TURN = {
    "once": "turned by uViewSkyboxMatrix",
    "none": "not turned by uViewSkyboxMatrix",
    "twice": "turned by uViewSkyboxMatrix twice",
    "inverted": "turned by the inverse (the transpose) of uViewSkyboxMatrix",
    "incident only": "with uViewSkyboxMatrix turning the incident vector before reflect() instead of the result",
}


def _weight_words(weight: str) -> str:
    return "1 (no weight)" if weight.startswith("1, ") else weight


def reflection_behaviour(direction: tuple[str, str], right_d: bool, weight: str | None, right_w: bool) -> str:
    """What a colReflected is: the lookup direction and the weight, the wrong one(s) by formula."""
    looks = f"{_LOOKUP[direction[0]]}, {_TURN[direction[1]]}"
    if right_d:
        w = f"weights it by {_weight_words(weight)}" if weight else "its weight is not 1 - clamp(V.normal, 0, 1)"
        return sentence(f"Your reflection looks up the right direction, but {w}")
    if right_w:
        return sentence(f"Your reflection's weight is right, but it looks up {looks}")
    w = f"weighted by {_weight_words(weight)}" if weight else "and its weight is wrong too"
    return sentence(f"Your reflection looks up {looks}, {w}")


def reflection_law(law: tuple[bool, bool, bool] | None, weight: str | None, right_w: bool) -> str:
    """A lookup direction no formula explains, by the parts of the mirror law it keeps."""
    if law is None:
        return sentence(f"Your reflection is weighted by {_weight_words(weight or '')}")
    angle, plane, away = law
    parts = [
        "makes the same angle with the normal as the view vector"
        if angle
        else "makes another angle with the normal than the view vector does",
        "lies in the plane of the view vector and the normal"
        if plane
        else "leaves the plane of the view vector and the normal",
        "points away from the surface" if away else "points into the surface",
    ]
    text = f"Your lookup direction (turned back by uViewSkyboxMatrix) {parts[0]}, {parts[1]} and {parts[2]}"
    if all(law):
        text = "Your lookup direction keeps the mirror law only after some other turn than uViewSkyboxMatrix's"
    tail = (
        "; its weight is right"
        if right_w
        else (f"; it is weighted by {_weight_words(weight)}" if weight else "; its weight is wrong too")
    )
    return sentence(text + tail + " (the mirror law asks for the same angle, in that plane, away from the surface)")


REFLECTION_ZERO = "Your colReflected is 0 on every input: nothing is looked up in uSamplerEnvMap."
REFLECTION_CHANGE = (
    "The exercise's colReflected is textureCube(uSamplerEnvMap, r) * k, with r = uViewSkyboxMatrix * "
    "reflect(I, normal), I = normalize(world_pos - uCameraPos), and k = 1 - clamp(dot(V, normal), 0, 1) with V = -I."
)


def example_parts(line: str) -> list[tuple[str, str]] | None:
    """The rows of a :func:`counterexample` of :func:`example`'s lines (None for any other line)."""
    head, _, rest = line.partition("\n")
    if head != "Counterexample:" or not rest.startswith("inputs: "):
        return None
    rows = []
    for row in rest.split("\n"):
        key, _, value = row.partition(": ")
        rows.append((key, value))
    return rows
