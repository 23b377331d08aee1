"""Mesh loading and the per-vertex data of EXERCISE.md, against hand-computed values."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vc10.core.mesh import ObjData, angle_between_deg, build_mesh, load_mesh, read_obj
from vc10.errors import AssetError

from .conftest import write_obj


def _finite(m):
    for name in ("positions", "uvs", "normals", "colors", "tangents", "bitangents"):
        arr = getattr(m, name)
        if arr is not None:
            assert np.isfinite(arr).all(), name
            assert arr.dtype == np.float32, name


def test_hand_computed_triangle(tmp_path):
    # a = (2,0,0), b = (0,3,0); UV edges ta = (1,0), tb = (0,1): M = I, T = a, B = b.
    path = write_obj(
        tmp_path / "t.obj", [(0, 0, 0), (2, 0, 0), (0, 3, 0)], [(0, 0), (1, 0), (0, 1)], [[(0, 0), (1, 1), (2, 2)]]
    )
    m = load_mesh(path)
    np.testing.assert_allclose(m.normals, [[0, 0, 1]] * 3)
    np.testing.assert_allclose(m.tangents, [[1, 0, 0]] * 3)
    np.testing.assert_allclose(m.bitangents, [[0, 1, 0]] * 3)
    assert m.stats["degenerate_uv_triangles"] == 0


def test_sheared_uvs_by_hand(tmp_path):
    # ta = (1, 0), tb = (1, 1): M = [[1, 1], [0, 1]], inverse [[1, -1], [0, 1]].
    # T = a*1 + b*0 = a = (1,0,0); B = a*(-1) + b*1 = (-1, 1, 0) -> Gram-Schmidt against n=(0,0,1): same.
    path = write_obj(
        tmp_path / "t.obj", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 0), (1, 0), (1, 1)], [[(0, 0), (1, 1), (2, 2)]]
    )
    m = load_mesh(path)
    np.testing.assert_allclose(m.tangents[0], [1, 0, 0], atol=1e-7)
    np.testing.assert_allclose(m.bitangents[0], np.array([-1, 1, 0]) / np.sqrt(2), atol=1e-7)


def test_mirrored_uvs_flip_the_tangent(tmp_path):
    path = write_obj(
        tmp_path / "t.obj", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(1, 0), (0, 0), (1, 1)], [[(0, 0), (1, 1), (2, 2)]]
    )
    m = load_mesh(path)
    np.testing.assert_allclose(m.tangents[0], [-1, 0, 0], atol=1e-7)
    np.testing.assert_allclose(m.bitangents[0], [0, 1, 0], atol=1e-7)


def test_degenerate_uv_quirk_uses_identity(tmp_path):
    # All three UVs equal: det = 0, gl-matrix leaves identity, so T = a and B = b (normalised,
    # then made orthogonal to n). a = (2, 0, 1), b = (0, 1, 0); n = normalize(a x b).
    pos = [(0, 0, 0), (2, 0, 1), (0, 1, 0)]
    path = write_obj(tmp_path / "t.obj", pos, [(0.5, 0.5)] * 3, [[(0, 0), (1, 1), (2, 2)]])
    m = load_mesh(path)
    a, b = np.array([2.0, 0, 1]), np.array([0.0, 1, 0])
    n = np.cross(a, b) / np.linalg.norm(np.cross(a, b))
    t = a / np.linalg.norm(a)
    t = t - n * (n @ t)
    bb = b - n * (n @ b)
    np.testing.assert_allclose(m.tangents[0], t / np.linalg.norm(t), atol=1e-6)
    np.testing.assert_allclose(m.bitangents[0], bb / np.linalg.norm(bb), atol=1e-6)
    assert m.stats["degenerate_uv_triangles"] == 1
    robust = load_mesh(path, mode="robust")
    np.testing.assert_array_equal(robust.tangents, 0)  # skipped, and zero stays zero (no NaN)
    _finite(robust)


def test_zero_area_triangle_gives_zero_not_nan(tmp_path):
    pos = [(0, 0, 0), (1, 0, 0), (2, 0, 0)]  # collinear
    path = write_obj(tmp_path / "t.obj", pos, [(0, 0), (1, 0), (0, 1)], [[(0, 0), (1, 1), (2, 2)]])
    for mode in ("solution", "template", "robust"):
        m = load_mesh(path, mode=mode)
        _finite(m)
        np.testing.assert_array_equal(m.normals, 0)
    assert load_mesh(path).stats["zero_area_triangles"] == 1


def test_template_acos_weight_nan_is_dropped(tmp_path):
    # |a.b| = 4 > 1: acos is NaN; the browser would spread NaN, vc10 drops the triangle's weight.
    pos = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 0, 1), (0.5, 0, 1), (0, 0.5, 1)]
    uvs = [(0, 0), (1, 0), (0, 1)]
    path = write_obj(tmp_path / "t.obj", pos, uvs, [[(0, 0), (1, 1), (2, 2)], [(3, 0), (4, 1), (5, 2)]])
    m = load_mesh(path, mode="template")
    _finite(m)
    assert m.stats["nan_weight_triangles"] == 1
    np.testing.assert_array_equal(m.normals[:3], 0)
    np.testing.assert_allclose(m.normals[3:], [[0, 0, 1]] * 3)  # acos(0) = pi/2 weight, normalised


def test_isolated_vertex_stays_zero():
    obj = ObjData(
        path=Path("mem.obj"),
        positions=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], float),
        uvs=np.array([[0, 0], [1, 0], [0, 1], [0, 0]], float),
        faces=np.array([[0, 1, 2]]),
    )
    m = build_mesh(obj)
    _finite(m)
    assert m.stats["isolated_vertices"] == 1
    np.testing.assert_array_equal(m.normals[3], 0)


def test_distinct_triples_become_distinct_vertices(tmp_path):
    # The same v/vt with two different vn: the course's loader makes two vertices.
    text = (
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvn 0 0 1\nvn 0 1 0\n"
        "f 1/1/1 2/2/1 3/3/1\nf 2/2/2 4/4/2 3/3/2\n"
    )
    (tmp_path / "q.obj").write_text(text)
    obj = read_obj(tmp_path / "q.obj")
    assert len(obj.positions) == 6
    assert obj.faces.tolist() == [[0, 1, 2], [3, 4, 5]]


def test_quads_are_fanned(tmp_path):
    (tmp_path / "q.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n"
    )
    assert read_obj(tmp_path / "q.obj").faces.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_vertex_colours_by_y(tmp_path):
    path = write_obj(
        tmp_path / "t.obj", [(0, -9, 0), (0, -8, 0), (0, 9, 0)], [(0, 0), (1, 0), (0, 1)], [[(0, 0), (1, 1), (2, 2)]]
    )
    np.testing.assert_array_equal(
        load_mesh(path).colors, np.array([[1, 0.25, 0.25, 1], [0.25, 1, 0.25, 1], [0.25, 0.25, 1, 1]], np.float32)
    )


@pytest.mark.parametrize(
    "text, problem",
    [
        ("", "is empty"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "contains no faces"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "no texture coordinate"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1//1 2//1 3//1\n", "no texture coordinate"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 9/1\n", "refers to vertices 9"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/2\n", "texture coordinates 2"),
        ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n", "vertex 1 has a NaN"),
        ("v 0 0\nf 1/1 1/1 1/1\n", "malformed 'v' line"),
        ("v 0 0 0\nvt 0 0\nf 1/1 1/1\n", "at least 3 corners"),
    ],
)
def test_bad_obj_is_named_and_explained(tmp_path, text, problem):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(AssetError) as err:
        read_obj(path)
    assert str(path) in str(err.value) and problem in str(err.value)


def test_missing_and_binary_obj(tmp_path):
    with pytest.raises(AssetError, match="no such mesh file"):
        read_obj(tmp_path / "nope.obj")
    (tmp_path / "bin.obj").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(AssetError, match="not a text OBJ"):
        read_obj(tmp_path / "bin.obj")


def test_no_tangents_when_not_asked(tmp_path):
    path = write_obj(
        tmp_path / "t.obj", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 0), (1, 0), (0, 1)], [[(0, 0), (1, 1), (2, 2)]]
    )
    m = load_mesh(path, tangents=False)
    assert m.tangents is None and m.bitangents is None and "degenerate_uv_triangles" not in m.stats


# --- the course's mesh -------------------------------------------------------------------------


def test_course_mesh_facts(exercise):
    obj = read_obj(exercise / "decorations.obj")
    m = build_mesh(obj)
    assert (m.vertex_count, m.triangle_count) == (10377, 19059)
    assert m.indices.dtype == np.uint16
    assert m.stats["degenerate_uv_triangles"] == 351  # EXERCISE.md's count, derived independently
    _finite(m)
    np.testing.assert_allclose(m.positions.min(0), [-7.01, -23.05, 4.95], atol=0.01)
    np.testing.assert_allclose(m.positions.max(0), [18.06, 23.58, 41.30], atol=0.01)
    np.testing.assert_allclose(m.uvs.min(0), [0.028, 0.029], atol=0.001)
    np.testing.assert_allclose(m.uvs.max(0), [0.969, 0.575], atol=0.001)
    counts = {tuple(c): n for c, n in zip(*np.unique(m.colors, axis=0, return_counts=True))}
    assert sorted(counts.values()) == [3459, 3459, 3459]
    lengths = np.linalg.norm(m.normals, axis=1)
    np.testing.assert_allclose(lengths, 1, atol=1e-6)
    # Tangent frames are orthogonal to the normal after Gram-Schmidt.
    assert np.abs(np.einsum("ij,ij->i", m.normals, m.tangents)).max() < 1e-5
    edges = np.linalg.norm(obj.positions[obj.faces[:, 1]] - obj.positions[obj.faces[:, 0]], axis=1)
    assert abs(np.median(edges) - 0.62) < 0.02


def test_course_mesh_modes_differ_as_documented(exercise):
    obj = read_obj(exercise / "decorations.obj")
    sol, tpl, rob = (build_mesh(obj, m) for m in ("solution", "template", "robust"))
    for m in (tpl, rob):
        _finite(m)
    assert tpl.stats["nan_weight_triangles"] == 0  # "this mesh happens never to reach" |a.b| > 1
    d_tpl = angle_between_deg(sol.normals, tpl.normals)
    d_rob = angle_between_deg(sol.normals, rob.normals)
    # Measured (docs/mesh.md): median 0.17 / 0.28 degrees; the modes are close but not equal.
    assert 0.05 < np.median(d_tpl) < 0.5 and 0.05 < np.median(d_rob) < 0.6
