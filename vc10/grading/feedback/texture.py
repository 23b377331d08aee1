"""Task 2's words: what a ``txtColor`` is (``vc10.grading.behaviour.texture``)."""

from __future__ import annotations

from vc10.grading.feedback import sentence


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
