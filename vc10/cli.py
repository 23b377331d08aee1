"""The ``vc10`` command: argument parsing and exit codes only; the work is in the library.

Exit codes: 0 ok, 1 mismatch (compare), 2 bad input, 3 GL failure.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

import moderngl
import numpy as np

from . import __version__
from .context import context_info, create_context
from .errors import GLFailure, InputError, Vc10Error
from .images import save_npy, save_png
from .render import AA_MODES, FORMATS, RenderOptions, Renderer
from .scene import SHADER_SETS, Scene, course_scene, default_scene, load_scene


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 1200x900, not {text!r}") from None
    return w, h


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="vc10", description="Headless renderer and test harness "
                                 "for the lighting-and-shading exercise.")
    ap.add_argument("--version", action="version", version=f"vc10 {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)

    r = sub.add_parser("render", help="render the scene to PNG (and .npy for float output)")
    src = r.add_mutually_exclusive_group()
    src.add_argument("--assets", type=Path, help="an exercise folder in the course's layout "
                     "(decorations.obj, textures/, cubemaps/christmas_polyhaven/)")
    src.add_argument("--scene", type=Path, help="a scene TOML file")
    r.add_argument("--shaders", choices=sorted(SHADER_SETS), default="solution",
                   help="vc10's shader set to start from (default: solution)")
    r.add_argument("--fragment", type=Path, help="bauble fragment shader (.js module or GLSL)")
    r.add_argument("--vertex", type=Path, help="bauble vertex shader (.js module or GLSL)")
    r.add_argument("--time", type=float, nargs="+", default=[0.0], metavar="T",
                   help="time(s) in seconds (default 0)")
    r.add_argument("--size", type=_size, help="canvas WxH (default 1200x900)")
    r.add_argument("--aa", choices=AA_MODES, default="none", help="antialiasing (default none)")
    r.add_argument("--format", choices=FORMATS, default="rgba8", help="framebuffer format")
    r.add_argument("--out", type=Path, default=Path("frame.png"),
                   help="output PNG; with several times, _t<T> is added to the name")

    sub.add_parser("info", help="print the GL renderer, version, GL_MAX_SAMPLES, GLSL ES 1.00 support")
    return ap


def scene_from_args(args: argparse.Namespace) -> Scene:
    overrides: dict = {}
    if args.size:
        overrides["size"] = args.size
    if args.fragment:
        overrides["fragment_shader"] = args.fragment.resolve()
    if args.vertex:
        overrides["vertex_shader"] = args.vertex.resolve()
    if args.scene:
        return load_scene(args.scene).with_(**overrides) if overrides else load_scene(args.scene)
    if args.assets:
        return course_scene(args.assets, shaders=args.shaders, **overrides)
    return default_scene(shaders=args.shaders, **overrides)


def output_paths(out: Path, times: Sequence[float]) -> list[Path]:
    if len(times) == 1:
        return [out]
    suffix = out.suffix or ".png"
    return [out.with_name(f"{out.stem}_t{t:g}{suffix}") for t in times]


def cmd_render(args: argparse.Namespace) -> int:
    scene = scene_from_args(args)
    options = RenderOptions(aa=args.aa, format=args.format)
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        for t, path in zip(args.time, output_paths(args.out, args.time)):
            frame = renderer.render(scene, t, options)
            if frame.dtype != np.uint8:
                save_npy(path.with_suffix(".npy"), frame)
                finite = np.nan_to_num(frame, nan=0.0, posinf=1.0, neginf=0.0)
                frame = np.round(np.clip(finite, 0.0, 1.0) * 255.0).astype(np.uint8)
            save_png(path, frame)
            print(f"wrote {path} (t={t:g}, {scene.size[0]}x{scene.size[1]}, aa={args.aa})")
        for w in renderer.warnings:
            print(f"warning: {w}", file=sys.stderr)
        renderer.release()
    finally:
        ctx.release()
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    ctx = create_context()
    try:
        print("\n".join(context_info(ctx).lines()))
    finally:
        ctx.release()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    handlers = {"render": cmd_render, "info": cmd_info}
    try:
        return handlers[args.command](args)
    except InputError as exc:
        print(f"vc10: error: {exc}", file=sys.stderr)
        return 2
    except (GLFailure, moderngl.Error) as exc:
        print(f"vc10: GL failure: {exc}", file=sys.stderr)
        return 3
    except Vc10Error as exc:
        print(f"vc10: {exc}", file=sys.stderr)
        return exc.exit_code


if __name__ == "__main__":
    sys.exit(main())
