"""What a student's ``colReflected`` is (task 4), from the probe's direction cube.

Every texel of the probe's cube map holds its own direction, so ``colReflected`` gives the
lookup direction (its direction) and the weight (its length). The direction is found by a search
over the exercise's own quantities (issue 36): a base vector (the incident vectors from the
camera and from world_light, ``normal``, ``world_normal``, reflect() of one about another in
either order, refract() with its ratio fitted), turned by ``uViewSkyboxMatrix`` (as a direction,
as a point, twice, by its transpose, only the incident vector, or not at all), its components
reordered or negated before or after the turn; the smallest that gives the lookup under every
skybox on :data:`~vc10.grading.behaviour.MIN_SHARE` of the cases (one weighted too little to show
a direction, or where the candidate is undefined, agrees with any) wins. The weight
is matched against functions of V.normal (a power of 1 - V.N fitted, then the weight search).
Where no direction fits, the mirror law is checked part by part: the angle to the normal, the
plane, the side of the surface. A claim that an input is not used comes only from a run that
moved it (the three skyboxes; the normal-map texel moved).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from itertools import permutations, product

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE, Behaviour, number
from vc10.grading.behaviour.search import MAX_UNDEFINED, Found, Terms, grown, join, smallest
from vc10.grading.feedback import reflection as reflection_words

ANGLE = 0.02  # rad, as the probe's
SEEN = 0.05  # a lookup weighted less than this shows no direction
UNCHANGED = 1e-4  # a moved input that changes colReflected by no more than this on every case is not used
RIGHT_WEIGHT = "1 - clamp(V.normal, 0, 1)"
TEXEL = "the normal-map texel"  # the moved run's input: it moves `normal` and nothing else


@dataclass(frozen=True)
class Scene:
    """What the region has at hand on the probe's cases, each (n, 3) unit: the incident vector I
    from the camera, the region's ``normal``, ``world_normal``, the incident vector from
    ``world_light``; and ``uViewSkyboxMatrix`` per run (label -> 4x4, row-major)."""

    I: np.ndarray
    normal: np.ndarray
    world_normal: np.ndarray
    light_incident: np.ndarray
    mats: dict[str, np.ndarray]


@dataclass(frozen=True)
class Lookup:
    """One lookup direction of the grammar: ``base`` (its key in :func:`bases`), how the skybox
    matrix turns it, and a signed reordering of its components (``order``, ``signs``) applied
    ``when`` ("before" or "after") the turn; ``eta`` a fitted refract() ratio."""

    base: tuple[str, ...]  # ("I",), ("reflect", "I", "normal"), ("refract", "I", "normal")
    turn: str
    order: tuple[int, ...] = (0, 1, 2)
    signs: tuple[int, ...] = (1, 1, 1)
    when: str = "after"
    eta: float | None = None

    @property
    def size(self) -> int:
        return base_size(self.base) + TURN_SIZES[self.turn] + (self.order != (0, 1, 2)) + (self.signs != (1, 1, 1))


RIGHT = Lookup(("reflect", "I", "normal"), "once")
TURN_SIZES = {"none": 0, "once": 2, "transpose": 2, "point": 2, "incident": 2, "twice": 4}
INVERTIBLE = ("none", "once", "transpose", "twice")  # a reordering before the turn is undone through these
INCIDENTS = ("I", "V", "Il", "L")  # from the camera, to it; from world_light, to it
NORMALS = ("normal", "world_normal", "nsum")
BASE_SIZES = {"I": 1, "V": 1, "Il": 1, "L": 1, "normal": 1, "world_normal": 1, "nsum": 3}
SIGNED_ORDERS = [(p, s) for p in permutations(range(3)) for s in product((1, -1), repeat=3)]


def base_size(base: tuple[str, ...]) -> int:
    """Leaves and operations: a vector 1 (normalize(normal + world_normal) 3), reflect() 1 more
    than its arguments, refract() 2 more (its fitted ratio)."""
    if len(base) == 1:
        return BASE_SIZES[base[0]]
    return {"reflect": 1, "refract": 2}[base[0]] + sum(BASE_SIZES[a] for a in base[1:])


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


def base_vector(base: tuple[str, ...], v: dict[str, np.ndarray], eta: float | None = None, m=None) -> np.ndarray:
    """The base's vector (n, 3); ``m`` (3x3) turns its first argument first (the "incident" turn)."""
    if len(base) == 1:
        return v[base[0]]
    a, b = v[base[1]], v[base[2]]
    if m is not None:
        a = a @ m.T
    return formulas.reflect(a, b) if base[0] == "reflect" else refract(a, b, float(eta or 1.0))


