"""The float64 reference renderer: closed-form values, symmetry, and agreement with GL that
converges as tessellation and supersampling rise."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vc10
from vc10.core.images import load_cubemap, load_rgba
from vc10.core.resources import asset_path
from vc10.core.scene import Camera, Light
from vc10.study import analytic
from vc10.study import raycast as reference

FLAT = np.array([[[200, 100, 50, 255]]], np.uint8)
UP = np.array([[[128, 128, 255, 255]]], np.uint8)  # (2c - 1) = (0.0039, 0.0039, 1): nearly unperturbed
GREY = tuple(np.full((2, 2, 4), (60, 90, 120, 255), np.uint8) for _ in range(6))
EYE_CAM = Camera(translation=(0.0, 0.0, -20.0), tilt=0.0, yaw=0.0, spin=0.0)  # view = T(0, 0, -20)


def test_bilinear_and_clamp_to_edge():
    img = np.array([[[0], [255]]], np.uint8).repeat(2, 0)  # 2x2: left 0, right 255
    v = reference.bilinear(img, np.array([[0.5, 0.5], [0.0, 0.5], [1.0, 0.5], [0.25, 0.5]]))
    np.testing.assert_allclose(v[:, 0], [0.5, 0.0, 1.0, 0.0])


def test_cube_lookup_face_table():
    faces = tuple(np.full((2, 2, 4), (k * 40, 0, 0, 255), np.uint8) for k in range(6))
    dirs = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]])
    np.testing.assert_allclose(reference.cube_lookup(faces, dirs)[:, 0] * 255, [0, 40, 80, 120, 160, 200])


def test_closed_form_pixel_at_the_nearest_point():
    # One sphere straight ahead (centre (0, 0, -20), r 5), light (3, 4, 0) in eye space, camera at 0.
    # The ray along -z hits p = (0, 0, -15) with N = (0, 0, 1) = V, so k = 0 (no reflection) and
    # by hand: L = (3, 4, 15)/sqrt(250), R = 2 (N.L) N - L, diffuse = N.L, specular = (R.V)^50.
    scene = reference.AnalyticScene(
        FLAT,
        UP,
        GREY,
        spheres=(((0.0, 0.0, 0.0), 5.0),),
        camera=EYE_CAM,
        light=Light(position=(3.0, 4.0, 20.0)),
        size=(4, 4),
    )
    rgb = reference.trace(scene, 0.0, np.array([[0.0, 0.0, -1.0]]), np.zeros((1, 2)))[0]
    c = 2 * 128 / 255 - 1
    n = np.array([c, c, 1]) / math.sqrt(2 * c * c + 1)  # T = (-sin phi, cos phi, 0) ... at the pole
    L = np.array([3, 4, 15]) / math.sqrt(250)
    V = np.array([0, 0, 1.0])
    # At theta = 0 the frame is T = (-sin phi, cos phi, 0), B = (cos phi, sin phi, 0) with phi
    # from atan2(0, 0) = 0: T = (0, 1, 0), B = (1, 0, 0) in model space = eye space here.
    Np = np.array([0, 1, 0]) * n[0] + np.array([1, 0, 0]) * n[1] + np.array([0, 0, 1]) * n[2]
    Np /= np.linalg.norm(Np)
    d = np.clip(Np @ L, 0, 1)
    s = np.clip((2 * (Np @ L) * Np - L) @ V, 0, 1) ** 50
    k = 1 - np.clip(V @ Np, 0, 1)
    expected = np.array([200, 100, 50]) / 255 * (0.9 * d + 0.5 * s + 0.3) + 0.8 * np.array([60, 90, 120]) / 255 * k
    np.testing.assert_allclose(rgb, expected, rtol=1e-12)


def test_symmetric_scene_gives_a_symmetric_image():
    # A sphere on the axis, flat textures, light at the camera: rotating the image by 180 degrees
    # leaves it unchanged (the pixel grid is symmetric about the centre).
    scene = reference.AnalyticScene(
        FLAT,
        np.array([[[128, 128, 255, 255]]], np.uint8),
        GREY,
        spheres=(((0.0, 0.0, 0.0), 4.0),),
        camera=EYE_CAM,
        light=Light(position=(0.0, 0.0, 20.0)),
        size=(64, 48),
    )
    img = reference.render(scene, 0.0)
    np.testing.assert_allclose(img, img[::-1, ::-1], atol=0.02)  # the normal map's tilt is tiny
    assert img[..., 0].std() > 0.05


@pytest.fixture(scope="module")
def default_analytic():
    return reference.AnalyticScene(
        load_rgba(asset_path("textures/base_color.png")),
        load_rgba(asset_path("textures/normal.png")),
        load_cubemap(asset_path("cubemap")).faces,
        size=(240, 180),
    )


def test_gl_converges_to_the_reference(renderer, tmp_path, default_analytic):
    ref = reference.render(default_analytic, 6.3, supersample=3)
    errors = []
    for rings in (6, 12, 48):
        obj = analytic.spheres_obj(tmp_path / f"s{rings}.obj", rings, 2 * rings)
        scene = vc10.default_scene(mesh=obj, size=(240, 180))
        f = renderer.render(scene, 6.3, vc10.RenderOptions(aa="ssaa3", format="rgba32f"))
        d = (np.clip(f[..., :3], 0, 1) - ref[..., :3]) * 255
        errors.append(float(np.sqrt((d**2).mean())))
    assert errors[0] > errors[1] > errors[2], errors
    assert errors[2] < 2.5, errors  # measured 1.0-1.6 (docs/tradeoff.md)
