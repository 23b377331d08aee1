"""What a student's ``computeDiffuseSpecIntens`` computes (task 1), from the probe's cases.

An argument is "ignored" only where changing it alone changes no output (the probe runs the
function again with it moved, in the same draw). Otherwise each wrong output, diffuse and specular
on their own, is said by the smallest expression of N, L, V, R, H and the arguments' slips
(:data:`LEGEND`) that gives it on :data:`~vc10.grading.behaviour.MIN_SHARE` of the cases
(``vc10.grading.behaviour.search``: clamps, |x|, fitted powers, factors and affine maps,
products), beside the exercise's; where none up to :data:`MAX_SIZE` does, that is said.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE, Behaviour
from vc10.grading.behaviour.search import Found, Terms, grown, join, products, smallest
from vc10.grading.feedback import glsl_float, number
from vc10.grading.feedback import phong as phong_words


@dataclass(frozen=True)
class Moved:
    """The function's outputs with one argument moved (the others as in the probe's cases)."""

    camera: np.ndarray | None = None  # (N, 2) with cameraPos moved
    light: np.ndarray | None = None  # (N, 2) with lightPos moved


def agree(out: np.ndarray, ref: np.ndarray, tol: float, rel: float) -> np.ndarray:
    """Per case: both (diffuse, specular) within the probe's tolerance of ``ref``."""
    diff = np.nan_to_num(np.abs(out.astype(np.float64) - ref), nan=np.inf)
    return (diff[:, 0] <= tol) & (diff[:, 1] <= tol + rel * np.abs(ref[:, 1]))


# The vectors a Phong function builds from its arguments: the exercise's N, L, V and R, the half
# vector, and the slips between them (a vector left unnormalised, a position left out), by symbol.
LEGEND = {
    "H": "H = normalize(L + V)",
    "L'": "L' = lightPos - position, not normalised",
    "V'": "V' = cameraPos - position, not normalised",
    "R'": "R' = reflect(-L', N)",
    "Lp": "Lp = normalize(lightPos), without position",
    "Vp": "Vp = normalize(cameraPos), without position",
    "V0": "V0 = normalize(-position), the camera at the origin",
    "Ls": "Ls = normalize(lightPos + position)",
    "Vs": "Vs = normalize(cameraPos + position)",
    "Rs": "Rs = reflect(-Ls, N)",
    "Rn": "Rn = reflect(N, -L), reflect()'s arguments swapped",
    "H'": "H' = L + V, not normalised",
}
CORE = ("N", "L", "R", "V", "H")  # in the order the course writes dot products: N.L before N.R (equal), R.V
# each slip with the vectors it stands in for a dot product with (L' in N.L, V' in R.V and N.V, ...)
PARTNERS = {
    "L'": ("N",),
    "V'": ("N", "R"),
    "R'": ("V",),
    "Lp": ("N",),
    "Vp": ("N", "R"),
    "V0": ("N", "R"),
    "Ls": ("N",),
    "Vs": ("N", "R"),
    "Rs": ("V",),
    "Rn": ("V",),
    "H'": ("N",),
}
UNBOUNDED = {"L'", "V'", "R'", "H'"}  # not unit length: their dot products leave [-1, 1]
MAX_SIZE = 6  # leaves and operations: clamp(R.V, 0, 1)^50 is 3, 0.5 * clamp(N.L, 0, 1) * clamp(R.V, 0, 1)^50 is 6
FACTORS = ("N.L", "N.V", "N.H", "R.V", "L.V")  # what a term is multiplied by (clamped)
SEARCHED = "N, L, V, R, H and the arguments"


def vectors(c) -> dict[str, np.ndarray]:
    """Every symbol of :data:`CORE` and :data:`LEGEND`, (n, 3) each."""
    unit, dot = formulas.unit, formulas.dot
    N = unit(c.normal)
    raw_l, raw_v = c.light - c.position, c.camera - c.position
    L, V = unit(raw_l), unit(raw_v)
    with np.errstate(invalid="ignore"):
        H = unit(L + V)
    return {
        "N": N,
        "L": L,
        "V": V,
        "R": 2 * dot(N, L)[:, None] * N - L,
        "H": H,
        "L'": raw_l,
        "V'": raw_v,
        "R'": 2 * dot(N, raw_l)[:, None] * N - raw_l,
        "Lp": unit(c.light),
        "Vp": unit(c.camera),
        "V0": unit(-c.position),
        "Ls": unit(c.light + c.position),
        "Vs": unit(c.camera + c.position),
        "Rs": 2 * dot(N, unit(c.light + c.position))[:, None] * N - unit(c.light + c.position),
        "Rn": N - 2 * dot(N, L)[:, None] * L,
        "H'": L + V,
    }


