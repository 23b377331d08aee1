"""Frames against references: pure functions from two arrays to a frozen comparison record.

Works on RGBA8 (uint8, 0-255) and float frames (float32, 1.0 = 255). Metrics are on the 0-255
scale. NaN and Inf always count as mismatches: a naive ``abs(a - b) > tol`` is False for NaN and
would let it pass, so every test below is written as "not (within tolerance)".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PixelStats:
    """Per-pixel agreement of two equally sized frames (RGB channels, 0-255 scale)."""

    shape: tuple[int, ...]
    max_abs: tuple[float, ...]  # per channel (RGB), NaN counted as inf
    rms: float  # sqrt(mean((a - b)^2)) over RGB, as matplotlib's compare_images defines it
    within8: float  # share of pixels whose worst channel differs by at most 8/255
    nonfinite: int  # pixels with NaN or Inf in either frame

    def __str__(self) -> str:
        return (f"within 8/255: {100 * self.within8:.3f} %, RMS {self.rms:.3f}, "
                f"max |d| {self.max_abs}, non-finite pixels {self.nonfinite}")


def to_255(frame: np.ndarray) -> np.ndarray:
    """float64 copy on the 0-255 scale (uint8 as is; float frames times 255)."""
    arr = np.asarray(frame)
    return arr.astype(np.float64) * (1.0 if arr.dtype == np.uint8 else 255.0)


def worst_channel_diff(a: np.ndarray, b: np.ndarray, channels: int = 3) -> np.ndarray:
    """(H, W) worst absolute channel difference on 0-255; NaN/Inf anywhere gives +inf."""
    d = np.abs(to_255(a)[..., :channels] - to_255(b)[..., :channels])
    d[~np.isfinite(d)] = np.inf
    return d.max(axis=-1)


def pixel_stats(a: np.ndarray, b: np.ndarray, threshold: float = 8.0) -> PixelStats:
    """Metrics of ``a`` against ``b``; raises ValueError if the sizes differ."""
    if a.shape[:2] != b.shape[:2]:
        raise ValueError(f"size mismatch: {a.shape[1]}x{a.shape[0]} against {b.shape[1]}x{b.shape[0]}")
    fa, fb = to_255(a)[..., :3], to_255(b)[..., :3]
    d = np.abs(fa - fb)
    bad = ~np.isfinite(d)
    nonfinite = int(bad.any(axis=-1).sum())
    d[bad] = np.inf
    worst = d.max(axis=-1)
    with np.errstate(invalid="ignore", over="ignore"):
        rms = float(np.sqrt(np.mean(d ** 2)))
    return PixelStats(shape=tuple(a.shape), max_abs=tuple(float(x) for x in d.reshape(-1, 3).max(0)),
                      rms=rms, within8=float((worst <= threshold).mean()), nonfinite=nonfinite)
