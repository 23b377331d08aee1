"""Numerical extremes (docs/extremes.md): GLSL float32 on this driver against float64.

For each: what vc10 does, that no NaN appears unless the shader itself makes one, and that a
NaN the shader makes is detected and reported (by the probe and the grader).
"""

from __future__ import annotations

import numpy as np
import pytest

import vc10
from vc10.core.images import save_png
from vc10.core.resources import asset_path
from vc10.grading.probes import function as probe
from vc10.study import analytic
from vc10.study import extremes as X


@pytest.mark.parametrize("shininess, max_err", [(1, 1e-5), (50, 1e-3), (1e4, 0.02), (1e6, 0.2)])
def test_shininess(ctx, shininess, max_err):
    r = X.shininess_case(ctx, shininess)
    assert r["nan_glsl"] == 0 and r["nan_float64"] == 0
    assert r["max_abs_error"] <= max_err, r  # float32's error in R.V, amplified by the exponent


def test_shininess_zero_is_pow_of_zero_to_zero(ctx):
    # GLSL leaves pow(0, 0) undefined; llvmpipe returns 0 where numpy returns 1, on the cases
    # where R.V clamps to 0 (the light behind the mirror direction). Never NaN.
    r = X.shininess_case(ctx, 0.0)
    assert r["nan_glsl"] == 0
    g, ref = X.single(ctx, (0, 0, 0), (0, 0, 1), (0, 3, 4), (0, -3, 4), 0.0)  # R = V exactly
    assert ref[1] == 1.0 and np.isfinite(g).all()


def test_n_dot_l_zero_and_slightly_negative(ctx):
    for light in ((5, 0, 0), (5, 0, -1e-4)):
        g, ref = X.single(ctx, (0, 0, 0), (0, 0, 1), (0, 3, 4), light)
        assert g[0] == 0.0 and ref[0] == 0.0


def test_light_on_the_surface_and_zero_normal(ctx):
    # normalize(0) is NaN in GLSL on llvmpipe (and in float64); the course solution's clamp()
    # turns NaN into 0 there, so no NaN reaches the frame; float64 keeps NaN.
    for args in (((1, 2, 3), (0, 0, 1), (0, 3, 4), (1, 2, 3)), ((0, 0, 0), (0, 0, 0), (0, 3, 4), (5, 0, 1))):
        g, ref = X.single(ctx, *args)
        assert np.isfinite(g).all() and np.isnan(ref).all()
    assert np.isnan(X.expression(ctx, "vec4(normalize(a), 1.0)", np.zeros((1, 3)))[0, :3]).all()


def test_nan_a_shader_makes_is_detected(ctx):
    src = vc10.core.shaders.ShaderSource(
        "precision highp float;\nvec2 computeDiffuseSpecIntens(in vec3 p, in vec3 n, in vec3 c, in vec3 l) {\n"
        "    return vec2(normalize(l - p).x, 0.0);\n}\nvoid main() {}\n",
        "nan.frag",
    )
    cases = probe.phong_cases()
    cases.light[:10] = cases.position[:10]  # light on the surface: normalize(0) = NaN, unclamped
    out = probe.run_probe(ctx, src, cases)
    v = probe.judge(out, cases, {"ref": probe.phong_reference(cases)})
    assert v.nonfinite == 10 and not v.passed


def test_pow_of_a_negative_base(ctx):
    g = X.expression(ctx, "vec4(pow(a.x, 2.0), pow(a.x, 0.5), pow(a.x, 0.0), 1.0)", np.array([[-0.5, 0, 0]]))[0]
    # Undefined in GLSL. llvmpipe: pow(-0.5, 2) = 0.25, pow(-0.5, 0.5) = NaN, pow(-0.5, 0) = 1.
    assert np.isnan(g[1]) and np.isfinite(g[[0, 2]]).all()


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1.0, 1e3, 1e6])
def test_coordinates_at_extreme_scales(ctx, scale):
    assert X.scaled_case(ctx, scale) < 5e-4


def test_grazing_view(ctx):
    g, ref = X.single(ctx, (0, 0, 0), (0, 0, 1), (5, 0, 1e-4), (0, 3, 4))
    assert np.allclose(g, ref, atol=1e-6)


def test_random_inputs_worst_relative_error(ctx):
    d, s = X.random_relative_error(ctx)
    assert d < 1e-4 and s < 1e-4  # measured 2.8e-5 for both (docs/extremes.md)


def test_texture_coordinates_at_and_beyond_the_edges(ctx, fresh_renderer, tmp_path):
    img = np.zeros((4, 4, 4), np.uint8)
    img[..., 3] = 255
    img[..., 0] = np.arange(4)[None, :] * 80  # red grows with u (columns)
    img[..., 1] = np.arange(4)[:, None] * 80  # green grows with v (rows, top first)
    tex = fresh_renderer.cache.texture2d(save_png(tmp_path / "c.png", img))
    uvs = np.array([[0, 0], [1, 1], [-0.5, 0.5], [1.5, 0.5], [0.5, -2], [0.5, 3]], float)
    got = np.round(X.sample_2d(ctx, tex, uvs)[:, :2] * 255)
    # clamp to edge: 0 and below give the first texel, 1 and above the last; 0.5 lies between
    # texels 1 and 2 (80 and 160 -> 120).
    assert got.tolist() == [[0, 0], [240, 240], [0, 120], [240, 120], [120, 0], [120, 240]]


def test_cube_map_edges_and_corners(ctx, fresh_renderer):
    cube = fresh_renderer.cache.cubemap(asset_path("cubemap"))
    dirs = np.array([[1, 1, 0], [-1, -1, -1], [1, -1, -1], [0, 1, -1], [1, 0, 1e-7], [0, 0, -1e-30]], float)
    got = X.sample_cube(ctx, cube, dirs)[:, :3] * 255
    unit = dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
    expected = (0.5 + 0.4 * unit) * 255  # the generator's colour: continuous across the seams
    assert np.isfinite(got).all()
    assert np.abs(got[:5] - expected[:5]).max() <= 2.5  # the last one sits in the -Z face's label


@pytest.mark.parametrize("near, far, max_changed", [(1e-4, 1e4, 0.02), (1e-2, 1e3, 1e-3), (10, 1e5, 1e-4)])
def test_near_far_ratios(renderer, near, far, max_changed):
    r = X.depth_precision(renderer, vc10.default_scene(size=(300, 225)), near, far)
    assert r["nan"] == 0 and r["changed"] <= max_changed, r


def test_tangents_at_uv_sphere_poles(tmp_path):
    r = X.tangent_poles(analytic.spheres_obj(tmp_path / "s.obj", 16, 32))
    assert r["pole_vertices"] > 0 and r["finite"]
    assert r["max_dot_tn"] < 1e-5 and r["min_len"] > 0.99
