"""GPU resources of one context: built on first use, cached, counted, released deliberately.

The cache uploads only what a scene's passes and its linked programs actually use (a sampler or
attribute the compiler optimised away builds nothing). Every creation is counted in
:attr:`ResourceCache.created`, which is how the tests prove that unused resources are never built.
CPU-side decoding (OBJ, PNG) is cached too, keyed by file identity, so edits are picked up; with
an :class:`~vc10.core.diskcache.AssetCache` the decoded arrays (and the cube map's mip chain, as this
driver built it) also survive the process, so a fresh grading child skips the decoding.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import moderngl
import numpy as np

from vc10.core.diskcache import AssetCache
from vc10.core.images import BLUE_TEXEL, load_cubemap, load_rgba
from vc10.core.mesh import MeshData, ObjData, build_mesh, read_obj
from vc10.core.scene import CUBE_FACES
from vc10.core.shaders import ShaderSource, compile_program
from vc10.exercise.model import Attribute

GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F
MESH_ARRAYS = ("positions", "uvs", "normals", "colors", "indices", "tangents", "bitangents")


_MISSING = (-1, -1, -1, -1, -1)  # a file not there: the loader then says what is missing


def file_key(path: Path) -> tuple[int, ...]:
    """Identity of a file's current content, from one stat (which follows links): the file
    itself (device, inode) and its size, mtime and ctime. No ``resolve()``: that walks every
    component of the path (a dozen lstat calls), for each texture of every render."""
    try:
        return _stat_key(os.stat(path))
    except FileNotFoundError:
        return _MISSING


def _stat_key(st: os.stat_result) -> tuple[int, ...]:
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)


def _entry_key(entry: os.DirEntry) -> tuple[int, ...]:
    """:func:`file_key` of a listed file, from its entry (whose stat follows links, as file_key's does)."""
    try:
        return _stat_key(entry.stat())
    except FileNotFoundError:
        return _MISSING


def folder_key(path: Path) -> tuple:
    """Identity of a folder's files (a cube map's faces): each one's :func:`file_key`, by name
    (from the listing's own entries: a render looks its cube map up by this key)."""
    with os.scandir(path) as entries:
        return tuple(sorted((e.name, _entry_key(e)) for e in entries if e.is_file()))


@dataclass
class MeshBuffers:
    """The uploaded vertex buffers of one mesh, one buffer per attribute actually used."""

    data: MeshData
    buffers: dict[str, moderngl.Buffer]
    index_buffer: moderngl.Buffer
    vaos: dict[int, moderngl.VertexArray] = field(default_factory=dict)


class _GL:
    """The few GL entry points moderngl does not wrap (a cube map's mip levels), from EGL."""

    def __init__(self) -> None:
        import ctypes

        egl = ctypes.CDLL("libEGL.so.1")
        egl.eglGetProcAddress.restype = ctypes.c_void_p
        egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        u, i, p = ctypes.c_uint, ctypes.c_int, ctypes.c_void_p

        def fn(name: str, *args: Any) -> Any:
            addr = egl.eglGetProcAddress(name.encode())
            if not addr:
                raise OSError(f"{name} not found")
            return ctypes.CFUNCTYPE(None, *args)(addr)

        self.bind_texture = fn("glBindTexture", u, u)
        self.get_tex_image = fn("glGetTexImage", u, i, u, u, p)
        self.tex_image_2d = fn("glTexImage2D", u, i, i, i, i, i, u, u, p)
        self.tex_parameteri = fn("glTexParameteri", u, u, i)


GL_TEXTURE_CUBE_MAP, GL_TEXTURE_CUBE_MAP_POSITIVE_X, GL_TEXTURE_MAX_LEVEL = 0x8513, 0x8515, 0x813D
GL_RGBA, GL_RGBA8, GL_UNSIGNED_BYTE = 0x1908, 0x8058, 0x1401


class ResourceCache:
    """Owns every GL object vc10 makes on ``ctx``; ``release()`` frees them all."""

    def __init__(self, ctx: moderngl.Context, disk: AssetCache | None = None) -> None:
        self.ctx = ctx
        self.disk = disk
        self.created: Counter[str] = Counter()
        self.bytes = 0  # GPU memory asked for: textures (with mip chains), buffers
        self._programs: dict[tuple[str, str, Hashable], moderngl.Program] = {}
        self._textures: dict[tuple, moderngl.Texture] = {}
        self._cubes: dict[tuple, moderngl.TextureCube] = {}
        self._meshes: dict[tuple, MeshBuffers] = {}
        self._objs: dict[tuple, Any] = {}
        self._misc: dict[str, Any] = {}
        with ctx:
            ctx.enable_direct(GL_TEXTURE_CUBE_MAP_SEAMLESS)  # WebGL (ES 3 / Vulkan) is seamless

    # -- programs --------------------------------------------------------------------------
    def program(self, vertex: ShaderSource, fragment: ShaderSource, owner: Hashable = None) -> moderngl.Program:
        """Compile once per (vertex, fragment) text and ``owner`` (the exercise: a uniform keeps
        the value it was last given, so two exercises never share a program); later calls reuse it."""
        key = (vertex.digest + vertex.label, fragment.digest + fragment.label, owner)
        prog = self._programs.get(key)
        if prog is None:
            prog = self._programs[key] = compile_program(self.ctx, vertex, fragment)
            self.created["program"] += 1
        return prog

    # -- textures --------------------------------------------------------------------------
    def texture2d(self, path: Path | None, mipmaps: bool = False) -> moderngl.Texture:
        """A 2D texture as the course sets it: LINEAR/LINEAR, CLAMP_TO_EDGE, no flip.

        ``path=None`` gives the browser's placeholder, one opaque blue texel. The course
        generates mipmaps and then sets MIN_FILTER to LINEAR, so they are never sampled: vc10
        builds them only when asked (``mipmaps=True`` also selects trilinear filtering).
        """
        key = ("blue",) if path is None else (file_key(path), mipmaps)
        tex = self._textures.get(key)
        if tex is not None:
            return tex
        rgba = BLUE_TEXEL if path is None else self.decoded(path)
        h, w = rgba.shape[:2]
        with self.ctx:
            tex = self.ctx.texture((w, h), 4, np.ascontiguousarray(rgba))  # a mapped cache entry: no copy
            tex.repeat_x = tex.repeat_y = False
            self.bytes += rgba.nbytes
            if mipmaps:
                tex.build_mipmaps()
                self.created["mipmaps"] += 1
                self.bytes += rgba.nbytes // 3
                tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            else:
                tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.created["texture2d"] += 1
        self._textures[key] = tex
        return tex

    def cubemap(self, folder: Path) -> moderngl.TextureCube:
        """The cube map, faces +X..-Z top row first, mipmapped, LINEAR_MIPMAP_LINEAR / LINEAR."""
        key = folder_key(folder)
        cube = self._cubes.get(key)
        if cube is not None:
            return cube
        levels = self._cube_levels(folder)
        size = levels[0][0].shape[0]
        with self.ctx:
            if len(levels) > 1:  # from the disk cache: every level straight from the mapped entry
                cube = self.ctx.texture_cube((size, size), 4, None)
                self._upload_levels(cube, levels)
            else:
                cube = self.ctx.texture_cube((size, size), 4, b"".join(f.tobytes() for f in levels[0]))
                cube.build_mipmaps()
                if self.disk is not None:
                    self._store_levels(folder, cube, size)
            cube.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        self.bytes += sum(f.nbytes for f in levels[0]) * 4 // 3
        self.created["cubemap"] += 1
        self.created["mipmaps"] += 1
        self._cubes[key] = cube
        return cube

    def decoded(self, path: Path) -> np.ndarray:
        """The image at ``path`` as (H, W, 4) uint8, from the disk cache where it holds it."""
        if self.disk is None:
            return load_rgba(path)
        return self.disk.arrays("rgba8", [path], "", lambda: {"rgba": load_rgba(path)})["rgba"]

    def _renderer_id(self) -> str:
        return f"{self.ctx.info.get('GL_RENDERER', '?')} | {self.ctx.info.get('GL_VERSION', '?')}"

    def _cube_inputs(self, folder: Path) -> list[Path]:
        return [p for name in CUBE_FACES for p in sorted(folder.glob(f"{name}.*")) if p.is_file()]

    def _cube_levels(self, folder: Path) -> list[list[np.ndarray]]:
        """The faces, and, where the disk cache holds them for this driver, every mip level.

        The levels are the ones this driver's ``build_mipmaps`` made (read back once), so an
        upload of them is pixel-identical to building them again."""
        if self.disk is not None:
            inputs = self._cube_inputs(folder)
            found = self.disk.get("cube-mips", inputs, self._renderer_id())
            if found is not None:
                n = len(found) // 6
                return [[found[f"l{lvl}f{f}"] for f in range(6)] for lvl in range(n)]
            faces = self.disk.arrays(
                "cube-faces", inputs, "", lambda: {f"f{i}": a for i, a in enumerate(load_cubemap(folder).faces)}
            )
            return [[faces[f"f{i}"] for i in range(6)]]
        return [list(load_cubemap(folder).faces)]

    def _store_levels(self, folder: Path, cube: moderngl.TextureCube, size: int) -> None:
        try:
            gl = _GL()
        except OSError:
            return
        arrays = {}
        gl.bind_texture(GL_TEXTURE_CUBE_MAP, cube.glo)
        for lvl in range(size.bit_length()):
            n = max(1, size >> lvl)
            for f in range(6):
                buf = np.empty((n, n, 4), np.uint8)
                gl.get_tex_image(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, lvl, GL_RGBA, GL_UNSIGNED_BYTE, buf.ctypes.data)
                arrays[f"l{lvl}f{f}"] = buf
        assert self.disk is not None
        self.disk.put("cube-mips", self._cube_inputs(folder), self._renderer_id(), arrays)

    def _upload_levels(self, cube: moderngl.TextureCube, levels: list[list[np.ndarray]]) -> None:
        gl = _GL()
        gl.bind_texture(GL_TEXTURE_CUBE_MAP, cube.glo)
        for lvl in range(len(levels)):
            for f, face in enumerate(levels[lvl]):
                n = face.shape[0]
                gl.tex_image_2d(
                    GL_TEXTURE_CUBE_MAP_POSITIVE_X + f,
                    lvl,
                    GL_RGBA8,
                    n,
                    n,
                    0,
                    GL_RGBA,
                    GL_UNSIGNED_BYTE,
                    np.ascontiguousarray(face).ctypes.data,
                )
        gl.tex_parameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, len(levels) - 1)
        self.created["mip levels uploaded"] += 1

    # -- meshes ----------------------------------------------------------------------------
    def obj(self, path: Path) -> ObjData:
        """The parsed OBJ (course loader's vertex rule), once per file content."""
        key = file_key(path)
        obj = self._objs.get(key)
        if obj is None:
            if self.disk is None:
                obj = read_obj(path)
            else:

                def parse() -> dict[str, np.ndarray]:
                    o = read_obj(path)
                    return {"positions": o.positions, "uvs": o.uvs, "faces": o.faces}

                a = self.disk.arrays("obj", [path], "", parse)
                obj = ObjData(path=path, positions=a["positions"], uvs=a["uvs"], faces=a["faces"])
            self._objs[key] = obj
        return obj

    def mesh(
        self, path: Path, mode: str, attributes: dict[str, Attribute], tangent_frames: Path | None = None
    ) -> MeshBuffers:
        """Vertex buffers for the attributes a program uses (name -> the exercise's
        :class:`~vc10.exercise.model.Attribute`); tangents only if it uses them (from
        ``tangent_frames``' per-triangle vectors where given)."""
        tangents = any(a.source in ("tangents", "bitangents") for a in attributes.values())
        override = tangent_frames if tangents else None
        key = (file_key(path), mode, tangents, file_key(override) if override else None)
        mb = self._meshes.get(key)
        if mb is not None:
            missing = [a for a in attributes if a not in mb.buffers]
            if not missing:
                return mb
        else:
            data = self._built(path, mode, tangents, override)
            if tangents:
                self.created["tangent_frames"] += 1
            with self.ctx:
                ibo = self.ctx.buffer(data.indices.tobytes())
            self.created["buffer"] += 1
            self.bytes += data.indices.nbytes
            mb = self._meshes[key] = MeshBuffers(data=data, buffers={}, index_buffer=ibo)
            missing = sorted(attributes)
        with self.ctx:
            for name in missing:
                field_name = attributes[name].source
                mb.buffers[name] = self.ctx.buffer(getattr(mb.data, field_name).tobytes())
                self.created["buffer"] += 1
                self.bytes += getattr(mb.data, field_name).nbytes
        return mb

    def _built(self, path: Path, mode: str, tangents: bool, override: Path | None) -> MeshData:
        """The vertex arrays of ``path`` (normals, tangent frames), from the disk cache where it
        holds them for this mode; a student's own tangent frames (``override``) are built fresh."""

        def build() -> MeshData:
            per_triangle = None
            if override is not None:
                with np.load(override) as frames:
                    per_triangle = (frames["tang"], frames["bitang"])
            return build_mesh(self.obj(path), mode=mode, tangents=tangents, per_triangle=per_triangle)  # type: ignore[arg-type]

        if self.disk is None or override is not None:
            return build()

        def arrays() -> dict[str, np.ndarray]:
            data = build()
            out = {f: getattr(data, f) for f in MESH_ARRAYS if getattr(data, f) is not None}
            out["stats"] = np.frombuffer(json.dumps(data.stats).encode(), np.uint8)
            return out

        found = self.disk.arrays("mesh", [path], f"{mode}:{tangents}", arrays)
        return MeshData(
            **{f: found[f] for f in MESH_ARRAYS if f in found},
            stats=json.loads(found["stats"].tobytes()),
        )

    def mesh_vao(
        self, mb: MeshBuffers, prog: moderngl.Program, attributes: dict[str, Attribute]
    ) -> moderngl.VertexArray:
        vao = mb.vaos.get(id(prog))
        if vao is None:
            content = [(mb.buffers[a], attributes[a].format, a) for a in sorted(attributes)]
            size = mb.data.indices.dtype.itemsize
            with self.ctx:
                vao = self.ctx.vertex_array(prog, content, index_buffer=mb.index_buffer, index_element_size=size)
            self.created["vao"] += 1
            mb.vaos[id(prog)] = vao
        return vao

    # -- anything else small (the skybox strip, framebuffers) ----------------------------------
    def get(self, key: str, make: Callable[[], Any], kind: str) -> Any:
        obj = self._misc.get(key)
        if obj is None:
            with self.ctx:
                obj = self._misc[key] = make()
            self.created[kind] += 1
        return obj

    def release(self) -> None:
        """Release every GL object this cache made (the context stays)."""
        with self.ctx:
            # Bind framebuffer 0 first: moderngl re-binds its current framebuffer later, and
            # binding a deleted one is GL_INVALID_OPERATION.
            self.ctx.detect_framebuffer(0).use()
            for mb in self._meshes.values():
                for vao in mb.vaos.values():
                    vao.release()
                for buf in mb.buffers.values():
                    buf.release()
                mb.index_buffer.release()
            owned: list[moderngl.Program | moderngl.Texture | moderngl.TextureCube] = [
                *self._programs.values(),
                *self._textures.values(),
                *self._cubes.values(),
            ]
            for obj in owned:
                obj.release()
            for obj in self._misc.values():
                for part in obj if isinstance(obj, tuple) else (obj,):
                    if hasattr(part, "release"):
                        part.release()
        self._programs.clear()
        self._textures.clear()
        self._cubes.clear()
        self._meshes.clear()
        self._misc.clear()
        self._objs.clear()


def active_names(prog: moderngl.Program) -> frozenset[str]:
    """Attributes and uniforms the linked program really uses."""
    return frozenset(name for name in prog)


def strip_vertices() -> np.ndarray:
    """The course's skybox strip: (-1,1) (1,-1) (-1,-1) (-1,1) (1,-1) (1,1)."""
    return np.array([-1, 1, 1, -1, -1, -1, -1, 1, 1, -1, 1, 1], dtype=np.float32)
