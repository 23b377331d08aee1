"""What a student's ``computeDiffuseSpecIntens`` computes (task 1), from the probe's cases.

The specular is matched to the quantity its outputs follow first, by rank correlation (a power
keeps the order, so Blinn-Phong's N.H is told from R.V before any exponent is fitted); the
exponent is fitted on that quantity only, and the whole description is said only where it
explains at least :data:`~vc10.grading.behaviour.MIN_SHARE` of the cases. The diffuse term is
matched to a dot product and a clamp the same way; an argument is "ignored" where changing it
alone changes no output (the probe runs the function again with it moved).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vc10.exercise import formulas
from vc10.grading.behaviour import MIN_SHARE, Behaviour, rank_correlation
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


def _vectors(c) -> dict[str, np.ndarray]:
    unit, dot = formulas.unit, formulas.dot
    N = unit(c.normal)
    L, V = unit(c.light - c.position), unit(c.camera - c.position)
    raw = c.light - c.position
    R = 2 * dot(N, L)[:, None] * N - L
    with np.errstate(invalid="ignore"):
        H = unit(L + V)
    return {"N": N, "L": L, "V": V, "R": R, "H": H, "raw": raw}


def specular_quantities(c) -> dict[str, np.ndarray]:
    """The dot products a specular term can follow, by the words that name them."""
    v, dot = _vectors(c), formulas.dot
    N, L, V, R, H, raw = (v[k] for k in ("N", "L", "V", "R", "H", "raw"))
    R_raw = 2 * dot(N, raw)[:, None] * N - raw
    return {
        "R.V": dot(R, V),
        "N.H": dot(N, H),
        "reflect(L, N).V": -dot(R, V),
        "N.V": dot(N, V),
        "N.L": dot(N, L),
        "L.V": dot(L, V),
        "R.V with L not normalised": dot(R_raw, V),
    }


def diffuse_candidates(c) -> dict[str, np.ndarray]:
    """The diffuse terms a student writes, by the words that name them."""
    v, dot = _vectors(c), formulas.dot
    N, L, V, H, raw = (v[k] for k in ("N", "L", "V", "H", "raw"))
    out: dict[str, np.ndarray] = {}
    for expr, note, q in (
        ("N.L", "", dot(N, L)),
        ("N.V", "", dot(N, V)),
        ("N.H", " with H = normalize(L + V)", dot(N, H)),
        ("L.V", "", dot(L, V)),
        ("N.L", " with L reversed (position - lightPos)", -dot(N, L)),
        ("N.L", " with L = lightPos - position not normalised", dot(N, raw)),
    ):
        out[f"clamp({expr}, 0, 1){note}"] = np.clip(q, 0, 1)
        out[f"{expr}, not clamped,{note}" if note else f"{expr}, not clamped"] = q
        out[f"|{expr}|{note}"] = np.abs(q)
        if "not normalised" in note:
            out[f"max({expr}, 0){note}"] = np.maximum(q, 0)
    return out


def _exponent(s: np.ndarray, q: np.ndarray) -> float | None:
    use = (q > 0.5) & (q < 0.999) & (s > 1e-4) & (s < 0.999) & np.isfinite(s)
    if use.sum() < 5:
        return None
    e = np.log(s[use]) / np.log(q[use])
    return float(np.sort(e)[len(e) // 2])


def _rounded(e: float) -> float:
    """A fitted exponent as the student wrote it: whole numbers stay whole."""
    return float(round(e)) if abs(e - round(e)) < 0.05 * max(1.0, abs(e)) else round(e, 1)


def _specular(s: np.ndarray, d: np.ndarray, c, exponent: float, tol: float, rel: float):
    """(words, prediction, share) of the specular's best description, or None: the quantity
    its outputs follow (rank correlation), a power fitted on it, and a factor it is scaled by."""
    qs = specular_quantities(c)
    finite = np.isfinite(s)
    if finite.sum() < len(s) // 2 or np.nanstd(s) < 1e-6:
        return None
    dot, v = formulas.dot, _vectors(c)
    factors = {"": np.ones_like(s), "your diffuse": d, "clamp(N.L, 0, 1)": np.clip(dot(v["N"], v["L"]), 0, 1)}
    lit = finite & (s > 1e-5)  # where there is a highlight to follow (elsewhere all terms are ~0)
    if lit.sum() < 10:
        return None
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = {(q, f): rank_correlation((s / factors[f])[lit], np.clip(qs[q], 0, 1)[lit]) for q in qs for f in factors}
    name, fname = max(rho, key=lambda k: rho[k])
    if rho[(name, fname)] < 0.9:
        return None
    x, f = np.clip(qs[name], 0, 1), factors[fname]
    with np.errstate(divide="ignore", invalid="ignore"):
        e = _exponent(s / f, x)
    best = None
    for n in {exponent, *(() if e is None else (_rounded(e),))}:
        with np.errstate(invalid="ignore", over="ignore"):
            pred = f * np.power(x, n)
        ok = np.abs(np.nan_to_num(s, nan=np.inf) - pred) <= tol + rel * np.abs(pred)
        share = float(ok.mean())
        if best is None or share > best[2] + 1e-9:
            best = ((name, n, fname), pred, share)
    return best


def describe(
    out: np.ndarray, c, exponent: float, tol: float, rel: float, function: str, moved: Moved | None = None
) -> Behaviour | None:
    """What ``out`` (the student's (diffuse, specular) on cases ``c``) computes, or None where
    no description explains :data:`MIN_SHARE` of the cases."""
    ref = formulas.phong_at(c.position, c.normal, c.camera, c.light, exponent)
    ignored = _ignored(out, moved)
    if ignored:
        return Behaviour(phong_words.phong_ignores(function, ignored), phong_words.phong_ignores_change(ignored), 1.0)
    if float(agree(out[:, ::-1], ref, tol, rel).mean()) >= MIN_SHARE:
        return Behaviour(phong_words.PHONG_SWAPPED, phong_words.PHONG_SWAPPED_CHANGE, 1.0)
    d = out[:, 0].astype(np.float64)
    s = out[:, 1].astype(np.float64)
    d_ok = np.abs(np.nan_to_num(d, nan=np.inf) - ref[:, 0]) <= tol
    s_ok = np.abs(np.nan_to_num(s, nan=np.inf) - ref[:, 1]) <= tol + rel * ref[:, 1]
    v = _vectors(c)
    negative = formulas.dot(v["R"], v["V"]) < 0
    wrong_s = ~s_ok
    if (
        d_ok.mean() >= MIN_SHARE
        and wrong_s.any()
        and float(np.mean(s_ok[~negative])) >= 0.995
        and float(np.mean(wrong_s[negative])) > 0.5
    ):
        return Behaviour(
            phong_words.phong_wrong_where_negative(), phong_words.PHONG_NEGATIVE_CHANGE, float(d_ok.mean())
        )
    diffuse = None
    if d_ok.mean() < MIN_SHARE:
        shares = {
            k: float(np.mean(np.abs(np.nan_to_num(d, nan=np.inf) - p) <= tol)) for k, p in diffuse_candidates(c).items()
        }
        k = max(shares, key=lambda k: shares[k])
        if shares[k] >= MIN_SHARE:
            diffuse = (k, shares[k])
    specular = None
    if s_ok.mean() < MIN_SHARE:
        found = _specular(s, d, c, exponent, tol, rel)
        if found is not None and found[2] >= MIN_SHARE:
            specular = (found[0], found[2])
    if diffuse is None and specular is None:
        return None
    d_right, s_right = bool(d_ok.mean() >= MIN_SHARE), bool(s_ok.mean() >= MIN_SHARE)
    share = min(
        float(d_ok.mean()) if diffuse is None else diffuse[1],
        float(s_ok.mean()) if specular is None else specular[1],
    )
    return Behaviour(
        phong_words.phong_behaviour(
            diffuse[0] if diffuse else None, d_right, specular[0] if specular else None, s_right
        ),
        phong_words.phong_change(not d_right, not s_right, exponent),
        share,
    )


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
