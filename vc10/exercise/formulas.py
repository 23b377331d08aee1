"""The course solution's formulas in float64 (numpy): the one copy the probe, the extremes suite
and the ray caster use (EXERCISE.md, "Task 1" to "Task 4").
"""

from __future__ import annotations

import numpy as np

AMBIENT, DIFFUSE, SPECULAR = 0.3, 0.9, 0.5  # the solution's weights: txtColor * (a + d * diffuse + s * specular)
REFLECTION = 0.8  # colReflected's weight in gl_FragColor
EXPONENT = 50.0


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def unit(v: np.ndarray) -> np.ndarray:
    """``normalize``: a zero vector gives NaN, as GLSL's does on most drivers."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return v / np.linalg.norm(v, axis=-1, keepdims=True)


def unit_or_zero(v: np.ndarray) -> np.ndarray:
    """Unit vectors where the length is not zero, zero vectors where it is (no NaN)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def phong(N: np.ndarray, L: np.ndarray, V: np.ndarray, exponent: float = EXPONENT, gated: bool = False) -> np.ndarray:
    """(..., 2): ``computeDiffuseSpecIntens`` on unit vectors, R = reflect(-L, N); ``gated``
    zeroes the specular where N.L <= 0 (the textbook variant the rubric may accept)."""
    ndl = dot(N, L)
    R = 2 * ndl[..., None] * N - L
    diffuse = np.clip(ndl, 0, 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        spec = np.power(np.clip(dot(R, V), 0, 1), exponent)
    if gated:
        spec = np.where(ndl > 0, spec, 0.0)
    return np.stack([diffuse, spec], -1)


def phong_at(
    position: np.ndarray,
    normal: np.ndarray,
    camera: np.ndarray,
    light: np.ndarray,
    exponent: float = EXPONENT,
    gated: bool = False,
) -> np.ndarray:
    """:func:`phong` from the function's own arguments (position, normal, cameraPos, lightPos)."""
    return phong(unit(normal), unit(light - position), unit(camera - position), exponent, gated)


def lit(texel: np.ndarray, diffuse_spec: np.ndarray) -> np.ndarray:
    """The solution's colour: ``txtColor * (ambient + 0.9 diffuse + 0.5 specular)``."""
    d, s = diffuse_spec[..., 0], diffuse_spec[..., 1]
    return texel * (d * DIFFUSE + s * SPECULAR + AMBIENT)[..., None]


def reflect(incident: np.ndarray, N: np.ndarray) -> np.ndarray:
    """GLSL's ``reflect(I, N) = I - 2 (N.I) N``."""
    return incident - 2 * dot(N, incident)[..., None] * N


def fresnel(V: np.ndarray, N: np.ndarray) -> np.ndarray:
    """Task 4's weight ``k = 1 - clamp(V.N, 0, 1)``."""
    return 1 - np.clip(dot(V, N), 0, 1)
