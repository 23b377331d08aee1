"""Frames against references: pure functions from two arrays to a frozen comparison record.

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

from vc10.compare.tolerance import BROWSER_TOLERANCE, DEFAULT_TOLERANCE, LIMITS, Tolerance  # noqa: F401  (vc10.compare.metrics names stay)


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


def _max3(x: np.ndarray) -> np.ndarray:
    """Max over the last axis of length 3, elementwise (numpy's reduce over it is slow)."""
    return np.maximum(np.maximum(x[..., 0], x[..., 1]), x[..., 2])


def _within(x: np.ndarray, y: np.ndarray, limit: float) -> np.ndarray:
    """(...) bool: every colour channel of x and y differs by at most ``limit`` (NaN: False)."""
    with np.errstate(invalid="ignore"):
        ok = np.abs(x[..., 0] - y[..., 0]) <= limit
        ok &= np.abs(x[..., 1] - y[..., 1]) <= limit
        ok &= np.abs(x[..., 2] - y[..., 2]) <= limit
    return ok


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


def box_mean(values: np.ndarray, weights: np.ndarray | None, size: int) -> np.ndarray:
    """Weighted mean of ``values`` (H, W, C) over size x size squares clipped to the frame.

    Separable running sums make it O(pixels) for any size; integer values (the int16
    differences of two RGBA8 frames) are summed exactly in int32. Where a square holds no
    weight the mean is 0.
    """
    r = size // 2
    h, w = values.shape[:2]

    def bounds(n: int) -> tuple[np.ndarray, np.ndarray]:
        return np.maximum(np.arange(n) - r, 0), np.minimum(np.arange(n) + r + 1, n)

    def window_sum(a: np.ndarray, axis: int) -> np.ndarray:
        # With C[k] the sum of the first k values, the window of i is C[min(i+r+1, n)] - C[max(i-r, 0)].
        a = np.moveaxis(a, axis, 0)
        n = a.shape[0]
        c = np.empty((n + 1,) + a.shape[1:], np.int32 if a.dtype.kind == "i" else np.float64)
        c[0] = 0
        np.cumsum(a, axis=0, out=c[1:])
        lo, hi = bounds(n)
        return np.moveaxis(c[hi] - c[lo], 0, axis)

    def box(a: np.ndarray) -> np.ndarray:
        return window_sum(window_sum(a, 0), 1)

    if weights is None:
        (ly, hy), (lx, hx) = bounds(h), bounds(w)
        den = np.outer(hy - ly, hx - lx).astype(np.float64)[..., None]
        return box(values) / den
    num = box(values * weights[..., None])
    den = box(weights.astype(np.float64))[..., None]
    return np.divide(num, den, out=np.zeros_like(num, dtype=np.float64), where=den > 0)


def local_shift(expected: np.ndarray, obtained: np.ndarray, size: int, mask: np.ndarray | None = None) -> float:
    """Largest |mean signed colour difference| over size x size squares (0-255), NaN taken as 0."""
    return _local_shift(to_255(obtained)[..., :3] - to_255(expected)[..., :3], size, mask)


def _local_shift(signed: np.ndarray, size: int, mask: np.ndarray | None) -> float:
    if signed.dtype.kind == "f":
        signed = np.where(np.isfinite(signed), signed, 0.0)  # non-finite: counted elsewhere
    weights = None if mask is None else mask.astype(np.float64)
    means = box_mean(signed if mask is None else signed.astype(np.float64), weights, size)
    if mask is not None:
        means = means[mask]
    return float(np.abs(means).max()) if means.size else 0.0


def compare(
    expected: np.ndarray,
    obtained: np.ndarray,
    tolerance: Tolerance = DEFAULT_TOLERANCE,
    mask: np.ndarray | None = None,
    flip: bool = False,
) -> Comparison:
    """Compare two (H, W, 4) frames; ``mask`` (H, W) bool limits the pixels compared.

    Two RGBA8 frames (the common case: renders, references, the grader) take a path that
    touches the whole frame only to find the pixels that differ, then works on those alone:
    identical frames are decided by one memory comparison, and a typical mismatch (a few
    per cent of the pixels) costs a fraction of a render. Every figure is the same as the
    general path's.
    """
    if (
        expected.dtype == np.uint8
        and obtained.dtype == np.uint8
        and not flip
        and expected.shape == obtained.shape
        and expected.ndim == 3
        and expected.shape[2] >= 3
    ):
        if mask is not None and mask.shape != expected.shape[:2]:
            es = tuple(expected.shape[1::-1])
            raise ValueError(f"mask is {mask.shape[1]}x{mask.shape[0]}, frames are {es[0]}x{es[1]}")
        return _compare_u8(expected, obtained, tolerance, mask)
    return _compare_general(expected, obtained, tolerance, mask, flip)


def _judged(c: Comparison) -> Comparison:
    """``c`` with its verdict: a reason for NaN pixels and one for every limit of
    :data:`~vc10.compare.tolerance.LIMITS` it does not keep."""
    reasons = [f"{c.nonfinite} pixels are NaN or Inf"] if c.nonfinite else []
    for lim in LIMITS:
        value = getattr(c, lim.metric)
        if not lim.passes(value, c.tolerance):
            reasons.append(lim.reason(value, c.tolerance))
    return replace(c, passed=not reasons, reasons=tuple(reasons))


def _compare_u8(
    expected: np.ndarray, obtained: np.ndarray, tolerance: Tolerance, mask: np.ndarray | None
) -> Comparison:
    """:func:`compare` for two RGBA8 frames of one size, on the pixels that differ.

    A pixel equal in both frames adds nothing to any metric: not to the RMS, the shifts or the
    maxima, and it matches itself in the window test. So the whole frame is read once (which
    pixels differ, in the compared colour channels or alpha), and everything else is computed
    on those pixels; the local shift on the smallest box that holds them, widened by half a
    window.
    """
    es = tuple(expected.shape[1::-1])
    h, w = expected.shape[:2]
    n = int(mask.sum()) if mask is not None else h * w
    base: dict[str, Any] = dict(size_ok=True, expected_size=es, obtained_size=es, pixels=n, tolerance=tolerance)
    if np.array_equal(expected, obtained):
        return Comparison(
            **base,
            max_abs=(0.0, 0.0, 0.0),
            max_abs_alpha=0.0,
            rms=0.0,
            mean_shift=(0.0, 0.0, 0.0),
            local_shift=0.0,
            over_threshold=0.0,
            window_failing=0.0,
            nonfinite=0,
            passed=True,
        )
    if expected.shape[2] == 4 and expected.flags.c_contiguous and obtained.flags.c_contiguous:
        differs = expected.view(np.uint32)[..., 0] != obtained.view(np.uint32)[..., 0]  # 50x .any(axis=-1)
    else:
        differs = (expected != obtained).any(axis=-1)
    if mask is not None:
        differs &= mask
    if np.count_nonzero(differs) > DENSE_SHARE * h * w:  # most pixels differ: whole-frame arrays are cheaper
        return _compare_general(expected, obtained, tolerance, mask)
    ys, xs = np.nonzero(differs)
    e = expected[ys, xs].astype(np.int16)
    o = obtained[ys, xs].astype(np.int16)
    signed = o[:, :3] - e[:, :3]
    absd = np.abs(signed)
    worst = _max3(absd)
    if n:
        rms = float(np.sqrt(np.sum(absd.astype(np.int64) ** 2) / (3 * n)))
        shift = tuple(float(v) / n for v in signed.sum(axis=0, dtype=np.int64))
        over = float((worst > tolerance.threshold).sum()) / n
        max_abs = tuple(float(v) for v in absd.max(axis=0)) if len(absd) else (0.0, 0.0, 0.0)
        alpha = float(np.abs(o[:, 3] - e[:, 3]).max()) if expected.shape[2] > 3 and len(o) else 0.0
    else:
        rms, shift, over, max_abs, alpha = 0.0, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0), 0.0
    # window test: only pixels beyond the threshold at their own place can fail it
    limit = np.floor(tolerance.threshold)
    cand = worst > limit
    failing = 0
    if cand.any() and n:
        cy, cx = ys[cand], xs[cand]
        a = expected[..., :3]
        b = obtained[..., :3]
        failing = int(
            (_search(a, b, cy, cx, limit, tolerance.window) | _search(b, a, cy, cx, limit, tolerance.window)).sum()
        )
    wf = failing / n if n else 0.0
    ls = 0.0
    if n and len(ys) and np.isfinite(tolerance.max_local_shift):
        ls = _local_shift_sparse(
            ys, xs, signed, tolerance.local_window // 2, (h, w), None if mask is None or mask.all() else mask
        )
    return _judged(
        Comparison(
            **base,
            max_abs=max_abs,
            max_abs_alpha=alpha,
            rms=rms,
            mean_shift=shift,
            local_shift=ls,
            over_threshold=over,
            window_failing=wf,
            nonfinite=0,
        )
    )


