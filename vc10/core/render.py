"""Draw the course's passes, in its order and state, into an offscreen framebuffer.

One frame: clear to opaque black, depth test LEQUAL; baubles (indexed triangles), then the
skybox strip at depth 1, so it fills only where no bauble is. Multisampled targets are resolved
with ``copy_framebuffer``; the result is read back once into a preallocated buffer and flipped
once, so callers get an (H, W, 4) array with the origin at the top left.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import moderngl
import numpy as np

from vc10.core import transforms as tf
from vc10.core.diskcache import AssetCache
from vc10.core.gpu import ResourceCache, active_names, file_key, strip_vertices
from vc10.core.options import AA_MODES, FORMATS, Format
from vc10.core.scene import FrameMatrices, Scene, frame_matrices
from vc10.core.shaders import ShaderSource, check_interface, load_shader
from vc10.errors import SceneError
from vc10.exercise.model import Exercise, Sampler, Uniform

AAMode = Literal["none", "msaa2", "msaa4", "ssaa2", "ssaa3"]
Window = tuple[int, int, int, int]
"""A box of a frame: x, y, width, height, in pixels, origin at the top left."""

CLEAR = (0.0, 0.0, 0.0, 1.0)  # the course's clear colour: every pixel no pass writes
# A footprint draw's fragment shader: every fragment of the pass's triangles, one colour.
FOOTPRINT_FRAGMENT = ShaderSource("void main() { gl_FragColor = vec4(1.0); }\n", "vc10-footprint.frag")
FOOTPRINT_MARGIN = 2
"""Pixels added to a footprint on every side: the footprint's program and a subject's compute the
same vertex shader's positions, but are two compilations of it."""


@dataclass(frozen=True)
class RenderOptions:
    """How to rasterise: antialiasing, framebuffer format, 2D texture filtering."""

    aa: AAMode = "none"
    format: Format = "rgba8"
    trilinear: bool = False  # the course: LINEAR, no mipmaps; True: mipmapped LINEAR_MIPMAP_LINEAR

    def __post_init__(self) -> None:
        if self.aa not in AA_MODES:
            raise SceneError(f"antialiasing must be one of {', '.join(AA_MODES)}, not {self.aa!r}")
        if self.format not in FORMATS:
            raise SceneError(f"format must be one of {', '.join(FORMATS)}, not {self.format!r}")