def atoms(c) -> tuple[Terms, np.ndarray]:
    """Signed dot products of the vectors (every pair of :data:`CORE`, each slip with its
    :data:`PARTNERS`), and whether each stays in [-1, 1]."""
    v = vectors(c)
    pairs = [(a, b) for i, a in enumerate(CORE) for b in CORE[i + 1 :]]
    pairs += [(b, a) if b.startswith("R") else (a, b) for b, partners in PARTNERS.items() for a in partners]
    texts, rows, legend, bounded = [], [], [], []
    for a, b in pairs:
        q = formulas.dot(v[a], v[b])
        for sign in (1, -1):
            texts.append(f"{'-' if sign < 0 else ''}{a}.{b}")
            rows.append(sign * q)
            legend.append(frozenset({a, b} & set(LEGEND)))
            bounded.append(not ({a, b} & UNBOUNDED))
    return Terms(texts, np.ones(len(texts), int), np.array(rows, np.float32), legend), np.array(bounded)


def terms(c) -> tuple[Terms, np.ndarray]:
    """The atoms as they are, clamped to [0, 1], as |x| (and max(x, 0) where clamp differs): what
    a term of a Phong function is before a power or a factor; and whether each lies in [0, 1]."""
    return forms(*atoms(c))


def forms(a: Terms, bounded: np.ndarray) -> tuple[Terms, np.ndarray]:
    """:func:`terms` of the atoms ``a`` (``bounded``: whether each stays in [-1, 1])."""
    clamp = Terms([f"clamp({t}, 0, 1)" for t in a.texts], a.sizes + 1, np.clip(a.values, 0, 1), a.legend)
    plus = np.array([not t.startswith("-") for t in a.texts], bool)  # bool even when empty
    pos = a.pick(plus)  # |-x| is |x|
    absolute = Terms([f"|{t}|" for t in pos.texts], pos.sizes + 1, np.abs(pos.values), pos.legend)
    free = a.pick(~bounded)
    maximum = Terms([f"max({t}, 0)" for t in free.texts], free.sizes + 1, np.maximum(free.values, 0), free.legend)
    inside = np.concatenate([np.zeros(len(a), bool), np.ones(len(a), bool), bounded[plus], np.zeros(len(free), bool)])
    return join(a, clamp, absolute, maximum), inside


RK = "Rk"  # reflect()'s formula written out with a coefficient of the student's own
SMALLEST_PRODUCT = 5  # clamp(N.L, 0, 1) * clamp(R.V, 0, 1): no product or sum is smaller


def fitted_reflections(target: np.ndarray, c, exponent: float) -> tuple[Terms, np.ndarray]:
    """Atoms Rk.V and -Rk.V for R written out with a coefficient other than 2, Rk = k (N.L) N - L
    (or + L, a sign slip): where the specular is clamp(Rk.V, 0, 1)^e with the exercise's e and
    inside (0, 1), its e-th root is k (N.L)(N.V) -+ L.V, linear in k: k by least squares, rounded
    to two decimals. None where k rounds to 0 (then it is L.V, the grammar's) or is the exercise's
    2 with -L (R itself); each atom's legend holds its own definition; all unbounded."""
    v = vectors(c)
    nl, nv, lv = formulas.dot(v["N"], v["L"]), formulas.dot(v["N"], v["V"]), formulas.dot(v["L"], v["V"])
    with np.errstate(invalid="ignore"):
        use = np.isfinite(target) & (target > 1e-3) & (target < 0.999) & (np.abs(nl * nv) > 0.05)
    texts, rows, legend = [], [], []
    none = Terms([], np.zeros(0, int), np.zeros((0, len(target))), []), np.zeros(0, bool)
    if use.sum() < 5:
        return none
    root = np.power(target[use], 1.0 / exponent)
    a = (nl * nv)[use]
    for sign, op in ((-1.0, "-"), (1.0, "+")):
        k = round(float(np.sum(a * (root - sign * lv[use])) / np.sum(a * a)), 2)
        if k == 0 or (sign < 0 and k == 2) or not np.isfinite(k):
            continue
        q = k * nl * nv + sign * lv
        words = f"{RK} = {glsl_float(k)} * dot(N, L) * N {op} L, where R = reflect(-L, N) = 2.0 * dot(N, L) * N - L"
        for s in (1, -1):
            texts.append(f"{'-' if s < 0 else ''}{RK}.V")
            rows.append(s * q)
            legend.append(frozenset({words}))
    if not texts:  # both k rounded to 0 (or -L's to 2): nothing of its own to add
        return none
    return Terms(texts, np.full(len(texts), 2), np.array(rows).reshape(len(texts), -1), legend), np.zeros(
        len(texts), bool
    )


