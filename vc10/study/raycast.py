"""A float64 reference renderer (numpy only): ray-cast analytic spheres with the exercise's shading.

It is the ground truth GL renders are measured against: the course solution's Phong, 2D texture
lookups with bilinear filtering and clamp-to-edge (texel centres, v = 0 the top row), tangent-space
normal mapping in the analytic tangent frame, cube-map reflection rotated by the skybox view, and
the skybox itself, with the GL face table and bilinear filtering of level 0. Matrices are built
here in float64 from the camera's numbers (not through vc10.core.transforms), so the reference shares
no code with the GL path beyond the sphere parametrisation (vc10.study.analytic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vc10.core.scene import Camera, Light
from vc10.exercise import formulas
from vc10.study import analytic


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _t(v) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = v
    return m


def bilinear(img: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """GL LINEAR sampling with CLAMP_TO_EDGE: uv (..., 2) -> (..., C) float64 in [0, 1]."""
    h, w = img.shape[:2]
    x = np.clip(uv[..., 0], 0, 1) * w - 0.5
    y = np.clip(uv[..., 1], 0, 1) * h - 0.5
    x0f, y0f = np.floor(x), np.floor(y)
    fx, fy = (x - x0f)[..., None], (y - y0f)[..., None]
    x0 = np.clip(x0f.astype(int), 0, w - 1)
    x1 = np.clip(x0f.astype(int) + 1, 0, w - 1)
    y0 = np.clip(y0f.astype(int), 0, h - 1)
    y1 = np.clip(y0f.astype(int) + 1, 0, h - 1)
    f = img.astype(np.float64) / 255.0
    top = f[y0, x0] * (1 - fx) + f[y0, x1] * fx
    bottom = f[y1, x0] * (1 - fx) + f[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def cube_lookup(faces: tuple[np.ndarray, ...], d: np.ndarray) -> np.ndarray:
    """Bilinear level-0 lookup of direction(s) d by the GL/WebGL face table (+X -X +Y -Y +Z -Z)."""
    ax = np.abs(d)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    major = ax.argmax(-1)
    face = np.where(
        major == 0, np.where(x > 0, 0, 1), np.where(major == 1, np.where(y > 0, 2, 3), np.where(z > 0, 4, 5))
    )
    sc = np.choose(face, [-z, z, x, x, x, -x])
    tc = np.choose(face, [-y, -y, z, -z, -y, -y])
    ma = np.maximum(np.choose(face, [ax[..., 0], ax[..., 0], ax[..., 1], ax[..., 1], ax[..., 2], ax[..., 2]]), 1e-300)
    uv = np.stack([(sc / ma + 1) / 2, (tc / ma + 1) / 2], -1)
    out = np.zeros(d.shape[:-1] + (faces[0].shape[-1],))
    for k, img in enumerate(faces):
        sel = face == k
        if sel.any():
            out[sel] = bilinear(img, uv[sel])
    return out


@dataclass(frozen=True)
class AnalyticScene:
    """Spheres with the exercise's camera, light, textures and cube map (arrays, RGBA8)."""

    base_color: np.ndarray
    normal_map: np.ndarray
    cube: tuple[np.ndarray, ...]
    spheres: tuple = analytic.SPHERES
    camera: Camera = Camera()
    light: Light = Light()
    size: tuple[int, int] = (1200, 900)
    exponent: float = 50.0


def matrices(scene: AnalyticScene, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """float64 view, skybox view and inverse zeroed skybox matrix, from the camera's numbers."""
    cam = scene.camera
    w, h = scene.size
    view = _t(cam.translation) @ _rx(cam.tilt) @ _rz(cam.yaw) @ _rz(t * cam.spin)
    sky = _t(cam.translation) @ _ry(-t * cam.spin)
    f = 1 / math.tan(math.radians(cam.fovy_deg) / 2)
    n, fa = cam.near, cam.far
    proj = np.array(
        [[f / (w / h), 0, 0, 0], [0, f, 0, 0], [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)], [0, 0, -1, 0]]
    )
    pv = proj @ sky
    pv[3, :3] = 0  # the course's zeroing of elements 3, 7, 11 (column-major): the bottom row
    return view, sky, np.linalg.inv(pv)