class _Target:
    """Framebuffer(s) for one size, sample count and format, plus the readback buffer."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], samples: int, fmt: str) -> None:
        dtype = "f1" if fmt == "rgba8" else "f4"
        self.dtype = dtype
        self.size = size
        self._objects: list = []
        color = ctx.renderbuffer(size, 4, samples=samples, dtype=dtype)
        depth = ctx.depth_renderbuffer(size, samples=samples)
        self.draw = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        self._objects += [color, depth, self.draw]
        if samples > 0:
            resolved = ctx.renderbuffer(size, 4, dtype=dtype)
            self.read = ctx.framebuffer(color_attachments=[resolved])
            self._objects += [resolved, self.read]
        else:
            self.read = self.draw
        w, h = size
        self.buffer = np.empty((h, w, 4), dtype=np.uint8 if fmt == "rgba8" else np.float32)

    def release(self) -> None:
        for obj in reversed(self._objects):
            obj.release()


class Renderer:
    """Renders scenes on one context. Programs, assets and targets are cached across frames."""

    def __init__(
        self, ctx: moderngl.Context, cache: ResourceCache | None = None, disk: AssetCache | None = None
    ) -> None:
        self.ctx = ctx
        self.cache = cache or ResourceCache(ctx, disk)
        self._owns_cache = cache is None
        self._sources: dict[tuple, ShaderSource] = {}
        self._mats: dict[tuple, FrameMatrices] = {}
        self.warnings: list[str] = []

    # -- sources -----------------------------------------------------------------------------
    def _source(self, path: Path | str | None, role: str, exercise: Exercise) -> ShaderSource:
        """The shader at ``path``, read again only when the file changed (interface checked once)."""
        if path is None:
            raise SceneError(f"the scene names no {role} shader")
        key = (role, file_key(Path(path)), exercise)
        src = self._sources.get(key)
        if src is None:
            src = load_shader(path)
            for w in check_interface(src, role, exercise):
                if w not in self.warnings:
                    self.warnings.append(w)
            self._sources[key] = src
        return src

    def bauble_program(self, scene: Scene) -> moderngl.Program:
        ex = scene.exercise
        return self.cache.program(
            self._source(scene.vertex_shader, ex.vertex_role, ex),
            self._source(scene.fragment_shader, ex.fragment_role, ex),
            ex,
        )

    def skybox_program(self, scene: Scene) -> moderngl.Program:
        ex = scene.exercise
        vertex, fragment = ex.roles(ex.skybox_pass)
        return self.cache.program(
            self._source(scene.skybox_vertex_shader, vertex, ex),
            self._source(scene.skybox_fragment_shader, fragment, ex),
            ex,
        )

    # -- frames ------------------------------------------------------------------------------
    def _matrices(self, scene: Scene, t: float) -> FrameMatrices:
        """The frame's matrices, made once per camera, light, size and time: a grade draws a
        dozen programs at the same three times (pyrr's calls, about 1 ms a render). Read-only,
        so no draw can change another's."""
        key = (scene.camera, scene.light, scene.size, t, math.copysign(1.0, t))  # -0.0 is a time of its own
        mats = self._mats.get(key)
        if mats is None:
            if len(self._mats) >= 64:  # an animation's frames: each time once
                self._mats.clear()
            mats = frame_matrices(scene.camera, scene.light, scene.size, t)
            for value in vars(mats).values():
                if isinstance(value, np.ndarray):
                    value.setflags(write=False)
            self._mats[key] = mats
        return mats

    def samples_for(self, aa: str) -> int:
        """MSAA sample count for ``aa``, clamped to GL_MAX_SAMPLES with a warning."""
        if not aa.startswith("msaa"):
            return 0
        wanted = int(aa[4:])
        limit = int(self.ctx.max_samples)
        if wanted > limit:
            warnings.warn(
                f"{aa} asks for {wanted} samples; this driver allows {limit}, using {limit}"
                + (" (no antialiasing)" if limit < 2 else ""),
                stacklevel=3,
            )
            return limit if limit >= 2 else 0
        return wanted

    def _target(self, size: tuple[int, int], samples: int, fmt: str) -> _Target:
        key = f"target:{size[0]}x{size[1]}:{samples}:{fmt}"
        return self.cache.get(key, lambda: _Target(self.ctx, size, samples, fmt), "framebuffer")

    def render(
        self, scene: Scene, t: float, options: RenderOptions | None = None, window: Window | None = None
    ) -> np.ndarray:
        """One frame at time ``t`` seconds: (H, W, 4), uint8 or float32, origin top-left.

        ``window`` (without antialiasing): only the pixels of that box are drawn (a scissor; the
        viewport stays the whole frame's, so every fragment is computed as without it) and read
        back, and the box's (h, w, 4) is returned: where a window holds every pixel the passes
        write (:meth:`footprint`), the rest of the frame is :data:`CLEAR` (:func:`framed`)."""
        opts = options or RenderOptions()
        factor = int(opts.aa[4:]) if opts.aa.startswith("ssaa") else 1
        w, h = scene.size
        size = (w * factor, h * factor)
        if window is not None and (factor > 1 or self.samples_for(opts.aa) > 0):
            raise SceneError(f"a window is drawn without antialiasing only, not with {opts.aa}")
        # Build (or fetch) everything first: each creation enters the context on its own, and a
        # `with ctx:` nested inside another leaves no context current on exit (glcontext's EGL
        # backend), after which GL calls are silently dropped and the readback is stale.
        target = self._target(size, self.samples_for(opts.aa), opts.format)
        passes = []
        if scene.baubles:
            passes.append(self._prepare_baubles(scene, opts))
        if scene.skybox:
            passes.append(self._prepare_skybox(scene))
        mats = self._matrices(scene, t)
        box = None if window is None else _gl_box(window, h)
        buffer = target.buffer if box is None else np.empty((box[3], box[2], 4), target.buffer.dtype)
        with self.ctx:
            self._begin(target, size, box)
            try:
                for draw in passes:
                    draw(mats)
            finally:
                if box is not None:
                    self.ctx.scissor = None
            if target.read is not target.draw:
                self.ctx.copy_framebuffer(target.read, target.draw)
            target.read.read_into(buffer, viewport=box, components=4, dtype=target.dtype)
        frame = buffer[::-1].copy()  # the one flip: GL's bottom row first -> top-left origin
        if factor > 1:
            frame = box_downsample(frame, factor)
        return frame

    def coverage(self, scene: Scene, t: float) -> np.ndarray:
        """(H, W) bool, origin top-left: pixels a bauble covers (depth < 1) without antialiasing.

        The region mask for comparing only the baubles (or, inverted, only the sky).
        """
        target = self._target(scene.size, 0, "rgba8")
        draw = self._prepare_baubles(scene, RenderOptions())
        mats = self._matrices(scene, t)
        w, h = scene.size
        with self.ctx:
            self._begin(target, scene.size)
            draw(mats)
            depth = np.frombuffer(target.draw.read(components=1, attachment=-1, dtype="f4"), np.float32)
        return depth.reshape(h, w)[::-1] < 1.0

    def footprint(self, scene: Scene, t: float) -> Window | None:
        """The box around every pixel the bauble pass can write at ``t``, :data:`FOOTPRINT_MARGIN`
        wider on each side (within the frame); None where its triangles cover no pixel.

        Which pixels a draw writes is the rasteriser's, from the vertex shader's positions: a
        fragment shader gives each its colour or discards it, but makes none. So one draw of the
        same triangles with a constant colour and no depth test finds them for any fragment
        shader, and (without antialiasing, and with no skybox, which fills the frame) a render
        in that box (``render(window=...)``) is the whole render's: the rest is :data:`CLEAR`.
        None too where the vertex shader samples a texture (the positions are then not the
        mesh's and the frame's matrices' alone)."""
        ex = scene.exercise
        vertex = self._source(scene.vertex_shader, ex.vertex_role, ex)
        prog = self.cache.program(vertex, FOOTPRINT_FRAGMENT, ex)
        if active_names(prog) & set(ex.samplers(ex.mesh_pass)):
            return None  # positions read from a texture: another subject's inputs could move them
        target = self._target(scene.size, 0, "rgba8")
        draw = self._prepare_baubles(scene, RenderOptions(), prog)
        mats = self._matrices(scene, t)
        w, h = scene.size
        with self.ctx:
            target.draw.use()
            self.ctx.viewport = (0, 0, w, h)
            target.draw.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
            draw(mats)
            target.read.read_into(target.buffer, components=4, dtype=target.dtype)
        written = target.buffer[::-1, :, 3] != 0  # top row first
        rows, cols = np.flatnonzero(written.any(axis=1)), np.flatnonzero(written.any(axis=0))
        if rows.size == 0:
            return None
        m = FOOTPRINT_MARGIN
        x0, y0 = max(0, int(cols[0]) - m), max(0, int(rows[0]) - m)
        x1, y1 = min(w, int(cols[-1]) + 1 + m), min(h, int(rows[-1]) + 1 + m)
        return (x0, y0, x1 - x0, y1 - y0)

    def _begin(self, target: _Target, size: tuple[int, int], box: Window | None = None) -> None:
        """The course's frame state, inside ``ctx`` (both ``render`` and ``coverage``): cleared to
        opaque black, depth test LEQUAL, no culling, no blending; ``box`` (GL's origin, bottom
        left): only that box drawn into (the scissor, reset by the caller). The whole target is
        cleared all the same: what a shader that never writes ``gl_FragColor`` leaves (undefined
        in GL) follows the clear in llvmpipe, and a cleared box alone left NaN where the whole
        clear leaves none (tests/hostile/no_fragcolor)."""
        ctx = self.ctx
        target.draw.use()
        ctx.viewport = (0, 0, *size)
        target.draw.clear(*CLEAR, depth=1.0)
        if box is not None:
            ctx.scissor = box
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        ctx.depth_func = "<="

    def _prepare_baubles(
        self, scene: Scene, opts: RenderOptions, prog: moderngl.Program | None = None
    ) -> Callable[[FrameMatrices], None]:
        """Fetch what the bauble pass uses (nothing more) and return the draw, run inside ``ctx``
        (``prog``: another program of the pass's vertex shader than the scene's)."""
        prog = prog or self.bauble_program(scene)
        used = active_names(prog)
        exercise = scene.exercise
        attributes = {n: a for n, a in exercise.attributes().items() if n in used}
        mesh = self.cache.mesh(scene.mesh, scene.normals, attributes, scene.tangent_frames)
        vao = self.cache.mesh_vao(mesh, prog, attributes)
        bind = self._textures(scene, exercise.mesh_pass, used, opts)
        write = _uniform_writer(
            prog, exercise.uniforms(exercise.mesh_pass), exercise.samplers(exercise.mesh_pass), used
        )

        def draw(mats: FrameMatrices) -> None:
            write(mats)
            bind()
            vao.render(moderngl.TRIANGLES)

        return draw

    def _prepare_skybox(self, scene: Scene) -> Callable[[FrameMatrices], None]:
        prog = self.skybox_program(scene)
        used = active_names(prog)
        exercise = scene.exercise
        sky = exercise.skybox_pass
        bind = self._textures(scene, sky, used, RenderOptions(), always=True)
        write = _uniform_writer(prog, exercise.uniforms(sky), exercise.samplers(sky), used)
        vbo = self.cache.get("skybox:strip", lambda: self.ctx.buffer(strip_vertices().tobytes()), "buffer")
        ((position, attribute),) = exercise.interfaces[exercise.roles(sky)[0]].attributes.items()
        vao = self.cache.get(
            f"skybox:vao:{id(prog)}", lambda: self.ctx.vertex_array(prog, [(vbo, attribute.format, position)]), "vao"
        )

        def draw(mats: FrameMatrices) -> None:
            write(mats)
            bind()
            vao.render(moderngl.TRIANGLE_STRIP)

        return draw

    def _textures(
        self, scene: Scene, pass_: str, used: frozenset[str], opts: RenderOptions, always: bool = False
    ) -> Callable[[], None]:
        """Fetch the textures a pass's linked program samples (nothing more) and return the
        binding, run inside ``ctx``. ``always`` binds a sampler's texture even where the compiler
        dropped the sampler (the skybox pass: the course binds its cube map regardless)."""
        bound: list[tuple[int, moderngl.Texture | moderngl.TextureCube]] = []
        for name, sampler in scene.exercise.samplers(pass_).items():
            if name not in used and not always:
                continue
            if sampler.texture == "cubemap":
                if scene.cubemap is None:
                    raise SceneError(f"{scene.fragment_shader}: uses {name} but the scene has no cube map")
                bound.append((sampler.unit, self.cache.cubemap(scene.cubemap)))
            else:
                bound.append(
                    (sampler.unit, self.cache.texture2d(getattr(scene, sampler.texture), mipmaps=opts.trilinear))
                )

        def bind() -> None:
            for unit, tex in bound:
                tex.use(unit)

        return bind

    def release(self) -> None:
        if self._owns_cache:
            self.cache.release()


def _uniform_writer(
    prog: moderngl.Program, uniforms: dict[str, Uniform], samplers: dict[str, Sampler], used: frozenset[str]
) -> Callable[[FrameMatrices], None]:
    """Set, inside ``ctx``, every uniform of the exercise that the linked program uses, computed
    from the frame as the exercise says (a matrix column-major, as gl-matrix stores it), and
    every sampler to its texture unit. A uniform with no value is left unset (it reads 0), as
    the course's framework leaves ``uCameraPos``."""
    members = {n: m for n in used if isinstance(m := prog.get(n, None), moderngl.Uniform)}
    computed = [(members[n], u.type, u.value) for n, u in uniforms.items() if n in members and u.value is not None]
    units = [(members[n], s.unit) for n, s in samplers.items() if n in members]

    def write(frame: FrameMatrices) -> None:
        for member, typ, value in computed:
            data = np.asarray(value(frame), dtype=np.float32)
            member.write(tf.to_gl(data) if typ.startswith("mat") else data.tobytes())
        for member, unit in units:
            member.value = unit

    return write


def _gl_box(window: Window, height: int) -> Window:
    """``window`` (origin top left) in GL's window coordinates (origin bottom left)."""
    x, y, w, h = window
    return (x, height - y - h, w, h)


def framed(pixels: np.ndarray, size: tuple[int, int], window: Window) -> np.ndarray:
    """A window's RGBA8 pixels (``render(window=...)``, converted as the whole frame would be) in
    the whole frame of ``size``, every other pixel :data:`CLEAR` (0, 0, 0, 255)."""
    if pixels.dtype != np.uint8 or pixels.ndim != 3 or pixels.shape[2] != 4:
        raise ValueError(f"framed takes (h, w, 4) RGBA8 pixels, not {pixels.shape} {pixels.dtype}")
    w, h = size
    clear = np.frombuffer(bytes(round(255 * c) for c in CLEAR), np.uint32)[0]
    frame = np.full((h, w), clear, np.uint32).view(np.uint8).reshape(h, w, 4)  # one word per pixel
    x, y, bw, bh = window
    frame[y : y + bh, x : x + bw] = pixels
    return frame


def box_downsample(frame: np.ndarray, factor: int) -> np.ndarray:
    """Average ``factor`` x ``factor`` blocks (supersampling).

    uint8 goes through Pillow's ``reduce`` one channel at a time (RGBA at once would weight
    colour by alpha), about 4x faster than numpy's small-axis sums: the exact rounded mean for
    factor 2, within 1 of it for 3 (Pillow's fixed-point arithmetic), as tested.
    """
    h, w, c = frame.shape
    if frame.dtype == np.uint8:
        from PIL import Image  # imported where used: a grading child's renders need none of it

        image = Image.fromarray(np.ascontiguousarray(frame), "RGBA")
        return np.dstack([np.asarray(ch.reduce(factor)) for ch in image.split()])
    total = np.zeros((h // factor, w // factor, c), np.float64)
    for dy in range(factor):
        for dx in range(factor):
            total += frame[dy::factor, dx::factor]
    return (total / (factor * factor)).astype(frame.dtype)
