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
        text += f", {how}"
    if order != "rgb":
        text += f", with its channels in the order .{order}"
    if lost:
        text += f", with its {dict(r='red', g='green', b='blue')[lost[0]]} channel always {lost[1]:g}"
    return sentence(text)


def texture_power(e: float) -> str:
    """The texel raised to a power, as the sentence says it."""
    return "squared (texel * texel)" if e == 2 else f"raised to the power {e:g} (pow(texel, {e:g}))"


TEXTURE_VERTEX_COLOUR = "Your txtColor is the vertex colour `color` on every input: no texture is looked up."


def texture_constant(rgb: tuple[float, ...]) -> str:
    colour = ", ".join(f"{x:.3g}" for x in rgb)
    return f"Your txtColor is ({colour}) on every input: it follows neither texCoord nor the vertex colour."


TEXTURE_COLOUR_ONLY = "Your txtColor equals the vertex colour `color` on nearly every input: the texture barely shows."


def texture_one_channel(channel: str) -> str:
    name = dict(r="red", g="green")[channel]
    return (
        f"Your txtColor is uSamplerTexture's {name} channel at texCoord in all three channels "
        f"(.{channel * 3}): a grey, not the texture's colour."
    )


TEXTURE_GREY = "Your txtColor has equal red, green and blue on every input: a grey, not the texture's colour."
TEXTURE_UNEXPLAINED = (
    "Your txtColor is no texel of uSamplerTexture or uSamplerNormalMap at coordinates affine in texCoord, "
    "as it is or with one change (its channels reordered, times or plus the vertex colour or a constant, "
    "1 - the texel, a power of it, mixed with the colour)."
)
TEXTURE_CHANGE = "The exercise's txtColor is texture2D(uSamplerTexture, texCoord), as it is."
