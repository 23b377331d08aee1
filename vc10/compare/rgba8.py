"""The RGBA8 path of :func:`vc10.compare.metrics.compare`: two 8-bit frames of one size (renders,
references, the grader's frames), every figure the whole-frame path's, in a fraction of its work.

A pixel equal in both frames adds nothing to any metric, so the frame is read once to find the
pixels that differ; where they are few (a typical mismatch: a highlight, a bauble) everything is
computed on them alone; where most differ (the sky turned) one int16 difference and one integral
image give every figure in a few passes. ``tests/test_compare.py`` holds both to the general
path, figure for figure.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from vc10.compare.general import Comparison, compare_general, judged, max3, signed_local_shift, window_failures
from vc10.compare.tolerance import Tolerance

TILE = 32
DENSE_SHARE = 0.25
"""Above this share of differing pixels the whole-frame figures (:func:`_dense_u8`) are cheaper
than per-pixel lists; a masked comparison that dense goes to the general path."""


def compare_u8(expected: np.ndarray, obtained: np.ndarray, tolerance: Tolerance, mask: np.ndarray | None) -> Comparison:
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
    if expected.shape[2] == 4 and expected.flags.c_contiguous and obtained.flags.c_contiguous:
        differs = expected.view(np.uint32)[..., 0] != obtained.view(np.uint32)[..., 0]  # 50x .any(axis=-1)
    else:
        differs = (expected != obtained).any(axis=-1)
    if mask is not None:
        differs &= mask
    count = np.count_nonzero(differs)
    if count == 0:  # identical where compared: every figure is 0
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
    if count > DENSE_SHARE * h * w:  # most pixels differ: whole-frame arrays are cheaper
        if mask is None:
            return judged(Comparison(**base, **_dense_u8(expected, obtained, tolerance)))
        return compare_general(expected, obtained, tolerance, mask)
    ys, xs = _where(differs)
    e = expected[ys, xs].astype(np.int16)
    o = obtained[ys, xs].astype(np.int16)
    signed = o[:, :3] - e[:, :3]
    local = None
    if n and len(ys) and np.isfinite(tolerance.max_local_shift):  # in a thread of its own, beside all below
        part = None if mask is None or mask.all() else mask
        local = _Beside(_local_shift_sparse, ys, xs, signed, tolerance.local_window // 2, (h, w), part)
    absd = np.abs(signed)
    worst = max3(absd)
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
        failing = window_failures(expected, obtained, ys[cand], xs[cand], limit, tolerance.window)
    wf = failing / n if n else 0.0
    ls = local.result() if local is not None else 0.0
    return judged(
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


def _dense_u8(expected: np.ndarray, obtained: np.ndarray, tolerance: Tolerance) -> dict[str, Any]:
    """The figures of two RGBA8 frames of one size most of whose pixels differ, over the whole
    frame (no mask), in the fewest passes: one int16 difference and its absolute value (both
    contiguous: numpy's abs of a 3-of-4-channel view takes 15x as long); sums of squares and of
    signed values exact in integers; the window test on the pixels over the threshold alone,
    beside the local shift from one integral image (:func:`_local_shift_integral`) in a second
    thread (numpy releases the GIL in both). Equal, figure for figure, to
    :func:`compare_general` (tests/test_compare.py)."""
    h, w = expected.shape[:2]
    n = h * w
    d = obtained.astype(np.int16)
    d -= expected
    colour = d[..., :3]
    local = None
    if np.isfinite(tolerance.max_local_shift):  # in a thread of its own, beside everything below
        local = _Beside(_local_shift_integral, colour, tolerance.local_window // 2)
    # per channel on strided views: numpy reduces those at memory speed, an (N, 3) axis-0
    # reduction about 8x slower
    sums = [int(colour[..., c].sum(dtype=np.int64)) for c in range(3)]
    absd = np.abs(d)
    maxima = [float(absd[..., c].max()) for c in range(3)]
    sq = sum(int(np.square(colour[..., c], dtype=np.int32).sum(dtype=np.int64)) for c in range(3))
    worst = np.maximum(np.maximum(absd[..., 0], absd[..., 1]), absd[..., 2])
    limit = np.floor(tolerance.threshold)
    cy, cx = _where(worst > limit)
    failing = window_failures(expected, obtained, cy, cx, limit, tolerance.window) if cy.size else 0
    return dict(
        max_abs=tuple(maxima),
        max_abs_alpha=float(absd[..., 3].max()) if d.shape[-1] > 3 else 0.0,
        rms=float(np.sqrt(sq / (3 * n))),
        mean_shift=tuple(v / n for v in sums),
        local_shift=local.result() if local is not None else 0.0,
        over_threshold=float(np.count_nonzero(worst > tolerance.threshold)) / n,
        window_failing=failing / n,
        nonfinite=0,
    )


def _where(flags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.nonzero`` of an (H, W) bool array, from the flat indices (on a 1200x900 frame about
    15x as fast as the 2-D ``nonzero``)."""
    ys, xs = np.divmod(np.flatnonzero(flags), flags.shape[1])
    return ys, xs


class _Beside(threading.Thread):
    """A function run in a thread of its own, its result (or its exception) taken by
    :meth:`result`. A thread per call, not a pool: a pool's threads would not survive the fork
    of a grading child, and starting one costs about 0.1 ms."""

    def __init__(self, fn: Any, *args: Any) -> None:
        """Starts ``fn(*args)`` at once."""
        super().__init__(daemon=True, name="vc10-compare")
        self.fn, self.args = fn, args
        self.value: Any = None
        self.error: BaseException | None = None
        self.start()

    def run(self) -> None:
        try:
            self.value = self.fn(*self.args)
        except BaseException as exc:  # raised again in the caller's thread
            self.error = exc

    def result(self) -> Any:
        self.join()
        if self.error is not None:
            raise self.error
        return self.value


def _local_shift_integral(signed: np.ndarray, r: int) -> float:
    """:func:`signed_local_shift` of an integer (H, W, 3) difference without a mask, exactly: every
    square sum from one integral image; where a square lies whole inside the frame (the
    interior) the largest |sum| gives the largest |mean|, so one division is made there, and
    the means are divided out only for the squares a border clips."""
    h, w = signed.shape[:2]
    ii = _integral(signed)  # (3, h + 1, w + 1)
    k = 2 * r + 1
    best = 0.0
    if h >= k and w >= k:  # centres r .. n-r-1 of each axis: squares whole inside
        rows = ii[:, k:] - ii[:, :-k]  # the squares' column sums, then their rows' differences
        inner = rows[:, :, k:] - rows[:, :, :-k]
        best = float(max(int(inner.max()), -int(inner.min())) / np.float64(k * k))
    ly, hy = np.maximum(np.arange(h) - r, 0), np.minimum(np.arange(h) + r + 1, h)
    lx, hx = np.maximum(np.arange(w) - r, 0), np.minimum(np.arange(w) + r + 1, w)
    clipped_y = (hy - ly) < k
    clipped_x = (hx - lx) < k
    for rows_, cols in ((clipped_y, np.ones(w, bool)), (~clipped_y, clipped_x)):  # the clipped squares
        ys, xs = np.nonzero(rows_)[0], np.nonzero(cols)[0]
        if ys.size and xs.size:
            if ys.size <= xs.size:  # gather the few rows first, then their columns; else the other way
                top, bottom = ii[:, ly[ys]], ii[:, hy[ys]]
                total = bottom[:, :, hx[xs]] - top[:, :, hx[xs]] - bottom[:, :, lx[xs]] + top[:, :, lx[xs]]
            else:
                left, right = ii[:, :, lx[xs]], ii[:, :, hx[xs]]
                total = right[:, hy[ys]] - right[:, ly[ys]] - left[:, hy[ys]] + left[:, ly[ys]]
            den = np.outer(hy[ys] - ly[ys], hx[xs] - lx[xs]).astype(np.float64)
            best = max(best, float(np.abs(total / den).max()))
    return best


def _integral(values: np.ndarray) -> np.ndarray:
    """(C, H+1, W+1) int32 integral image of integer (H, W, C) values, a zero row and column
    first, one plane per channel: the running sum along each row is a contiguous cumsum, and
    the one down the rows a vector add per row (numpy's ``cumsum(axis=0)`` walks the columns;
    on interleaved channels both take about 2.5x as long on a 1200x900 frame)."""
    h, w, c = values.shape
    ii = np.zeros((c, h + 1, w + 1), np.int32)
    planes = ii[:, 1:, 1:]
    planes[...] = values.transpose(2, 0, 1)  # planar first: a cumsum over a strided view is slow
    np.cumsum(planes, axis=2, out=planes)
    for y in range(1, h):
        np.add(planes[:, y - 1], planes[:, y], out=planes[:, y])
    return ii


def _local_shift_sparse(
    ys: np.ndarray, xs: np.ndarray, signed: np.ndarray, r: int, shape: tuple[int, int], mask: np.ndarray | None
) -> float:
    """:func:`signed_local_shift` of a difference that is zero but at (ys, xs), exactly.

    Square means are computed tile by tile (TILE x TILE centres), the tiles in the order of an
    upper bound of their means (the |values| in the tile and its neighbours over the smallest
    square area, (r + 1)^2); a tile whose bound cannot beat the best mean so far is skipped.
    """
    h, w = shape
    dense = np.zeros((h, w, 3), np.int16)
    dense[ys, xs] = signed
    if len(ys) > 0.05 * h * w or r >= TILE:  # dense: the whole-frame running sums are cheaper
        return _local_shift_integral(dense, r) if mask is None else signed_local_shift(dense, 2 * r + 1, mask)
    ty, tx = (h + TILE - 1) // TILE, (w + TILE - 1) // TILE
    mass = np.zeros((ty + 2, tx + 2, 3), np.int64)  # |values| per tile, with a border of empty tiles
    tile = (ys // TILE + 1) * (tx + 2) + xs // TILE + 1
    for c in range(3):  # bincount: np.add.at's scatter is about 10x slower
        mass[..., c] = np.bincount(tile, np.abs(signed[:, c]), (ty + 2) * (tx + 2)).reshape(ty + 2, tx + 2)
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
    integral image), as :func:`signed_local_shift` has it; with a mask only centres on it count."""
    (s0y, c0y, c1y, h), (s0x, c0x, c1x, w) = rows, cols
    c = np.zeros((sub.shape[0] + 1, sub.shape[1] + 1, 3), np.int32)
    np.cumsum(np.cumsum(sub, axis=0, dtype=np.int32), axis=1, out=c[1:, 1:])
    k = 2 * r + 1
    if mask is None and c0y - r >= 0 and c1y + r <= h and c0x - r >= 0 and c1x + r <= w:
        # every square whole inside: slices of the integral image, one division (of the largest |sum|)
        ny, nx = c1y - c0y, c1x - c0x
        total = c[k : k + ny, k : k + nx] - c[:ny, k : k + nx]
        total -= c[k : k + ny, :nx]
        total += c[:ny, :nx]
        return float(max(int(total.max()), -int(total.min())) / np.float64(k * k))
    gy, gx = np.arange(c0y, c1y), np.arange(c0x, c1x)
    ly, hy = np.maximum(gy - r, 0), np.minimum(gy + r + 1, h)
    lx, hx = np.maximum(gx - r, 0), np.minimum(gx + r + 1, w)
    py, qy, px, qx = ly - s0y, hy - s0y, lx - s0x, hx - s0x  # in sub's integral image
    total = c[np.ix_(qy, qx)] - c[np.ix_(py, qx)] - c[np.ix_(qy, px)] + c[np.ix_(py, px)]
    if mask is None:
        den = np.outer(hy - ly, hx - lx).astype(np.float64)[..., None]
        return float(np.abs(total / den).max())
    assert ii is not None
    den = (ii[hy][:, hx] - ii[ly][:, hx] - ii[hy][:, lx] + ii[ly][:, lx]).astype(np.float64)[..., None]
    means = np.divide(total, den, out=np.zeros(total.shape, np.float64), where=den > 0)
    inside = mask[c0y:c1y, c0x:c1x]
    return float(np.abs(means[inside]).max()) if inside.any() else 0.0
