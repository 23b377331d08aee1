"""Task 3a's JavaScript half judged per triangle: the float64 formula and the likely causes.

The course's main JavaScript file (``ex11.js``, ``ex10.js``, ...) computes the per-triangle
tangent frame between ``// ==== TASK 3a) ====`` markers (EXERCISE.md, "The JavaScript tangent
task"). The page runs the student's whole file (``vc10.grading.checks.jsrun``) and records what
the region leaves in ``tang`` and ``bitang`` for each triangle, every value the Float32Array the
page would have; it is compared here with the float64 formula
``T = normalize(M_inv[0] a + M_inv[1] b)``, ``B = normalize(M_inv[2] a + M_inv[3] b)``, and a
failure is read for a mistake EXERCISE.md lists. What the page uploads is judged in
``vc10.grading.checks.jsupload``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vc10.exercise import formulas
from vc10.grading.feedback import tangents as tangent_words
from vc10.grading.outcome import Cause, Counterexample


@dataclass(frozen=True)
class TangentInputs:
    """What the framework hands region 3a, per triangle, as the page's Float32Arrays hold it."""

    a: np.ndarray
    b: np.ndarray
    n: np.ndarray
    m_inv: np.ndarray  # (M, 4) column-major mat2, identity where M is singular
    tang: np.ndarray  # the course's formula, float64
    bitang: np.ndarray
    scale_t: np.ndarray  # (|m0| |a| + |m1| |b|) / |T|: how much float32 rounding can grow
    scale_b: np.ndarray
    singular: np.ndarray  # (M,) bool: degenerate UVs, where gl-matrix's invert leaves identity
    flat: np.ndarray  # (M,) bool: zero area (a x b = 0): T is float32 rounding's, not the formula's


def tangent_inputs(positions: np.ndarray, uvs: np.ndarray, faces: np.ndarray) -> TangentInputs:
    p, uv = positions.astype(np.float32), uvs.astype(np.float32)
    a = (p[faces[:, 1]] - p[faces[:, 0]]).astype(np.float64)  # float32 differences, as vec3.subtract
    b = (p[faces[:, 2]] - p[faces[:, 0]]).astype(np.float64)
    ta = uv[faces[:, 1]] - uv[faces[:, 0]]
    tb = uv[faces[:, 2]] - uv[faces[:, 0]]
    # gl-matrix's mat2.invert in float32: det = a0 a3 - a2 a1; null (identity stays) when det == 0
    det = ta[:, 0] * tb[:, 1] - tb[:, 0] * ta[:, 1]
    singular = det == 0
    inv = np.divide(np.float32(1), det, out=np.zeros_like(det), where=~singular)
    m_inv = np.stack([tb[:, 1] * inv, -ta[:, 1] * inv, -tb[:, 0] * inv, ta[:, 0] * inv], 1).astype(np.float64)
    m_inv[singular] = (1.0, 0.0, 0.0, 1.0)
    raw_t = m_inv[:, :1] * a + m_inv[:, 1:2] * b
    raw_b = m_inv[:, 2:3] * a + m_inv[:, 3:4] * b
    la, lb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale_t = (np.abs(m_inv[:, 0]) * la + np.abs(m_inv[:, 1]) * lb) / np.linalg.norm(raw_t, axis=1)
        scale_b = (np.abs(m_inv[:, 2]) * la + np.abs(m_inv[:, 3]) * lb) / np.linalg.norm(raw_b, axis=1)
    cross = np.cross(a, b)
    return TangentInputs(
        a,
        b,
        formulas.unit_or_zero(cross),
        m_inv,
        formulas.unit_or_zero(raw_t),
        formulas.unit_or_zero(raw_b),
        np.nan_to_num(scale_t, nan=1.0, posinf=1e9),
        np.nan_to_num(scale_b, nan=1.0, posinf=1e9),
        singular,
        np.logical_not(cross.any(axis=1)),
    )


@dataclass(frozen=True)
class TangentVerdict:
    passed: bool
    share_ok: float
    nonfinite: int
    worst: int | None  # triangle index of the clearest counterexample
    cause: Cause | None


TOLERANCE = 1e-5
"""Per component, times :attr:`TangentInputs.scale_t`: float32 rounding of the course formula
(each gl-matrix store rounds; cancellation in ``m0 a + m1 b`` grows it by that factor)."""
MIN_SHARE = 0.999


