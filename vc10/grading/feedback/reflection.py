"""Task 4's words: what a ``colReflected`` is (``vc10.grading.behaviour.reflection``): the lookup
direction the search found, written as the exercise's code would write it, with what it means
beside it, and the weight."""

from __future__ import annotations

import re

from vc10.grading.feedback import sentence

RIGHT_WEIGHT = "1 - clamp(V.normal, 0, 1)"
RIGHT_LOOKUP = "uViewSkyboxMatrix * reflect(I, normal)"

# the grammar's vectors as the region writes them (I and V as the exercise's change sentence defines them)
_VECTOR = {
    "I": "I",
    "V": "V",
    "Il": "normalize(world_pos - world_light)",
    "L": "normalize(world_light - world_pos)",
    "normal": "normal",
    "world_normal": "world_normal",
    "nsum": "normalize(normal + world_normal)",
}
# what a base vector means, where it is not the exercise's reflect(I, normal)
_BASE = {
    ("reflect", "V", "normal"): "the mirror direction reversed: the vector from the surface to the camera went into "
    "reflect()",
    ("reflect", "normal", "I"): "reflect()'s arguments swapped: the normal mirrored about the incident vector",
    ("reflect", "normal", "V"): "reflect()'s arguments swapped: the normal mirrored about the view vector",
    ("reflect", "I", "world_normal"): "the mirror direction about world_normal instead of the normal-mapped `normal`",
    ("reflect", "I", "nsum"): "the mirror direction about normalize(normal + world_normal)",
    ("reflect", "Il", "normal"): "the light's incident vector reflected instead of the camera's",
    ("reflect", "L", "normal"): "the light vector reflected instead of the camera's incident vector",
    ("normal",): "the normal itself, not a reflected direction",
    ("world_normal",): "world_normal itself, not a reflected direction",
    ("I",): "the view direction I = normalize(world_pos - uCameraPos) itself, not reflected",
    ("V",): "the direction to the camera, -I, not reflected",
    ("Il",): "the light's incident vector itself, not reflected",
    ("L",): "the light vector itself, not reflected",
}
_TURN = {
    "twice": "turned by uViewSkyboxMatrix twice",
    "transpose": "turned by the inverse (the transpose) of uViewSkyboxMatrix",
    "point": "turned as a point (w = 1): the matrix's translation added",
    "incident": "with uViewSkyboxMatrix turning the incident vector before reflect() instead of the result",
}
NOT_TURNED = "not turned by uViewSkyboxMatrix: every skybox gives the same lookup"
TEXEL_UNUSED = "moving the normal-map texel changes nothing: `normal` is never used"
SEARCHED = (
    "Your lookup direction is none the search builds from I, V, normal, world_normal and world_light (reflect() "
    "either way round, refract(), uViewSkyboxMatrix as a direction, a point, twice or transposed, swizzles, signs)"
)


def _plain(text: str) -> bool:
    """A name or one call (``reflect(I, normal)``): no brackets needed before a swizzle or a sign."""
    if " " not in text:
        return True
    text = re.sub(r"\)\.[xyz]{3}$", ")", text)  # reflect(I, normal).zyx is as plain as the call
    head = text.find("(")
    if head <= 0 or " " in text[:head] or not text.endswith(")"):
        return False
    depth = 0
    for i, ch in enumerate(text[head:], head):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0:
            return i == len(text) - 1
    return False


def _reordered(text: str, order: tuple[int, ...], signs: tuple[int, ...]) -> str:
    """``text`` with its components reordered (``.xzy``) and signs flipped (``-x`` or ``* vec3(..)``)."""
    if tuple(order) != (0, 1, 2):
        text = f"{text if _plain(text) else f'({text})'}.{''.join('xyz'[k] for k in order)}"
    if tuple(signs) == (-1, -1, -1):
        return f"-{text}" if _plain(text) else f"-({text})"
    if tuple(signs) != (1, 1, 1):
        text = f"{text if _plain(text) else f'({text})'} * vec3({', '.join(str(s) for s in signs)})"
    return text