def search(
    target: np.ndarray,
    c,
    agree_with: Callable[[np.ndarray, slice], np.ndarray],
    own: np.ndarray | None = None,
    exponent: float | None = None,
) -> Found | None:
    """The smallest expression of :data:`SEARCHED` (at most :data:`MAX_SIZE`) that gives ``target``
    (one output of the student's function) on :data:`MIN_SHARE` of the cases, or None. Where
    nothing of the grammar's terms and their powers, factors and affine maps fits, R written out
    with a fitted coefficient (:func:`fitted_reflections`, given the ``exponent``), then products
    (size 5 and up), then sums of two terms."""
    base, inside = terms(c)
    value = float(np.round(np.nanmedian(target), 2)) if np.isfinite(target).any() else 0.0
    constant = Terms([number(value)], np.ones(1, int), np.full((1, len(target)), value), [frozenset()])
    yours = (
        Terms(["your diffuse"], np.ones(1, int), own[None, :], [frozenset()])
        if own is not None
        else constant.pick(np.zeros(1, bool))
    )
    found = smallest(join(constant, yours, base, grown(base, target, inside)), lambda v: agree_with(v, slice(None)))
    if found is not None:
        return found
    written = None
    rk = forms(*fitted_reflections(target, c, exponent)) if exponent is not None else None
    if rk is not None and len(rk[0]):
        every = join(rk[0], grown(rk[0], target, rk[1]))
        written = smallest(every.pick(every.sizes <= MAX_SIZE), lambda v: agree_with(v, slice(None)))
        if written is not None and written.size < SMALLEST_PRODUCT:
            return written
    clamped = base.pick(np.array([t.startswith("clamp(") for t in base.texts]))
    factors = clamped.pick(np.isin(clamped.texts, [f"clamp({f}, 0, 1)" for f in FACTORS]))
    factors = join(factors, yours)
    nonzero = clamped.pick(np.abs(clamped.values).max(axis=1) > 1e-3)  # x + 0 is x, found already
    product = products(factors, clamped, target, agree_with, MAX_SIZE) or products(
        factors, nonzero, target, agree_with, MAX_SIZE, "+"
    )
    found_ = [f for f in (written, product) if f is not None]
    return min(found_, key=lambda f: (f.size, -f.share)) if found_ else None