def judge(
    tang: np.ndarray, bitang: np.ndarray, inp: TangentInputs, recorded: np.ndarray | None = None
) -> TangentVerdict:
    """``recorded``: the triangles for which the page reached the end of the region (a ``continue``
    skips the others: fine where the UVs are degenerate and no tangent exists, wrong elsewhere)."""
    tol_t = TOLERANCE * (1.0 + inp.scale_t)[:, None]
    tol_b = TOLERANCE * (1.0 + inp.scale_b)[:, None]
    seen = np.ones(len(tang), bool) if recorded is None else recorded
    with np.errstate(invalid="ignore"):
        ok_t = (np.abs(tang - inp.tang) <= tol_t).all(axis=1) | (~seen & inp.singular)
        ok_b = (np.abs(bitang - inp.bitang) <= tol_b).all(axis=1) | (~seen & inp.singular)
    ok = ok_t & ok_b
    nonfinite = int((~np.isfinite(tang[seen])).any(axis=1).sum() + (~np.isfinite(bitang[seen])).any(axis=1).sum())
    share = float(ok.mean()) if len(ok) else 1.0
    passed = share >= MIN_SHARE and nonfinite == 0
    worst = None
    if not ok.all():
        err = np.nan_to_num(np.abs(tang - inp.tang).max(axis=1) + np.abs(bitang - inp.bitang).max(axis=1), nan=9.0)
        # the clearest counterexample: a failing triangle whose UV matrix is well conditioned
        failing = np.where(~ok)[0]
        decided = failing[~(inp.singular | inp.flat)[failing]]  # a triangle with a tangent to show
        failing = decided if len(decided) else failing
        conditioning = np.abs(inp.m_inv[failing]).max(axis=1) * (1 + inp.scale_t[failing] + inp.scale_b[failing])
        worst = int(failing[np.argmin(conditioning - 1e-9 * err[failing])])
    return TangentVerdict(
        passed, share, nonfinite, worst, None if passed else likely_cause(tang, bitang, inp, ok_t, ok_b, seen)
    )


def likely_cause(
    tang: np.ndarray,
    bitang: np.ndarray,
    inp: TangentInputs,
    ok_t: np.ndarray,
    ok_b: np.ndarray,
    seen: np.ndarray | None = None,
) -> Cause | None:
    """A mistake EXERCISE.md lists, read off what the region wrote on most triangles."""
    skipped = (np.zeros(len(tang), bool) if seen is None else ~seen) & ~inp.singular
    if skipped.sum() and float(np.mean(skipped | (ok_t & ok_b))) > 0.99:
        # the count is the sentence's, not the kind's: two students who skip other numbers are one row
        return Cause(
            "skips triangles", {}, tangent_words.js_likely("skips triangles", {"triangles": str(int(skipped.sum()))})
        )
    near = lambda x, y: np.nan_to_num(np.abs(x - y), nan=9.0).max(axis=1) < 1e-3  # noqa: E731
    most = lambda m: float(np.mean(m)) > 0.9  # noqa: E731
    with np.errstate(invalid="ignore"):  # NaN is not zero: a region that writes NaN wrote something
        zero = (np.abs(tang).max(axis=1) == 0) & (np.abs(bitang).max(axis=1) == 0)
    if most(zero):
        return _likely("zero")
    if most(~np.isfinite(tang).all(axis=1) | ~np.isfinite(bitang).all(axis=1)):
        return _likely("nan")
    if most(near(tang, inp.bitang) & near(bitang, inp.tang)):
        return _likely("swapped")
    for got, ref, name in ((tang, inp.tang, "tang"), (bitang, inp.bitang, "bitang")):
        with np.errstate(invalid="ignore", divide="ignore"):
            length = np.linalg.norm(got, axis=1)
            direction = np.einsum("ij,ij->i", got, ref) / length
        if most((np.abs(length - 1) > 1e-3) & (direction > 1 - 1e-6)):
            return _likely("not normalised", vector=name)
    if most(ok_t) and most(near(bitang, inp.tang)):
        return _likely("normalised into the wrong vector")
    unit = formulas.unit_or_zero
    m0, m1, m2, m3 = (inp.m_inv[:, k : k + 1] for k in range(4))
    plus = {
        "tang": [unit(m0 + inp.a + m1 * inp.b), unit(m0 * inp.a + m1 + inp.b), unit(m0 + inp.a + m1 + inp.b)],
        "bitang": [unit(m2 + inp.a + m3 * inp.b), unit(m2 * inp.a + m3 + inp.b), unit(m2 + inp.a + m3 + inp.b)],
    }
    for got, name in ((tang, "tang"), (bitang, "bitang")):
        if any(most(near(got, p)) for p in plus[name]):
            return _likely("plus for times", vector=name)
    if most(ok_t) and most(
        near(bitang, inp.tang) | near(np.abs(bitang), np.abs(formulas.unit_or_zero(np.cross(inp.n, inp.tang))))
    ):
        return _likely("bitangent from the tangent")
    for got, ref, name in ((tang, inp.tang, "tang"), (bitang, inp.bitang, "bitang")):
        failing = ~(ok_t if name == "tang" else ok_b) & np.isfinite(got).all(axis=1)
        if not failing.any():
            continue
        g, r = got[failing], ref[failing]
        scale = np.linalg.norm(g, axis=1) * np.linalg.norm(r, axis=1) + 1e-30
        parallel = np.linalg.norm(np.cross(g, r), axis=1) <= 1e-4 * scale
        for k in range(3):
            # a wrong component before normalising: the other two stay parallel to the formula's
            j1, j2 = (j for j in range(3) if j != k)
            sub = np.abs(g[:, j1] * r[:, j2] - g[:, j2] * r[:, j1]) <= 1e-4 * scale
            if float(np.mean(sub & ~parallel)) > 0.9:
                return _likely("one component", vector=name, component=str(k))
    said = {n: e for n, e in (("tang", _combination(tang, inp, 0)), ("bitang", _combination(bitang, inp, 2))) if e}
    if said:
        return _likely("combination", **said)
    if most(ok_t) and not most(ok_b):
        return _likely("bitangent wrong")
    if most(ok_b) and not most(ok_t):
        return _likely("tangent wrong")
    return None


