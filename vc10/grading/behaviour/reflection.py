"""What a student's ``colReflected`` is (task 4), from the probe's direction cube.

Every texel of the probe's cube map holds its own direction, so ``colReflected`` gives the
lookup direction (its direction) and the weight (its length). The direction is found by a search
over the exercise's own quantities (issue 36): a base vector (the incident vectors from the
camera and from world_light, ``normal``, ``world_normal``, reflect() of one about another in
either order, refract() with its ratio fitted), turned by ``uViewSkyboxMatrix`` (as a direction,
as a point, twice, by its transpose, only the incident vector, or not at all), its components
reordered or negated before or after the turn (the pieces: ``lookup``); the mirror law with a
coefficient of the student's own, b Y - k dot(N, X) N, its k and b fitted (``mirror``); the
smallest that gives the lookup under every skybox on :data:`~vc10.grading.behaviour.MIN_SHARE` of
the cases (one weighted too little to show a direction, or where the candidate is undefined, agrees
with any) wins, of equal sizes the grammar's. The weight is matched against functions of V.normal
(``reflection_weight``). Where no direction fits, the mirror law is checked part by part: the angle to the normal, the
plane, the side of the surface. A claim that an input is not used comes only from a run that
moved it (the three skyboxes; the normal-map texel moved).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE, Behaviour
from vc10.grading.behaviour.lookup import (
    ANGLE,
    INCIDENTS,
    INVERTIBLE,
    NORMALS,
    PRE_TURNS,
    REFRACTS,
    RIGHT,
    SIGNED_ORDERS,
    TURNS,
    Lookup,
    Scene,
    base_vector,
    bases,
    split_turn,
    turned,
    unturned,
    vectors,
)
from vc10.grading.behaviour.mirror import MIRROR_SMALLEST, mirror_search
from vc10.grading.behaviour.reflection_weight import RIGHT_WEIGHT, weight_of, weight_text
from vc10.grading.behaviour.search import MAX_UNDEFINED
from vc10.grading.feedback import reflection as reflection_words

PRE_ARGUMENTS = {"incident": INCIDENTS, "normal": NORMALS}  # what a turn before reflect() turns
SEEN = 0.05  # a lookup weighted less than this shows no direction
UNCHANGED = 1e-4  # a moved input that changes colReflected by no more than this on every case is not used
TEXEL = "the normal-map texel"  # the moved run's input: it moves `normal` and nothing else


def fitted_eta(d: np.ndarray, i: np.ndarray, n: np.ndarray, seen: np.ndarray) -> float | None:
    """refract()'s ratio from the lookups ``d`` (runs, n, 3) turned back: the tangential part of
    refract(I, N, eta) is eta times I's, so eta = |d_t| / |I_t| (median, two decimals)."""
    it = i - formulas.dot(i, n)[:, None] * n
    dt = d - formulas.dot(d, n)[..., None] * n
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.linalg.norm(dt, axis=-1) / np.linalg.norm(it, axis=-1)
        same_way = formulas.dot(dt, it) > 0
    use = seen & same_way & (np.linalg.norm(it, axis=-1) > 0.1) & np.isfinite(ratio)
    if use.sum() < 10:
        return None
    eta = round(float(np.median(ratio[use])), 2)
    return eta if 0.1 < eta < 3 and eta != 1 else None


def candidates(scene: Scene, d: dict[str, np.ndarray], seen: np.ndarray):
    """(turn, when, lookups, vectors (K, runs, n, 3)) for every turn: the vectors a lookup of the
    grammar compares with ``d`` (label -> (n, 3) the student's unit lookups), turned for "after",
    as they are (and ``d`` turned back) for "before"."""
    v, labels = vectors(scene), list(scene.mats)
    mats = [scene.mats[k] for k in labels]
    dd = np.stack([d[k] for k in labels])
    for turn in TURNS:
        pre = split_turn(turn)[0]
        items: list[tuple[tuple[str, ...], float | None]] = [
            (b, None) for b in bases() if pre is None or (len(b) > 1 and b[PRE_TURNS[pre]] in PRE_ARGUMENTS[pre])
        ]
        if turn in INVERTIBLE:
            back = np.stack([unturned(turn, dd[j], m) for j, m in enumerate(mats)])
            for a, b in REFRACTS:
                eta = fitted_eta(back, v[a], v[b], seen)
                items += [(("refract", a, b), eta)] if eta is not None else []
        raw = [np.stack([base_vector(b, v, eta, m[:3, :3].astype(np.float64), pre) for m in mats]) for b, eta in items]
        after = np.stack([[turned(turn, p[j], m) for j, m in enumerate(mats)] for p in raw])
        yield turn, "after", items, after, dd
        if turn in INVERTIBLE and turn != "none":
            yield turn, "before", items, np.stack(raw), back


