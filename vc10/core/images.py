"""Images to RGBA8 arrays, and cube maps checked before upload.

Orientation is stated once, here: arrays are (H, W, 4) uint8 with the image's **top row first**,
which is also texel row 0 on upload, because WebGL does not flip (``UNPACK_FLIP_Y`` is false). So
texture coordinate v = 0 samples the top of the PNG, as students see in their browser. No sRGB
conversion; images without alpha get 255.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vc10.core.atomic import write_atomic
from vc10.core.scene import CUBE_FACES
from vc10.errors import AssetError

if TYPE_CHECKING:  # Pillow is imported where an image is read or written (15 ms of a grading child's start)
    from PIL import Image

MAX_PIXELS = 64 * 1024 * 1024  # refuse decompression bombs long before they are decoded
FACE_TARGETS = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")


def load_rgba(path: str | Path, max_pixels: int = MAX_PIXELS) -> np.ndarray:
    """Decode a PNG/JPEG to (H, W, 4) uint8, top row first; raise :class:`AssetError` if unusable."""
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                w, h = im.size
                if w * h > max_pixels:
                    raise AssetError(
                        path, f"{w}x{h} pixels is more than the {max_pixels} vc10 accepts (a decompression bomb?)"
                    )
                im.load()
                arr = _to_rgba8(im)
    except FileNotFoundError:
        raise AssetError(path, "no such image file") from None
    except IsADirectoryError:
        raise AssetError(path, "is a folder, not an image") from None
    except UnidentifiedImageError:
        raise AssetError(path, "not an image Pillow can read (corrupt, or not PNG/JPEG)") from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise AssetError(path, f"refused as a decompression bomb ({exc})") from None
    except (OSError, SyntaxError, ValueError) as exc:  # truncated or damaged data
        raise AssetError(path, f"damaged or truncated image data ({exc})") from None
    if arr.ndim != 3 or arr.shape[2] != 4:
        raise AssetError(path, f"decoded to an unexpected shape {arr.shape}")
    return np.ascontiguousarray(arr)


def _to_rgba8(im: Image.Image) -> np.ndarray:
    """RGBA8 as a browser decodes it. Pillow's ``convert("RGBA")`` clips 16-bit and 32-bit
    greyscale ("I;16", "I") to 255 (all white); those are scaled to 8 bits here instead, as a
    browser's decoder does (v / 257, rounded), and float images ("F") from [0, 1]."""
    if im.mode in ("I;16", "I;16B", "I;16L", "I;16N", "I", "F"):
        v = np.asarray(im, dtype=np.float64)
        if im.mode == "F":
            v = np.nan_to_num(v, nan=0.0) * 255.0
        else:
            v = v / (257.0 if im.mode.startswith("I;16") or v.max(initial=0) > 255 else 1.0)
        g = np.clip(np.rint(v), 0, 255).astype(np.uint8)
        return np.dstack([g, g, g, np.full_like(g, 255)])
    return np.asarray(im.convert("RGBA") if im.mode != "RGBA" else im, dtype=np.uint8)


def to_rgba8(frame: np.ndarray) -> np.ndarray:
    """A float frame (0..1) as the RGBA8 canvas stores it: clamped, times 255 and rounded half to
    even in float32, NaN and -Inf 0, +Inf 255 (uint8 frames are returned as they are). The one
    float-to-8-bit rule, and llvmpipe's own: ``tests/test_render.py`` checks that a float render
    converted here equals the RGBA8 render of the same frame byte for byte."""
    if frame.dtype == np.uint8:
        return frame
    f = np.array(frame, dtype=np.float32)  # a copy: the caller's frame stays as it was
    np.clip(f, 0.0, 1.0, out=f)  # +-Inf clamp; NaN stays NaN
    nan = np.isnan(f)
    if nan.any():
        f[nan] = 0.0
    f *= np.float32(255.0)
    np.rint(f, out=f)
    return f.astype(np.uint8)


def nonfinite_pixels(frame: np.ndarray) -> int:
    """How many pixels of a float frame hold NaN or Inf in any channel (0 for uint8 frames)."""
    if frame.dtype == np.uint8:
        return 0
    bad = ~np.isfinite(frame)
    return int(bad.any(axis=-1).sum()) if bad.any() else 0


def save_png(path: str | Path, frame: np.ndarray) -> Path:
    """Write an (H, W, 4) uint8 frame (top row first) atomically: a crash leaves no half file."""
    from PIL import Image

    image = Image.fromarray(np.ascontiguousarray(frame, dtype=np.uint8), "RGBA")
    return write_atomic(path, lambda fh: image.save(fh, format="PNG"))


