"""Task 3's words: what a ``normal`` is (``vc10.grading.behaviour.normalmap``)."""

from __future__ import annotations

from vc10.grading.feedback import sentence

_NPRIME = "n' = normalize(2c - 1) from the normal-map texel c"
_FRAME_WORDS = {"T": "world_tang", "B": "world_bitang", "N": "world_normal"}


def normal_behaviour(formula: str, unused: list[str] | None = None) -> str:
    """What a task-3 normal is, from the formula that explains it (vc10.grading.behaviour.normalmap);
    ``unused``: the inputs measured unused (moved, nothing changed), None where not measured."""
    x = "n'" if "n'" in formula else "c"
    with_x = _NPRIME if x == "n'" else "c the normal-map texel as it is (not mapped to 2c - 1)"
    if formula.endswith(" alone"):
        k = formula[0]
        if unused is not None and "the normal-map texel" in unused:  # measured: the texel moved, nothing changed
            return (
                f"Your normal is {_FRAME_WORDS[k]} normalised, whatever the normal-map texel is: the normal map "
                "has no effect."
            )
        return f"Your normal is {_FRAME_WORDS[k]} normalised on nearly every input: the normal map barely changes it."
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
    if formula[:12] in ("normalize(T ", "normalize(B ", "normalize(N ") and formula.endswith(f" * {x})"):
        return (
            f"Your normal is {formula} (component by component, no frame), with {with_x}: the texel is never "
            "turned into the T, B, N frame."
        )
    if formula.startswith("normalize(N + "):
        return f"Your normal is {formula}, with {with_x}: the texel is added to N, not turned into the T, B, N frame."
    if "uSamplerTexture" in formula:
        return "Your normal is built from a texel of uSamplerTexture (the base colour), not of the normal map."
    return sentence(f"Your normal is {formula}, with {with_x}")


_TIMES = {2: "2c - 1 applied twice", 3: "2c - 1 applied three times"}
_INVERSE = {
    -1: "(c + 1) / 2 up to a factor: the inverse of 2c - 1, the encoding a normal map stores",
    -2: "(c + 3) / 4 up to a factor: the inverse of 2c - 1 applied twice",
}


def normal_remapped(remap: str, times: int) -> str:
    """The exercise's normal with the texel remapped by another ``a c + b`` (``times``: it is the
    exercise's 2c - 1 applied that often, -1 its inverse; 0 neither)."""
    what = _TIMES.get(times) or _INVERSE.get(times)
    return sentence(
        f"Your normal is normalize(T * m.x + B * m.y + N * m.z) with m = normalize({remap}) from the normal-map "
        f"texel c{f' ({what})' if what else ''}, where the exercise's m is normalize(2c - 1)"
    )


_GLSL_DECODE = {"2c - 1": "2.0 * c.{} - 1.0", "c": "c.{}", "0.5c + 0.5": "0.5 * c.{} + 0.5"}
"""One channel's decode as GLSL a student can paste (the sentence's parts keep the short names)."""


def normal_per_channel(decodes: list[str]) -> tuple[str, str]:
    """(the sentence, m as a formula) for a texel decoded channel by channel: ``decodes`` per
    x, y, z, each "2c - 1", "c" or "0.5c + 0.5"."""
    m = f"m = normalize(vec3({', '.join(_GLSL_DECODE[d].format(k) for d, k in zip(decodes, 'xyz'))}))"
    groups: dict[str, list[str]] = {}
    for d, k in zip(decodes, "xyz"):
        groups.setdefault(d, []).append(k)
    parts = [f"2c - 1 on {' and '.join(groups['2c - 1'])} only"] if "2c - 1" in groups else []
    parts += [f"{' and '.join(ks)} {_AS[d]}" for d, ks in groups.items() if d != "2c - 1"]
    text = (
        f"Your normal is normalize(T * m.x + B * m.y + N * m.z) with {m} from the normal-map texel c: "
        f"{', '.join(parts)}, where the exercise's m is normalize(2c - 1) on every channel"
    )
    return sentence(text), m


_AS = {
    "c": "the texel as it is (not mapped to 2c - 1)",
    "0.5c + 0.5": "encoded again (c * 0.5 + 0.5, the inverse of 2c - 1)",
}


def normal_fitted(formula: str) -> str:
    """A normal summed from the frame and the texel with coefficients of the student's own."""
    return sentence(f"Your normal is {formula}, with {_NPRIME}; the exercise's is {_RIGHT}")


def normal_ignores(names: list[str]) -> str:
    """Inputs measured unused: moving each alone changed the normal on no case."""
    return sentence(
        f"Your normal stays the same whatever {' or '.join(names)} is (moving it changes nothing); "
        "the exercise's uses world_tang, world_bitang, world_normal and the normal-map texel"
    )


NORMAL_UNEXPLAINED = (
    "Your normal differs from the exercise's, and no sum of T, B, N and the texel's channels n'.x, n'.y, n'.z "
    "(each term with a coefficient of its own, normalised or not) gives it."
)
_RIGHT = "normalize(T * n'.x + B * n'.y + N * n'.z)"


NORMAL_CHANGE = (
    "The exercise's normal is normalize(T * n'.x + B * n'.y + N * n'.z), with T, B, N the normalised world_tang, "
    f"world_bitang and world_normal and {_NPRIME}."
)
