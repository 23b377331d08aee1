"""Frames against references: pure functions from two arrays to a frozen comparison record.

Works on RGBA8 (uint8, 0-255) and float frames (float32, 1.0 = 255); metrics are on the 0-255
scale, on the colour channels (alpha is compared separately, since the canvas is opaque). NaN and
Inf always count as mismatches: a naive ``abs(a - b) > tol`` is False for NaN and would let it
pass, so every test below is written as "not (within tolerance)" and non-finite values are turned
into +inf differences first.

Writing artifacts (diff images) is :mod:`vc10.artifacts`' job; nothing here touches the disk.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Tolerance:
    """When two frames count as the same picture.

    A pixel *fails* when even the best pixel of the other frame's 3x3 neighbourhood (in both
    directions, as dEQP's fuzzy compare does) differs by more than ``threshold`` (0-255) in some
    channel. The frames match when at most ``max_failing`` of the pixels fail, the plain RMS is at
    most ``max_rms``, the mean signed difference over the frame is at most ``max_mean_shift``, and
    the mean signed difference over any ``local_window`` x ``local_window`` square is at most
    ``max_local_shift`` in every channel. The last one catches what per-pixel thresholds forgive:
    a light turned by a degree or a highlight slightly too broad shifts whole regions by 2-4/255,
    while another rasterizer's differences are thin and of both signs, and average out.
    Defaults come from ``scripts/tolerance_study.py`` (docs/tolerances.md).
    """

    threshold: float = 24.0
    max_failing: float = 0.0005
    max_rms: float = 3.0
    max_mean_shift: float = 0.35
    window: int = 1  # neighbourhood radius: 1 = 3x3, 0 = exact pixel
    local_window: int = 33
    max_local_shift: float = 1.75

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


DEFAULT_TOLERANCE = Tolerance()
BROWSER_TOLERANCE = Tolerance(threshold=8.0, max_failing=0.005, max_rms=1.5, max_mean_shift=1.0, window=0,
                              max_local_shift=float("inf"))
"""The brief's goal for the course's browser frames: 99.5 % of pixels within 8/255, RMS <= 1.5."""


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
        s = (f"{verdict}: RMS {self.rms:.3f}, {100 * self.over_threshold:.3f} % over "
             f"{self.tolerance.threshold:g}/255, {100 * self.window_failing:.4f} % failing the "
             f"{2 * self.tolerance.window + 1}x{2 * self.tolerance.window + 1} window, mean shift "
             f"{max((abs(v) for v in self.mean_shift), default=0):.3f}, local shift "
             f"{self.local_shift:.2f}, max |d| "
             f"{max(self.max_abs, default=0):g}")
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


def channel_diff(expected: np.ndarray, obtained: np.ndarray) -> np.ndarray:
    """(H, W, C) absolute difference on 0-255 with +inf wherever either value is not finite."""
    d = np.abs(to_255(obtained) - to_255(expected))
    d[~np.isfinite(d)] = np.inf
    return d


def window_failing(expected: np.ndarray, obtained: np.ndarray, threshold: float, radius: int = 1) -> np.ndarray:
    """(H, W) bool: pixels with no match within ``threshold`` in the other frame's neighbourhood.

    Checked in both directions (each obtained pixel against expected's neighbourhood and each
    expected pixel against obtained's), so a shifted edge is forgiven but a missing or extra
    highlight is not. Non-finite values never match.
    """
    a = to_255(expected)[..., :3]
    b = to_255(obtained)[..., :3]
    return _one_way(b, a, threshold, radius) | _one_way(a, b, threshold, radius)


def _one_way(src: np.ndarray, other: np.ndarray, threshold: float, radius: int) -> np.ndarray:
    h, w = src.shape[:2]
    padded = np.pad(other, ((radius, radius), (radius, radius), (0, 0)), constant_values=np.nan)
    matched = np.zeros((h, w), dtype=bool)
    for dy in range(2 * radius + 1):
        for dx in range(2 * radius + 1):
            d = np.abs(src - padded[dy:dy + h, dx:dx + w])
            with np.errstate(invalid="ignore"):
                ok = (d <= threshold).all(axis=-1)  # NaN compares False: never a match
            matched |= ok
    return ~matched


def box_mean(values: np.ndarray, weights: np.ndarray, size: int) -> np.ndarray:
    """Weighted mean of ``values`` (H, W, C) over size x size squares clipped to the frame.

    Integral images make it O(pixels) for any size; where a square holds no weight the mean is 0.
    """
    h, w = weights.shape
    r = size // 2

    def window_sum(a: np.ndarray) -> np.ndarray:
        s = np.zeros((h + 1, w + 1) + a.shape[2:], np.float64)
        s[1:, 1:] = a.cumsum(0).cumsum(1)
        y0, y1 = np.clip(np.arange(h) - r, 0, h), np.clip(np.arange(h) + r + 1, 0, h)
        x0, x1 = np.clip(np.arange(w) - r, 0, w), np.clip(np.arange(w) + r + 1, 0, w)
        return s[y1][:, x1] - s[y0][:, x1] - s[y1][:, x0] + s[y0][:, x0]

    num = window_sum(values * weights[..., None])
    den = window_sum(weights.astype(np.float64))[..., None]
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)


def local_shift(expected: np.ndarray, obtained: np.ndarray, size: int,
                mask: np.ndarray | None = None) -> float:
    """Largest |mean signed colour difference| over size x size squares (0-255), NaN taken as 0."""
    signed = to_255(obtained)[..., :3] - to_255(expected)[..., :3]
    signed[~np.isfinite(signed)] = 0.0  # counted as mismatches elsewhere
    weights = np.ones(signed.shape[:2]) if mask is None else mask.astype(np.float64)
    means = box_mean(signed, weights, size)
    if mask is not None:
        means = means[mask]
    return float(np.abs(means).max()) if means.size else 0.0


def compare(expected: np.ndarray, obtained: np.ndarray, tolerance: Tolerance = DEFAULT_TOLERANCE,
            mask: np.ndarray | None = None, flip: bool = False) -> Comparison:
    """Compare two (H, W, 4) frames; ``mask`` (H, W) bool limits the pixels compared."""
    es, os_ = tuple(expected.shape[1::-1]), tuple(obtained.shape[1::-1])
    if expected.shape[:2] != obtained.shape[:2]:
        return Comparison(size_ok=False, expected_size=es, obtained_size=os_, tolerance=tolerance,
                          reasons=(f"size mismatch: expected {es[0]}x{es[1]}, obtained {os_[0]}x{os_[1]}",))
    if mask is None:
        mask = np.ones(expected.shape[:2], dtype=bool)
    elif mask.shape != expected.shape[:2]:
        raise ValueError(f"mask is {mask.shape[1]}x{mask.shape[0]}, frames are {es[0]}x{es[1]}")
    n = int(mask.sum())
    d = channel_diff(expected, obtained)
    colour, alpha = d[..., :3][mask], d[..., 3][mask] if d.shape[-1] > 3 else np.zeros(n)
    worst = colour.max(axis=-1) if n else np.zeros(0)
    nonfinite = int((~np.isfinite(colour)).any(axis=-1).sum())
    with np.errstate(over="ignore", invalid="ignore"):
        rms = float(np.sqrt(np.mean(colour ** 2))) if n else 0.0
        signed = (to_255(obtained)[..., :3] - to_255(expected)[..., :3])[mask]
        shift = tuple(float(v) for v in signed.mean(axis=0)) if n else (0.0, 0.0, 0.0)
    failing = window_failing(expected, obtained, tolerance.threshold, tolerance.window)[mask] if n else np.zeros(0, bool)
    over = float((~(worst <= tolerance.threshold)).mean()) if n else 0.0
    wf = float(failing.mean()) if n else 0.0

    ls = local_shift(expected, obtained, tolerance.local_window, mask) if n and np.isfinite(
        tolerance.max_local_shift) else 0.0
    flip_mean, flip_pct = None, {}
    if flip:
        flip_mean, flip_pct = flip_metrics(expected, obtained, mask)

    reasons = []
    if nonfinite:
        reasons.append(f"{nonfinite} pixels are NaN or Inf")
    if not wf <= tolerance.max_failing:
        reasons.append(f"{100 * wf:.4f} % of pixels fail the window test (allowed {100 * tolerance.max_failing:g} %)")
    if not rms <= tolerance.max_rms:
        reasons.append(f"RMS {rms:.3f} > {tolerance.max_rms:g}")
    if not all(abs(v) <= tolerance.max_mean_shift for v in shift):
        reasons.append(f"mean shift {max(shift, key=abs):+.3f} beyond {tolerance.max_mean_shift:g}")
    if not ls <= tolerance.max_local_shift:
        reasons.append(f"a {tolerance.local_window}x{tolerance.local_window} region is shifted by "
                       f"{ls:.2f} (allowed {tolerance.max_local_shift:g})")
    return Comparison(
        size_ok=True, expected_size=es, obtained_size=os_, pixels=n,
        max_abs=tuple(float(v) for v in (colour.max(axis=0) if n else np.zeros(3))),
        max_abs_alpha=float(alpha.max()) if n else 0.0, rms=rms, mean_shift=shift,
        local_shift=ls, over_threshold=over, window_failing=wf, nonfinite=nonfinite, flip_mean=flip_mean,
        flip_percentiles=flip_pct, tolerance=tolerance, passed=not reasons, reasons=tuple(reasons))


def flip_metrics(expected: np.ndarray, obtained: np.ndarray,
                 mask: np.ndarray | None = None) -> tuple[float, dict[str, float]]:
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
