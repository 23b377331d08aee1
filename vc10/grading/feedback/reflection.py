"""Task 4's words: what a ``colReflected`` is (``vc10.grading.behaviour.reflection``): the lookup
direction the search found, written in GLSL a student can paste into the region (a mat4 turns a
vec4: ``(uViewSkyboxMatrix * vec4(r, 0.0)).xyz``), with what it means beside it, and the weight."""

from __future__ import annotations

import re

from vc10.grading.feedback import glsl_float, sentence

RIGHT_WEIGHT = "1 - clamp(V.normal, 0, 1)"
RIGHT_LOOKUP = "(uViewSkyboxMatrix * vec4(reflect(I, normal), 0.0)).xyz"

# the grammar's vectors as the region writes them (I and V as the exercise's change sentence defines them)
_VECTOR = {
    "I": "I",
    "V": "V",
    "Il": "normalize(world_pos.xyz - world_light.xyz)",
    "L": "normalize(world_light.xyz - world_pos.xyz)",
    "normal": "normal",
    "world_normal": "world_normal.xyz",
    "nsum": "normalize(normal + world_normal.xyz)",
}
# what a base vector means, where it is not the exercise's reflect(I, normal)
_BASE = {
    ("reflect", "V", "normal"): "the mirror direction reversed: reflect(V, normal) = 2.0 * dot(normal, I) * normal - I "
    "= -reflect(I, normal), the vector from the surface to the camera where the law takes I",
    ("reflect", "normal", "I"): "reflect()'s arguments swapped: the normal mirrored about the incident vector",
    ("reflect", "normal", "V"): "reflect()'s arguments swapped: the normal mirrored about the view vector",
    ("reflect", "I", "world_normal"): "the mirror direction about world_normal instead of the normal-mapped `normal`",
    ("reflect", "I", "nsum"): "the mirror direction about normalize(normal + world_normal)",
    ("reflect", "Il", "normal"): "the light's incident vector reflected instead of the camera's",
    ("reflect", "L", "normal"): "the light vector reflected instead of the camera's incident vector",
    ("normal",): "the normal itself, not a reflected direction",
    ("world_normal",): "world_normal itself, not a reflected direction",
    ("I",): "the view direction I = normalize(world_pos.xyz - uCameraPos.xyz) itself, not reflected",
    ("V",): "the direction to the camera, -I, not reflected",
    ("Il",): "the light's incident vector itself, not reflected",
    ("L",): "the light vector itself, not reflected",
}
_TURN = {
    "twice": "turned by uViewSkyboxMatrix twice",
    "transpose": "turned by the inverse (the transpose) of uViewSkyboxMatrix",
    "point": "turned as a point (vec4(r, 1.0): w = 1 adds the matrix's translation; a direction has w = 0.0)",
    "incident": "with uViewSkyboxMatrix turning the incident vector before reflect() instead of the result",
    "normal": "with uViewSkyboxMatrix turning the normal before reflect() instead of the result",
    "incident+once": "with uViewSkyboxMatrix turning the incident vector before reflect() as well as the result",
    "normal+once": "with uViewSkyboxMatrix turning the normal before reflect() as well as the result",
}
NOT_TURNED = "not turned by uViewSkyboxMatrix: every skybox gives the same lookup"
TEXEL_UNUSED = "moving the normal-map texel changes nothing: `normal` is never used"
SEARCHED = (
    "Your lookup direction is none the search builds from I, V, normal, world_normal and world_light (reflect() "
    "either way round, refract(), the mirror law b * Y - k * dot(N, X) * N with b and k fitted, uViewSkyboxMatrix as a "
    "direction, a point, twice or transposed, swizzles, signs)"
)


def _closing(text: str, head: int) -> int:
    """The index of the bracket that closes the one at ``head``."""
    depth = 0
    for i, ch in enumerate(text[head:], head):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0:
            return i
    return len(text)


_SWIZZLE = re.compile(r"\.[xyz]{3}$")


def _plain(text: str) -> bool:
    """A name, one call (``reflect(I, normal)``) or one bracket, each with a swizzle or not
    (``(M * vec4(r, 0.0)).xyz``): no brackets needed before a swizzle or a sign."""
    if " " not in text:
        return True
    text = _SWIZZLE.sub("", text)
    head = text.find("(")
    if head < 0 or " " in text[:head] or not text.endswith(")"):
        return False
    return _closing(text, head) == len(text) - 1


def _reordered(text: str, order: tuple[int, ...], signs: tuple[int, ...]) -> str:
    """``text`` with its components reordered (``.xzy``, in place of a ``.xyz`` it ends with) and
    signs flipped (``-x`` or ``* vec3(..)``)."""
    if tuple(order) != (0, 1, 2):
        swizzle = "".join("xyz"[k] for k in order)
        if text.endswith(").xyz") and _plain(text):
            text = f"{text[:-3]}{swizzle}"
        else:
            text = f"{text if _plain(text) else f'({text})'}.{swizzle}"
    if tuple(signs) == (-1, -1, -1):
        return f"-{text}" if _plain(text) else f"-({text})"
    if tuple(signs) != (1, 1, 1):
        text = f"{text if _plain(text) else f'({text})'} * vec3({', '.join(str(s) for s in signs)})"
    return text


