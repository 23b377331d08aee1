"""What a student's ``normal`` is (task 3), from the probe's frames and normal-map texels.

The student's normal is matched against the normals a region can build from the frame (T, B, N
normalised, or as they come) and the texel c (remapped, n' = normalize(2c - 1), or not): every
signed arrangement of the texel's components on T, B and N (swapped, a sign, a component left
out), the frame transposed, the texel used as it is in the world's axes, the texel added to N,
one vector alone. Where none explains :data:`~vc10.grading.behaviour.MIN_SHARE` of the cases, the
runs with one input moved say which inputs the normal depends on.
"""

from __future__ import annotations

from itertools import permutations, product

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE, Behaviour
from vc10.grading.feedback import normalmap as normalmap_words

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


def describe(
    out: np.ndarray, T, B, N, texel, base_texel, tol: float, moved: list[np.ndarray] | None = None
) -> Behaviour | None:
    """``out``: (n, >=3) the student's normal; ``moved``: their normal with world_tang,
    world_bitang, world_normal and the texel moved one at a time (as :data:`INPUTS`)."""
    got = np.nan_to_num(out[:, :3].astype(np.float64), nan=np.inf, posinf=np.inf, neginf=np.inf)
    undefined = ~np.isfinite(got).all(axis=1)  # normalize() of a zero vector: where a formula gives 0

    def share(pred: np.ndarray) -> float:
        zero = np.abs(pred).max(axis=1) == 0
        return float(np.mean((np.abs(got - pred).max(axis=1) <= tol) | (undefined & zero)))

    shares = {name: share(pred) for name, pred in candidates(T, B, N, texel, base_texel).items()}
    name = max(shares, key=lambda k: shares[k])
    if shares[name] >= MIN_SHARE and name != RIGHT:
        return Behaviour(normalmap_words.normal_behaviour(name), normalmap_words.NORMAL_CHANGE, shares[name])
    if moved is None or len(moved) != len(INPUTS):
        return None
    depends = [
        float(np.mean(np.abs(np.nan_to_num(m[:, :3], nan=np.inf) - got).max(axis=1) > 1e-4)) > 0.5 for m in moved
    ]
    if all(depends):
        return None  # it uses every input, in a way no formula above describes
    used = [i for i, d in zip(INPUTS, depends) if d]
    unused = [i for i, d in zip(INPUTS, depends) if not d]
    return Behaviour(normalmap_words.normal_depends(used, unused), normalmap_words.NORMAL_CHANGE, 1.0)
