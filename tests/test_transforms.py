"""gl-matrix's operations on the course's numbers, against values derived by hand."""

from __future__ import annotations

import math

import numpy as np
import pyrr

from vc10.core import transforms as tf
from vc10.core.scene import Camera, Light, frame_matrices


def test_perspective_matches_gl_matrix_formula():
    p = tf.perspective(45 * math.pi / 180, 1200 / 900, 0.1, 100.0)
    e = tf.gl_elements(p)
    f = 1 / math.tan(math.pi / 8)  # 2.41421356...
    expected = np.zeros(16)
    expected[0], expected[5] = f / (4 / 3), f
    expected[10], expected[11] = -100.1 / 99.9, -1.0
    expected[14] = -20.0 / 99.9
    np.testing.assert_array_equal(e, expected.astype(np.float32))
    assert abs(float(e[0]) - 1.8106601717798212) < 1e-7


def test_translate_lands_in_elements_12_to_14():
    e = tf.gl_elements(tf.translate(tf.identity(), (0, -25, -60)))
    assert list(e[12:15]) == [0, -25, -60] and e[15] == 1 and e[0] == e[5] == e[10] == 1


def test_rotations_turn_the_right_way():
    # Right-handed: Rz(90 deg) takes x to y, Rx(90 deg) takes y to z, Ry(90 deg) takes z to x.
    q = math.pi / 2
    np.testing.assert_allclose(tf.rotate_z(tf.identity(), q) @ [1, 0, 0, 0], [0, 1, 0, 0], atol=1e-7)
    np.testing.assert_allclose(tf.rotate_x(tf.identity(), q) @ [0, 1, 0, 0], [0, 0, 1, 0], atol=1e-7)
    np.testing.assert_allclose(tf.rotate_y(tf.identity(), q) @ [0, 0, 1, 0], [1, 0, 0, 0], atol=1e-7)
    # gl-matrix rotateX stores out[5] = c, out[6] = s, out[9] = -s, out[10] = c (column-major).
    e = tf.gl_elements(tf.rotate_x(tf.identity(), 0.3))
    assert (e[5], e[6], e[9], e[10]) == tuple(
        np.float32(v) for v in (math.cos(0.3), math.sin(0.3), -math.sin(0.3), math.cos(0.3))
    )


def test_pyrr_conventions_are_what_transforms_assumes():
    # pyrr's matrices are row-vector (p @ M) and its x rotation by a turns the other way.
    m = pyrr.matrix44.create_from_x_rotation(0.3)
    assert m[1, 2] == -math.sin(0.3)  # column convention Rx(0.3) has +sin at [2, 1]: transposed and negated
    assert list(pyrr.matrix44.create_from_translation([1, 2, 3])[3, :3]) == [1, 2, 3]


def test_view_at_t0_by_hand():
    m = frame_matrices(Camera(), Light(), (1200, 900), 0.0)
    # Hand-derived: V = T(0,-25,-60) Rx(-3.14/2) Rz(3.14/3); the model point (0, 0, 10) is
    # unchanged by Rz, then Rx and T move it.
    a = -3.14 / 2
    # Rx(a) (0, 0, z) = (0, -sin(a) z, cos(a) z)
    expected = np.array([0.0, -math.sin(a) * 10 - 25, math.cos(a) * 10 - 60, 1.0])
    np.testing.assert_allclose(m.view @ np.array([0, 0, 10, 1], np.float32), expected, atol=1e-5)
    # A model x-axis point: Rz(3.14/3) then Rx.
    b = 3.14 / 3
    x, y = math.cos(b), math.sin(b)
    expected = np.array([x, math.cos(a) * y - 25, math.sin(a) * y - 60, 1.0])
    np.testing.assert_allclose(m.view @ np.array([1, 0, 0, 1], np.float32), expected, atol=1e-5)
    assert m.view.dtype == np.float32
    np.testing.assert_array_equal(m.model_view, m.view)  # model is the identity


def test_view_rotates_about_model_z_over_time():
    m0 = frame_matrices(Camera(), Light(), (1200, 900), 0.0)
    m2 = frame_matrices(Camera(), Light(), (1200, 900), math.pi)  # Rz(pi/2) further
    p = np.array([0, 1, 0, 1], np.float32)
    # Rz(pi/2) takes (1,0,0) to (0,1,0): the t=pi frame sees y where t=0 sees... the image of x.
    np.testing.assert_allclose(m2.view @ np.array([1, 0, 0, 1], np.float32), m0.view @ p, atol=1e-5)


def test_skybox_quirk_zeroes_bottom_row_not_translation():
    cam, size, t = Camera(), (1200, 900), 1.0
    m = frame_matrices(cam, Light(), size, t)
    pv = tf.multiply(m.projection, m.skybox_view)
    e = tf.gl_elements(pv).copy()
    # P's bottom row is (0, 0, -1, 0), so P*V's is minus V's third row: (-sin(-t/2), 0, -cos(-t/2), 60).
    th = -t * cam.spin
    np.testing.assert_allclose(e[[3, 7, 11, 15]], [math.sin(th), 0, -math.cos(th), 60], atol=1e-6)
    e[[3, 7, 11]] = 0
    zeroed = tf.from_gl_elements(e)
    np.testing.assert_allclose(
        m.skybox_projection_view_inv.astype(np.float64) @ zeroed.astype(np.float64), np.eye(4), atol=1e-5
    )
    # Hand-derived: bottom row of the zeroed matrix is (0, 0, 0, -(-60)) = (0, 0, 0, 60).
    np.testing.assert_allclose(zeroed[3], [0, 0, 0, 60], atol=1e-5)
    # The translation column (elements 12-14) is untouched by the quirk.
    np.testing.assert_array_equal(e[12:15], tf.gl_elements(pv)[12:15])


def test_light_position_is_the_course_constant():
    lp = frame_matrices(Camera(), Light(), (1200, 900), 0.0).light_pos
    np.testing.assert_allclose(lp, [40 * math.sin(1), 40 * math.cos(1), 20, 1], rtol=1e-7)


def test_invert_returns_none_for_singular_like_gl_matrix():
    assert tf.invert(np.zeros((4, 4), np.float32)) is None
    m = tf.translate(tf.rotate_x(tf.identity(), 0.7), (1, 2, 3))
    np.testing.assert_allclose(tf.invert(m) @ m, np.eye(4), atol=1e-6)


def test_to_gl_is_column_major():
    m = tf.translate(tf.identity(), (7, 8, 9))
    assert list(np.frombuffer(tf.to_gl(m), np.float32)[12:15]) == [7, 8, 9]
