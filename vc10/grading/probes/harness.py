"""Run a student's region once per case: one point per case, the varyings set per point, the
region's border value read back from a float framebuffer.

The fragment shader is the student's own file with the other regions the course solution's
(``vc10.grading.handin.splicing.splice_own_file``, as the render test uses) and one line after the student's
region that writes the border value to ``gl_FragColor`` and returns. Nothing is put before the
student's text, and the only names added live in the harness's vertex shader (``vc10_in_*``),
which a fragment shader cannot see, so the student's program is their own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import moderngl
import numpy as np

from vc10.core.shaders import ShaderSource, compile_program
from vc10.exercise.model import Exercise
from vc10.grading.behaviour import Behaviour
from vc10.grading.outcome import Counterexample

WIDTH = 64  # framebuffer width; one pixel per case
GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F


@dataclass
class Inputs:
    """What the region sees: varyings per case ((N, k) arrays, missing ones zero), uniforms
    (name -> value), and textures (sampler name -> a builder that makes it on a context)."""

    varyings: dict[str, np.ndarray]
    uniforms: dict[str, tuple[float, ...]] = field(default_factory=dict)
    textures: dict[str, TextureSpec] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(next(iter(self.varyings.values())))


@dataclass(frozen=True)
class TextureSpec:
    """A float texture: ``data`` (h, w, 4) for 2D or (6, n, n, 4) for a cube (+X -X +Y -Y +Z -Z,
    row 0 first), and its filter."""

    data: np.ndarray
    linear: bool = True

    def make(self, ctx: moderngl.Context) -> moderngl.Texture | moderngl.TextureCube:
        data = np.ascontiguousarray(self.data, np.float32)
        filt = (moderngl.LINEAR, moderngl.LINEAR) if self.linear else (moderngl.NEAREST, moderngl.NEAREST)
        tex: moderngl.Texture | moderngl.TextureCube
        if data.ndim == 4:
            tex = ctx.texture_cube((data.shape[2], data.shape[1]), 4, data.tobytes(), dtype="f4")
        else:
            tex = ctx.texture((data.shape[1], data.shape[0]), 4, data.tobytes(), dtype="f4")
            tex.repeat_x = tex.repeat_y = False
        tex.filter = filt
        return tex


def texel_uv(n: int) -> tuple[np.ndarray, int]:
    """(n, 2) texCoord at the centres of a WIDTH-wide texture's first ``n`` texels (one per case,
    nearest filtering), and that texture's height."""
    h = -(-n // WIDTH)
    i = np.arange(n)
    return np.stack([(i % WIDTH + 0.5) / WIDTH, (i // WIDTH + 0.5) / h], -1), h


def vertex_shader(varyings: dict[str, str]) -> str:
    """Each varying copied from an attribute of the same type; the point at its case's pixel."""
    attrs = "".join(f"attribute {typ} vc10_in_{name};\n" for name, typ in varyings.items())
    decls = "".join(f"varying {typ} {name};\n" for name, typ in varyings.items())
    copies = "".join(f"    {name} = vc10_in_{name};\n" for name in varyings)
    return (
        f"#version 100\nattribute vec2 vc10_p;\n{attrs}{decls}void main() {{\n{copies}"
        "    gl_Position = vec4(vc10_p, 0.0, 1.0);\n    gl_PointSize = 1.0;\n}\n"
    )


def capture_line(expr: str) -> str:
    """The read-out after the student's region: the border value, then stop."""
    return f"gl_FragColor = {expr}; return;"


def run(ctx: moderngl.Context, source: ShaderSource, sets: list[Inputs], exercise: Exercise) -> list[np.ndarray]:
    """(N, 4) float32 per input set: what ``source`` (with its capture line) writes for each
    case; one program for all sets (raises ShaderCompileError)."""
    varyings = exercise.fragment_interface.varyings
    prog = compile_program(ctx, ShaderSource(vertex_shader(varyings), "vc10-probe.vert"), source)
    try:
        return [_draw(ctx, prog, inputs, exercise) for inputs in sets]
    finally:
        prog.release()


def _draw(ctx: moderngl.Context, prog: moderngl.Program, inputs: Inputs, exercise: Exercise) -> np.ndarray:
    varyings = exercise.fragment_interface.varyings
    n = inputs.n
    height = -(-n // WIDTH)
    objects: list = []
    with ctx:
        try:
            ctx.enable_direct(GL_TEXTURE_CUBE_MAP_SEAMLESS)  # as WebGL (and vc10's renderer) samples cubes
            i = np.arange(n)
            pos = np.stack([(2 * (i % WIDTH) + 1) / WIDTH - 1, (2 * (i // WIDTH) + 1) / height - 1], -1)
            buffers = [(ctx.buffer(pos.astype("f4").tobytes()), "2f", "vc10_p")]
            for name, typ in varyings.items():
                if prog.get(f"vc10_in_{name}", None) is None:
                    continue  # not read by the region: the linker dropped it
                k = int(typ[-1]) if typ.startswith("vec") else 1
                data = np.zeros((n, k), np.float32)
                if name in inputs.varyings:
                    data[:] = inputs.varyings[name][:, :k]
                buffers.append((ctx.buffer(data.tobytes()), f"{k}f", f"vc10_in_{name}"))
            objects += [b for b, *_ in buffers]
            for name, value in inputs.uniforms.items():
                member = prog.get(name, None)
                if isinstance(member, moderngl.Uniform):
                    member.value = value
            samplers = exercise.fragment_interface.samplers
            for name, spec in inputs.textures.items():
                tex = spec.make(ctx)
                objects.append(tex)
                tex.use(samplers[name].unit)
                member = prog.get(name, None)
                if isinstance(member, moderngl.Uniform):
                    member.value = samplers[name].unit
            vao = ctx.vertex_array(prog, [(b, f, a) for b, f, a in buffers])
            color = ctx.renderbuffer((WIDTH, height), 4, dtype="f4")
            fbo = ctx.framebuffer(color_attachments=[color])
            objects += [vao, color, fbo]
            fbo.use()
            ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND)
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            vao.render(moderngl.POINTS)
            out = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(height * WIDTH, 4)
        finally:
            ctx.detect_framebuffer(0).use()
            for obj in reversed(objects):
                obj.release()
    return out[:n].copy()


# --- judging ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Finding:
    """What a probe found: right or not on the cases that decide, which known mistake (by the
    exercise's name) explains the outputs, and a counterexample in the student's terms."""

    passed: bool
    share_ok: float
    cause: str | None = None  # a Mistake's name
    also: tuple[str, ...] = ()  # further causes (another part of the same region)
    counterexample: Counterexample | None = None
    nonfinite: int = 0
    details: str = ""
    behaviour: Behaviour | None = None  # what the region computes, where no known mistake says it


def best_cause(
    errors: dict[str, np.ndarray], use: np.ndarray, right: float, known: set[str], min_share: float = 0.95
) -> str | None:
    """The mistake of the catalogue (``known``: its names) whose prediction agrees with the
    student's outputs on the most cases of ``use`` (``errors``: name -> per-case error, <= 1
    agrees), if it explains at least ``min_share`` of them and more than the right answer does."""
    best, share = None, 0.0
    for name, err in errors.items():
        if name not in known:
            continue
        s = float(np.mean(err[use] <= 1.0)) if use.any() else 0.0
        if s > share:
            best, share = name, s
    return best if best is not None and share >= min_share and share > right else None


def fmt(x: np.ndarray, digits: int = 3) -> str:
    return "(" + ", ".join(f"{float(c):.{digits}g}" for c in np.ravel(x)) + ")"


def known_names(exercise: Exercise) -> set[str]:
    """The names of the mistakes in ``exercise``'s catalogue: the only ones a probe names."""
    return {m.name for m in exercise.mistakes}
