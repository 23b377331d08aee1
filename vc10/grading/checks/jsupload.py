"""Task 3a judged by what the page draws with: the tangents it uploads, against the solution's.

A whole file's verdict is its page's upload (aVertexTangent / aVertexBitangent) against the course
solution's region run in the same page, or, where that cannot run, the course template's sums of
the formula's tangents in float64; the per-triangle verdict (``vc10.grading.checks.jstask``)
explains a failure. A region alone is judged per triangle only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vc10.grading.checks.jsrun import RegionRun
from vc10.grading.checks.jstask import TangentInputs, TangentVerdict, judge


def _normalize(v: np.ndarray) -> np.ndarray:
    """gl-matrix 2.8.1's vec3.normalize in place: a zero (or NaN) vector is left as it is."""
    with np.errstate(invalid="ignore", divide="ignore"):
        length2 = np.einsum("ij,ij->i", v, v)
        return np.where((length2 > 0)[:, None], v / np.sqrt(np.where(length2 > 0, length2, 1.0))[:, None], v)


@dataclass(frozen=True)
class PageUpload:
    """What the course solution's page uploads for aVertexTangent / aVertexBitangent, and the
    vertices where that is decided (:func:`upload_of`)."""

    tang: np.ndarray  # (V, 3)
    bitang: np.ndarray
    decided: np.ndarray  # (V,) bool


def upload_of(tang: np.ndarray, bitang: np.ndarray, faces: np.ndarray, inp: TangentInputs) -> PageUpload:
    """A page's uploaded tangents as the reference (the solution's region run in the student's
    page). Undecided: the vertices of triangles with degenerate UVs (no tangent exists) or with
    zero area (v1 = v2, a pole of a sphere: the formula's m0 a + m1 b cancels, and what is left
    is float32 rounding, which another order of the same operations, `vec3.scaleAndAdd`, rounds
    to another unit vector)."""
    decided = np.isfinite(tang).all(axis=1) & np.isfinite(bitang).all(axis=1)
    decided[faces[inp.singular | inp.flat].ravel()] = False
    return PageUpload(tang, bitang, decided)


def page_upload(positions: np.ndarray, faces: np.ndarray, inp: TangentInputs) -> PageUpload:
    """The course template's sums over each vertex's triangles (normals weighted by its
    ``acos(dot(a, b))``), normalised and made orthogonal to the vertex normal (EXERCISE.md, "Mesh
    and per-vertex data"), of the formula's tangents, in float64: the reference where the
    solution's region cannot be run in the student's page, and the tests' independent one."""
    v = len(positions)
    with np.errstate(invalid="ignore"):
        weight = np.arccos(np.einsum("ij,ij->i", inp.a, inp.b))  # the page's Math.acos(vec3.dot(a, b))
    sums = [np.zeros((v, 3)) for _ in range(3)]
    for k in range(3):
        for total, per in zip(sums, (inp.n * weight[:, None], inp.tang, inp.bitang), strict=True):
            np.add.at(total, faces[:, k], per)
    n, t, b = (_normalize(x) for x in sums)
    t = _normalize(t - n * np.einsum("ij,ij->i", n, t)[:, None])
    b = _normalize(b - n * np.einsum("ij,ij->i", n, b)[:, None])
    return upload_of(t, b, faces, inp)


UPLOAD_TOLERANCE = 1e-4
"""Per component of the uploaded unit vectors: float32 sums of up to a vertex's triangles'
unit tangents, three normalisations and a projection, against float64."""


@dataclass(frozen=True)
class UploadVerdict:
    passed: bool
    share_ok: float  # of the decided vertices
    worst: int | None  # a vertex where the upload differs most


def judge_upload(tang: np.ndarray | None, bitang: np.ndarray | None, expected: PageUpload) -> UploadVerdict:
    """Whether the page draws with the solution's tangents: every decided vertex within
    :data:`UPLOAD_TOLERANCE` (a buffer missing or of the wrong length draws nothing right)."""
    if tang is None or bitang is None or tang.shape != expected.tang.shape or bitang.shape != expected.bitang.shape:
        return UploadVerdict(False, 0.0, None)
    with np.errstate(invalid="ignore"):
        err = np.maximum(np.abs(tang - expected.tang).max(axis=1), np.abs(bitang - expected.bitang).max(axis=1))
    err = np.where(np.isnan(err), np.inf, err)[expected.decided]
    ok = err <= UPLOAD_TOLERANCE
    share = float(ok.mean()) if len(ok) else 1.0
    worst = None if ok.all() else int(np.flatnonzero(expected.decided)[int(np.argmax(err))])
    return UploadVerdict(bool(ok.all()), share, worst)


@dataclass(frozen=True)
class PageVerdict:
    """The tangent task's verdict: a whole file's by what its page uploads (the region's own
    tangents explain a failure); a region alone's by its tangents per triangle."""

    passed: bool
    triangles: TangentVerdict
    upload: UploadVerdict | None  # None: a region alone


def page_verdict(run: RegionRun, inp: TangentInputs, expected: PageUpload | None) -> PageVerdict:
    v = judge(*run.pair, inp, run.recorded)
    if run.page is None or expected is None:
        return PageVerdict(v.passed, v, None)
    up = judge_upload(run.page.uploaded_tang, run.page.uploaded_bitang, expected)
    return PageVerdict(up.passed, v, up)
