"""GPU resources of one context: built on first use, cached, counted, released deliberately.

The cache uploads only what a scene's passes and its linked programs actually use (a sampler or
attribute the compiler optimised away builds nothing). Every creation is counted in
:attr:`ResourceCache.created`, which is how the tests prove that unused resources are never built.
CPU-side decoding (OBJ, PNG) is cached too, keyed by file identity, so edits are picked up.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import moderngl
import numpy as np

from .images import BLUE_TEXEL, CubeMap, load_cubemap, load_rgba
from .mesh import MeshData, read_obj, build_mesh
from .shaders import ShaderSource, compile_program

GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F

# attribute -> (MeshData field, moderngl format)
BAUBLE_ATTRIBUTES: dict[str, tuple[str, str]] = {
    "aVertexPosition": ("positions", "3f"),
    "aVertexColor": ("colors", "4f"),
    "aVertexNormal": ("normals", "3f"),
    "aVertexTangent": ("tangents", "3f"),
    "aVertexBitangent": ("bitangents", "3f"),
    "aTextureCoord": ("uvs", "2f"),
}


def file_key(path: Path) -> tuple[str, int, int]:
    """Identity of a file's current content: resolved path, size, mtime."""
    try:
        st = path.stat()
    except FileNotFoundError:
        return (str(path), -1, -1)  # the loader then says what is missing
    return (str(path.resolve()), st.st_size, st.st_mtime_ns)


def folder_key(path: Path) -> tuple:
    return (str(path.resolve()),) + tuple(
        file_key(p)[1:] for p in sorted(path.iterdir()) if p.is_file())


@dataclass
class MeshBuffers:
    """The uploaded vertex buffers of one mesh, one buffer per attribute actually used."""

    data: MeshData
    buffers: dict[str, moderngl.Buffer]
    index_buffer: moderngl.Buffer
    vaos: dict[int, moderngl.VertexArray] = field(default_factory=dict)


class ResourceCache:
    """Owns every GL object vc10 makes on ``ctx``; ``release()`` frees them all."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.created: Counter[str] = Counter()
        self.bytes = 0  # GPU memory asked for: textures (with mip chains), buffers
        self._programs: dict[tuple[str, str], moderngl.Program] = {}
        self._textures: dict[tuple, moderngl.Texture] = {}
        self._cubes: dict[tuple, moderngl.TextureCube] = {}
        self._meshes: dict[tuple, MeshBuffers] = {}
        self._objs: dict[tuple, Any] = {}
        self._misc: dict[str, Any] = {}
        with ctx:
            ctx.enable_direct(GL_TEXTURE_CUBE_MAP_SEAMLESS)  # WebGL (ES 3 / Vulkan) is seamless

    # -- programs --------------------------------------------------------------------------
    def program(self, vertex: ShaderSource, fragment: ShaderSource) -> moderngl.Program:
        """Compile once per (vertex, fragment) text; later calls reuse the program."""
        key = (vertex.digest + vertex.label, fragment.digest + fragment.label)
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
        rgba = BLUE_TEXEL if path is None else load_rgba(path)
        h, w = rgba.shape[:2]
        with self.ctx:
            tex = self.ctx.texture((w, h), 4, rgba.tobytes())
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
        faces: CubeMap = load_cubemap(folder)
        with self.ctx:
            cube = self.ctx.texture_cube((faces.size, faces.size), 4, b"".join(f.tobytes() for f in faces.faces))
            cube.build_mipmaps()
            cube.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        self.bytes += sum(f.nbytes for f in faces.faces) * 4 // 3
        self.created["cubemap"] += 1
        self.created["mipmaps"] += 1
        self._cubes[key] = cube
        return cube

    # -- meshes ----------------------------------------------------------------------------
    def mesh(self, path: Path, mode: str, attributes: frozenset[str],
             tangent_frames: Path | None = None) -> MeshBuffers:
        """Vertex buffers for the attributes a program uses; tangents only if it uses them
        (from ``tangent_frames``' per-triangle vectors where given)."""
        tangents = bool({"aVertexTangent", "aVertexBitangent"} & attributes)
        override = tangent_frames if tangents else None
        key = (file_key(path), mode, tangents, file_key(override) if override else None)
        mb = self._meshes.get(key)
        if mb is not None:
            missing = [a for a in attributes if a not in mb.buffers]
            if not missing:
                return mb
        else:
            obj_key = file_key(path)
            obj = self._objs.get(obj_key)
            if obj is None:
                obj = self._objs[obj_key] = read_obj(path)
            per_triangle = None
            if override is not None:
                with np.load(override) as frames:
                    per_triangle = (frames["tang"], frames["bitang"])
            data = build_mesh(obj, mode=mode, tangents=tangents, per_triangle=per_triangle)  # type: ignore[arg-type]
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
                field_name, _ = BAUBLE_ATTRIBUTES[name]
                mb.buffers[name] = self.ctx.buffer(getattr(mb.data, field_name).tobytes())
                self.created["buffer"] += 1
                self.bytes += getattr(mb.data, field_name).nbytes
        return mb

    def mesh_vao(self, mb: MeshBuffers, prog: moderngl.Program,
                 attributes: frozenset[str]) -> moderngl.VertexArray:
        vao = mb.vaos.get(id(prog))
        if vao is None:
            content = [(mb.buffers[a], BAUBLE_ATTRIBUTES[a][1], a) for a in sorted(attributes)]
            size = mb.data.indices.dtype.itemsize
            with self.ctx:
                vao = self.ctx.vertex_array(prog, content, index_buffer=mb.index_buffer,
                                            index_element_size=size)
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
            for obj in [*self._programs.values(), *self._textures.values(), *self._cubes.values()]:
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