def lookup_formula(
    base: tuple[str, ...], turn: str, order: tuple[int, ...], signs: tuple[int, ...], when: str, eta: float | None
) -> str:
    """The lookup direction as the region would write it: ``uViewSkyboxMatrix * reflect(normal, I)``,
    ``(uViewSkyboxMatrix * reflect(I, normal)).xzy``, ``uViewSkyboxMatrix * vec4(r, 1.0)``."""
    args = [_VECTOR[a] for a in base[1:]]
    if turn == "incident":
        args[0] = f"uViewSkyboxMatrix * {args[0]}"
    if len(base) == 1:
        x = _VECTOR[base[0]]
    elif base[0] == "refract":
        x = f"refract({', '.join(args)}, {eta:g})"
    else:
        x = f"reflect({', '.join(args)})"
    if when == "before":
        x = _reordered(x, order, signs)
    inner = x if _plain(x) else f"({x})"
    x = {
        "once": f"uViewSkyboxMatrix * {inner}",
        "twice": f"uViewSkyboxMatrix * (uViewSkyboxMatrix * {inner})",
        "transpose": f"vec4({x}, 0.0) * uViewSkyboxMatrix",
        "point": f"uViewSkyboxMatrix * vec4({x}, 1.0)",
    }.get(turn, x)
    return _reordered(x, order, signs) if when == "after" else x


def _components(order: tuple[int, ...], signs: tuple[int, ...]) -> list[str]:
    out = []
    if tuple(order) != (0, 1, 2):
        moved = [k for k in range(3) if order[k] != k]
        out.append(
            f"its {' and '.join('xyz'[k] for k in moved)} swapped"
            if len(moved) == 2
            else f"its components reordered (.{''.join('xyz'[k] for k in order)})"
        )
    flipped = [k for k in range(3) if signs[k] < 0]
    if len(flipped) == 3:
        out.append("reversed")
    elif flipped:
        out.append(f"its {' and '.join('xyz'[k] for k in flipped)} negated")
    return out


def lookup_glosses(
    base: tuple[str, ...], turn: str, order: tuple[int, ...], signs: tuple[int, ...], unturned: bool
) -> list[str]:
    """What each wrong part of the found lookup means; ``unturned``: every skybox gave the same
    lookup (measured), the only ground for saying the matrix is not applied."""
    out = [_BASE[base]] if tuple(base) in _BASE else []
    out += ["refract() where reflect() belongs"] if base[0] == "refract" else []
    out += [_TURN[turn]] if turn in _TURN else []
    out += [NOT_TURNED] if turn == "none" and unturned else []
    return out + _components(order, signs)


def _weight_words(weight: str) -> str:
    return "1 (no weight)" if weight.startswith("1, ") else weight


def lookup_behaviour(formula: str, glosses: list[str], weight: str | None, right_w: bool) -> str:
    """A found lookup direction beside the exercise's, and the weight where it is wrong."""
    looks = f"{formula} ({'; '.join(glosses)})" if glosses else formula
    if right_w:
        return sentence(
            f"Your reflection's weight is right, but it looks up {looks}, where the exercise's looks up {RIGHT_LOOKUP}"
        )
    w = f"weighted by {_weight_words(weight)}" if weight else "and its weight is wrong too"
    return sentence(f"Your reflection looks up {looks}, {w}; the exercise's looks up {RIGHT_LOOKUP}")


def weight_behaviour(weight: str | None) -> str:
    """The right lookup direction with a wrong weight."""
    w = (
        f"weights it by {_weight_words(weight)}, where the exercise's weight is {RIGHT_WEIGHT}"
        if weight
        else f"its weight is not {RIGHT_WEIGHT}, and no expression of V.normal up to size 5 gives it"
    )
    return sentence(f"Your reflection looks up the right direction, but {w}")


def reflection_law(law: tuple[bool, bool, bool] | None, weight: str | None, right_w: bool) -> str:
    """A lookup direction no formula of the search explains, by the parts of the mirror law it keeps."""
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
    text = f"{SEARCHED}: turned back by uViewSkyboxMatrix, it {parts[0]}, {parts[1]} and {parts[2]}"
    if all(law):
        text = f"{SEARCHED}: it keeps the mirror law only after some other turn than uViewSkyboxMatrix's"
    tail = (
        "; its weight is right"
        if right_w
        else (f"; it is weighted by {_weight_words(weight)}" if weight else "; its weight is wrong too")
    )
    return sentence(text + tail + " (the mirror law asks for the same angle, in that plane, away from the surface)")


REFLECTION_ZERO = "Your colReflected is 0 on every input the probe tried: no reflection reaches the picture."
REFLECTION_CHANGE = (
    "The exercise's colReflected is textureCube(uSamplerEnvMap, r) * k, with r = uViewSkyboxMatrix * "
    "reflect(I, normal), I = normalize(world_pos - uCameraPos), and k = 1 - clamp(dot(V, normal), 0, 1) with V = -I."
)
