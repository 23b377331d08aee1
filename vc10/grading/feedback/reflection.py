"""Task 4's words: what a ``colReflected`` is (``vc10.grading.behaviour.reflection``)."""

from __future__ import annotations

from vc10.grading.feedback import sentence

_LOOKUP = {
    "mirror": "the mirror direction reflect(I, normal)",
    "mirror reversed": "the mirror direction reversed, -reflect(I, normal) (the vector from the surface to the camera "
    "went into reflect())",
    "mirror about world_normal": "the mirror direction about world_normal, not about the normal-mapped `normal`",
    "mirror about the normals' sum": "the mirror direction about normalize(normal + world_normal), not about `normal`",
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


RIGHT_WEIGHT = "1 - clamp(V.normal, 0, 1)"


def _weight_words(weight: str) -> str:
    return "1 (no weight)" if weight.startswith("1, ") else weight


def reflection_behaviour(direction: tuple[str, str], right_d: bool, weight: str | None, right_w: bool) -> str:
    """What a colReflected is: the lookup direction and the weight, the wrong one(s) by formula."""
    looks = f"{_LOOKUP[direction[0]]}, {_TURN[direction[1]]}"
    if right_d:
        w = (
            f"weights it by {_weight_words(weight)}, where the exercise's weight is {RIGHT_WEIGHT}"
            if weight
            else f"its weight is not {RIGHT_WEIGHT}, and no expression of V.normal up to size 5 gives it"
        )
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
