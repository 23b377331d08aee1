"""Task 1's causes: which known Phong mistake explains the outputs of the student's
``computeDiffuseSpecIntens`` on the probe's cases (``vc10.grading.probe`` runs it).

Each known mistake (the exercise's, by name) is predicted in float64 on the same cases and
judged with the probe's own agreement rule; ``pow`` of a negative base has no single prediction
(GLSL leaves it undefined) and is recognised by where the outputs go wrong: only where R.V < 0.
"""

from __future__ import annotations

import numpy as np

from vc10.exercise import formulas
from vc10.grading.probe import PhongCases, ProbeVerdict, phong_reference
from vc10.grading.rubric import Rubric

NEGATIVE_BASE = "pow of a negative base"


def predictions(c: PhongCases, exponent: float) -> dict[str, np.ndarray]:
    """(N, 2) (diffuse, specular) of each known mistake."""
    unit, dot, clip = formulas.unit, formulas.dot, np.clip
    N = unit(c.normal)
    L, V = unit(c.light - c.position), unit(c.camera - c.position)
    raw_L = c.light - c.position
    ndl = dot(N, L)
    R = 2 * ndl[:, None] * N - L
    R_raw = 2 * dot(N, raw_L)[:, None] * N - raw_L
    with np.errstate(invalid="ignore", over="ignore"):
        spec = lambda rv: np.power(clip(rv, 0, 1), exponent)  # noqa: E731
        return {
            "specular mirrored (R or V reversed)": np.stack([clip(ndl, 0, 1), spec(-dot(R, V))], -1),
            "light vector not normalised": np.stack([clip(dot(N, raw_L), 0, 1), spec(dot(R_raw, V))], -1),
            "light vector reversed": formulas.phong(N, -L, V, exponent),
            "camera position ignored": formulas.phong(N, L, unit(-c.position), exponent),
            "diffuse not clamped": np.stack([ndl, spec(dot(R, V))], -1),
        }


def _agree(out: np.ndarray, ref: np.ndarray, tol: float, rel: float) -> np.ndarray:
    diff = np.nan_to_num(np.abs(out.astype(np.float64) - ref), nan=np.inf)
    return (diff[:, 0] <= tol) & (diff[:, 1] <= tol + rel * np.abs(ref[:, 1]))


def cause(
    out: np.ndarray, c: PhongCases, right: np.ndarray, exponent: float, tol: float, rel: float, min_share: float = 0.95
) -> str | None:
    """The known mistake that explains the student's outputs, or None."""
    ok = _agree(out, right, tol, rel)
    N, L, V = formulas.unit(c.normal), formulas.unit(c.light - c.position), formulas.unit(c.camera - c.position)
    R = 2 * formulas.dot(N, L)[:, None] * N - L
    negative = formulas.dot(R, V) < 0
    if negative.any() and ok[~negative].mean() >= 0.995 and (~ok[negative]).mean() > 0.5:
        return NEGATIVE_BASE
    best, share = None, float(ok.mean())
    for name, pred in predictions(c, exponent).items():
        s = float(_agree(out, pred, tol, rel).mean())
        if s >= min_share and s > share:
            best, share = name, s
    return best


def read_off(out: np.ndarray, cases: PhongCases, v: ProbeVerdict, rb: Rubric, hint_of: dict[str, str]) -> list[str]:
    """Likely causes read off the student's outputs where no single known mistake explains
    them all (mistakes combined, an exponent of their own), most telling first; ``hint_of``: the
    exercise's Phong mistakes by name."""
    hints = []
    ref = phong_reference(cases, rb.exponents[0])
    d, s = out[:, 0].astype(np.float64), out[:, 1].astype(np.float64)
    if np.nanmin(d) < -1e-3:
        hints.append(hint_of.get("diffuse not clamped", "diffuse goes negative: clamp N.L to [0, 1]"))
    if np.nanmax(d) > 1 + 1e-3 or np.nanmax(s) > 1 + 1e-3:
        hints.append("values above 1: are L, V and N normalised?")
    if np.allclose(d, ref[:, 1], atol=1e-2) and np.allclose(s, ref[:, 0], atol=1e-2):
        hints.append("diffuse and specular are swapped: return vec2(diffuse, specular)")
    corr = np.corrcoef(np.nan_to_num(d), ref[:, 0])[0, 1] if np.std(d) > 0 else 0.0
    if corr < -0.5:
        hints.append(hint_of.get("light vector reversed", "diffuse is high where it should be low: is L reversed?"))
    e = v.exponent_estimate
    if e is not None and all(abs(e - x) > 2 for x in rb.exponents) and np.abs(d - ref[:, 0]).max() < 1e-2:
        broad = "broader" if e < rb.exponents[0] else "narrower"
        hints.append(
            f"the highlight is {broad} than expected: your specular behaves like (R.V)^{e:.0f}, "
            f"the exercise uses {rb.exponents[0]:g}"
        )
    if e is None and np.nanmax(np.abs(s)) < 1e-6 and ref[:, 1].max() > 0.5:
        hints.append("there is no specular highlight at all")
    return hints
