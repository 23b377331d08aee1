"""Task 4's lookup direction as the mirror law with coefficients of the student's own (issue 36,
third round): b Y - k dot(N, X) N, X and Y among I, V, the light's incident vector and its
reverse, N ``normal`` or ``world_normal``, turned by ``uViewSkyboxMatrix`` as the grammar turns
(``vc10.grading.behaviour.lookup``). ``I - 1.0 * dot(normal, I) * normal`` (1 where the law has
2), ``I - 2.0 * dot(normal, V) * normal`` (another vector in the dot) are not in the grammar of
reflect() and refract(): their k and b are fitted to the student's directions by least squares
(the cube lookup ignores length, so only the direction counts: k / b up to a positive factor,
except where the matrix turns it as a point and its translation makes length count), rounded as
a student writes them, and said only where the rounded form gives the lookup on
:data:`~vc10.grading.behaviour.MIN_SHARE` of the cases.
"""

from __future__ import annotations

import dataclasses
from itertools import product

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE
from vc10.grading.behaviour.lookup import ANGLE, Lookup, Scene, base_size, turned, unturned, vectors
from vc10.grading.behaviour.search import MAX_UNDEFINED

MIRROR_TURNS = ("once", "none", "transpose", "twice", "point")
MIRROR_X = ("I", "Il")  # in dot() and as Y; V and L, their negations, are the fitted coefficients' signs
MIRROR_N = ("normal", "world_normal")
NEGATED = {"I": "V", "V": "I", "Il": "L", "L": "Il"}
MAX_COEFFICIENT = 10.0  # |a / b| beyond this is the normal term alone (b ~ 0): the grammar's `normal`, not a law
MIRROR_SMALLEST = base_size(("mirror", "I", "I", "normal"))  # unturned: no lookup of the family is smaller
REFIT = 5 * ANGLE  # the fit is repeated on the cases within this angle of the first fit (outliers left out)


def mirror_vector(base: tuple[str, ...], coefficients: tuple[float, float], v: dict[str, np.ndarray]) -> np.ndarray:
    """b Y - k dot(N, X) N for the base ("mirror", Y, X, N), (n, 3)."""
    _, y, x, n = base
    b, k = coefficients
    return b * v[y] - k * formulas.dot(v[n], v[x])[:, None] * v[n]


def _fit_pair(
    t: np.ndarray, p: np.ndarray, q: np.ndarray, u: np.ndarray | None, use: np.ndarray
) -> tuple[float, float] | None:
    """(a, b) with ``t`` (runs, n, 3) unit along a p + b q + u on the cases ``use``: least squares
    of t x (a p + b q + u) = 0; where u is None (only the direction counts) a and b are known up to
    a positive factor: the smallest eigenvector, the sign that points along t. None where too few
    cases tell or the fit is singular."""
    if use.sum() < 10:
        return None
    cp, cq = np.cross(t, p)[use], np.cross(t, q)[use]
    g = np.array([[np.sum(cp * cp), np.sum(cp * cq)], [np.sum(cp * cq), np.sum(cq * cq)]])
    if u is None:
        a, b = np.linalg.eigh(g)[1][:, 0]
        along = np.sum(t[use] * (a * p[use] + b * q[use]))
        return (float(a), float(b)) if along >= 0 else (-float(a), -float(b))
    cu = np.cross(t, u)[use]
    if abs(np.linalg.det(g)) < 1e-12 * max(float(np.abs(g).max()), 1e-300) ** 2:
        return None
    a, b = np.linalg.solve(g, -np.array([np.sum(cp * cu), np.sum(cq * cu)]))
    return float(a), float(b)