def load_frame(path: str | Path) -> np.ndarray:
    """A frame to compare: ``.npy`` float frames (what ``render --format rgba32f`` writes) and
    float TIFFs as float32 (1.0 = 255, NaN and Inf kept, so a comparison sees them); any other
    image as RGBA8 (:func:`load_rgba`)."""
    path = Path(path)
    if path.suffix.lower() == ".npy":
        try:  # mapped first: its header's shape is checked before any pixel is read
            mapped = np.load(path, mmap_mode="r", allow_pickle=False)
        except FileNotFoundError:
            raise AssetError(path, "no such frame file") from None
        except (OSError, ValueError) as exc:
            raise AssetError(path, f"not a readable .npy array ({exc})") from None
        if mapped.ndim != 3 or mapped.shape[2] not in (3, 4) or mapped.dtype.kind not in "fu":
            raise AssetError(path, f"a frame is (H, W, 3 or 4) float or uint8, not {mapped.shape} {mapped.dtype}")
        if mapped.shape[0] * mapped.shape[1] > MAX_PIXELS:
            raise AssetError(
                path, f"{mapped.shape[1]}x{mapped.shape[0]} pixels is more than the {MAX_PIXELS} vc10 accepts"
            )
        arr = np.array(mapped)  # read, and the file let go
        del mapped
        if arr.shape[2] == 3:
            alpha = np.full(arr.shape[:2] + (1,), 1.0 if arr.dtype.kind == "f" else 255, arr.dtype)
            arr = np.concatenate([arr, alpha], axis=2)
        return np.ascontiguousarray(arr.astype(np.float32) if arr.dtype.kind == "f" else arr)
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                if im.mode == "F" and im.width * im.height <= MAX_PIXELS:
                    g = np.asarray(im, dtype=np.float32)
                    return np.dstack([g, g, g, np.ones_like(g)])
    except (OSError, UnidentifiedImageError, ValueError, Image.DecompressionBombError, Image.DecompressionBombWarning):
        pass  # load_rgba says what is wrong
    return load_rgba(path)


def save_npy(path: str | Path, array: np.ndarray) -> Path:
    """Write a frame (float, or RGBA8 between the grading child and its report) as .npy, atomically."""
    return write_atomic(path, lambda fh: np.save(fh, array))


@dataclass(frozen=True)
class CubeMap:
    """Six validated faces in upload order +X -X +Y -Y +Z -Z, each (S, S, 4) uint8."""

    folder: Path
    faces: tuple[np.ndarray, ...]

    @property
    def size(self) -> int:
        return int(self.faces[0].shape[0])


def _face_file(folder: Path, name: str) -> Path | None:
    for ext in (".png", ".jpg", ".jpeg"):
        candidate = folder / f"{name}{ext}"
        if candidate.is_file():
            return candidate
    return None


def load_cubemap(folder: str | Path) -> CubeMap:
    """Load ``px nx py ny pz nz`` from ``folder``; say which face is missing or wrong."""
    folder = Path(folder)
    if not folder.is_dir():
        raise AssetError(folder, "no such cube-map folder")
    files = {name: _face_file(folder, name) for name in CUBE_FACES}
    missing = [f"{n} ({t})" for (n, p), t in zip(files.items(), FACE_TARGETS) if p is None]
    if missing:
        raise AssetError(
            folder, f"cube map is missing face {', '.join(missing)}; expected px nx py ny pz nz as .png or .jpg"
        )
    faces = []
    first: tuple[str, tuple[int, ...]] | None = None
    paths = [files[name] for name in CUBE_FACES]
    from concurrent.futures import ThreadPoolExecutor  # here: a warm grade decodes nothing (and logging comes with it)

    with ThreadPoolExecutor(max_workers=min(6, os.cpu_count() or 1)) as pool:  # Pillow decodes without the GIL
        decoded = pool.map(load_rgba, paths)  # in face order: the first bad face is the one named
        for (name, target), path, arr in zip(zip(CUBE_FACES, FACE_TARGETS), paths, decoded):
            assert path is not None
            faces.append(_checked_face(name, target, path, arr, first))
            first = first or (name, arr.shape)
    return CubeMap(folder=folder, faces=tuple(faces))


def _checked_face(
    name: str, target: str, path: Path, arr: np.ndarray, first: tuple[str, tuple[int, ...]] | None
) -> np.ndarray:
    """A decoded face, square and the size of the ``first`` one (else the error naming both)."""
    h, w = arr.shape[:2]
    if h != w:
        raise AssetError(path, f"cube face {name} ({target}) is {w}x{h}; faces must be square")
    if first is not None and arr.shape != first[1]:
        raise AssetError(
            path,
            f"cube face {name} ({target}) is {w}x{h} but face {first[0]} "
            f"is {first[1][1]}x{first[1][0]}; all six must be equal",
        )
    return arr


BLUE_TEXEL = np.array([[[0, 0, 255, 255]]], dtype=np.uint8)
"""What the browser samples until an image has loaded: one opaque blue texel."""
