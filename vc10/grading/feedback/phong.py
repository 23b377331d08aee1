"""Task 1's words (the Phong function): its verdicts, and what the function computes where no known
mistake explains it (``vc10.grading.behaviour.phong``)."""

from __future__ import annotations

from vc10.grading.feedback import sentence


def phong_passed(function: str, variant: str) -> str:
    return f"Your {function} is right (it matches: {variant})."


def phong_cause(hint: str) -> str:
    return sentence(f"Your Phong is wrong: {hint}")


def phong_nonfinite(count: int) -> str:
    return f"It returns NaN or Inf for {count} inputs."


def phong_found(
    diffuse: str | None, diffuse_right: bool, specular: str | None, specular_right: bool, e: float, searched: str
) -> str:
    """What a Phong function computes: each wrong output by the formula found for it, beside the
    exercise's; a wrong output no formula fits, said as such (``searched``: what was searched)."""
    parts = []
    for what, found, right, expected in (
        ("diffuse", diffuse, diffuse_right, "clamp(N.L, 0, 1)"),
        ("specular", specular, specular_right, f"clamp(R.V, 0, 1)^{e:g}"),
    ):
        if right:
            parts.append(f"your {what} term is right")
        elif found:
            parts.append(f"your {what} is {found}, where the exercise's is {expected}")
        else:
            parts.append(f"no expression of {searched} gives your {what}")
    if diffuse_right:
        return sentence(f"{parts[0]}, but {parts[1]}")
    if specular_right:
        return sentence(f"{parts[0]} ({parts[1]})")
    return sentence(f"{parts[0]}; {parts[1]}")


SUM_OF_BOTH = "the exercise's diffuse plus its specular"


def phong_template(function: str, value: str) -> str:
    return (
        f"Your {function} is still the course template's: it returns {value} whatever its arguments are, "
        "with no diffuse or specular computed."
    )


def phong_constant(function: str, value: str) -> str:
    return f"Your {function} returns {value} on every input: it uses none of its arguments."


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
    """Both outputs right on nearly every input, yet not on enough of them to pass."""
    return (
        f"Your {function} matches the course's Phong model on nearly every input, but not on all: "
        "the counterexample below is one where it differs."
    )