def describe(
    out: np.ndarray, c, exponent: float, tol: float, rel: float, function: str, moved: Moved | None = None
) -> Behaviour | None:
    """What ``out`` (the student's (diffuse, specular) on cases ``c``) computes: an argument it
    never uses (from the moved runs), its outputs swapped, or each wrong output's formula (or, where
    none up to :data:`MAX_SIZE` fits, that none does); None where it is right."""
    ref = formulas.phong_at(c.position, c.normal, c.camera, c.light, exponent)
    ignored = _ignored(out, moved)
    if ignored:
        return Behaviour(
            phong_words.phong_ignores(function, ignored),
            phong_words.phong_ignores_change(ignored),
            1.0,
            kind="ignores",
            params={"ignored": ", ".join(ignored)},
        )
    if float(agree(out[:, ::-1], ref, tol, rel).mean()) >= MIN_SHARE:
        return Behaviour(phong_words.PHONG_SWAPPED, phong_words.PHONG_SWAPPED_CHANGE, 1.0, kind="swapped")
    d = np.nan_to_num(out[:, 0].astype(np.float64), nan=np.inf)
    s = np.nan_to_num(out[:, 1].astype(np.float64), nan=np.inf)
    d_ok = float(np.mean(np.abs(d - ref[:, 0]) <= tol))
    s_ok = float(np.mean(np.abs(s - ref[:, 1]) <= tol + rel * ref[:, 1]))
    d_right, s_right = d_ok >= MIN_SHARE, s_ok >= MIN_SHARE
    if d_right and s_right:
        return None
    diffuse = None if d_right else search(d, c, lambda p, cols: np.abs(d[cols] - p) <= tol)
    specular = None
    if not s_right:
        specular = search(
            s, c, lambda p, cols: np.abs(s[cols] - p) <= tol + rel * np.abs(p), own=np.clip(d, -2, 2), exponent=exponent
        )
    if specular is None and not s_right and d_right and _wrong_where_negative(s, ref, c, tol, rel):
        return Behaviour(
            phong_words.phong_wrong_where_negative(),
            phong_words.PHONG_NEGATIVE_CHANGE,
            d_ok,
            kind="wrong where R.V < 0",
        )
    found = [f for f in (diffuse, specular) if f is not None]
    words = phong_words.phong_found(
        _said(diffuse, exponent),
        d_right,
        _said(specular, exponent),
        s_right,
        exponent,
        f"{SEARCHED} up to size {MAX_SIZE}",
    )
    shares = [f.share for f in found] + [x for x, right in ((d_ok, d_right), (s_ok, s_right)) if right]
    share = min(shares) if found else 0.0
    rows = tuple(
        (what, str(_said(f, exponent)), expected)
        for what, f, expected in (
            ("diffuse", diffuse, "clamp(N.L, 0, 1)"),
            ("specular", specular, f"clamp(R.V, 0, 1)^{exponent:g}"),
        )
        if f is not None
    )
    return Behaviour(
        words,
        phong_words.phong_change(not d_right, not s_right, exponent),
        share,
        rows,
        None if specular is None else specular.values,
        kind="formula",
    )


def _said(found, exponent: float) -> str | None:
    """A found formula with the symbols it uses beyond N, L, V, R spelled out, and the sum of the
    exercise's own two terms said as such."""
    if found is None:
        return None
    legend = [LEGEND[k] for k in LEGEND if k in found.legend]
    legend += sorted(k for k in found.legend if k not in LEGEND)  # a fitted vector's own definition (Rk)
    if found.text == f"clamp(N.L, 0, 1) + clamp(R.V, 0, 1)^{exponent:g}":
        legend.append(phong_words.SUM_OF_BOTH)
    return found.text + (f" ({'; '.join(legend)})" if legend else "")


def _wrong_where_negative(s: np.ndarray, ref: np.ndarray, c, tol: float, rel: float) -> bool:
    """The specular right wherever R.V >= 0 and wrong on most cases where R.V < 0 (pow() of a
    negative base: no single value to search for)."""
    v = vectors(c)
    negative = formulas.dot(v["R"], v["V"]) < 0
    ok = np.abs(s - ref[:, 1]) <= tol + rel * ref[:, 1]
    return bool(negative.any() and np.mean(ok[~negative]) >= 0.995 and np.mean(~ok[negative]) > 0.5)


def _ignored(out: np.ndarray, moved: Moved | None) -> list[str]:
    """The arguments whose change alone changes no output (of a function that returns something)."""
    if moved is None or not np.isfinite(out).all() or np.abs(out).max() < 1e-6:
        return []
    names = []
    for name, other in (("cameraPos", moved.camera), ("lightPos", moved.light)):
        if name == "cameraPos" and np.abs(out[:, 1]).max() < 1e-3:
            continue  # no specular at all: the camera has nothing to change (said otherwise)
        if other is not None and np.isfinite(other).all() and np.abs(other - out).max() <= 1e-6:
            names.append(name)
    return names
