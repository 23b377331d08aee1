"""The weight of a student's ``colReflected`` (task 4): its length on the probe's direction cube,
matched against functions of V.normal (the exercise's 1 - V.N and the known slips, a power of
1 - V.N fitted, then the smallest expression of V.normal and V.world_normal the search finds).
Split from ``vc10.grading.behaviour.reflection``, which finds the lookup direction."""

from __future__ import annotations

import numpy as np

from vc10.grading.behaviour import MIN_SHARE
from vc10.grading.behaviour.search import Found, Terms, grown, join, smallest
from vc10.grading.feedback import number

RIGHT_WEIGHT = "1 - clamp(V.normal, 0, 1)"


def weights(vn: np.ndarray, vn0: np.ndarray) -> dict[str, np.ndarray]:
    """Weight name -> k: vn = clamp(V.normal, 0, 1), vn0 the same with world_normal."""
    return {
        "1 - clamp(V.normal, 0, 1)": 1 - vn,
        "1, no weight": np.ones_like(vn),
        "clamp(V.normal, 0, 1)": vn,
        "1 - clamp(V.N, 0, 1) with the unperturbed world_normal": 1 - vn0,
    }


MAX_WEIGHT_SIZE = 5  # leaves and operations: 0.5 * (1 - clamp(V.normal, 0, 1)) is 5


UNNORMALISED = "V' = uCameraPos.xyz - world_pos.xyz, not normalised"


def weight_search(
    lengths: np.ndarray, vn: np.ndarray, vn0: np.ndarray, tol: float, far: np.ndarray | None = None
) -> Found | None:
    """The smallest expression of V.normal and V.world_normal (as they are, clamped, |x|, 1 - x,
    with fitted powers, factors and affine maps, or a constant), and of V'.normal with V' the view
    vector left unnormalised (``far``: V'.normal, clamped or not), that is the lookup's weight
    under every skybox (``lengths``: (runs, n) the lengths of colReflected)."""
    texts, rows = [], []
    for name, q in (("V.normal", vn), ("V.world_normal", vn0), ("V'.normal", far)):
        if q is None:
            continue
        for sign in ("", "-") if name != "V'.normal" else ("",):  # -V' clamped is 1 - V' clamped nearly everywhere
            x = q if not sign else -q
            texts += [f"{sign}{name}", f"clamp({sign}{name}, 0, 1)", f"1 - clamp({sign}{name}, 0, 1)"]
            rows += [x, np.clip(x, 0, 1), 1 - np.clip(x, 0, 1)]
        if name != "V'.normal":  # |V'.N| leaves [0, 1]: no power of it is fitted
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


def weight_of(lengths, vn, vn0, raw_vn, raw_vn0, tol: float, far=None) -> tuple[str | None, float]:
    """The weight's formula (:func:`weights`, a fitted power of 1 - V.N, else the weight search;
    ``far``: V'.normal, the view vector unnormalised) and the share of the cases it explains; None
    where nothing fits."""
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
    found = weight_search(lengths, raw_vn, raw_vn0, tol, far)  # none of the weights students are known to write
    if found is None:
        return None, 0.0
    return (f"{found.text} ({UNNORMALISED})" if "V'" in found.text else found.text), found.share


def weight_text(weight: str) -> str:
    return (
        "1"
        if weight.startswith("1, ")
        else weight.replace("V.N, 0, 1) with the unperturbed world_normal", "V.world_normal, 0, 1)")
    )
