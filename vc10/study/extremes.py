"""Numerical extremes: what GLSL float32 (on this driver) and the float64 reference do at the edges.

Each function returns plain numbers so that ``tests/test_extremes.py`` can assert on them and
``scripts/extremes_table.py`` can print the table in docs/extremes.md.
"""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np

from vc10.core.render import Renderer, RenderOptions
from vc10.core.scene import Camera, Scene
from vc10.core.shaders import ShaderSource
from vc10.exercise import formulas
from vc10.grading.probes import function as probe
from vc10.study.analytic import SPHERES

PHONG = ShaderSource(
    """precision highp float;
vec2 phong(vec3 position, vec3 normal, vec3 cameraPos, vec3 lightPos, float shininess) {
    vec3 N = normalize(normal);
    vec3 L = normalize(lightPos - position);
    vec3 V = normalize(cameraPos - position);
    vec3 R = reflect(-L, N);
    return vec2(clamp(dot(N, L), 0.0, 1.0), pow(clamp(dot(R, V), 0.0, 1.0), shininess));
}
void main() {}
""",
    "vc10-extremes-phong.frag",
)


def phong64(p: np.ndarray, n: np.ndarray, c: np.ndarray, l: np.ndarray, shininess: float) -> np.ndarray:
    """The solution's Phong in float64 (the one copy, ``vc10.exercise.formulas``)."""
    return formulas.phong_at(p, n, c, l, shininess)


def glsl_phong(ctx: moderngl.Context, p, n, c, l, shininess: float) -> np.ndarray:
    out = probe.evaluate(
        ctx, PHONG, {"a": p, "b": n, "c": c, "d": l}, expr=f"vec4(phong(a, b, c, d, {float(shininess)!r}), 0.0, 1.0)"
    )
    return out[:, :2].astype(np.float64)


def shininess_case(ctx: moderngl.Context, shininess: float) -> dict[str, float]:
    """Max |GLSL - float64| over the probe's cases, and NaN counts, for one exponent."""
    cs = probe.phong_cases()
    g = glsl_phong(ctx, cs.position, cs.normal, cs.camera, cs.light, shininess)
    r = phong64(cs.position, cs.normal, cs.camera, cs.light, shininess)
    finite = np.isfinite(g).all(axis=1)
    return {
        "max_abs_error": float(np.abs(g[finite] - r[finite]).max()) if finite.any() else float("nan"),
        "nan_glsl": int((~finite).sum()),
        "nan_float64": int((~np.isfinite(r)).any(axis=1).sum()),
    }


