"""Failure artifacts: expected, obtained, amplified difference, heat map and a side-by-side PNG.

Separate from :mod:`vc10.compare.metrics` so that comparing stays pure; every file is written atomically,
and a passing comparison removes the stale artifacts of the same case.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vc10.compare.general import channel_diff
from vc10.core.images import save_png, to_rgba8

KINDS = ("expected", "obtained", "diff", "heat", "side")
AMPLIFY = 8.0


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