def _signed_sums(t: np.ndarray, signs: np.ndarray) -> np.ndarray:
    """(..., 8): t's three components summed with each sign pattern (no BLAS call: these are tiny)."""
    return t[..., 0, None] * signs[:, 0] + t[..., 1, None] * signs[:, 1] + t[..., 2, None] * signs[:, 2]


SCREEN = 4  # every lookup is screened on every SCREEN-th case first, the survivors checked on all
SCREEN_SHARE = 0.9


def _screened(dd, pu, undefined, seen, orders, signs) -> np.ndarray:
    """(6, K, 8): the share of the cases (every :data:`SCREEN`-th) on which each signed order of
    each candidate agrees with the student's lookup under every skybox."""
    c = slice(None, None, SCREEN)
    with np.errstate(invalid="ignore"):
        cos = np.stack([_signed_sums(dd[None, :, c] * pu[:, :, c][..., o], signs) for o in orders])
    ok = (cos >= np.cos(ANGLE)) | ~seen[None, None, :, c, None] | undefined[None, :, :, c, None]
    return ok.all(axis=2).mean(axis=2)


def unit_lookups(rgbs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Label -> (n, 3) the student's lookup directions, unit (NaN where the output is not finite)."""
    finite = {k: np.isfinite(r).all(axis=1)[:, None] for k, r in rgbs.items()}
    return {k: np.where(finite[k], formulas.unit_or_zero(np.where(finite[k], r, 0.0)), np.nan) for k, r in rgbs.items()}


def direction_search(scene: Scene, rgbs: dict[str, np.ndarray], seen: np.ndarray) -> tuple[Lookup | None, float, float]:
    """(the smallest lookup that gives the student's direction on MIN_SHARE of the cases, its
    share, the exercise's own share); ``seen``: (runs, n) where the lookup has weight."""
    d = unit_lookups(rgbs)
    orders = np.array([p for p, _ in SIGNED_ORDERS[::8]])  # the 6 orders (8 sign patterns each)
    signs = np.array([s for _, s in SIGNED_ORDERS[:8]], float)
    best: tuple[tuple[int, float, int], Lookup] | None = None
    right_share, index = 0.0, 0
    for turn, when, items, p, dd in candidates(scene, d, seen):
        length = np.linalg.norm(p, axis=-1)  # (K, runs, n)
        undefined = ~(length > 1e-9)  # normalize(0), refract() past the critical angle: GLSL leaves it open
        with np.errstate(invalid="ignore", divide="ignore"):
            pu = p / length[..., None]
        screen = _screened(dd, pu, undefined, seen, orders, signs)
        right = items.index((RIGHT.base, None)) if (turn, when) == ("once", "after") else None
        if right is not None:
            screen[0, right, 0] = 1.0  # always checked: the exercise's own share decides "right"
        screen[:, undefined.any(axis=1).mean(axis=1) > MAX_UNDEFINED, :] = 0.0
        for o, k, s in zip(*np.nonzero(screen >= SCREEN_SHARE)):
            with np.errstate(invalid="ignore"):
                cos = (dd * pu[k][..., orders[o]] * signs[s]).sum(axis=-1)
            share = float(((cos >= np.cos(ANGLE)) | ~seen | undefined[k]).all(axis=0).mean())
            if right is not None and (o, k, s) == (0, right, 0):
                right_share = share
            look = Lookup(items[k][0], turn, tuple(int(x) for x in orders[o]), tuple(int(x) for x in signs[s]), when)
            look = dataclasses.replace(look, eta=items[k][1])
            key = (look.size, -share, index + int(k) * 48 + int(o) * 8 + int(s))
            if share >= MIN_SHARE and (best is None or key < best[0]):
                best = (key, look)
        index += len(items) * 48
    if best is None:
        return None, 0.0, right_share
    return best[1], -best[0][1], right_share


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Two runs' outputs equal within float tolerance on every case (NaN where both are)."""
    return bool(np.abs(np.nan_to_num(a[:, :3], nan=1e9) - np.nan_to_num(b[:, :3], nan=1e9)).max() <= UNCHANGED)


def describe(
    runs: dict[str, np.ndarray], scene: Scene, weight_tol: float, moved: dict[str, np.ndarray] | None = None
) -> Behaviour | None:
    """``runs``: skybox label -> (n, 4) colReflected (``scene.mats``' labels); ``moved``: input
    name -> colReflected with that input moved, under the first skybox (:data:`TEXEL`)."""
    rgbs = {
        k: np.nan_to_num(o[:, :3].astype(np.float64), nan=np.inf, posinf=np.inf, neginf=np.inf) for k, o in runs.items()
    }
    finite = np.all([np.isfinite(r).all(axis=1) for r in rgbs.values()], axis=0)
    if finite.mean() < MIN_SHARE:
        return None  # NaN: the render's sentence and the counterexample say it
    if finite.all() and all(np.abs(r).max() < 1e-4 for r in rgbs.values()):
        return Behaviour(reflection_words.REFLECTION_ZERO, reflection_words.REFLECTION_CHANGE, 1.0, kind="zero")
    V = -scene.I
    vn = np.clip(formulas.dot(V, scene.normal), 0, 1)
    vn0 = np.clip(formulas.dot(V, scene.world_normal), 0, 1)
    lengths = np.stack([np.linalg.norm(r, axis=1) for r in rgbs.values()])
    far = None if scene.distance is None else scene.distance * formulas.dot(V, scene.normal)  # V'.normal
    weight, w_share = weight_of(
        lengths, vn, vn0, formulas.dot(V, scene.normal), formulas.dot(V, scene.world_normal), weight_tol, far
    )
    right_w = weight == RIGHT_WEIGHT
    seen = lengths > SEEN
    found, d_share, right_share = direction_search(scene, rgbs, seen) if seen.sum() >= 10 else (None, 0.0, 0.0)
    right_d = right_share >= MIN_SHARE
    if not right_d and seen.sum() >= 10 and (found is None or found.size > MIRROR_SMALLEST):
        mirror, m_share = mirror_search(scene, unit_lookups(rgbs), seen)
        if mirror is not None and (found is None or mirror.size < found.size):  # of equal sizes, the grammar's
            found, d_share = mirror, m_share
    if right_w and right_d:
        return None  # right where it is seen: the verdict's cases differ elsewhere
    first = next(iter(runs))
    unturned_measured = all(_same(runs[first], o) for o in runs.values())
    texel_unused = moved is not None and TEXEL in moved and _same(runs[first], moved[TEXEL])
    rows: tuple[tuple[str, str, str], ...] = ()
    kind = "weight" if right_d else "lookup" if found is not None else "mirror law"
    if right_d:
        does = reflection_words.weight_behaviour(weight)
        share = w_share
        rows = () if weight is None else (("weight k", weight_text(weight), RIGHT_WEIGHT),)
    elif found is not None:
        formula = reflection_words.lookup_formula(
            found.base, *split_turn(found.turn), found.order, found.signs, found.when, found.eta, found.coefficients
        )
        glosses = reflection_words.lookup_glosses(
            found.base, found.turn, found.order, found.signs, unturned_measured, found.coefficients
        )
        if texel_unused and not {"normal", "nsum"} & set(found.base):
            glosses.append(reflection_words.TEXEL_UNUSED)
        does = reflection_words.lookup_behaviour(formula, glosses, weight, right_w)
        share = min(d_share, w_share) if weight is not None else d_share
        rows = (("lookup direction r", formula, reflection_words.RIGHT_LOOKUP),)
        rows += () if right_w or weight is None else (("weight k", weight_text(weight), RIGHT_WEIGHT),)
    else:
        law = _mirror_law(rgbs, scene, seen.all(axis=0))
        if law is None and weight is None:
            return None
        does = reflection_words.reflection_law(law, weight, right_w)
        share = 0.0 if law is None or not all(law) else w_share
        rows = ()
    return Behaviour(does, reflection_words.REFLECTION_CHANGE, share, rows, kind=kind)


def _mirror_law(rgbs, scene: Scene, seen) -> tuple[bool, bool, bool] | None:
    """(same angle to the normal as the view vector, in the plane of the view vector and the
    normal, away from the surface) for the direction un-turned by the skybox matrix, each where
    it holds on :data:`MIN_SHARE` of the seen cases; None where nothing is seen."""
    if seen.sum() < 10:
        return None
    n, V = scene.normal, -scene.I
    plane = formulas.unit_or_zero(np.cross(V, n))
    held = []
    for label, rgb in rgbs.items():
        d = formulas.unit_or_zero(np.where(np.isfinite(rgb), rgb, 0.0) @ scene.mats[label][:3, :3].astype(np.float64))
        d = d[seen]
        nn, vv, pp = n[seen], V[seen], plane[seen]
        held.append(
            (
                np.mean(np.abs(formulas.dot(d, nn) - formulas.dot(vv, nn)) <= ANGLE),
                np.mean(np.abs(formulas.dot(d, pp)) <= ANGLE),
                np.mean(formulas.dot(d, nn) > -1e-3),
            )
        )
    worst = np.min(np.array(held), axis=0)
    return (bool(worst[0] >= MIN_SHARE), bool(worst[1] >= MIN_SHARE), bool(worst[2] >= MIN_SHARE))
