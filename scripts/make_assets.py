#!/usr/bin/env python3
"""Generate vc10's own default assets into assets/ (deterministic; the outputs are committed).

    python scripts/make_assets.py [--out assets]

- baubles.obj: three UV-mapped baubles (sphere, cap, hanging ring), z-up, placed like the
  course's (EXERCISE.md's boxes: centres from its bounding boxes), one per colour band of y.
- textures/base_color.png: red body with gold bands and dots, gold cap and ring region.
- textures/normal.png: a tangent-space normal map computed from an analytic height field.
- cubemap/{px,nx,py,ny,pz,nz}.png: colour 0.5 + 0.4 * direction (continuous across edges, a distinct hue
  at each face centre), each face labelled with its axis (+X ...)
  in a built-in bitmap font, with a white marker in its top-left corner, so any flip or swap
  of faces is visible in a render.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from PIL import Image, ImageFilter

# Sphere centres and radius read off the course mesh's per-bauble bounding boxes.
BAUBLES = [((11.05, -16.04, 21.93), 7.0), ((0.0, 0.0, 11.95), 7.0), ((4.0, 16.57, 22.29), 7.0)]
SPHERE_V = (0.03, 0.575)  # v range of the sphere in the texture (the course's spans 0.029-0.575)
METAL_V = (0.70, 0.95)  # cap and ring: a gold strip of the texture

BLUR = 3  # pixels of Gaussian blur on the cube faces' white marks
LABELS = {"px": "+X", "nx": "-X", "py": "+Y", "ny": "-Y", "pz": "+Z", "nz": "-Z"}
GLYPHS = {  # 5x7 bitmap font, enough for the labels
    "+": ["00000", "00100", "00100", "11111", "00100", "00100", "00000"],
    "-": ["00000", "00000", "00000", "11111", "00000", "00000", "00000"],
    "X": ["10001", "10001", "01010", "00100", "01010", "10001", "10001"],
    "Y": ["10001", "10001", "01010", "00100", "00100", "00100", "00100"],
    "Z": ["11111", "00001", "00010", "00100", "01000", "10000", "11111"],
}


class ObjWriter:
    def __init__(self) -> None:
        self.v: list[tuple[float, float, float]] = []
        self.vt: list[tuple[float, float]] = []
        self.f: list[tuple[int, int, int]] = []

    def grid(self, pos: np.ndarray, uv: np.ndarray) -> None:
        """Add a (rows+1, cols+1) grid of vertices as quads split into two triangles."""
        rows, cols = pos.shape[0] - 1, pos.shape[1] - 1
        base = len(self.v)
        self.v += [tuple(p) for p in pos.reshape(-1, 3)]
        self.vt += [tuple(t) for t in uv.reshape(-1, 2)]
        idx = np.arange((rows + 1) * (cols + 1)).reshape(rows + 1, cols + 1) + base + 1
        for r in range(rows):
            for c in range(cols):
                a, b, cc, d = idx[r, c], idx[r, c + 1], idx[r + 1, c + 1], idx[r + 1, c]
                self.f += [(a, d, cc), (a, cc, b)]

    def text(self) -> str:
        out = ["# vc10 default mesh: three baubles, z-up (scripts/make_assets.py)", "o baubles"]
        out += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in self.v]
        out += [f"vt {u:.6f} {v:.6f}" for u, v in self.vt]
        out += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in self.f]
        return "\n".join(out) + "\n"


def bauble(obj: ObjWriter, centre: tuple[float, float, float], r: float) -> None:
    cx, cy, cz = centre
    # Sphere, outward winding; v runs from the top pole (SPHERE_V[0]) to the bottom pole.
    th = np.linspace(0.0, math.pi, 33)[:, None]  # polar angle from +z
    ph = np.linspace(0.0, 2.0 * math.pi, 65)[None, :]
    pos = np.stack(
        np.broadcast_arrays(cx + r * np.sin(th) * np.cos(ph), cy + r * np.sin(th) * np.sin(ph), cz + r * np.cos(th)),
        axis=-1,
    )
    uv = np.stack(
        np.broadcast_arrays(ph / (2 * math.pi) * 0.94 + 0.03, SPHERE_V[0] + th / math.pi * (SPHERE_V[1] - SPHERE_V[0])),
        axis=-1,
    )
    obj.grid(pos, uv)
    # Cap: an open cylinder around the top pole.
    top = cz + r
    ring_h = np.array([top - 0.4, top + 1.2])[:, None]
    ph = np.linspace(0.0, 2.0 * math.pi, 25)[None, :]
    rc = 1.6
    pos = np.stack(np.broadcast_arrays(cx + rc * np.cos(ph), cy + rc * np.sin(ph), ring_h), axis=-1)[::-1]
    uv = np.stack(np.broadcast_arrays(ph / (2 * math.pi), np.array([[METAL_V[0]], [METAL_V[0] + 0.05]])), axis=-1)
    obj.grid(pos, uv)
    # Ring: a torus in the x-z plane above the cap.
    R, rr = 3.6, 0.3
    rz = top + 1.2 + R
    a = np.linspace(0.0, 2.0 * math.pi, 49)[:, None]  # around the ring
    b = np.linspace(0.0, 2.0 * math.pi, 9)[None, :]  # around the tube
    px = cx + (R + rr * np.cos(b)) * np.cos(a)
    pz = rz + (R + rr * np.cos(b)) * np.sin(a)
    py = cy + rr * np.sin(b) + 0 * a
    pos = np.stack(np.broadcast_arrays(px, py, pz), axis=-1)
    uv = np.stack(np.broadcast_arrays(a / (2 * math.pi), METAL_V[0] + 0.1 + b / (2 * math.pi) * 0.15), axis=-1)
    obj.grid(pos, uv)


def base_color(n: int) -> np.ndarray:
    v, u = np.mgrid[0:n, 0:n].astype(np.float64) / (n - 1)
    img = np.zeros((n, n, 3))
    img[:] = (0.72, 0.05, 0.06)
    band = np.abs(np.sin(v * math.pi * 18.0)) > 0.93
    img[band] = (0.95, 0.78, 0.35)
    du, dv = (u * 24) % 1 - 0.5, (v * 36) % 1 - 0.5
    dots = (du * du + dv * dv < 0.06) & ~band
    img[dots] = (0.98, 0.92, 0.70)
    metal = v > SPHERE_V[1] + 0.05
    img[metal] = np.stack([0.85 + 0.1 * np.sin(u[metal] * 40), 0.68 + 0.0 * u[metal], 0.30 + 0.0 * u[metal]], -1)
    return np.round(np.clip(img, 0, 1) * 255).astype(np.uint8)


def normal_map(n: int, amplitude: float = 0.0012) -> np.ndarray:
    """Height h(u, v) = dimples; tangent-space normal = normalize(-dh/du, -dh/dv, 1)."""
    v, u = np.mgrid[0:n, 0:n].astype(np.float64) / (n - 1)
    ku, kv = 2 * math.pi * 12, 2 * math.pi * 18
    body = v < SPHERE_V[1]
    dhdu = -amplitude * ku * np.sin(ku * u) * np.cos(kv * v) * body
    dhdv = -amplitude * kv * np.cos(ku * u) * np.sin(kv * v) * body
    nrm = np.stack([-dhdu, -dhdv, np.ones_like(u)], -1)
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    rgb = np.round((nrm * 0.5 + 0.5) * 255).astype(np.uint8)
    return np.concatenate([rgb, np.full((n, n, 1), 255, np.uint8)], -1)


def face_directions(name: str, n: int) -> np.ndarray:
    """Unit direction of every texel centre of face ``name`` (row 0 = top row), by the GL/WebGL
    cube-map face table, so that colours can be continuous across the faces' edges."""
    t, s = (np.mgrid[0:n, 0:n] + 0.5) / n
    sc, tc = 2 * s - 1, 2 * t - 1
    one = np.ones_like(sc)
    d = {
        "px": (one, -tc, -sc),
        "nx": (-one, -tc, sc),
        "py": (sc, one, tc),
        "ny": (sc, -one, -tc),
        "pz": (sc, -tc, one),
        "nz": (-sc, -tc, -one),
    }[name]
    d = np.stack(d, -1)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def cube_face(name: str, n: int) -> np.ndarray:
    # Colour is a smooth function of direction (0.5 + 0.4 d): each face has its own hue at its
    # centre (+X red, -X cyan, +Y green, -Y magenta, +Z blue, -Z yellow), colours meet without
    # seams at the edges (a rotated or swapped face shows as a seam), and the reflections stay
    # smooth for any rasterizer's choice of mip level.
    img = 0.5 + 0.4 * face_directions(name, n)
    # White marks (the top-left marker, the label) drawn into a mask that is then blurred: soft
    # edges keep reflections of the sky smooth, so rasterizers that choose cube-map LODs a little
    # differently (softpipe vs llvmpipe) do not disagree by whole glyph edges.
    mark = np.zeros((n, n), np.float64)
    m = n // 8
    mark[:m, :m] = 1.0  # the top-left marker
    label = LABELS[name]
    scale = n // 32
    width = len(label) * 6 * scale
    x0, y0 = (n - width) // 2, (n - 7 * scale) // 2
    for k, ch in enumerate(label):
        glyph = np.array([[c == "1" for c in row] for row in GLYPHS[ch]])
        big = np.kron(glyph, np.ones((scale, scale), bool))
        xs = x0 + k * 6 * scale
        region = mark[y0 : y0 + big.shape[0], xs : xs + big.shape[1]]
        region[big] = 1.0
    soft = Image.fromarray(np.round(mark * 255).astype(np.uint8), "L").filter(ImageFilter.GaussianBlur(BLUR))
    mark = np.asarray(soft, np.float64) / 255.0
    mark[: m - 2 * BLUR, : m - 2 * BLUR] = 1.0  # the marker's inside stays pure white
    img = img * (1 - mark[..., None]) + mark[..., None]
    return np.round(np.clip(img, 0, 1) * 255).astype(np.uint8)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "assets")
    args = ap.parse_args()
    out: Path = args.out
    (out / "textures").mkdir(parents=True, exist_ok=True)
    (out / "cubemap").mkdir(parents=True, exist_ok=True)
    obj = ObjWriter()
    for centre, r in BAUBLES:
        bauble(obj, centre, r)
    (out / "baubles.obj").write_text(obj.text(), encoding="utf-8")
    Image.fromarray(base_color(512), "RGB").save(out / "textures" / "base_color.png", optimize=True)
    Image.fromarray(normal_map(512), "RGBA").save(out / "textures" / "normal.png", optimize=True)
    for name in LABELS:
        Image.fromarray(cube_face(name, 256), "RGB").save(out / "cubemap" / f"{name}.png", optimize=True)
    print(f"wrote {len(obj.v)} vertices, {len(obj.f)} triangles and 8 images under {out}")


if __name__ == "__main__":
    main()