def _search(
    src: np.ndarray, other: np.ndarray, ys: np.ndarray, xs: np.ndarray, limit: float, radius: int
) -> np.ndarray:
    """For the candidate pixels (ys, xs) of ``src``: True where no pixel of ``other`` within
    ``radius`` matches within ``limit`` (the same place is already known not to)."""
    h, w = src.shape[:2]
    signed = (lambda x: x.astype(np.int16)) if src.dtype == np.uint8 else (lambda x: x)  # noqa: E731
    values = signed(src[ys, xs])
    found = np.zeros(ys.size, dtype=bool)
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            if dy == 0 and dx == 0:
                continue
            yy, xx = ys + dy, xs + dx
            inside = (yy >= 0) & (yy < h) & (xx >= 0) & (xx < w)
            near = signed(other[np.clip(yy, 0, h - 1), np.clip(xx, 0, w - 1)])
            found |= inside & _within(values, near, limit)
    return ~found


TILE = 32
DENSE_SHARE = 0.25
"""Above this share of differing pixels the RGBA8 path hands over to the whole-frame one."""


def _local_shift_sparse(
    ys: np.ndarray, xs: np.ndarray, signed: np.ndarray, r: int, shape: tuple[int, int], mask: np.ndarray | None
) -> float:
    """:func:`_local_shift` of a difference that is zero but at (ys, xs), exactly.

    Square means are computed tile by tile (TILE x TILE centres), the tiles in the order of an
    upper bound of their means (the |values| in the tile and its neighbours over the smallest
    square area, (r + 1)^2); a tile whose bound cannot beat the best mean so far is skipped.
    """
    h, w = shape
    dense = np.zeros((h, w, 3), np.int16)
    dense[ys, xs] = signed
    if len(ys) > 0.05 * h * w or r >= TILE:  # dense: the whole-frame running sums are cheaper
        return _local_shift(dense, 2 * r + 1, mask)
    ty, tx = (h + TILE - 1) // TILE, (w + TILE - 1) // TILE
    mass = np.zeros((ty + 2, tx + 2, 3), np.int64)  # |values| per tile, with a border of empty tiles
    np.add.at(mass, (ys // TILE + 1, xs // TILE + 1), np.abs(signed))
    near = np.zeros((ty, tx, 3), np.int64)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            near += mass[1 + dy : ty + 1 + dy, 1 + dx : tx + 1 + dx]

    def smallest_extent(n: int, tiles: int) -> np.ndarray:  # per tile: the shortest clipped side
        c0 = np.arange(tiles) * TILE
        c1 = np.minimum(c0 + TILE, n) - 1
        return np.minimum(
            np.minimum(c0 + r + 1, n) - np.maximum(c0 - r, 0), np.minimum(c1 + r + 1, n) - np.maximum(c1 - r, 0)
        )

    area = np.outer(smallest_extent(h, ty), smallest_extent(w, tx)).astype(np.float64)
    bound = near.max(axis=-1) / area  # r < TILE: a square meets at most 3x3 tiles
    order = np.argsort(bound, axis=None)[::-1]
    ii = None
    if mask is not None:
        ii = np.zeros((h + 1, w + 1), np.int32)
        np.cumsum(np.cumsum(mask, axis=0, dtype=np.int32), axis=1, out=ii[1:, 1:])
        bound = np.full_like(bound, np.inf)  # a masked square's area can be 1 pixel: no bound
    best = 0.0
    for flat in order:
        a, b = divmod(int(flat), tx)
        if not near[a, b].any():
            if mask is None:
                break  # in bound order: every tile left is empty too
            continue
        if bound[a, b] <= best:
            break  # no tile left can beat it
        cy0, cy1 = a * TILE, min(a * TILE + TILE, h)  # the centres of this tile
        cx0, cx1 = b * TILE, min(b * TILE + TILE, w)
        sy0, sy1 = max(cy0 - r, 0), min(cy1 + r, h)  # the values their squares reach
        sx0, sx1 = max(cx0 - r, 0), min(cx1 + r, w)
        best = max(best, _box_max(dense[sy0:sy1, sx0:sx1], r, (sy0, cy0, cy1, h), (sx0, cx0, cx1, w), mask, ii))
    return best


def _box_max(
    sub: np.ndarray,
    r: int,
    rows: tuple[int, int, int, int],
    cols: tuple[int, int, int, int],
    mask: np.ndarray | None,
    ii: np.ndarray | None,
) -> float:
    """max |mean| over the (2r+1)-squares centred in [c0, c1) of one axis pair, from ``sub``,
    the frame's values in [s0, s0 + len) (every value those squares reach). A square's mean is
    over its part inside the frame of size ``n``, or over its mask pixels (``ii``: the mask's
    integral image), as :func:`_local_shift` has it; with a mask only centres on it count."""
    (s0y, c0y, c1y, h), (s0x, c0x, c1x, w) = rows, cols
    c = np.zeros((sub.shape[0] + 1, sub.shape[1] + 1, 3), np.int32)
    np.cumsum(np.cumsum(sub, axis=0, dtype=np.int32), axis=1, out=c[1:, 1:])
    gy, gx = np.arange(c0y, c1y), np.arange(c0x, c1x)
    ly, hy = np.maximum(gy - r, 0), np.minimum(gy + r + 1, h)
    lx, hx = np.maximum(gx - r, 0), np.minimum(gx + r + 1, w)
    py, qy, px, qx = ly - s0y, hy - s0y, lx - s0x, hx - s0x  # in sub's integral image
    total = c[qy][:, qx] - c[py][:, qx] - c[qy][:, px] + c[py][:, px]
    if mask is None:
        den = np.outer(hy - ly, hx - lx).astype(np.float64)[..., None]
        return float(np.abs(total / den).max())
    assert ii is not None
    den = (ii[hy][:, hx] - ii[ly][:, hx] - ii[hy][:, lx] + ii[ly][:, lx]).astype(np.float64)[..., None]
    means = np.divide(total, den, out=np.zeros(total.shape, np.float64), where=den > 0)
    inside = mask[c0y:c1y, c0x:c1x]
    return float(np.abs(means[inside]).max()) if inside.any() else 0.0


def _compare_general(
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
    worst = _max3(absd)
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
        _local_shift(signed[..., :3], tolerance.local_window, None if whole else mask)
        if n and np.isfinite(tolerance.max_local_shift)
        else 0.0
    )
    flip_mean: float | None = None
    flip_pct: dict[str, float] = {}
    if flip:
        flip_mean, flip_pct = flip_metrics(expected, obtained, mask)

    return _judged(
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


@dataclass(frozen=True)
class PixelStats:
    """The brief's two browser numbers: share within 8/255 and RMS (colour channels, 0-255)."""

    within8: float
    rms: float
    max_abs: tuple[float, ...]

    def __str__(self) -> str:
        return f"within 8/255: {100 * self.within8:.3f} %, RMS {self.rms:.3f}, max |d| {self.max_abs}"


def pixel_stats(expected: np.ndarray, obtained: np.ndarray) -> PixelStats:
    c = compare(expected, obtained, Tolerance(threshold=8.0, window=0))
    if not c.size_ok:
        raise ValueError(c.reasons[0])
    return PixelStats(within8=1.0 - c.over_threshold, rms=c.rms, max_abs=c.max_abs)
