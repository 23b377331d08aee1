"""What a student's ``normal`` is (task 3), from the probe's frames and normal-map texels.

The student's normal is matched against the normals a region can build from the frame (T, B, N
normalised, or as they come) and the texel c (remapped, n' = normalize(2c - 1), or not): every
signed arrangement of the texel's components on T, B and N (swapped, a sign, a component left
out), the frame transposed, the texel used as it is in the world's axes, the texel added to N,
one vector alone. Where none explains :data:`~vc10.grading.behaviour.MIN_SHARE` of the cases, the
runs with one input moved say which inputs the normal depends on.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import permutations, product

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE, Behaviour, linear
from vc10.grading.feedback import normalmap as normalmap_words
from vc10.grading.feedback import number

FRAME = ("T", "B", "N")
INPUTS = ("world_tang", "world_bitang", "world_normal", "the normal-map texel")


def _arrangements():
    """(rows, words) for every signed permutation of the texel's components on (T, B, N), and
    each with one of the three terms left out: rows[k] = (component, sign) or None."""
    seen = set()
    for perm in permutations(range(3)):
        for signs in product((1, -1), repeat=3):
            rows = tuple((perm[k], signs[k]) for k in range(3))
            for drop in (None, 0, 1, 2):
                r = tuple(None if k == drop else rows[k] for k in range(3))
                if r not in seen:
                    seen.add(r)
                    yield r


def _expr(rows, x: str) -> str:
    terms = []
    for k, row in sorted(enumerate(rows), key=lambda kr: kr[1][0] if kr[1] else 9):  # by the texel's x, y, z
        if row is None:
            continue
        comp, sign = row
        terms.append(("-" if sign < 0 else "+", f"{FRAME[k]} * {x}.{'xyz'[comp]}"))
    out = ("-" if terms[0][0] == "-" else "") + terms[0][1]
    for sign, t in terms[1:]:
        out += f" {sign} {t}"
    return f"normalize({out})"


def candidates(T, B, N, texel, base_texel) -> dict[str, np.ndarray]:
    """Normal (N, 3) a region can compute, by the formula that names it (the right one too)."""
    unit = formulas.unit_or_zero
    Th, Bh, Nh = unit(T), unit(B), unit(N)
    frame = np.stack([Th, Bh, Nh], 1)  # (n, 3 vectors, 3)
    xs = {"n'": unit(2 * texel - 1), "c": texel}
    out: dict[str, np.ndarray] = {}
    for xname, x in xs.items():
        for rows in _arrangements():
            coef = np.zeros((len(T), 3))
            for k, row in enumerate(rows):
                if row is not None:
                    coef[:, k] = row[1] * x[:, row[0]]
            out[_expr(rows, xname)] = unit(np.einsum("nk,nkj->nj", coef, frame))
        out[f"normalize({xname}) in the world's axes"] = unit(x)
        out[f"transpose(mat3(T, B, N)) * {xname}"] = unit(np.einsum("nkj,nj->nk", frame, x))
        out[f"normalize(N + {xname})"] = unit(Nh + x)
        for letter, v in zip(FRAME, (Th, Bh, Nh)):  # one frame vector times the texel, component by component
            out[f"normalize({letter} * {xname})"] = unit(v * x)
    n_ = xs["n'"]
    out["T * n'.x + B * n'.y + N * n'.z, not normalised"] = np.einsum("nk,nkj->nj", n_, frame)
    out["normalize(T * n'.x + B * n'.y + N * n'.z) with T, B, N not normalised"] = unit(
        np.einsum("nk,nkj->nj", n_, np.stack([T, B, N], 1))
    )
    base = np.broadcast_to(unit(2 * base_texel - 1), n_.shape)
    out["normalize(T * b'.x + B * b'.y + N * b'.z) with b' from uSamplerTexture"] = unit(
        np.einsum("nk,nkj->nj", base, frame)
    )
    for letter, v in zip(FRAME, (Th, Bh, Nh)):
        out[f"{letter} alone"] = v
    return out


RIGHT = "normalize(T * n'.x + B * n'.y + N * n'.z)"


UNCHANGED = 1e-4  # a moved input that changes the normal by no more than this on every case is not used


def unused(got: np.ndarray, moved: list[np.ndarray] | None) -> list[str] | None:
    """The inputs (:data:`INPUTS`) whose move changes the normal on no case beyond float tolerance,
    from the runs with each moved (None where there are no such runs): never inferred from a fit."""
    if moved is None or len(moved) != len(INPUTS):
        return None
    with np.errstate(invalid="ignore"):
        return [
            name
            for name, m in zip(INPUTS, moved)
            if np.abs(np.nan_to_num(m[:, :3].astype(np.float64), nan=np.inf) - got).max() <= UNCHANGED
        ]


def _basis(T, B, N, x) -> tuple[list[str], np.ndarray]:
    """The vectors a normal is summed from: each of T, B, N times each of x's components, each of
    T, B, N alone (c = (n' + 1) / 2 is such a sum), and x itself in the world's axes; (m, n, 3)."""
    names, vecs = [], []
    for letter, v in zip(FRAME, (T, B, N)):
        for k in range(3):
            names.append(f"{letter} * n'.{'xyz'[k]}")
            vecs.append(v * x[:, k : k + 1])
    for letter, v in zip(FRAME, (T, B, N)):
        names.append(letter)
        vecs.append(v)
    names.append("n'")
    vecs.append(x)
    return names, np.array(vecs)


def _sum_words(names: list[str], coef: np.ndarray) -> str:
    out = ""
    for name, k in zip(names, coef):
        if k == 0:
            continue
        mag = "" if abs(k) == 1 else f"{number(abs(k))} * "
        sign = ("-" if k < 0 else "") if not out else (" - " if k < 0 else " + ")
        out += f"{sign}{mag}{name}"
    return out


def fitted(got: np.ndarray, T, B, N, texel, ok: Callable[[np.ndarray], np.ndarray]) -> tuple[str, float] | None:
    """The normal as a sum of :func:`_basis`'s vectors with fitted coefficients (up to a common
    factor where the normal is normalised: a homogeneous least-squares fit of got x sum = 0), the
    frame normalised or as it comes; the smallest (fewest terms) that explains MIN_SHARE."""
    unit = formulas.unit_or_zero
    finite = np.isfinite(got).all(axis=1)
    if finite.sum() < 10:
        return None
    unit_length = bool(np.mean(np.abs(np.linalg.norm(got[finite], axis=1) - 1) < 1e-2) > 0.95)
    best: tuple[int, float, str] | None = None
    for frame_words, frame in (("", (unit(T), unit(B), unit(N))), (" with T, B, N not normalised", (T, B, N))):
        names, vecs = _basis(frame[0], frame[1], frame[2], unit(2 * texel - 1))
        for _ in range(2):  # fit, then refit on the terms that matter
            coef = _fit(got[finite], vecs[:, finite], unit_length)
            if coef is None:
                break
            keep = np.abs(coef) >= 0.05 * np.abs(coef).max()
            coef = np.where(keep, coef, 0.0)
            vecs = vecs * keep[:, None, None]
        if coef is None or not coef.any():
            continue
        scaled = _written(coef, vecs, unit_length, ok)
        if scaled is None:
            continue
        coef, share = scaled
        terms = int(np.count_nonzero(coef))
        words = _sum_words(names, coef)
        words = (f"normalize({words})" if unit_length else f"{words}, not normalised") + frame_words
        if share >= MIN_SHARE and (best is None or (terms, -share) < (best[0], -best[1])):
            best = (terms, share, words)
    return None if best is None else (best[2], best[1])


_EXERCISE = np.array([1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0], float)  # T * n'.x + B * n'.y + N * n'.z on _basis


def _written(coef: np.ndarray, vecs: np.ndarray, unit_length: bool, ok: Callable[[np.ndarray], np.ndarray]):
    """(coefficients as a student writes them, the share they explain): a normalised sum is the
    same times any positive factor, so of the scalings that make one coefficient +-1 the one that
    explains most, then differs from the exercise's in fewest terms; None where none is finite."""
    options = [coef] if not unit_length else [s * coef / abs(coef[j]) for j in np.flatnonzero(coef) for s in (1, -1)]
    best = None
    for c in options:
        c = np.round(c, 2)
        pred = np.einsum("m,mnj->nj", c, vecs)
        share = float(np.mean(ok(formulas.unit_or_zero(pred) if unit_length else pred)))
        key = (round(share, 3), -int(np.count_nonzero(c != _EXERCISE)), -int(np.count_nonzero(np.abs(c) != 1)))
        if best is None or key > best[0]:
            best = (key, c, share)
    return None if best is None else (best[1], best[2])


def _fit(got: np.ndarray, vecs: np.ndarray, unit_length: bool) -> np.ndarray | None:
    """Coefficients c (m,) of sum c_m vecs_m ~ got: up to a factor where the normal is unit length,
    else by plain least squares."""
    m = len(vecs)
    active = np.abs(vecs).max(axis=(1, 2)) > 0
    if not active.any():
        return None
    if unit_length:
        rows = np.cross(got[None, :, :], vecs).transpose(1, 2, 0).reshape(-1, m)[:, active]  # (3n, m')
        _, _, vt = np.linalg.svd(rows, full_matrices=False)
        sub = vt[-1] / np.abs(vt[-1]).max()  # up to a factor and a sign: :func:`_written` chooses
    else:
        sub, *_ = np.linalg.lstsq(
            vecs[active].transpose(1, 2, 0).reshape(-1, int(active.sum())), got.ravel(), rcond=None
        )
    coef = np.zeros(m)
    coef[active] = sub
    return coef


RIGHT_M = "m = normalize(2c - 1)"
MAX_DENOMINATOR = 8  # a remap a c + b is said with whole a, b up to this (its scale is lost to normalize())


def remapped(got: np.ndarray, T, B, N, texel, ok: Callable[[np.ndarray], np.ndarray]) -> tuple[str, int, float] | None:
    """The normal as the exercise's, normalize(T * m.x + B * m.y + N * m.z) with the texel remapped
    by m = a c + b other than 2c - 1: b / a fitted by least squares (got, turned back by the
    frame, is parallel to c + b / a), said with whole numbers; (``a c + b``, k where it is the
    exercise's 2c - 1 applied k times, k = -1 its inverse, else 0; share). None where it fits
    no better than MIN_SHARE, or where it is 2c - 1 or c itself."""
    unit = formulas.unit_or_zero
    frame = np.stack([unit(T), unit(B), unit(N)], 2)  # columns T, B, N
    finite = np.isfinite(got).all(axis=1) & (np.abs(np.linalg.det(frame)) > 1e-3)
    if finite.sum() < 10:
        return None
    local = np.linalg.solve(frame[finite], got[finite][:, :, None])[:, :, 0]
    u, w = np.cross(local, texel[finite]), np.cross(local, np.ones(3))
    ratio = float(-(u * w).sum() / max(float((w * w).sum()), 1e-12))
    sign = 1.0 if np.median(formulas.dot(local, texel[finite] + ratio)) >= 0 else -1.0
    for a in range(1, MAX_DENOMINATOR + 1):
        b = a * ratio
        if abs(ratio - round(b) / a) <= 5e-3:
            break
    else:
        return None
    a_, b_ = sign * a, sign * round(b)
    if b_ == 0 or b_ / a_ == -0.5:
        return None  # c itself, or the exercise's 2c - 1 (another cause made it fail)
    share = float(np.mean(ok(unit(np.einsum("nij,nj->ni", frame, a_ * texel + b_)))))
    if share < MIN_SHARE:
        return None
    times = next((k for k in (2, 3, -1, -2) if sign > 0 and abs(ratio - (0.5**k - 1)) < 1e-3), 0)
    return linear([a_], ["c"], b_), times, share


# how a student decodes one channel of the texel: the exercise's 2c - 1, the texel as it is, the
# encoding the wrong way round (c * 0.5 + 0.5); as (a, b) of a c + b
DECODES = {"2c - 1": (2.0, -1.0), "c": (1.0, 0.0), "0.5c + 0.5": (0.5, 0.5)}


def per_channel(
    got: np.ndarray, T, B, N, texel, ok: Callable[[np.ndarray], np.ndarray]
) -> tuple[list[str], float] | None:
    """The exercise's normal with each channel of the texel decoded on its own, not all three alike
    (2c - 1 on x and y, the texel as it is on z): every mix of :data:`DECODES` but the three
    uniform ones (the exercise's, c itself and the inverse: the candidates and :func:`remapped`
    hold them); (the decode per channel, the share) of the mix that explains most, where it
    explains MIN_SHARE."""
    unit = formulas.unit_or_zero
    frame = np.stack([unit(T), unit(B), unit(N)], 2)  # columns T, B, N
    best: tuple[float, list[str]] | None = None
    for names in product(DECODES, repeat=3):
        if len(set(names)) == 1:
            continue
        a = np.array([DECODES[k][0] for k in names])
        b = np.array([DECODES[k][1] for k in names])
        share = float(np.mean(ok(unit(np.einsum("nij,nj->ni", frame, a * texel + b)))))
        if share >= MIN_SHARE and (best is None or share > best[0]):
            best = (share, list(names))
    return None if best is None else (best[1], best[0])


def describe(
    out: np.ndarray, T, B, N, texel, base_texel, tol: float, moved: list[np.ndarray] | None = None
) -> Behaviour | None:
    """``out``: (n, >=3) the student's normal; ``moved``: their normal with world_tang,
    world_bitang, world_normal and the texel moved one at a time (as :data:`INPUTS`)."""
    got = np.nan_to_num(out[:, :3].astype(np.float64), nan=np.inf, posinf=np.inf, neginf=np.inf)
    undefined = ~np.isfinite(got).all(axis=1)  # normalize() of a zero vector: where a formula gives 0

    def ok(pred: np.ndarray) -> np.ndarray:
        zero = np.abs(pred).max(axis=1) == 0
        return (np.abs(got - pred).max(axis=1) <= tol) | (undefined & zero)

    ignored = unused(got, moved)
    shares = {name: float(ok(pred).mean()) for name, pred in candidates(T, B, N, texel, base_texel).items()}
    name = max(shares, key=lambda k: shares[k])
    if shares[name] >= MIN_SHARE and name != RIGHT:
        words = normalmap_words.normal_behaviour(name, ignored)
        return Behaviour(words, normalmap_words.NORMAL_CHANGE, shares[name], kind="frame", params={"frame": name})
    if shares[name] >= MIN_SHARE:
        return None  # right where it is said: the verdict's cases differ elsewhere
    remap = remapped(got, T, B, N, texel, ok)
    if remap is not None:
        words = normalmap_words.normal_remapped(*remap[:2])
        return Behaviour(
            words,
            normalmap_words.NORMAL_CHANGE,
            remap[2],
            (("normal", f"m = normalize({remap[0]})", RIGHT_M),),
            kind="remapped",
        )
    channels = per_channel(got, T, B, N, texel, ok)
    if channels is not None:
        words, m = normalmap_words.normal_per_channel(channels[0])
        return Behaviour(
            words, normalmap_words.NORMAL_CHANGE, channels[1], (("normal", m, RIGHT_M),), kind="per channel"
        )
    found = fitted(got, T, B, N, texel, ok)
    if found is not None:
        words = normalmap_words.normal_fitted(found[0])
        return Behaviour(words, normalmap_words.NORMAL_CHANGE, found[1], (("normal", found[0], RIGHT),), kind="formula")
    if ignored:
        return Behaviour(
            normalmap_words.normal_ignores(ignored),
            normalmap_words.NORMAL_CHANGE,
            1.0,
            kind="ignores",
            params={"ignored": ", ".join(ignored)},
        )
    return Behaviour(normalmap_words.NORMAL_UNEXPLAINED, normalmap_words.NORMAL_CHANGE, 0.0, kind="unexplained")
