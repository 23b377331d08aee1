"""Frames against references: pure functions from two arrays to a frozen comparison record.

Works on RGBA8 (uint8, 0-255) and float frames (float32, 1.0 = 255); metrics are on the 0-255
scale, on the colour channels (alpha is compared separately, since the canvas is opaque). NaN and
Inf always count as mismatches: a naive ``abs(a - b) > tol`` is False for NaN and would let it
pass, so every test is written as "not (within tolerance)" and non-finite values are turned into
+inf differences first. :func:`compare` is the entry point: two RGBA8 frames take
:mod:`vc10.compare.rgba8`, anything else :mod:`vc10.compare.general`, which holds the record and
the helpers both share.

Writing artifacts (diff images) is :mod:`vc10.compare.artifacts`' job; nothing here touches the disk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vc10.compare.general import (
    Comparison,
    compare_general,
)
from vc10.compare.rgba8 import compare_u8
from vc10.compare.tolerance import DEFAULT_TOLERANCE, Tolerance


def compare(
    expected: np.ndarray,
    obtained: np.ndarray,
    tolerance: Tolerance = DEFAULT_TOLERANCE,
    mask: np.ndarray | None = None,
    flip: bool = False,
) -> Comparison:
    """Compare two (H, W, 4) frames; ``mask`` (H, W) bool limits the pixels compared.

    Two RGBA8 frames (the common case: renders, references, the grader) take a path
    (:mod:`vc10.compare.rgba8`) that touches the whole frame only to find the pixels that
    differ, then works on those alone: identical frames are decided by one memory comparison,
    and a typical mismatch (a few per cent of the pixels) costs a fraction of a render; frames
    that differ everywhere take a few whole-frame passes. Every figure is the same as the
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
        return compare_u8(expected, obtained, tolerance, mask)
    return compare_general(expected, obtained, tolerance, mask, flip)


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
