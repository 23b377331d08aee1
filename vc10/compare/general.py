"""The comparison record and its general path: any two frames (RGBA8 or float, flipped, masked).

:func:`vc10.compare.metrics.compare` is the entry point: it sends two RGBA8 frames to the fast
path (:mod:`vc10.compare.rgba8`) and everything else here; both share the record, the verdict
(:func:`judged`) and the window and shift helpers below.

Works on RGBA8 (uint8, 0-255) and float frames (float32, 1.0 = 255); metrics are on the 0-255
scale, on the colour channels (alpha is compared separately, since the canvas is opaque). NaN and
Inf always count as mismatches: a naive ``abs(a - b) > tol`` is False for NaN and would let it
pass, so every test below is written as "not (within tolerance)" and non-finite values are turned
into +inf differences first.

Writing artifacts (diff images) is :mod:`vc10.compare.artifacts`' job; nothing here touches the disk.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from vc10.compare.tolerance import DEFAULT_TOLERANCE, LIMITS, Tolerance


@dataclass(frozen=True)
class Comparison:
    """Everything measured about ``obtained`` against ``expected``."""

    size_ok: bool
    expected_size: tuple[int, int]
    obtained_size: tuple[int, int]
    pixels: int = 0  # compared (inside the mask)
    max_abs: tuple[float, ...] = ()  # per colour channel, inf where non-finite
    max_abs_alpha: float = 0.0
    rms: float = 0.0  # sqrt(mean((a - b)^2)) over colour channels, as matplotlib's compare_images
    mean_shift: tuple[float, ...] = ()  # mean(obtained - expected) per colour channel
    local_shift: float = 0.0  # max |mean signed difference| over local_window squares, any channel
    over_threshold: float = 0.0  # share of pixels whose worst channel differs by > threshold
    window_failing: float = 0.0  # share failing even the best match in the neighbourhood
    nonfinite: int = 0
    flip_mean: float | None = None
    flip_percentiles: dict[str, float] = field(default_factory=dict)
    tolerance: Tolerance = DEFAULT_TOLERANCE
    passed: bool = False
    reasons: tuple[str, ...] = ()

    def summary(self) -> str:
        if not self.size_ok:
            return self.reasons[0]
        verdict = "match" if self.passed else "MISMATCH"
        s = (
            f"{verdict}: RMS {self.rms:.3f}, {100 * self.over_threshold:.3f} % over "
            f"{self.tolerance.threshold:g}/255, {100 * self.window_failing:.4f} % failing the "
            f"{2 * self.tolerance.window + 1}x{2 * self.tolerance.window + 1} window, mean shift "
            f"{max((abs(v) for v in self.mean_shift), default=0):.3f}, local shift "
            f"{self.local_shift:.2f}, max |d| "
            f"{max(self.max_abs, default=0):g}"
        )
        if self.nonfinite:
            s += f", {self.nonfinite} NaN/Inf pixels"
        if self.flip_mean is not None:
            s += f", FLIP mean {self.flip_mean:.4f}"
        if self.reasons:
            s += " (" + "; ".join(self.reasons) + ")"
        return s

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["max_abs"] = [_finite_or_str(v) for v in self.max_abs]
        d["max_abs_alpha"] = _finite_or_str(self.max_abs_alpha)
        d["rms"] = _finite_or_str(self.rms)
        return d


def _finite_or_str(v: float) -> float | str:
    return v if np.isfinite(v) else str(v)


def to_255(frame: np.ndarray) -> np.ndarray:
    """float64 copy on the 0-255 scale (uint8 as is; float frames times 255)."""
    arr = np.asarray(frame)
    return arr.astype(np.float64) * (1.0 if arr.dtype == np.uint8 else 255.0)


def signed_difference(expected: np.ndarray, obtained: np.ndarray) -> np.ndarray:
    """obtained - expected on 0-255: int16 for two uint8 frames, else float64 (NaN stays NaN)."""
    if expected.dtype == np.uint8 and obtained.dtype == np.uint8:
        return obtained.astype(np.int16) - expected.astype(np.int16)
    with np.errstate(over="ignore", invalid="ignore"):
        return to_255(obtained) - to_255(expected)


def channel_diff(expected: np.ndarray, obtained: np.ndarray) -> np.ndarray:
    """(H, W, C) absolute difference on 0-255 with +inf wherever either value is not finite."""
    d = np.abs(to_255(obtained) - to_255(expected))
    d[~np.isfinite(d)] = np.inf
    return d


def window_failing(expected: np.ndarray, obtained: np.ndarray, threshold: float, radius: int = 1) -> np.ndarray:
    """(H, W) bool: pixels with no match within ``threshold`` in the other frame's neighbourhood.

    Checked in both directions (each obtained pixel against expected's neighbourhood and each
    expected pixel against obtained's), so a shifted edge is forgiven but a missing or extra
    highlight is not. Non-finite values never match. uint8 frames use int16 arithmetic.
    """
    if expected.dtype == np.uint8 and obtained.dtype == np.uint8:
        a = expected[..., :3].astype(np.int16)
        b = obtained[..., :3].astype(np.int16)
        limit: float = np.floor(threshold)
    else:
        a, b = to_255(expected)[..., :3], to_255(obtained)[..., :3]
        limit = threshold
    return _one_way(b, a, limit, radius) | _one_way(a, b, limit, radius)


def max3(x: np.ndarray) -> np.ndarray:
    """Max over the last axis of length 3, elementwise (numpy's reduce over it is slow)."""
    return np.maximum(np.maximum(x[..., 0], x[..., 1]), x[..., 2])


def _within(x: np.ndarray, y: np.ndarray, limit: float) -> np.ndarray:
    """(...) bool: every colour channel of x and y differs by at most ``limit`` (NaN: False).
    Two uint8 arrays are compared as max - min (no wrap-around, no int16 copy)."""
    with np.errstate(invalid="ignore"):
        if x.dtype == np.uint8 and y.dtype == np.uint8:
            ok = _absdiff_u8(x[..., 0], y[..., 0]) <= limit
            ok &= _absdiff_u8(x[..., 1], y[..., 1]) <= limit
            ok &= _absdiff_u8(x[..., 2], y[..., 2]) <= limit
            return ok
        ok = np.abs(x[..., 0] - y[..., 0]) <= limit
        ok &= np.abs(x[..., 1] - y[..., 1]) <= limit
        ok &= np.abs(x[..., 2] - y[..., 2]) <= limit
    return ok


def _absdiff_u8(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.maximum(x, y) - np.minimum(x, y)


def _one_way(src: np.ndarray, other: np.ndarray, limit: float, radius: int) -> np.ndarray:
    """Pixels of ``src`` with no pixel of ``other`` within ``limit`` in their neighbourhood.

    Most pixels match the pixel at the same place, so only the rest are looked up around.
    """
    matched = _within(src, other, limit)
    ys, xs = np.nonzero(~matched)
    if ys.size == 0 or radius == 0:
        return ~matched
    failing = np.zeros(matched.shape, dtype=bool)
    lost = _search(src, other, ys, xs, limit, radius)
    failing[ys[lost], xs[lost]] = True
    return failing


def _bounds(n: int, r: int) -> tuple[np.ndarray, np.ndarray]:
    """Each index's window [lo, hi) of radius ``r``, clipped to 0..n."""
    return np.maximum(np.arange(n) - r, 0), np.minimum(np.arange(n) + r + 1, n)


def _window_sum(a: np.ndarray, axis: int, r: int) -> np.ndarray:
    # With C[k] the sum of the first k values, the window of i is C[min(i+r+1, n)] - C[max(i-r, 0)]:
    # as three slices along ``axis`` (windows cut by the first edge, whole ones, cut by the last).
    n = a.shape[axis]

    def along(start: int | None, stop: int | None) -> tuple[slice, ...]:
        return (slice(None),) * axis + (slice(start, stop),)

    shape = a.shape[:axis] + (n + 1,) + a.shape[axis + 1 :]
    c = np.empty(shape, np.int32 if a.dtype.kind == "i" else np.float64)
    c[along(0, 1)] = 0
    np.cumsum(a, axis=axis, out=c[along(1, None)])
    if n < 2 * r:  # every window cut by both edges
        lo, hi = _bounds(n, r)
        return np.take(c, hi, axis=axis) - np.take(c, lo, axis=axis)
    out = np.empty_like(c[along(1, None)])
    out[along(0, r)] = c[along(r + 1, 2 * r + 1)] - c[along(0, 1)]
    out[along(r, n - r)] = c[along(2 * r + 1, n + 1)] - c[along(0, n - 2 * r)]
    out[along(n - r, None)] = c[along(n, n + 1)] - c[along(n - 2 * r, n - r)]
    return out


def box_sum(values: np.ndarray, size: int) -> np.ndarray:
    """Sum of ``values`` (H, W, C) over size x size squares clipped to the frame (separable
    running sums: O(pixels) for any size; integer values summed exactly in int32)."""
    r = size // 2
    return _window_sum(_window_sum(values, 0, r), 1, r)


def box_count(shape: tuple[int, int], size: int) -> np.ndarray:
    """(H, W, 1) float64: how many pixels the clipped size x size square of each pixel holds."""
    r = size // 2
    (ly, hy), (lx, hx) = _bounds(shape[0], r), _bounds(shape[1], r)
    return np.outer(hy - ly, hx - lx).astype(np.float64)[..., None]


def box_mean(values: np.ndarray, weights: np.ndarray | None, size: int) -> np.ndarray:
    """Weighted mean of ``values`` (H, W, C) over size x size squares clipped to the frame.

    Separable running sums make it O(pixels) for any size; integer values (the int16
    differences of two RGBA8 frames) are summed exactly in int32. Where a square holds no
    weight the mean is 0.
    """
    if weights is None:
        return box_sum(values, size) / box_count(values.shape[:2], size)
    num = box_sum(values * weights[..., None], size)
    den = box_sum(weights.astype(np.float64), size)[..., None]
    return np.divide(num, den, out=np.zeros_like(num, dtype=np.float64), where=den > 0)


def local_shift(expected: np.ndarray, obtained: np.ndarray, size: int, mask: np.ndarray | None = None) -> float:
    """Largest |mean signed colour difference| over size x size squares (0-255), NaN taken as 0."""
    return signed_local_shift(to_255(obtained)[..., :3] - to_255(expected)[..., :3], size, mask)


def signed_local_shift(signed: np.ndarray, size: int, mask: np.ndarray | None) -> float:
    if signed.dtype.kind == "f":
        signed = np.where(np.isfinite(signed), signed, 0.0)  # non-finite: counted elsewhere
    weights = None if mask is None else mask.astype(np.float64)
    means = box_mean(signed if mask is None else signed.astype(np.float64), weights, size)
    if mask is not None:
        means = means[mask]
    return float(np.abs(means).max()) if means.size else 0.0


def judged(c: Comparison) -> Comparison:
    """``c`` with its verdict: a reason for NaN pixels and one for every limit of
    :data:`~vc10.compare.tolerance.LIMITS` it does not keep."""
    reasons = [f"{c.nonfinite} pixels are NaN or Inf"] if c.nonfinite else []
    for lim in LIMITS:
        value = getattr(c, lim.metric)
        if not lim.passes(value, c.tolerance):
            reasons.append(lim.reason(value, c.tolerance))
    return replace(c, passed=not reasons, reasons=tuple(reasons))


def _search(
    src: np.ndarray, other: np.ndarray, ys: np.ndarray, xs: np.ndarray, limit: float, radius: int
) -> np.ndarray:
    """For the candidate pixels (ys, xs) of ``src``: True where no pixel of ``other`` within
    ``radius`` matches within ``limit`` in the first three channels (the same place is already
    known not to). All the neighbours of a block of candidates are gathered at once, by flat
    index from one contiguous array (whole RGBA8 pixels as uint32 where the frame is one, with
    no copy; a 2-D gather from a strided view costs about 15x as much per pixel); candidates at
    the frame's border, whose windows it clips, are looked at on their own."""
    h, w = src.shape[:2]
    offsets = np.array(_neighbours(radius), dtype=np.int64).reshape(-1, 2)
    lost = np.ones(ys.size, dtype=bool)
    if offsets.size == 0 or ys.size == 0:
        return lost
    r = radius
    inner = (ys >= r) & (ys < h - r) & (xs >= r) & (xs < w - r)
    if (~inner).any():
        lost[~inner] = _search_clipped(src, other, ys[~inner], xs[~inner], limit, offsets)
    if not inner.any():
        return lost
    iy, ix = ys[inner], xs[inner]
    packed = other.dtype == np.uint8 and other.ndim == 3 and other.shape[2] == 4 and other.flags.c_contiguous
    flat: np.ndarray = (
        other.view(np.uint32).reshape(-1) if packed else np.ascontiguousarray(other[..., :3]).reshape(h * w, 3)
    )
    step = offsets[:, 0] * w + offsets[:, 1]
    out = np.ones(iy.size, dtype=bool)
    block = max(1, SEARCH_BLOCK // len(offsets))
    for start in range(0, iy.size, block):
        by, bx = iy[start : start + block], ix[start : start + block]
        idx = (by * w + bx)[:, None] + step  # (k, neighbours)
        near = np.take(flat, idx, axis=0)
        if packed:
            near = near.view(np.uint8).reshape(*idx.shape, 4)
        values = src[by, bx, :3][:, None, :]
        out[start : start + block] = ~_within(values, near[..., :3], limit).any(axis=1)
    lost[inner] = out
    return lost


def _search_clipped(
    src: np.ndarray, other: np.ndarray, ys: np.ndarray, xs: np.ndarray, limit: float, offsets: np.ndarray
) -> np.ndarray:
    """:func:`_search` for candidates whose window the frame's border clips."""
    h, w = src.shape[:2]
    yy, xx = ys[:, None] + offsets[:, 0], xs[:, None] + offsets[:, 1]
    inside = (yy >= 0) & (yy < h) & (xx >= 0) & (xx < w)
    near = other[np.clip(yy, 0, h - 1), np.clip(xx, 0, w - 1), :3]
    return ~(inside & _within(src[ys, xs, :3][:, None, :], near, limit)).any(axis=1)


SEARCH_BLOCK = 1 << 19
"""Candidate-neighbour pairs gathered at once by :func:`_search` (a few MB of int16)."""


def window_failures(a: np.ndarray, b: np.ndarray, ys: np.ndarray, xs: np.ndarray, limit: float, radius: int) -> int:
    """How many of the candidates (ys, xs) fail the window test: no match around them in the
    other frame, looked for one way (obtained around expected) and, for those it matched, the
    other way."""
    lost = _search(a, b, ys, xs, limit, radius)
    keep = ~lost
    if keep.any():
        lost[keep] = _search(b, a, ys[keep], xs[keep], limit, radius)
    return int(lost.sum())


def _neighbours(radius: int) -> list[tuple[int, int]]:
    """The offsets of a (2r+1)^2 window but the centre, nearest first (the likeliest match of
    a shifted edge is next to it)."""
    out = [(dy, dx) for dy in range(-radius, radius + 1) for dx in range(-radius, radius + 1) if dy or dx]
    return sorted(out, key=lambda d: (d[0] * d[0] + d[1] * d[1], d))


def compare_general(
    expected: np.ndarray,
    obtained: np.ndarray,
    tolerance: Tolerance = DEFAULT_TOLERANCE,
    mask: np.ndarray | None = None,
    flip: bool = False,
) -> Comparison:
    """Every metric over the whole frame: float frames, FLIP, and the reference for the
    uint8 path (tests/test_compare.py checks that the two agree figure for figure)."""
    es, os_ = tuple(expected.shape[1::-1]), tuple(obtained.shape[1::-1])
    if expected.shape[:2] != obtained.shape[:2]:
        return Comparison(
            size_ok=False,
            expected_size=es,
            obtained_size=os_,
            tolerance=tolerance,
            reasons=(f"size mismatch: expected {es[0]}x{es[1]}, obtained {os_[0]}x{os_[1]}",),
        )
    if mask is None:
        mask = np.ones(expected.shape[:2], dtype=bool)
    elif mask.shape != expected.shape[:2]:
        raise ValueError(f"mask is {mask.shape[1]}x{mask.shape[0]}, frames are {es[0]}x{es[1]}")
    n = int(mask.sum())
    whole = bool(mask.all())
    signed = signed_difference(expected, obtained)  # int16 for two uint8 frames: exact and fast
    colour = signed[..., :3] if whole else signed[..., :3][mask]
    colour = colour.reshape(-1, 3)
    absd = np.abs(colour)
    if absd.dtype.kind == "f":
        absd[~np.isfinite(absd)] = np.inf
    worst = max3(absd)
    nonfinite = int((~np.isfinite(worst)).sum()) if absd.dtype.kind == "f" else 0
    acc = np.int64 if absd.dtype.kind == "i" else np.float64
    with np.errstate(over="ignore", invalid="ignore"):
        rms = float(np.sqrt(np.sum(absd.astype(acc) ** 2, dtype=acc) / absd.size)) if n else 0.0
        shift = tuple(float(v) / n for v in colour.sum(axis=0, dtype=acc)) if n else (0.0, 0.0, 0.0)
    alpha = np.abs(signed[..., 3][mask]) if signed.shape[-1] > 3 and n else np.zeros(1)
    failing = window_failing(expected, obtained, tolerance.threshold, tolerance.window)
    over = float((~(worst <= tolerance.threshold)).mean()) if n else 0.0
    wf = float((failing if whole else failing[mask]).mean()) if n else 0.0
    ls = (
        signed_local_shift(signed[..., :3], tolerance.local_window, None if whole else mask)
        if n and np.isfinite(tolerance.max_local_shift)
        else 0.0
    )
    flip_mean: float | None = None
    flip_pct: dict[str, float] = {}
    if flip:
        flip_mean, flip_pct = flip_metrics(expected, obtained, mask)

    return judged(
        Comparison(
            size_ok=True,
            expected_size=es,
            obtained_size=os_,
            pixels=n,
            max_abs=tuple(float(v) for v in (absd.max(axis=0) if n else np.zeros(3))),
            max_abs_alpha=float(np.nan_to_num(alpha.astype(np.float64), nan=np.inf).max()),
            rms=rms,
            mean_shift=shift,
            local_shift=ls,
            over_threshold=over,
            window_failing=wf,
            nonfinite=nonfinite,
            flip_mean=flip_mean,
            flip_percentiles=flip_pct,
            tolerance=tolerance,
        )
    )


def flip_metrics(
    expected: np.ndarray, obtained: np.ndarray, mask: np.ndarray | None = None
) -> tuple[float, dict[str, float]]:
    """NVIDIA FLIP (LDR) mean and percentiles, through the ``flip-evaluator`` package.

    Non-finite values are mapped to 0 and 1 first (FLIP needs [0, 1]); they are already counted
    as mismatches by :func:`compare`. About 2 s for 1200x900 on two cores.
    """
    import flip_evaluator  # optional dependency: pip install 'vc10[flip]'

    def ldr(x: np.ndarray) -> np.ndarray:
        f = to_255(x)[..., :3] / 255.0
        return np.clip(np.nan_to_num(f, nan=0.0, posinf=1.0, neginf=0.0), 0, 1).astype(np.float32)

    err, _, _ = flip_evaluator.evaluate(ldr(expected), ldr(obtained), "LDR", applyMagma=False)
    err = np.asarray(err)
    if err.ndim == 3:
        err = err[..., 0]
    values = err[mask] if mask is not None else err.ravel()
    pct = {f"p{p}": float(np.percentile(values, p)) for p in (50, 90, 99)}
    return float(values.mean()), pct


# --- small helpers used by the tests and the store -----------------------------------------------