def turned(turn: str, p: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``p`` turned by the skybox matrix ``m`` (4x4, row-major) as ``turn`` says."""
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
    for turn in ("once", "none", "transpose", "point", "incident", "twice"):
        items: list[tuple[tuple[str, ...], float | None]] = [
            (b, None) for b in bases() if turn != "incident" or (len(b) > 1 and b[1] in INCIDENTS)
        ]
        if turn in INVERTIBLE:
            back = np.stack([unturned(turn, dd[j], m) for j, m in enumerate(mats)])
            for a, b in REFRACTS:
                eta = fitted_eta(back, v[a], v[b], seen)
                items += [(("refract", a, b), eta)] if eta is not None else []
        raw = [
            np.stack(
                [base_vector(b, v, eta, m[:3, :3].astype(np.float64) if turn == "incident" else None) for m in mats]
            )
            for b, eta in items
        ]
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


def direction_search(scene: Scene, rgbs: dict[str, np.ndarray], seen: np.ndarray) -> tuple[Lookup | None, float, float]:
    """(the smallest lookup that gives the student's direction on MIN_SHARE of the cases, its
    share, the exercise's own share); ``seen``: (runs, n) where the lookup has weight."""
    finite = {k: np.isfinite(r).all(axis=1)[:, None] for k, r in rgbs.items()}
    d = {k: np.where(finite[k], formulas.unit_or_zero(np.where(finite[k], r, 0.0)), np.nan) for k, r in rgbs.items()}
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
    weight, w_share = _weight(
        lengths, vn, vn0, formulas.dot(V, scene.normal), formulas.dot(V, scene.world_normal), weight_tol
    )
    right_w = weight == RIGHT_WEIGHT
    seen = lengths > SEEN
    found, d_share, right_share = direction_search(scene, rgbs, seen) if seen.sum() >= 10 else (None, 0.0, 0.0)
    right_d = right_share >= MIN_SHARE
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
        rows = () if weight is None else (("weight k", _weight_text(weight), RIGHT_WEIGHT),)
    elif found is not None:
        formula = reflection_words.lookup_formula(
            found.base, found.turn, found.order, found.signs, found.when, found.eta
        )
        glosses = reflection_words.lookup_glosses(found.base, found.turn, found.order, found.signs, unturned_measured)
        if texel_unused and not {"normal", "nsum"} & set(found.base):
            glosses.append(reflection_words.TEXEL_UNUSED)
        does = reflection_words.lookup_behaviour(formula, glosses, weight, right_w)
        share = min(d_share, w_share) if weight is not None else d_share
        rows = (("lookup direction r", formula, reflection_words.RIGHT_LOOKUP),)
        rows += () if right_w or weight is None else (("weight k", _weight_text(weight), RIGHT_WEIGHT),)
    else:
        law = _mirror_law(rgbs, scene, seen.all(axis=0))
        if law is None and weight is None:
            return None
        does = reflection_words.reflection_law(law, weight, right_w)
        share = 0.0 if law is None or not all(law) else w_share
        rows = ()
    return Behaviour(does, reflection_words.REFLECTION_CHANGE, share, rows, kind=kind)


def _weight(lengths, vn, vn0, raw_vn, raw_vn0, tol: float) -> tuple[str | None, float]:
    """The weight's formula (:func:`weights`, a fitted power of 1 - V.N, else the weight search)
    and the share of the cases it explains; None where nothing fits."""
    w_shares = {k: float(np.mean(np.abs(lengths - w).max(axis=0) <= tol)) for k, w in weights(vn, vn0).items()}
    length = lengths.max(axis=0)
    # V.N clamped to 0 (a surface facing away) makes log(1 - V.N) 0: no power is measured there
    grazing = (vn > 1e-4) & (vn < 0.999) & (length > 1e-4) & (length < 0.999)
    if grazing.sum() > 10:
        with np.errstate(divide="ignore", invalid="ignore"):
            p = float(np.sort(np.log(length[grazing]) / np.log(1 - vn[grazing]))[grazing.sum() // 2])
        if np.isfinite(p):
            p = float(round(p)) if abs(p - round(p)) < 0.1 else round(p, 1)
        if np.isfinite(p) and p not in (0.0, 1.0):
            with np.errstate(invalid="ignore"):
                w = np.power(1 - vn, p)
            w_shares[f"(1 - clamp(V.normal, 0, 1))^{p:g}"] = float(np.mean(np.abs(lengths - w).max(axis=0) <= tol))
    name = max(w_shares, key=lambda k: w_shares[k])
    if w_shares[name] >= MIN_SHARE:
        return name, w_shares[name]
    found = weight_search(lengths, raw_vn, raw_vn0, tol)  # none of the weights students are known to write
    return (found.text, found.share) if found is not None else (None, 0.0)


def _weight_text(weight: str) -> str:
    return (
        "1"
        if weight.startswith("1, ")
        else weight.replace("V.N, 0, 1) with the unperturbed world_normal", "V.world_normal, 0, 1)")
    )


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
