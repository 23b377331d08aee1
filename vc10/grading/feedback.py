"""The words students read: every sentence a verdict leads with, in one place.

The grading logic (``vc10.grading.grader``) decides what is wrong and hands the facts here; a
known mistake's own hint is the exercise's data (``vc10.exercise``, ``Mistake.hint``). Changing a
wording never changes how a verdict is reached.
"""

from __future__ import annotations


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
    return f"Counterexample: {example}."


def also(hint: str) -> str:
    return f"Also: {hint}."


def probe_right_render_wrong(what: str, defines: str) -> str:
    return (
        f"Your region computes the course's {defines} on every input the function-level test tried, yet "
        f"the picture of your {what} differs from the solution's: the course staff will take a look."
    )


def probe_wrong_render_right(example: str, hint: str = "") -> str:
    return (
        f"The pictures match, so this test is credited; on inputs the function-level test chose, your region "
        f"differs{f' ({hint})' if hint else ''}: {example}. The course staff will take a look."
    )


def picture_pointer(t: float, coded: bool) -> str:
    return (
        f"The report shows the course solution's picture beside yours at t = {t:g}"
        f"{' with the coded texture (red = u, green = v)' if coded else ''}."
    )


# --- task 1 (Phong) -----------------------------------------------------------------------------


def phong_passed(function: str, variant: str) -> str:
    return f"Your {function} is right (it matches: {variant})."


def phong_cause(hint: str) -> str:
    return sentence(f"Your Phong is wrong: {hint}")


def phong_counterexample(function: str, example: str) -> str:
    return sentence(f"Your {function} is wrong: {example}")


# --- human look ---------------------------------------------------------------------------------

HUMAN_LOOK_PROBE_STRICTER = "the render passed, the function-level probe found a difference"
HUMAN_LOOK_RENDER_STRICTER = "the render failed, the function-level probe found the region right"
