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