def _likely(kind: str, **params: str) -> Cause:
    """A likely cause of the tangent task's, with the words after "Your tangent frame is wrong:"."""
    return Cause(kind, params, tangent_words.js_likely(kind, params))


def _combination(got: np.ndarray, inp: TangentInputs, first: int) -> str | None:
    """Which of M_inv's entries (or 1, or none) ``got`` takes a and b with, where that explains
    95 % of the triangles and is not the course's (M_inv[first] a + M_inv[first + 1] b)."""
    coef = {f"M_inv[{k}]": inp.m_inv[:, k : k + 1] for k in range(4)}
    coef |= {f"-M_inv[{k}]": -inp.m_inv[:, k : k + 1] for k in range(4)}
    coef |= {"1": np.ones((len(got), 1)), "0": np.zeros((len(got), 1))}
    use = ~(inp.singular | inp.flat) & np.isfinite(got).all(axis=1)
    if use.sum() < 10:
        return None
    best, share = None, 0.0
    for x, cx in coef.items():
        for y, cy in coef.items():
            pred = formulas.unit_or_zero(cx * inp.a + cy * inp.b)
            s = float(np.mean(np.abs(got - pred).max(axis=1)[use] < 1e-3))
            if s > share:
                best, share = (x, y), s
    if best is None or share < 0.95 or best == (f"M_inv[{first}]", f"M_inv[{first + 1}]"):
        return None
    terms = [f"{c} * a" if c != "1" else "a" for c in best[:1] if c != "0"]
    terms += [f"{c} * b" if c != "1" else "b" for c in best[1:] if c != "0"]
    return " + ".join(terms).replace("+ -", "- ") if terms else "0"


def counterexample(i: int, tang: np.ndarray, bitang: np.ndarray, inp: TangentInputs) -> Counterexample:
    v = lambda x: "(" + ", ".join(f"{float(c):.4g}" for c in x) + ")"  # noqa: E731
    return Counterexample(
        f"triangle {i}: a = {v(inp.a[i])}, b = {v(inp.b[i])}, M_inv = {v(inp.m_inv[i])}",
        f"tang = {v(tang[i])}, bitang = {v(bitang[i])}",
        f"tang = {v(inp.tang[i])}, bitang = {v(inp.bitang[i])}",
    )
