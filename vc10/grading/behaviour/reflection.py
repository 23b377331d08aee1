"""What a student's ``colReflected`` is (task 4), from the probe's direction cube.

Every texel of the probe's cube map holds its own direction, so ``colReflected`` gives the
lookup direction (its direction) and the weight (its length). The direction is matched against
the vectors a region can look up (the mirror direction about ``normal`` or about the unperturbed
``world_normal``, reversed, the normal, the view direction) under each way of applying
``uViewSkyboxMatrix`` (once, not at all, twice, inverted, to the incident vector only); the
weight against functions of V.normal (a power of 1 - V.N fitted). Where no direction fits, the
mirror law is checked part by part: the angle to the normal, the plane, the side of the surface.
"""

from __future__ import annotations

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE, Behaviour, number
from vc10.grading.behaviour.search import Found, Terms, grown, join, smallest
from vc10.grading.feedback import reflection as reflection_words

ANGLE = 0.02  # rad, as the probe's
RIGHT_WEIGHT = "1 - clamp(V.normal, 0, 1)"


def _rot(m: np.ndarray, v: np.ndarray) -> np.ndarray:
    return v @ m[:3, :3].astype(np.float64).T


def _angle(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = formulas.dot(formulas.unit(got), formulas.unit(want))
    return np.nan_to_num(np.arccos(np.clip(cos, -1, 1)), nan=np.pi)


def lookups(I: np.ndarray, n: np.ndarray, n0: np.ndarray, m: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """(vector, rotation) -> the direction looked up: I the incident vector, n the region's
    ``normal``, n0 the unperturbed world_normal, m the skybox matrix."""
    vectors = {
        "mirror": formulas.reflect(I, n),
        "mirror reversed": -formulas.reflect(I, n),
        "mirror about world_normal": formulas.reflect(I, n0),
        "mirror about the normals' sum": formulas.reflect(I, formulas.unit_or_zero(n + n0)),
        "normal": n,
        "world_normal": n0,
        "view": I,
        "to camera": -I,
    }
    rotations = {"once": lambda v: _rot(m, v), "none": lambda v: v, "twice": lambda v: _rot(m, _rot(m, v))}
    rotations["inverted"] = lambda v: _rot(m.T, v)
    out = {(k, r): f(v) for k, v in vectors.items() for r, f in rotations.items()}
    out[("mirror", "incident only")] = formulas.reflect(_rot(m, I), n)
    return out


def weights(vn: np.ndarray, vn0: np.ndarray) -> dict[str, np.ndarray]:
    """Weight name -> k: vn = clamp(V.normal, 0, 1), vn0 the same with world_normal."""
    return {
        "1 - clamp(V.normal, 0, 1)": 1 - vn,
        "1, no weight": np.ones_like(vn),
        "clamp(V.normal, 0, 1)": vn,
        "1 - clamp(V.N, 0, 1) with the unperturbed world_normal": 1 - vn0,
    }


MAX_WEIGHT_SIZE = 5  # leaves and operations: 0.5 * (1 - clamp(V.normal, 0, 1)) is 5


def weight_search(lengths: np.ndarray, vn: np.ndarray, vn0: np.ndarray, tol: float) -> Found | None:
    """The smallest expression of V.normal and V.world_normal (as they are, clamped, |x|, 1 - x,
    with fitted powers, factors and affine maps, or a constant) that is the lookup's weight under
    every skybox (``lengths``: (runs, n) the lengths of colReflected)."""
    texts, rows = [], []
    for name, q in (("V.normal", vn), ("V.world_normal", vn0)):
        for sign in ("", "-"):
            x = q if not sign else -q
            texts += [f"{sign}{name}", f"clamp({sign}{name}, 0, 1)", f"1 - clamp({sign}{name}, 0, 1)"]
            rows += [x, np.clip(x, 0, 1), 1 - np.clip(x, 0, 1)]
        texts += [f"|{name}|", f"1 - |{name}|"]
        rows += [np.abs(q), 1 - np.abs(q)]
    sizes = np.array([1 + t.count("(") + t.count("|") // 2 + t.startswith("1 - ") for t in texts])
    base = Terms(texts, sizes, np.array(rows), [frozenset()] * len(texts))
    target = lengths.max(axis=0)
    inside = np.array([t.startswith(("clamp", "1 - clamp", "|", "1 - |")) for t in texts])
    value = round(float(np.median(target)), 2)
    constant = Terms([number(value)], np.ones(1, int), np.full((1, len(target)), value), [frozenset()])
    every = join(constant, base, grown(base, target, inside))
    every = every.pick(every.sizes <= MAX_WEIGHT_SIZE)
    return smallest(every, lambda v: np.abs(lengths[None, :, :] - v[:, None, :]).max(axis=1) <= tol)


def describe(runs: dict[str, np.ndarray], mats: dict[str, np.ndarray], I, n, n0, weight_tol: float) -> Behaviour | None:
    """``runs``: skybox label -> (N, 4) colReflected; ``mats``: label -> uViewSkyboxMatrix."""
    rgbs = {k: np.nan_to_num(o[:, :3].astype(np.float64), nan=np.inf) for k, o in runs.items()}
    if not all(np.isfinite(r).all() for r in rgbs.values()):
        return None
    if all(np.abs(r).max() < 1e-4 for r in rgbs.values()):
        return Behaviour(reflection_words.REFLECTION_ZERO, reflection_words.REFLECTION_CHANGE, 1.0)
    V = -I
    vn = np.clip(formulas.dot(V, n), 0, 1)
    vn0 = np.clip(formulas.dot(V, n0), 0, 1)
    lengths = np.stack([np.linalg.norm(r, axis=1) for r in rgbs.values()])
    length = lengths.max(axis=0)
    # the weight: a function of V.normal the same under every skybox
    w_shares = {k: float(np.mean(np.abs(lengths - w).max(axis=0) <= weight_tol)) for k, w in weights(vn, vn0).items()}
    grazing = (vn < 0.999) & (length > 1e-4) & (length < 0.999)
    if grazing.sum() > 10:
        with np.errstate(divide="ignore", invalid="ignore"):
            p = np.sort(np.log(length[grazing]) / np.log(1 - vn[grazing]))[grazing.sum() // 2]
        p = float(round(p)) if abs(p - round(p)) < 0.1 else round(float(p), 1)
        if p not in (0.0, 1.0):
            with np.errstate(invalid="ignore"):
                w = np.power(1 - vn, p)
            w_shares[f"(1 - clamp(V.normal, 0, 1))^{p:g}"] = float(
                np.mean(np.abs(lengths - w).max(axis=0) <= weight_tol)
            )
    w_name = max(w_shares, key=lambda k: w_shares[k])
    weight = w_name if w_shares[w_name] >= MIN_SHARE else None
    if weight is None:  # none of the weights students are known to write: the search's smallest
        found = weight_search(lengths, formulas.dot(V, n), formulas.dot(V, n0), weight_tol)
        if found is not None:
            weight, w_name = found.text, found.text
            w_shares[w_name] = found.share
    # the direction, where it is seen (the lookup has weight)
    seen = length > 0.05
    d_shares: dict[tuple[str, str], float] = {}
    for label, rgb in rgbs.items():
        for key, want in lookups(I, n, n0, mats[label]).items():
            ok = (_angle(rgb, want) <= ANGLE) | ~seen
            d_shares[key] = min(d_shares.get(key, 1.0), float(ok.mean()))
    key = max(d_shares, key=lambda k: d_shares[k])
    direction = key if d_shares[key] >= MIN_SHARE else None
    right_w, right_d = weight == "1 - clamp(V.normal, 0, 1)", direction == ("mirror", "once")
    if right_w and right_d:
        return None  # right where it is seen: the verdict's cases differ elsewhere
    if direction is None:
        law = _mirror_law(rgbs, mats, I, n, seen)
        if law is None and weight is None:
            return None
        does = reflection_words.reflection_law(law, weight, right_w)
    else:
        does = reflection_words.reflection_behaviour(direction, right_d, weight, right_w)
    rows = () if right_w or weight is None else (("weight k", _weight_text(weight), RIGHT_WEIGHT),)
    return Behaviour(does, reflection_words.REFLECTION_CHANGE, min(d_shares[key], w_shares[w_name]), rows)


def _weight_text(weight: str) -> str:
    return (
        "1"
        if weight.startswith("1, ")
        else weight.replace("V.N, 0, 1) with the unperturbed world_normal", "V.world_normal, 0, 1)")
    )


def _mirror_law(rgbs, mats, I, n, seen) -> tuple[bool, bool, bool] | None:
    """(same angle to the normal as the view vector, in the plane of the view vector and the
    normal, away from the surface) for the direction un-turned by the skybox matrix, each where
    it holds on :data:`MIN_SHARE` of the seen cases; None where nothing is seen."""
    if seen.sum() < 10:
        return None
    V = -I
    plane = formulas.unit_or_zero(np.cross(V, n))
    held = []
    for label, rgb in rgbs.items():
        d = formulas.unit(_rot(mats[label].T, rgb))[seen]
        nn, vv, pp = n[seen], V[seen], plane[seen]
        held.append(
            (
                np.mean(np.abs(formulas.dot(d, nn) - formulas.dot(vv, nn)) <= ANGLE),
                np.mean(np.abs(formulas.dot(d, pp)) <= ANGLE),
                np.mean(formulas.dot(d, nn) > -1e-3),
            )
        )
    worst = np.min(np.array(held), axis=0)
    return tuple(bool(x >= MIN_SHARE) for x in worst)  # type: ignore[return-value]
