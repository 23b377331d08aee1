"""Failure artifacts: expected, obtained, amplified difference, heat map and a side-by-side PNG.

Separate from :mod:`vc10.compare.metrics` so that comparing stays pure; every file is written atomically,
and a passing comparison removes the stale artifacts of the same case.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vc10.compare.general import box_count, box_mean, box_sum, channel_diff, signed_difference
from vc10.core.images import save_png, to_rgba8

KINDS = ("expected", "obtained", "diff", "heat", "side")
AMPLIFY = 8.0


CROP_WINDOW = 15


def worst_crop(
    expected: np.ndarray, obtained: np.ndarray, size: tuple[int, int] = (320, 240)
) -> tuple[np.ndarray, np.ndarray, tuple[int, int, int, int]]:
    """The ``size`` (w, h) window of both frames around the largest mean colour difference over
    15x15 squares (the first such square, row by row), and the window (x, y, w, h)."""
    m = _worst_means(expected, obtained)
    y, x = np.unravel_index(int(np.argmax(m)), m.shape)
    w, h = size
    x0 = int(np.clip(x - w // 2, 0, max(0, m.shape[1] - w)))
    y0 = int(np.clip(y - h // 2, 0, max(0, m.shape[0] - h)))
    box = (x0, y0, min(w, m.shape[1]), min(h, m.shape[0]))
    return expected[y0 : y0 + h, x0 : x0 + w], obtained[y0 : y0 + h, x0 : x0 + w], box


def _worst_means(expected: np.ndarray, obtained: np.ndarray) -> np.ndarray:
    """(H, W): each pixel's square's mean |difference|, its largest channel. For two RGBA8 frames
    only the box around every differing pixel, widened by half a square, is summed (every other
    square holds zeros alone and reads 0), in int32: the same sums, so the same means, as over
    the whole frame in float64 (a 1200x900 frame's crop took 270 ms so)."""
    if expected.dtype != np.uint8 or obtained.dtype != np.uint8:  # float frames: NaN as 0, Inf as 255
        signed = signed_difference(expected, obtained)[..., :3]
        d = np.abs(np.nan_to_num(signed.astype(np.float64), posinf=255, neginf=255))
        return box_mean(d, None, CROP_WINDOW).max(axis=-1)
    h, w = int(expected.shape[0]), int(expected.shape[1])
    out = np.zeros((h, w), np.float64)
    differs = _rgb_differs(expected, obtained)
    rows, cols = np.flatnonzero(differs.any(axis=1)), np.flatnonzero(differs.any(axis=0))
    if not len(rows):
        return out
    r = CROP_WINDOW // 2
    y0, y1 = max(int(rows[0]) - r, 0), min(int(rows[-1]) + r + 1, h)
    x0, x1 = max(int(cols[0]) - r, 0), min(int(cols[-1]) + r + 1, w)
    d = np.abs(signed_difference(expected[y0:y1, x0:x1, :3], obtained[y0:y1, x0:x1, :3]))
    sums = box_sum(d, CROP_WINDOW)
    # The largest channel's sum over the count: the largest channel's mean (a division by one
    # positive count rounds in the order of its numerators), one division a pixel, not three.
    worst = np.maximum(np.maximum(sums[..., 0], sums[..., 1]), sums[..., 2])
    out[y0:y1, x0:x1] = worst / box_count((h, w), CROP_WINDOW)[y0:y1, x0:x1, 0]
    return out


def _rgb_differs(expected: np.ndarray, obtained: np.ndarray) -> np.ndarray:
    """(H, W) bool: the pixels whose red, green or blue differ (alpha ignored)."""
    if expected.shape[2] == 4 and expected.flags.c_contiguous and obtained.flags.c_contiguous:
        rgb = np.frombuffer(bytes([255, 255, 255, 0]), np.uint32)[0]  # R, G, B's bytes in any byte order
        return ((expected.view(np.uint32)[..., 0] ^ obtained.view(np.uint32)[..., 0]) & rgb) != 0
    return (expected[..., :3] != obtained[..., :3]).any(axis=-1)


def opaque_rgba8(frame: np.ndarray) -> np.ndarray:
    """A frame as the opaque RGBA8 picture every artifact is saved as (RGB gains alpha 255)."""
    out = to_rgba8(frame)
    if out.shape[-1] == 3:
        out = np.concatenate([out, np.full(out.shape[:2] + (1,), 255, np.uint8)], -1)
    return out


def diff_image(expected: np.ndarray, obtained: np.ndarray, amplify: float = AMPLIFY) -> np.ndarray:
    """|obtained - expected| times ``amplify``, opaque; NaN/Inf show as magenta."""
    d = channel_diff(expected, obtained)[..., :3]
    bad = ~np.isfinite(d).all(axis=-1)
    img = np.clip(np.nan_to_num(d, posinf=0.0) * amplify, 0, 255).astype(np.uint8)
    img[bad] = (255, 0, 255)
    return np.concatenate([img, np.full(img.shape[:2] + (1,), 255, np.uint8)], -1)


def heat_image(expected: np.ndarray, obtained: np.ndarray, full_scale: float = 32.0) -> np.ndarray:
    """Worst-channel difference as a black-red-yellow-white ramp; ``full_scale``/255 is white."""
    d = channel_diff(expected, obtained)[..., :3].max(axis=-1)
    x = np.clip(np.nan_to_num(d, posinf=full_scale) / full_scale, 0, 1)
    r = np.clip(3 * x, 0, 1)
    g = np.clip(3 * x - 1, 0, 1)
    b = np.clip(3 * x - 2, 0, 1)
    img = (np.stack([r, g, b], -1) * 255).astype(np.uint8)
    return np.concatenate([img, np.full(img.shape[:2] + (1,), 255, np.uint8)], -1)


def side_by_side(expected: np.ndarray, obtained: np.ndarray) -> np.ndarray:
    """expected | obtained | amplified difference, with a 4-pixel grey gutter."""
    e, o, d = opaque_rgba8(expected), opaque_rgba8(obtained), diff_image(expected, obtained)
    gutter = np.full((e.shape[0], 4, 4), (128, 128, 128, 255), np.uint8)
    return np.concatenate([e, gutter, o, gutter, d], axis=1)


def artifact_paths(folder: Path, name: str) -> dict[str, Path]:
    return {kind: Path(folder) / f"{name}-{kind}.png" for kind in KINDS}


def write_artifacts(folder: Path, name: str, expected: np.ndarray, obtained: np.ndarray) -> dict[str, Path]:
    """Write the five artifact PNGs of case ``name``; returns their paths."""
    paths = artifact_paths(folder, name)
    if expected.shape[:2] != obtained.shape[:2]:  # nothing to diff: keep the two frames
        save_png(paths["expected"], opaque_rgba8(expected))
        save_png(paths["obtained"], opaque_rgba8(obtained))
        return {k: paths[k] for k in ("expected", "obtained")}
    save_png(paths["expected"], opaque_rgba8(expected))
    save_png(paths["obtained"], opaque_rgba8(obtained))
    save_png(paths["diff"], diff_image(expected, obtained))
    save_png(paths["heat"], heat_image(expected, obtained))
    save_png(paths["side"], side_by_side(expected, obtained))
    return paths


def clear_artifacts(folder: Path, name: str) -> None:
    """Remove the artifacts a previous failing run of ``name`` left behind."""
    for path in artifact_paths(folder, name).values():
        path.unlink(missing_ok=True)
