"""The analytic scene: UV spheres whose surface, UVs and tangent frame are known in closed form.

The same parametrisation serves the float64 reference renderer (exact spheres) and the GL
renders (tessellated spheres written as OBJ), so the two differ only by tessellation and
rasterisation, which is what the trade-off study measures.

A sphere of centre c and radius r, polar angle theta from +z (0..pi), azimuth phi (0..2 pi):
``p = c + r (sin t cos f, sin t sin f, cos t)``; ``u = U0 + (U1 - U0) f / 2pi``,
``v = V0 + (V1 - V0) t / pi`` (v = 0 is the top row of the texture, the north pole's side).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

U_RANGE = (0.03, 0.97)
V_RANGE = (0.03, 0.575)
# The three baubles of vc10's default scene (sphere centres, radius 7): scripts/make_assets.py.
SPHERES: tuple[tuple[tuple[float, float, float], float], ...] = (
    ((11.05, -16.04, 21.93), 7.0),
    ((0.0, 0.0, 11.95), 7.0),
    ((4.0, 16.57, 22.29), 7.0),
)


@dataclass(frozen=True)
class SurfacePoint:
    """Closed-form data at (theta, phi): model-space point, unit normal, tangent, bitangent, uv."""

    position: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray  # normalised dp/du (direction of increasing phi)
    bitangent: np.ndarray  # normalised dp/dv (direction of increasing theta)
    uv: np.ndarray


def surface(centre: np.ndarray, r: float, theta: np.ndarray, phi: np.ndarray) -> SurfacePoint:
    st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
    n = np.stack([st * cp, st * sp, ct], -1)
    t = np.stack([-sp, cp, np.zeros_like(sp)], -1)
    b = np.stack([ct * cp, ct * sp, -st], -1)
    u = U_RANGE[0] + (U_RANGE[1] - U_RANGE[0]) * phi / (2 * math.pi)
    v = V_RANGE[0] + (V_RANGE[1] - V_RANGE[0]) * theta / math.pi
    return SurfacePoint(np.asarray(centre) + r * n, n, t, b, np.stack([u, v], -1))


def angles(centre: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(theta, phi) of model-space points on the sphere about ``centre``; phi in [0, 2 pi)."""
    d = p - centre
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    theta = np.arccos(np.clip(d[..., 2], -1, 1))
    phi = np.mod(np.arctan2(d[..., 1], d[..., 0]), 2 * math.pi)
    return theta, phi


def spheres_obj(path: Path, rings: int, segments: int, spheres: tuple = SPHERES) -> Path:
    """Write the spheres tessellated as a UV grid (``rings`` x ``segments`` quads each), with the
    seam duplicated so UVs are continuous, outward winding, as an OBJ the course loader reads."""
    lines = ["# vc10 analytic scene: UV spheres"]
    faces = []
    base = 0
    for centre, r in spheres:
        th = np.linspace(0, math.pi, rings + 1)
        ph = np.linspace(0, 2 * math.pi, segments + 1)
        T, P = np.meshgrid(th, ph, indexing="ij")
        s = surface(np.asarray(centre), r, T, P)
        pos, uv = s.position.reshape(-1, 3), s.uv.reshape(-1, 2)
        lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in pos]
        lines += [f"vt {u:.9f} {v:.9f}" for u, v in uv]
        idx = np.arange((rings + 1) * (segments + 1)).reshape(rings + 1, segments + 1) + base + 1
        for i in range(rings):
            for j in range(segments):
                a, b, c, d = idx[i, j], idx[i, j + 1], idx[i + 1, j + 1], idx[i + 1, j]
                if i < rings - 1:  # (a, d, c) collapses at the south pole's row
                    faces.append((a, d, c))
                if i > 0:  # (a, c, b) collapses at the north pole's row
                    faces.append((a, c, b))
        base += len(pos)
    lines += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
