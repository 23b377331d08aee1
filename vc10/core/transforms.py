"""gl-matrix's matrix operations, as the course's JavaScript performs them.

Matrices here are ordinary numpy arrays in column-vector convention (``M @ p``), dtype float32.
gl-matrix computes each operation in float64 (JavaScript numbers) from float32 inputs and rounds
to float32 when it stores into its ``Float32Array``; every function below does the same, so the
matrices match the browser's to the last bit in all but rare ties. :func:`to_gl` gives the
column-major order that ``uniformMatrix4fv`` uploads.

pyrr builds the elementary matrices. Its convention is row vectors (``p @ M``), so its
matrices are the transpose of ours, and its ``create_from_{x,y,z}_rotation(a)`` rotates by ``-a``
in column-vector convention; both facts are handled here once and tested against hand-derived
values in ``tests/test_transforms.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pyrr

Mat4 = np.ndarray

_F32 = np.float32
_F64 = np.float64


def _store(m: np.ndarray) -> Mat4:
    """Round to float32, as a store into gl-matrix's Float32Array does."""
    return np.asarray(m, dtype=_F64).astype(_F32)


def identity() -> Mat4:
    return np.eye(4, dtype=_F32)


def multiply(a: Mat4, b: Mat4) -> Mat4:
    """``mat4.multiply(out, a, b)``: out = a * b."""
    return _store(a.astype(_F64) @ b.astype(_F64))


def translate(a: Mat4, v: tuple[float, float, float]) -> Mat4:
    """``mat4.translate(out, a, v)``: out = a * T(v)."""
    t = pyrr.matrix44.create_from_translation(np.asarray(v, dtype=_F64), dtype=_F64).T
    return _store(a.astype(_F64) @ t)


def _rotation(axis: str, rad: float) -> np.ndarray:
    builder = {
        "x": pyrr.matrix44.create_from_x_rotation,
        "y": pyrr.matrix44.create_from_y_rotation,
        "z": pyrr.matrix44.create_from_z_rotation,
    }[axis]
    # pyrr's rotation by -rad, transposed into column-vector convention, is the rotation by rad.
    return builder(-float(rad), dtype=_F64).T


def rotate_x(a: Mat4, rad: float) -> Mat4:
    """``mat4.rotateX(out, a, rad)``: out = a * Rx(rad)."""
    return _store(a.astype(_F64) @ _rotation("x", rad))


def rotate_y(a: Mat4, rad: float) -> Mat4:
    """``mat4.rotateY(out, a, rad)``: out = a * Ry(rad)."""
    return _store(a.astype(_F64) @ _rotation("y", rad))


def rotate_z(a: Mat4, rad: float) -> Mat4:
    """``mat4.rotateZ(out, a, rad)``: out = a * Rz(rad)."""
    return _store(a.astype(_F64) @ _rotation("z", rad))


def perspective(fovy: float, aspect: float, near: float, far: float) -> Mat4:
    """``mat4.perspective(out, fovy, aspect, near, far)`` with a finite far plane.

    gl-matrix evaluates ``f = 1 / tan(fovy / 2)``, ``nf = 1 / (near - far)`` and stores
    ``f / aspect, f, (far + near) * nf, -1, 2 * far * near * nf``; the same expressions, in the
    same order, are used here (pyrr's builder takes degrees and rounds differently).
    """
    f = 1.0 / math.tan(fovy / 2.0)
    nf = 1.0 / (near - far)
    m = np.zeros((4, 4), dtype=_F64)
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) * nf
    m[3, 2] = -1.0
    m[2, 3] = 2.0 * far * near * nf
    return _store(m)


def invert(a: Mat4) -> Mat4 | None:
    """``mat4.invert``: the inverse, or ``None`` where gl-matrix returns null (det == 0)."""
    a64 = a.astype(_F64)
    if np.linalg.det(a64) == 0.0:
        return None
    return _store(np.linalg.inv(a64))


def transpose(a: Mat4) -> Mat4:
    return np.ascontiguousarray(a.T)


def to_gl(m: Mat4) -> bytes:
    """Column-major float32 bytes, the layout ``uniformMatrix4fv`` uploads."""
    return np.ascontiguousarray(m.astype(_F32).T).tobytes()


def gl_elements(m: Mat4) -> np.ndarray:
    """The 16 elements in gl-matrix's storage order (index 12-14 is the translation)."""
    return np.ascontiguousarray(m.T).reshape(16)


def from_gl_elements(e: np.ndarray) -> Mat4:
    return np.ascontiguousarray(np.asarray(e, dtype=_F32).reshape(4, 4).T)
