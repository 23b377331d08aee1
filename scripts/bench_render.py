#!/usr/bin/env python3
"""Benchmark rendering: warm frames of the scene against a trivial pass, and cold CLI renders.

    python scripts/bench_render.py [--assets ../shared/exercise] [--repeat 15]

Every figure is a median; each is also given as a ratio to a baseline measured in the same run
(a full-screen constant-colour pass with the same target and readback, and a bare
``python -c "import vc10"`` for the cold figures), because these machines are shared and noisy.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import moderngl
import numpy as np
from _bench import median_ms

import vc10
from vc10.core.render import RenderOptions

REPO = Path(__file__).resolve().parents[1]
TRIVIAL_VS = "#version 100\nattribute vec2 p;\nvoid main(){ gl_Position = vec4(p, 0.0, 1.0); }\n"
TRIVIAL_FS = "#version 100\nprecision highp float;\nvoid main(){ gl_FragColor = vec4(0.2, 0.4, 0.6, 1.0); }\n"


def trivial_pass(ctx: moderngl.Context, size: tuple[int, int]):
    with ctx:
        prog = ctx.program(vertex_shader=TRIVIAL_VS, fragment_shader=TRIVIAL_FS)
        vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
        vao = ctx.vertex_array(prog, [(vbo, "2f", "p")])
        fbo = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer(size, 4)], depth_attachment=ctx.depth_renderbuffer(size)
        )
    buf = np.empty((size[1], size[0], 4), np.uint8)

    def run() -> np.ndarray:
        with ctx:
            fbo.use()
            fbo.clear(0, 0, 0, 1, depth=1.0)
            vao.render(moderngl.TRIANGLES)
            fbo.read_into(buf, components=4)
        return buf[::-1].copy()

    return run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", type=Path, default=REPO.parent / "shared" / "exercise")
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    ctx = vc10.create_context()
    print(f"renderer: {vc10.context_info(ctx).renderer}")
    renderer = vc10.Renderer(ctx)
    if (args.assets / "decorations.obj").is_file():
        scene, label = vc10.course_scene(args.assets), "course scene"
    else:
        scene, label = vc10.default_scene(), "default scene (course assets absent)"
    size = scene.size
    base = median_ms(trivial_pass(ctx, size), args.repeat)
    print(f"\nwarm frames, {size[0]}x{size[1]}, {label}, median of {args.repeat}")
    print(f"{'case':<28}{'ms':>9}{'x trivial':>11}")
    print(f"{'trivial full-screen pass':<28}{base:9.1f}{1.0:11.2f}")
    for shaders in ("solution", "template"):
        sc = (
            scene.with_(**{})
            if shaders == "solution"
            else (
                vc10.course_scene(args.assets, shaders="template")
                if "course" in label
                else vc10.default_scene("template")
            )
        )
        for aa in ("none", "msaa4", "ssaa2"):
            opts = RenderOptions(aa=aa)
            ms = median_ms(lambda sc=sc, opts=opts: renderer.render(sc, 6.3, opts), args.repeat)
            print(f"{shaders + ' ' + aa:<28}{ms:9.1f}{ms / base:11.2f}")

    print("\ncold, a new process each time, median of 5")
    with tempfile.TemporaryDirectory() as tmp:

        def cold_import() -> None:
            subprocess.run([sys.executable, "-c", "import vc10"], check=True)

        def cold_render() -> None:
            subprocess.run(
                [sys.executable, "-m", "vc10.cli", "render", "--out", f"{tmp}/f.png"], check=True, capture_output=True
            )

        def cold_course() -> None:
            subprocess.run(
                [sys.executable, "-m", "vc10.cli", "render", "--assets", str(args.assets), "--out", f"{tmp}/c.png"],
                check=True,
                capture_output=True,
            )

        imp = median_ms(cold_import, 5)
        print(f"{'python -c import vc10':<28}{imp:9.0f}{1.0:11.2f}")
        ms = median_ms(cold_render, 5)
        print(f"{'vc10 render (default)':<28}{ms:9.0f}{ms / imp:11.2f}")
        if "course" in label:
            ms = median_ms(cold_course, 5)
            print(f"{'vc10 render --assets':<28}{ms:9.0f}{ms / imp:11.2f}")
    renderer.release()
    ctx.release()


if __name__ == "__main__":
    main()
