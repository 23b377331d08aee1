"""The pieces Task 4's lookup directions are built from (``vc10.grading.behaviour.reflection``
searches them, ``mirror`` fits the mirror law's coefficients): what the region has at hand on the
probe's cases, one lookup of the grammar, its leaves and sizes, and the skybox matrix's turns.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations, product

import numpy as np

from vc10.exercise import formulas

ANGLE = 0.02  # rad, as the probe's: a lookup agrees with a formula within this angle


@dataclass(frozen=True)
class Scene:
    """What the region has at hand on the probe's cases, each (n, 3) unit: the incident vector I
    from the camera, the region's ``normal``, ``world_normal``, the incident vector from
    ``world_light``; ``uViewSkyboxMatrix`` per run (label -> 4x4, row-major); and the distance
    from the camera, (n,), where known (a view vector left unnormalised is that long)."""

    I: np.ndarray
    normal: np.ndarray
    world_normal: np.ndarray
    light_incident: np.ndarray
    mats: dict[str, np.ndarray]
    distance: np.ndarray | None = None


@dataclass(frozen=True)
class Lookup:
    """One lookup direction of the grammar: ``base`` (its key in :func:`bases`), how the skybox
    matrix turns it, and a signed reordering of its components (``order``, ``signs``) applied
    ``when`` ("before" or "after") the turn; ``eta`` a fitted refract() ratio; ``coefficients``
    (b, k) the fitted mirror law's, b Y - k dot(N, X) N for the base ("mirror", Y, X, N)."""

    base: tuple[
        str, ...
    ]  # ("I",), ("reflect", "I", "normal"), ("refract", "I", "normal"), ("mirror", "I", "I", "normal")
    turn: str
    order: tuple[int, ...] = (0, 1, 2)
    signs: tuple[int, ...] = (1, 1, 1)
    when: str = "after"
    eta: float | None = None
    coefficients: tuple[float, float] | None = None

    @property
    def size(self) -> int:
        scaled = self.coefficients is not None and self.coefficients[0] != 1  # b Y: one more fitted constant
        return (
            base_size(self.base)
            + TURN_SIZES[self.turn]
            + (self.order != (0, 1, 2))
            + (self.signs != (1, 1, 1))
            + scaled
        )


RIGHT = Lookup(("reflect", "I", "normal"), "once")
TURN_SIZES = {
    "once": 2,
    "none": 0,
    "transpose": 2,
    "point": 2,
    "incident": 2,
    "twice": 4,
    "normal": 2,
    "incident+once": 4,
    "normal+once": 4,
}
TURNS = tuple(TURN_SIZES)  # in the order searched (of equal sizes and shares, the first wins)
PRE_TURNS = {"incident": 1, "normal": 2}  # a turn of reflect()'s argument (its index in the base) before it
INVERTIBLE = ("none", "once", "transpose", "twice")  # a reordering before the turn is undone through these
INCIDENTS = ("I", "V", "Il", "L")  # from the camera, to it; from world_light, to it
NORMALS = ("normal", "world_normal", "nsum")
BASE_SIZES = {"I": 1, "V": 1, "Il": 1, "L": 1, "normal": 1, "world_normal": 1, "nsum": 3}
SIGNED_ORDERS = [(p, s) for p in permutations(range(3)) for s in product((1, -1), repeat=3)]


def base_size(base: tuple[str, ...]) -> int:
    """Leaves and operations: a vector 1 (normalize(normal + world_normal) 3), reflect() 1 more
    than its arguments, refract() 2 more (its fitted ratio), the mirror law with a fitted
    coefficient, Y - k dot(N, X) N, 3 more than its three vectors (dot, the product with k, the
    difference: larger than reflect(), which it holds)."""
    if len(base) == 1:
        return BASE_SIZES[base[0]]
    return {"reflect": 1, "refract": 2, "mirror": 3}[base[0]] + sum(BASE_SIZES[a] for a in base[1:])


def vectors(scene: Scene) -> dict[str, np.ndarray]:
    """Each leaf of the grammar by its key (:data:`INCIDENTS`, :data:`NORMALS`), (n, 3)."""
    unit = formulas.unit_or_zero
    I, il = unit(scene.I), unit(scene.light_incident)
    return {
        "I": I,
        "V": -I,
        "Il": il,
        "L": -il,
        "normal": unit(scene.normal),
        "world_normal": unit(scene.world_normal),
        "nsum": unit(scene.normal + scene.world_normal),
    }


def bases() -> list[tuple[str, ...]]:
    """The base vectors: each leaf, reflect() of an incident vector about a normal and of a normal
    about an incident vector (reflect's arguments swapped); refract() is added per turn, once its
    ratio is fitted."""
    out: list[tuple[str, ...]] = [(k,) for k in (*INCIDENTS, *NORMALS)]
    out += [("reflect", a, b) for a in INCIDENTS for b in NORMALS]
    out += [("reflect", a, b) for a in ("normal", "world_normal") for b in ("I", "V")]
    return out


REFRACTS = (("I", "normal"), ("I", "world_normal"))


def refract(i: np.ndarray, n: np.ndarray, eta: float) -> np.ndarray:
    """GLSL's refract(I, N, eta): the zero vector past the critical angle."""
    c = formulas.dot(n, i)[:, None]
    k = 1 - eta * eta * (1 - c * c)
    return np.where(k >= 0, eta * i - (eta * c + np.sqrt(np.maximum(k, 0))) * n, 0.0)


def split_turn(turn: str) -> tuple[str | None, str]:
    """(the argument of reflect() the matrix turns first, "incident" or "normal", or None; the turn
    of the result): "incident+once" turns both, "normal" only the normal argument."""
    pre, _, post = turn.partition("+")
    return (pre, post or "none") if pre in PRE_TURNS else (None, turn)


def base_vector(
    base: tuple[str, ...], v: dict[str, np.ndarray], eta: float | None = None, m=None, pre: str | None = None
) -> np.ndarray:
    """The base's vector (n, 3); ``m`` (3x3) turns the argument ``pre`` says first (the
    "incident" and "normal" turns)."""
    if len(base) == 1:
        return v[base[0]]
    args = [v[base[1]], v[base[2]]]
    if m is not None and pre is not None:
        args[PRE_TURNS[pre] - 1] = args[PRE_TURNS[pre] - 1] @ m.T
    a, b = args
    return formulas.reflect(a, b) if base[0] == "reflect" else refract(a, b, float(eta or 1.0))


def turned(turn: str, p: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``p`` turned by the skybox matrix ``m`` (4x4, row-major) as ``turn`` says (a turn of
    reflect()'s argument is the base's: only what follows it turns ``p``)."""
    turn = split_turn(turn)[1]
    r = m[:3, :3].astype(np.float64)
    if turn == "once":
        return p @ r.T
    if turn == "transpose":
        return p @ r
    if turn == "twice":
        return p @ (r @ r).T
    if turn == "point":
        return p @ r.T + m[:3, 3].astype(np.float64)
    return p


def unturned(turn: str, d: np.ndarray, m: np.ndarray) -> np.ndarray:
    """The inverse of :func:`turned` for the :data:`INVERTIBLE` turns (the matrix is a rotation)."""
    r = m[:3, :3].astype(np.float64)
    return {"once": d @ r, "transpose": d @ r.T, "twice": d @ (r @ r), "none": d}[turn]
