"""What a student's ``txtColor`` is (task 2), from the probe's coded textures.

Each texel of the coded textures holds its own coordinates and which texture it is
(``vc10.grading.checks.texture``), and each case's vertex colour differs: so an output is
explained as a texel of one texture at coordinates that are an affine function of ``texCoord``
(fitted by least squares: a scale, an offset, a swap, a flip), possibly times or plus the vertex
colour, with its channels in another order, one channel lost, or grey (equal channels).
"""

from __future__ import annotations

from itertools import permutations

import numpy as np

from vc10.grading.behaviour import MIN_SHARE, Behaviour, linear
from vc10.grading.behaviour.search import rounded_exponent
from vc10.grading.feedback import number
from vc10.grading.feedback import texture as texture_words

_CHANNELS = "rgb"


def _fit(uv: np.ndarray, st: np.ndarray, use: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(2, 3) coefficients of (s, t) = A (u, v, 1) on ``use``, and the prediction on every case."""
    if use.sum() < 10:
        return None
    X = np.concatenate([uv, np.ones((len(uv), 1))], 1)
    A, *_ = np.linalg.lstsq(X[use], st[use], rcond=None)
    A = np.round(A.T, 2)  # as a student writes them: 2.0, 0.5, 1.0 - v
    return A, X @ A.T


def coordinates(A: np.ndarray) -> str:
    """The fitted lookup coordinates in the student's terms: ``(u, 1 - v)``, ``(2u, 2v)``."""
    return f"({linear(list(A[0, :2]), ['u', 'v'], A[0, 2])}, {linear(list(A[1, :2]), ['u', 'v'], A[1, 2])})"


def _combos(rgb: np.ndarray, colour: np.ndarray, ids: dict[str, float]):
    """(how, order, estimated texel, sampler) for every way the output can come from one texel:
    its channels reordered, times or plus the vertex colour, inverted, times or plus a constant,
    raised to a power, mixed with the vertex colour (each constant fitted on the blue channel, which holds which
    texture was read and nothing else); ``how`` as the sentence says it."""
    for perm in permutations(range(3)):
        order = "".join(_CHANNELS[k] for k in perm)
        est = np.empty_like(rgb)
        est[:, list(perm)] = rgb  # out's channel i holds the texel's channel perm[i]
        for name in ids:
            yield "", order, est, name
    with np.errstate(divide="ignore", invalid="ignore"):
        times_colour = rgb / colour
    for name, ident in ids.items():
        yield "times the vertex colour `color`", "rgb", times_colour, name
        yield "plus the vertex colour `color`", "rgb", rgb - colour, name
        yield "inverted (1 - the texel)", "rgb", 1 - rgb, name
        blue = float(np.median(rgb[:, 2]))
        k = round(blue / ident, 2)
        if k not in (0.0, 1.0):
            yield f"times {number(k)}", "rgb", rgb / k, name
        d = round(blue - ident, 2)
        if d != 0:
            yield f"{'plus' if d > 0 else 'minus'} {number(abs(d))}", "rgb", rgb - d, name
        if 0 < blue < 1:  # a power: blue = ident^p
            e = float(rounded_exponent(np.array(np.log(blue) / np.log(ident))))
            if e not in (0.0, 1.0) and 0.2 <= e <= 10:
                with np.errstate(invalid="ignore"):
                    yield texture_words.texture_power(e), "rgb", np.power(np.clip(rgb, 0, None), 1 / e), name
        w = round((blue - ident) / (float(colour[0, 2]) - ident), 2)
        if 0 < w < 1:
            yield (
                f"mixed with the vertex colour `color` as mix(texel, color, {number(w)})",
                "rgb",
                (rgb - w * colour) / (1 - w),
                name,
            )


def describe(
    out: np.ndarray, uv: np.ndarray, colour: np.ndarray, ids: dict[str, float], tol: float, read: set[str] | None = None
) -> Behaviour | None:
    """``out``: (N, >=3) txtColor on cases at ``uv`` with vertex colours ``colour`` (N, 3);
    ``ids``: sampler name -> the blue value its coded texels hold; ``read``: the samplers whose
    texture, moved, changes the output (None where not measured): a description names no other."""
    rgb = np.nan_to_num(out[:, :3].astype(np.float64), nan=np.inf)
    if not np.isfinite(rgb).all():
        return None
    n = len(rgb)
    if np.abs(rgb - rgb[0]).max() <= tol:  # the cases move texCoord and the colour: it follows neither
        return Behaviour(
            texture_words.texture_constant(tuple(rgb[0])), texture_words.TEXTURE_CHANGE, 1.0, kind="constant"
        )
    kept = np.abs(rgb - colour).max(axis=1) <= tol
    if kept.mean() >= MIN_SHARE:
        words = (
            texture_words.TEXTURE_VERTEX_COLOUR if read is not None and not read else texture_words.TEXTURE_COLOUR_ONLY
        )
        return Behaviour(words, texture_words.TEXTURE_CHANGE, float(kept.mean()), kind="vertex colour")
    grey = np.abs(rgb - rgb[:, :1]).max(axis=1) <= tol
    if grey.mean() >= MIN_SHARE and rgb[:, 0].std() > 10 * tol:
        for k in range(2):
            if np.mean(np.abs(rgb[:, 0] - uv[:, k]) <= tol) >= MIN_SHARE and (
                read is None or "uSamplerTexture" in read
            ):
                return Behaviour(
                    texture_words.texture_one_channel("rgb"[k]),
                    texture_words.TEXTURE_CHANGE,
                    float(grey.mean()),
                    kind="one coordinate",
                    params={"channel": "rgb"[k]},
                )
        return Behaviour(texture_words.TEXTURE_GREY, texture_words.TEXTURE_CHANGE, float(grey.mean()), kind="grey")
    best: tuple[tuple[float, int], str] | None = None  # ((share, -changes), words): the simplest of the best
    found: dict[str, str] = {}  # what the best lookup is, as the overview groups it
    for how, order, est, name in _combos(rgb, colour, ids):
        if read is not None and name not in read:
            continue  # measured: moving that texture changes nothing
        ident = ids[name]
        for lost in (None, 0, 1, 2) if (how, order) == ("", "rgb") else (None,):
            keep = [k for k in range(3) if k != lost]
            which = np.abs(est[:, 2] - ident) <= tol if lost != 2 else np.ones(n, bool)
            inside = which & (est[:, 0] > 0.01) & (est[:, 0] < 0.99) & (est[:, 1] > 0.01) & (est[:, 1] < 0.99)
            fit = _fit(uv, est[:, :2], inside)
            if fit is None:
                continue
            A, st = fit
            want = np.concatenate([np.clip(st, 0.5 / 128, 1 - 0.5 / 128), np.full((n, 1), ident)], 1)
            # dividing by a colour or a factor < 1, or taking a root, scales the error
            loose = 5 if how.startswith(("times", "raised", "squared")) else 1
            ok = (np.abs(est[:, keep] - want[:, keep]) <= tol * loose).all(axis=1)
            const = 0.0
            if lost is not None:
                vals = rgb[:, lost]
                const = float(np.round(vals.mean(), 2))
                ok &= np.abs(vals - const) <= tol
            share = float(ok.mean())
            at_uv = bool(np.allclose(A, [[1, 0, 0], [0, 1, 0]]))
            changes = (
                (not at_uv) + (name != "uSamplerTexture") + (how != "") + (order != "rgb") + 2 * (lost is not None)
            )
            key = (round(share, 3), -changes)
            if share < MIN_SHARE or changes == 0 or (best and key <= best[0]):
                continue
            lost_words = None if lost is None else (_CHANNELS[lost], const)
            best = (key, texture_words.texture_behaviour(name, coordinates(A), at_uv, how, order, lost_words))
            found = {"sampler": name, "at": coordinates(A), "how": how, "order": order, "lost": str(lost_words or "")}
    if best is None:  # said as such: the counterexample follows
        return Behaviour(texture_words.TEXTURE_UNEXPLAINED, texture_words.TEXTURE_CHANGE, 0.0, kind="unexplained")
    return Behaviour(best[1], texture_words.TEXTURE_CHANGE, best[0][0], kind="lookup", params=found)