def _mirror_text(base: tuple[str, ...], coefficients: tuple[float, float]) -> str:
    """b Y - k dot(N, X) N as GLSL: ``I - 1.0 * dot(normal, I) * normal``."""
    _, y, x, n = base
    b, k = coefficients
    scaled = "" if b == 1 else f"{glsl_float(b)} * "
    return f"{scaled}{_VECTOR[y]} - {glsl_float(k)} * dot({_VECTOR[n]}, {_VECTOR[x]}) * {_VECTOR[n]}"


def lookup_formula(
    base: tuple[str, ...],
    turned_first: str | None,
    turn: str,
    order: tuple[int, ...],
    signs: tuple[int, ...],
    when: str,
    eta: float | None,
    coefficients: tuple[float, float] | None = None,
) -> str:
    """The lookup direction as GLSL the region could hold: ``(uViewSkyboxMatrix * vec4(reflect(normal,
    I), 0.0)).xyz``, ``(uViewSkyboxMatrix * vec4(reflect(I, normal), 0.0)).xzy``, ``vec4(r, 1.0)``
    for a point; ``coefficients`` the fitted mirror law's (b, k) for a ("mirror", Y, X, N) base;
    ``turned_first``: reflect()'s argument the matrix turns before ``turn`` turns the result
    ("incident", "normal" or None: ``behaviour.lookup.split_turn``'s halves)."""
    args = [_VECTOR[a] for a in base[1:]]
    if turned_first is not None:
        k = 0 if turned_first == "incident" else 1
        args[k] = f"(uViewSkyboxMatrix * vec4({args[k]}, 0.0)).xyz"
    if len(base) == 1:
        x = _VECTOR[base[0]]
    elif base[0] == "mirror" and coefficients is not None:
        x = _mirror_text(base, coefficients)
    elif base[0] == "refract":
        x = f"refract({', '.join(args)}, {glsl_float(eta or 1.0)})"
    else:
        x = f"reflect({', '.join(args)})"
    if when == "before":
        x = _reordered(x, order, signs)
    x = {
        "once": f"(uViewSkyboxMatrix * vec4({x}, 0.0)).xyz",
        "twice": f"(uViewSkyboxMatrix * (uViewSkyboxMatrix * vec4({x}, 0.0))).xyz",
        "transpose": f"(vec4({x}, 0.0) * uViewSkyboxMatrix).xyz",
        "point": f"(uViewSkyboxMatrix * vec4({x}, 1.0)).xyz",
    }.get(turn, x)
    return _reordered(x, order, signs) if when == "after" else x


MIRROR_LAW = "reflect(I, normal) = I - 2.0 * dot(normal, I) * normal"
_REVERSED = {("I", "V"), ("V", "I"), ("Il", "L"), ("L", "Il")}  # (a vector, its negation)


def _mirror_gloss(base: tuple[str, ...], coefficients: tuple[float, float]) -> str:
    """What a fitted mirror law changes of the exercise's, part by part."""
    _, y, x, n = base
    b, k = coefficients
    parts = []
    if y != "I" or b != 1:
        parts.append(f"{'' if b == 1 else f'{glsl_float(b)} * '}{_VECTOR[y]} where it has I")
    if k != 2:
        parts.append(f"{glsl_float(k)} where it has 2.0")
    if x != "I":
        same = ""
        if (y, x) in _REVERSED:  # Y - k dot(N, -Y) N is Y + k dot(N, Y) N: either spelling, one formula
            scaled = "" if b == 1 else f"{glsl_float(b)} * "  # b is fitted under the point turn alone
            same = f" (the same as {scaled}{_VECTOR[y]} + {glsl_float(k)} * dot({_VECTOR[n]}, {_VECTOR[y]}) * {_VECTOR[n]})"
        parts.append(f"{_VECTOR[x]} in dot() where it has I{same}")
    if n != "normal":
        parts.append(f"{_VECTOR[n]} where it has normal")
    if not parts:
        return f"the mirror law {MIRROR_LAW}"
    text = f"the mirror law {MIRROR_LAW} with {', '.join(parts[:-1])}{' and ' if len(parts) > 1 else ''}{parts[-1]}"
    if k == b and x == y:  # Y - (N.Y) N: Y's part along the normal taken away once, not twice
        text += f": {_VECTOR[y]} with its part along the normal removed, not reversed (a direction along the surface)"
    return text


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
    base: tuple[str, ...],
    turn: str,
    order: tuple[int, ...],
    signs: tuple[int, ...],
    unturned: bool,
    coefficients: tuple[float, float] | None = None,
) -> list[str]:
    """What each wrong part of the found lookup means; ``unturned``: every skybox gave the same
    lookup (measured), the only ground for saying the matrix is not applied."""
    out = [_BASE[base]] if tuple(base) in _BASE else []
    out += [_mirror_gloss(base, coefficients)] if base[0] == "mirror" and coefficients is not None else []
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
    f"The exercise's colReflected is textureCube(uSamplerEnvMap, r) * k, with r = {RIGHT_LOOKUP}, "
    "I = normalize(world_pos.xyz - uCameraPos.xyz), and k = 1.0 - clamp(dot(V, normal), 0.0, 1.0) with V = -I."
)
