"""The words students read: every sentence a verdict leads with, in one place.

The grading logic (``vc10.grading.grader``) decides what is wrong and hands the facts here; a
known mistake's own hint is the exercise's data (``vc10.exercise``, ``Mistake.hint``). Changing a
wording never changes how a verdict is reached. The sentences shared by the tasks are here; each
task's own are in a module mirroring ``vc10.grading.behaviour`` (``phong``, ``texture``,
``normalmap``, ``reflection``) and ``tangents`` (the JavaScript task), the set-up's in ``setup``.
"""

from __future__ import annotations

from vc10.grading.outcome import Counterexample


def number(x: float) -> str:
    """A fitted coefficient as a student would write it: 2, 0.5, -1, 0.25 (two decimals at most)."""
    r = round(float(x), 2)
    return f"{r:g}" if r != 0 else "0"


def glsl_float(x: float) -> str:
    """A constant as a GLSL float literal: 2.0, 0.5, 0.66 (GLSL ES 1.00 promotes no int to float,
    so a formula a student pastes needs the point)."""
    text = number(x)
    return text if any(ch in text for ch in ".e") else f"{text}.0"


def sentence(text: str) -> str:
    """A lead sentence: capital first, one full stop."""
    text = text.strip().rstrip(".")
    end = "" if text.endswith(("?", "!")) else "."
    return text[:1].upper() + text[1:] + end if text else ""


# --- render-graded tasks (2-4) ------------------------------------------------------------------


def render_passed(what: str, checked: str) -> str:
    return f"Your {what} matches the course solution in all {checked}."


RENDER_DIFFERS = "differs from the course solution at t ="
JS_DIFFERS = "Your tangents or bitangents differ from"


def render_differs(what: str, times: list[str], where: str) -> str:
    return f"Your {what} {RENDER_DIFFERS} {', '.join(times)}, most {where} of the frame."


def render_nan(what: str, pixels: int, t: float) -> str:
    return (
        f"Your {what} writes NaN or Inf at {pixels} pixels at t = {t:g} (the canvas shows them as black): "
        "normalize() of a zero vector, pow() or sqrt() of a negative number, 0/0?"
    )


def counterexample(found: Counterexample) -> str:
    """One counterexample as the output shows it: the inputs, their value, the expected value,
    each on a line of its own (the report shows the same fields as a table)."""
    return f"Counterexample:\ninputs: {found.inputs}\nyours: {found.yours}\nexpected: {found.expected}"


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


def probe_said(passed: bool, share: float, mistake: str | None) -> str:
    """The details' line of what a render-graded task's function-level probe found (for the staff)."""
    if passed:
        return "function-level probe: agrees with the course formula on every case"
    known = f"; matches the known mistake '{mistake}'" if mistake else ""
    return f"function-level probe: agrees on {100 * share:.1f} % of its cases{known}"


PROBE_COULD_NOT_RUN_HERE = "function-level probe: could not run on this region (it needs code from elsewhere)"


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


def endless_loop(task: str | None, at: str) -> str:
    """``task``: the label of the task whose region holds the loop (None: outside the regions)."""
    where = f"your TASK {task}) code" if task is not None else "your code outside the task regions"
    return sentence(f"{where} has a loop that never ends ({at}): a browser would hang or lose the WebGL context")


def browser_verified(where: str, near: float, renderer: str, agrees: bool) -> str:
    return (
        f"Close to the tolerance at {where} ({near:.2f} of its limit): re-rendered in the browser ({renderer}), "
        f"which {'agrees with' if agrees else 'overrules'} vc10's renderer."
    )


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


def change(text: str) -> str:
    """What to change, after the sentence that says what the code does."""
    return sentence(text)