def trace(scene: AnalyticScene, t: float, dirs: np.ndarray, ndc: np.ndarray) -> np.ndarray:
    """Unclamped RGB for eye-space ray directions ``dirs`` (N, 3) from the eye-space camera at 0;
    ``ndc`` (N, 2) are the same rays' normalised device coordinates (for the skybox)."""
    view, sky, pv_inv = matrices(scene, t)
    rot, inv_view = view[:3, :3], np.linalg.inv(view)
    n = len(dirs)
    best = np.full(n, np.inf)
    hit_sphere = np.full(n, -1)
    for k, (centre, r) in enumerate(scene.spheres):
        c = rot @ np.asarray(centre, float) + view[:3, 3]
        dd = np.einsum("ij,ij->i", dirs, dirs)
        dc = dirs @ c
        disc = dc * dc - dd * (c @ c - r * r)
        ok = disc >= 0
        s = np.where(ok, (dc - np.sqrt(np.where(ok, disc, 0))) / dd, np.inf)
        s = np.where(s > 0, s, np.inf)
        closer = s < best
        best = np.where(closer, s, best)
        hit_sphere = np.where(closer, k, hit_sphere)
    out = np.zeros((n, 3))
    hit = hit_sphere >= 0
    # --- the skybox where no sphere is hit
    if (~hit).any():
        v = (
            np.concatenate([ndc[~hit], np.zeros((int((~hit).sum()), 1)), np.ones((int((~hit).sum()), 1))], -1)
            @ pv_inv.T
        )
        out[~hit] = cube_lookup(scene.cube, formulas.unit_or_zero(v[:, :3] / v[:, 3:]))[:, :3]
    if not hit.any():
        return out
    p = dirs[hit] * best[hit][:, None]  # eye space
    centres = np.array([c for c, _ in scene.spheres], float)[hit_sphere[hit]]
    p_model = (np.concatenate([p, np.ones((len(p), 1))], -1) @ inv_view.T)[:, :3]
    theta, phi = analytic.angles(centres, p_model)
    sp = analytic.surface(centres, 1.0, theta, phi)
    N, T, B = sp.normal @ rot.T, sp.tangent @ rot.T, sp.bitangent @ rot.T
    txt = bilinear(scene.base_color, sp.uv)[:, :3]
    c = bilinear(scene.normal_map, sp.uv)[:, :3]
    nm = formulas.unit_or_zero(2 * c - 1)
    Np = formulas.unit_or_zero(T * nm[:, :1] + B * nm[:, 1:2] + N * nm[:, 2:3])
    light = (view @ np.array([*scene.light.position, 1.0]))[:3]
    L = formulas.unit_or_zero(light - p)
    V = formulas.unit_or_zero(-p)
    colour = formulas.lit(txt, formulas.phong(Np, L, V, scene.exponent))
    weight = formulas.fresnel(V, Np)
    refl = formulas.reflect(formulas.unit_or_zero(p), Np)
    env = cube_lookup(scene.cube, refl @ sky[:3, :3].T)[:, :3]
    out[hit] = colour + formulas.REFLECTION * env * weight[:, None]
    return out


def render(
    scene: AnalyticScene, t: float, supersample: int = 1, clamp: bool = True, rows_per_chunk: int = 64
) -> np.ndarray:
    """(H, W, 4) float64 frame, origin top-left, alpha 1; ``supersample`` x ``supersample``
    samples per pixel on a regular grid, each clamped to [0, 1] first when ``clamp`` (as the
    RGBA8 canvas stores it)."""
    w, h = scene.size
    cam = scene.camera
    tan = math.tan(math.radians(cam.fovy_deg) / 2)
    n = supersample
    offs = (np.arange(n) + 0.5) / n
    out = np.zeros((h, w, 4))
    out[..., 3] = 1.0
    for y0 in range(0, h, rows_per_chunk):
        ys = np.arange(y0, min(h, y0 + rows_per_chunk))
        py = (ys[:, None] + offs[None, :]).reshape(-1)  # sample rows
        px = (np.arange(w)[:, None] + offs[None, :]).reshape(-1)
        X, Y = np.meshgrid(px / w * 2 - 1, 1 - py / h * 2)
        dirs = np.stack([X * tan * w / h, Y * tan, -np.ones_like(X)], -1).reshape(-1, 3)
        rgb = trace(scene, t, dirs, np.stack([X, Y], -1).reshape(-1, 2))
        if clamp:
            rgb = np.clip(rgb, 0, 1)
        rgb = rgb.reshape(len(ys), n, w, n, 3).mean(axis=(1, 3))
        out[ys[0] : ys[-1] + 1, :, :3] = rgb
    return out