def single(ctx: moderngl.Context, p, n, c, l, shininess: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """GLSL and float64 (diffuse, specular) of one configuration."""
    a, b, c_, d = (np.asarray(x, float)[None, :] for x in (p, n, c, l))
    return glsl_phong(ctx, a, b, c_, d, shininess)[0], phong64(a, b, c_, d, shininess)[0]


def expression(ctx: moderngl.Context, expr: str, a: np.ndarray) -> np.ndarray:
    """A GLSL expression of vec3 ``a`` (one row per case): returns (N, 4)."""
    return probe.evaluate(
        ctx,
        ShaderSource("precision highp float;\nvoid main() {}\n", "expr.frag"),
        {"a": np.asarray(a, float)},
        expr=expr,
    ).astype(np.float64)


def scaled_case(ctx: moderngl.Context, scale: float) -> float:
    """Worst relative error of GLSL Phong at coordinates of the given scale (1e-6 ... 1e6)."""
    cs = probe.phong_cases()
    g = glsl_phong(ctx, cs.position * scale, cs.normal, cs.camera * scale, cs.light * scale, 50.0)
    r = phong64(cs.position * scale, cs.normal, cs.camera * scale, cs.light * scale, 50.0)
    return float(np.max(np.abs(g - r) / np.maximum(np.abs(r), 1e-3)))


def random_relative_error(ctx: moderngl.Context, seed: int = 3) -> tuple[float, float]:
    """Worst relative error of GLSL against float64 over random inputs (diffuse, specular)."""
    cs = probe.phong_cases(seed=seed)
    g = glsl_phong(ctx, cs.position, cs.normal, cs.camera, cs.light, 50.0)
    r = phong64(cs.position, cs.normal, cs.camera, cs.light, 50.0)
    rel = np.abs(g - r) / np.maximum(np.abs(r), 1e-3)
    return float(rel[:, 0].max()), float(rel[:, 1].max())


def depth_precision(renderer: Renderer, scene: Scene, near: float, far: float, t: float = 6.3) -> dict[str, float]:
    """Share of bauble pixels that change when the near/far planes move from the course's 0.1/100.

    The sky is left out: the course's skybox matrix keeps the projection's depth row, so the sky
    itself moves with near and far (a quirk, not a precision effect).
    """
    scene = scene.with_(skybox=False)
    base = renderer.render(scene, t, RenderOptions(format="rgba32f"))
    cam = scene.camera
    moved = renderer.render(
        scene.with_(camera=Camera(cam.fovy_deg, near, far, cam.translation, cam.tilt, cam.yaw, cam.spin)),
        t,
        RenderOptions(format="rgba32f"),
    )
    d = np.abs(moved - base).max(axis=-1)
    return {"changed": float((d > 1 / 255).mean()), "nan": int((~np.isfinite(moved)).any(axis=-1).sum())}


def sample_cube(ctx: moderngl.Context, cube: moderngl.TextureCube, dirs: np.ndarray) -> np.ndarray:
    """(N, 4) float: textureCube(cube, d) for each direction, as the exercise samples it."""
    src = ShaderSource("precision highp float;\nuniform samplerCube vc10_cube;\nvoid main() {}\n", "cube.frag")
    with ctx:
        cube.use(7)
    return _with_sampler(ctx, src, "vc10_cube", 7, dirs, "textureCube(vc10_cube, a)")


def sample_2d(ctx: moderngl.Context, tex: moderngl.Texture, uvs: np.ndarray) -> np.ndarray:
    src = ShaderSource("precision highp float;\nuniform sampler2D vc10_tex;\nvoid main() {}\n", "tex.frag")
    with ctx:
        tex.use(7)
    a = np.zeros((len(uvs), 3))
    a[:, :2] = uvs
    return _with_sampler(ctx, src, "vc10_tex", 7, a, "texture2D(vc10_tex, a.xy)")


def _with_sampler(ctx, src: ShaderSource, name: str, unit: int, a: np.ndarray, expr: str) -> np.ndarray:
    """Evaluate ``expr`` with the texture bound at ``unit`` (the harness's inputs use units 0-3).

    One input at a time, replicated over the whole harness: neighbouring pixels then agree, the
    derivatives are zero and a mipmapped texture is sampled at level 0, as a smooth surface is.
    """
    rows = []
    for row in np.asarray(a, float):
        full = np.broadcast_to(row, (probe.SIDE * probe.SIDE, 3))
        rows.append(probe.evaluate(ctx, src, {"a": full}, expr=expr, samplers={name: unit})[0])
    return np.array(rows, np.float64)


def tangent_poles(obj: Path) -> dict[str, float]:
    """Tangent frames at the poles of a tessellated UV sphere: finite, unit or zero, orthogonal."""
    from vc10.core.mesh import load_mesh

    m = load_mesh(obj)
    z = m.positions[:, 2]
    centre_z = [c[2] for c, _ in SPHERES]
    pole = np.zeros(len(z), bool)
    for cz in centre_z:
        pole |= np.isclose(np.abs(z - cz), 7.0, atol=1e-6)
    if m.tangents is None:
        raise ValueError(f"{obj}: the mesh was built without tangents")
    t, n = m.tangents[pole], m.normals[pole]
    lengths = np.linalg.norm(t, axis=1)
    return {
        "pole_vertices": int(pole.sum()),
        "finite": bool(np.isfinite(t).all()),
        "max_dot_tn": float(np.abs(np.einsum("ij,ij->i", t, n)).max()),
        "min_len": float(lengths.min()),
        "max_len": float(lengths.max()),
    }