def _written_mirror(y: str, x: str, n: str, a: float, b: float, scaled: bool) -> list[Lookup]:
    """a (N.X) N + b Y as a student writes it: b Y' - k dot(N, X') N with b and k positive (Y' and
    X' the vectors or their negations), b = 1 where only the direction counts (``scaled`` False),
    rounded to one then two decimals; none where k or b rounds to 0 (Y alone, or the normal alone:
    the grammar's smaller expressions) or where it is reflect(Y', N) (the grammar's own)."""
    if not np.isfinite(a) or not np.isfinite(b) or abs(b) < 1e-9 or abs(a / b) > MAX_COEFFICIENT:
        return []
    if not scaled:
        a, b = a / abs(b), float(np.sign(b))
    y2, x2 = (y if b > 0 else NEGATED[y]), (x if a < 0 else NEGATED[x])
    out = []
    for digits in (1, 2):
        bb, k = round(abs(float(b)), digits), round(abs(float(a)), digits)
        if bb == 0 or k == 0 or (x2 == y2 and bb == 1 and k == 2):
            continue
        look = Lookup(("mirror", y2, x2, n), "", coefficients=(bb, k))
        out += [look] if look not in out else []
    return out


def mirror_search(scene: Scene, d: dict[str, np.ndarray], seen: np.ndarray) -> tuple[Lookup | None, float]:
    """The smallest b Y - k dot(N, X) N (Y, X among I, V and the light's incident vector and its
    reverse, N ``normal`` or ``world_normal``) under each of :data:`MIRROR_TURNS` whose k and b,
    fitted to the student's directions ``d`` and rounded, give the lookup under every skybox on
    MIN_SHARE of the cases; (None, 0.0) where none does."""
    v, labels = vectors(scene), list(scene.mats)
    mats = [scene.mats[k] for k in labels]
    dd = np.stack([d[k] for k in labels])
    best: tuple[tuple[int, float], Lookup] | None = None
    for turn in MIRROR_TURNS:
        back = np.stack([unturned("once" if turn == "point" else turn, dd[j], m) for j, m in enumerate(mats)])
        offset = (
            np.stack(
                [np.broadcast_to(m[:3, 3].astype(np.float64) @ m[:3, :3].astype(np.float64), dd[0].shape) for m in mats]
            )
            if turn == "point"
            else None
        )
        use = seen & np.isfinite(back).all(axis=-1)
        for n, x, y in product(MIRROR_N, MIRROR_X, MIRROR_X):
            p = np.broadcast_to(formulas.dot(v[n], v[x])[:, None] * v[n], back.shape)
            q = np.broadcast_to(v[y], back.shape)
            fit, keep = None, use
            for _ in range(2):  # fit, then refit without the cases far from the first fit
                fit = _fit_pair(back, p, q, offset, keep)
                if fit is None:
                    break
                guess = fit[0] * p + fit[1] * q + (0.0 if offset is None else offset)
                with np.errstate(invalid="ignore", divide="ignore"):
                    cos = np.sum(back * guess, axis=-1) / np.linalg.norm(guess, axis=-1)
                keep = use & (cos >= np.cos(REFIT))
            for look in _written_mirror(y, x, n, fit[0], fit[1], turn == "point") if fit is not None else []:
                look = dataclasses.replace(look, turn=turn)
                share = _lookup_share(look, v, mats, dd, seen)
                key = (look.size, -share)
                if share >= MIN_SHARE and (best is None or key < best[0]):
                    best = (key, look)
                if share >= MIN_SHARE:
                    break  # one decimal explains it: no second decimal is said
    return (None, 0.0) if best is None else (best[1], -best[0][1])


def _lookup_share(look: Lookup, v: dict[str, np.ndarray], mats: list[np.ndarray], dd: np.ndarray, seen) -> float:
    """The share of the cases on which ``look`` gives the student's lookup ``dd`` (runs, n, 3) under
    every skybox (a case weighted too little to show a direction, or where ``look`` is 0, agrees)."""
    assert look.coefficients is not None
    p = mirror_vector(look.base, look.coefficients, v)
    pred = np.stack([turned(look.turn, p, m) for m in mats])
    length = np.linalg.norm(pred, axis=-1)
    undefined = ~(length > 1e-9)
    if undefined.any(axis=0).mean() > MAX_UNDEFINED:
        return 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.sum(dd * pred, axis=-1) / length
    return float(((cos >= np.cos(ANGLE)) | ~seen | undefined).all(axis=0).mean())
