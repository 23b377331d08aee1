"""OBJ to vertex arrays, exactly as the course's loader and JavaScript build them.

numpy in, numpy out; no GL. The OBJ is read with the course loader's rule: every distinct
``v/vt/vn`` triple of the face list becomes its own vertex, in order of first appearance, and
faces keep their order (trimesh's OBJ loader merges by position or by position and UV, which
changes seams, so the triples are unpacked here). Normals, tangents, bitangents and colours follow
EXERCISE.md, quirks included, in float64, and are stored as float32. No NaN or Inf ever leaves
this module: :func:`build_mesh` checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vc10.core.scene import NORMAL_MODES, NormalMode
from vc10.errors import AssetError

MAX_OBJ_BYTES = 256 * 1024 * 1024


@dataclass(frozen=True)
class ObjData:
    """The unpacked OBJ: one row per distinct v/vt/vn triple, triangles in file order."""

    path: Path
    positions: np.ndarray  # (N, 3) float64
    uvs: np.ndarray  # (N, 2) float64
    faces: np.ndarray  # (M, 3) int64 indices into the vertex rows


@dataclass(frozen=True)
class MeshData:
    """Per-vertex arrays ready for upload (float32) and what was noticed building them."""

    positions: np.ndarray
    uvs: np.ndarray
    normals: np.ndarray
    colors: np.ndarray
    indices: np.ndarray  # (M, 3) uint16 where the vertex count allows, else uint32
    tangents: np.ndarray | None = None
    bitangents: np.ndarray | None = None
    stats: dict[str, int] = field(default_factory=dict)

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])


def _index(token: str, count: int, path: Path, lineno: int, what: str) -> int:
    try:
        i = int(token)
    except ValueError:
        raise AssetError(path, f"line {lineno}: face index {token!r} is not an integer") from None
    i = i - 1 if i > 0 else count + i  # OBJ is 1-based; negative indices count from the end
    if not 0 <= i < count or token == "0":
        raise AssetError(
            path, f"line {lineno}: face refers to {what} {token}, but only {count} {what} lines precede it"
        )
    return i


def read_obj(path: str | Path) -> ObjData:
    """Parse an OBJ with the course loader's vertex rule; raise :class:`AssetError` on bad input."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_OBJ_BYTES:
            raise AssetError(path, f"{size} bytes is more than the {MAX_OBJ_BYTES} an OBJ may have")
        text = path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise AssetError(path, "no such mesh file") from None
    except IsADirectoryError:
        raise AssetError(path, "is a folder, not an OBJ file") from None
    except UnicodeDecodeError as exc:
        raise AssetError(path, f"not a text OBJ file (byte {exc.start} is not UTF-8)") from None

    v: list[list[float]] = []
    vt: list[list[float]] = []
    nvn = 0
    keys: dict[tuple[int, int, int], int] = {}
    corner_v: list[int] = []
    corner_vt: list[int] = []
    tris: list[tuple[int, int, int]] = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        parts = raw.split("#", 1)[0].split()
        if not parts:
            continue
        tag = parts[0]
        try:
            if tag == "v":
                v.append([float(x) for x in parts[1:4]])
                if len(v[-1]) != 3:
                    raise ValueError
            elif tag == "vt":
                vt.append([float(x) for x in parts[1:3]] + [0.0] * (2 - len(parts[1:3])))
                if len(parts) < 2:
                    raise ValueError
            elif tag == "vn":
                nvn += 1
        except ValueError:
            raise AssetError(path, f"line {lineno}: malformed {tag!r} line: {raw.strip()!r}") from None
        if tag != "f":
            continue
        if len(parts) < 4:
            raise AssetError(path, f"line {lineno}: a face needs at least 3 corners")
        rows = []
        for corner in parts[1:]:
            fields = corner.split("/")
            if len(fields) < 2 or fields[1] == "":
                raise AssetError(
                    path,
                    f"line {lineno}: face corner {corner!r} has no texture "
                    "coordinate; the exercise needs UVs (vt) on every corner",
                )
            iv = _index(fields[0], len(v), path, lineno, "vertices")
            it = _index(fields[1], len(vt), path, lineno, "texture coordinates")
            ivn = _index(fields[2], nvn, path, lineno, "normals") if len(fields) > 2 and fields[2] else -1
            key = (iv, it, ivn)
            row = keys.get(key)
            if row is None:
                row = keys[key] = len(corner_v)
                corner_v.append(iv)
                corner_vt.append(it)
            rows.append(row)
        for k in range(1, len(rows) - 1):  # fan, as the course loader triangulates
            tris.append((rows[0], rows[k], rows[k + 1]))
    if not tris:
        raise AssetError(path, "contains no faces" if v else "is empty (no vertices, no faces)")
    positions = np.asarray(v, dtype=np.float64)[corner_v]
    uvs = np.asarray(vt, dtype=np.float64)[corner_vt]
    if not np.isfinite(positions).all():
        bad = int(np.argwhere(~np.isfinite(np.asarray(v))).flat[0] // 3 + 1)
        raise AssetError(path, f"vertex {bad} has a NaN or infinite coordinate")
    if not np.isfinite(uvs).all():
        raise AssetError(path, "a texture coordinate is NaN or infinite")
    return ObjData(path=path, positions=positions, uvs=uvs, faces=np.asarray(tris, dtype=np.int64))


def _normalize(v: np.ndarray) -> np.ndarray:
    """gl-matrix's ``vec3.normalize``: a zero vector stays zero, never NaN."""
    length2 = np.einsum("ij,ij->i", v, v)
    scale = np.zeros_like(length2)
    np.divide(1.0, np.sqrt(length2), out=scale, where=length2 > 0)
    return v * scale[:, None]


def _vertex_sum(n_vertices: int, faces: np.ndarray, per_face: np.ndarray) -> np.ndarray:
    out = np.zeros((n_vertices, 3), dtype=np.float64)
    for corner in range(3):
        np.add.at(out, faces[:, corner], per_face)
    return out


def vertex_colors(positions: np.ndarray) -> np.ndarray:
    """The course's colour by model-space y: red below -8, green below 9, else blue."""
    y = positions[:, 1]
    colors = np.empty((len(y), 4), dtype=np.float64)
    colors[:] = (0.25, 0.25, 1.0, 1.0)
    colors[y < 9] = (0.25, 1.0, 0.25, 1.0)
    colors[y < -8] = (1.0, 0.25, 0.25, 1.0)
    return colors


def face_normals(positions: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edges ``a = v1 - v0``, ``b = v2 - v0`` and the unit face normal (zero for zero area)."""
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    a, b = p1 - p0, p2 - p0
    return a, b, _normalize(np.cross(a, b))


def vertex_normals(obj: ObjData, mode: NormalMode, stats: dict[str, int]) -> np.ndarray:
    """Unit per-vertex normals: face normals summed with ``mode``'s weights, then normalised."""
    a, b, n = face_normals(obj.positions, obj.faces)
    stats["zero_area_triangles"] = int((~np.any(n, axis=1)).sum())
    if mode == "solution":
        weighted = n
    elif mode == "template":
        # acos of the dot of the unnormalised edges (a quirk, not an angle): NaN where |a.b| > 1.
        dot = np.einsum("ij,ij->i", a, b)
        with np.errstate(invalid="ignore"):
            w = np.arccos(dot)
        bad = ~np.isfinite(w)
        stats["nan_weight_triangles"] = int(bad.sum())
        w[bad] = 0.0  # the browser would spread NaN over the vertex; vc10 drops the triangle
        weighted = n * w[:, None]
    else:  # robust: weight by the true corner angle, trimesh's well-tested implementation
        import trimesh  # imported here: it costs ~0.7 s, and only robust mode needs it

        angles = trimesh.triangles.angles(obj.positions[obj.faces])
        angles = np.nan_to_num(angles, nan=0.0)
        return _normalize(
            trimesh.geometry.weighted_vertex_normals(len(obj.positions), obj.faces, n, angles, use_loop=False)
        )
    return _normalize(_vertex_sum(len(obj.positions), obj.faces, weighted))


def tangent_frames(
    obj: ObjData,
    normals: np.ndarray,
    mode: NormalMode,
    stats: dict[str, int],
    per_triangle: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Task 3a: per-vertex T and B, Gram-Schmidt against the normal, as the solution does.

    The 2x2 UV matrix is inverted as gl-matrix's ``mat2.invert`` does: from float32 UV edges,
    failing only at an exactly zero determinant, where the course leaves identity (T = a,
    B = b). ``robust`` mode skips those triangles instead. ``per_triangle`` replaces the
    formula's (T, B) of each triangle (a student's JavaScript, say); the framework's sums follow.
    """
    f = obj.faces
    p = obj.positions
    a, b = p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]
    uv32 = obj.uvs.astype(np.float32)
    ta = (uv32[f[:, 1]] - uv32[f[:, 0]]).astype(np.float64)
    tb = (uv32[f[:, 2]] - uv32[f[:, 0]]).astype(np.float64)
    det = ta[:, 0] * tb[:, 1] - tb[:, 0] * ta[:, 1]
    singular = det == 0.0
    stats["degenerate_uv_triangles"] = int(singular.sum())
    inv_det = np.divide(1.0, det, out=np.zeros_like(det), where=~singular)
    # inverse of M = [ta tb] (columns): [[tb.y, -tb.x], [-ta.y, ta.x]] / det
    i00, i01 = tb[:, 1] * inv_det, -tb[:, 0] * inv_det
    i10, i11 = -ta[:, 1] * inv_det, ta[:, 0] * inv_det
    if mode != "robust":
        i00, i01, i10, i11 = (
            np.where(singular, ident, m) for m, ident in ((i00, 1.0), (i01, 0.0), (i10, 0.0), (i11, 1.0))
        )
    t = _normalize(a * i00[:, None] + b * i10[:, None])
    bt = _normalize(a * i01[:, None] + b * i11[:, None])
    if mode == "robust":
        t[singular] = 0.0
        bt[singular] = 0.0
    if per_triangle is not None:
        t, bt = (np.asarray(v, dtype=np.float64).reshape(len(f), 3) for v in per_triangle)
    n_vertices = len(p)
    t_sum = _normalize(_vertex_sum(n_vertices, f, t))
    b_sum = _normalize(_vertex_sum(n_vertices, f, bt))
    t_ortho = _normalize(t_sum - normals * np.einsum("ij,ij->i", normals, t_sum)[:, None])
    b_ortho = _normalize(b_sum - normals * np.einsum("ij,ij->i", normals, b_sum)[:, None])
    return t_ortho, b_ortho


def build_mesh(
    obj: ObjData,
    mode: NormalMode = "solution",
    tangents: bool = True,
    per_triangle: tuple[np.ndarray, np.ndarray] | None = None,
) -> MeshData:
    """Vertex arrays for the exercise's shaders; ``tangents=False`` skips task 3a's work,
    ``per_triangle`` replaces its per-triangle (T, B) (see :func:`tangent_frames`)."""
    if mode not in NORMAL_MODES:
        raise ValueError(f"normal mode must be one of {NORMAL_MODES}, not {mode!r}")
    stats: dict[str, int] = {}
    normals = vertex_normals(obj, mode, stats)
    tang = bitang = None
    if tangents:
        tang, bitang = tangent_frames(obj, normals, mode, stats, per_triangle)
    n_vertices = len(obj.positions)
    used = np.zeros(n_vertices, dtype=bool)
    used[obj.faces.ravel()] = True
    stats["isolated_vertices"] = int((~used).sum())
    index_type = np.uint16 if n_vertices <= 65536 else np.uint32
    arrays = {
        "positions": obj.positions,
        "uvs": obj.uvs,
        "normals": normals,
        "colors": vertex_colors(obj.positions),
        "tangents": tang,
        "bitangents": bitang,
    }
    out: dict[str, np.ndarray | None] = {}
    for name, arr in arrays.items():
        if arr is None:
            out[name] = None
            continue
        arr32 = np.ascontiguousarray(arr, dtype=np.float32)
        if not np.isfinite(arr32).all():  # float32 overflow of huge coordinates, say
            raise AssetError(obj.path, f"{name} are not finite in float32 (coordinates too large?)")
        out[name] = arr32
    return MeshData(indices=np.ascontiguousarray(obj.faces, dtype=index_type), stats=stats, **out)  # type: ignore[arg-type]


def load_mesh(path: str | Path, mode: NormalMode = "solution", tangents: bool = True) -> MeshData:
    """:func:`read_obj` then :func:`build_mesh`."""
    return build_mesh(read_obj(path), mode=mode, tangents=tangents)


def angle_between_deg(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Per-row angle in degrees between two sets of unit vectors (0 where either is zero)."""
    dot = np.clip(np.einsum("ij,ij->i", u.astype(np.float64), v.astype(np.float64)), -1.0, 1.0)
    valid = np.any(u, axis=1) & np.any(v, axis=1)
    return np.where(valid, np.degrees(np.arccos(dot)), 0.0)
