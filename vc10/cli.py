"""The ``vc10`` command: argument parsing and exit codes only; the work is in the library (the
grading commands in ``vc10.grading.commands``, compare and refs in ``vc10.compare.commands``).

Exit codes: 0 ok, 1 mismatch (compare), 2 bad input, 3 GL failure.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from vc10 import __version__
from vc10.core.options import AA_MODES, FORMATS, QUALITIES
from vc10.errors import GLFailure, InputError, Vc10Error

if TYPE_CHECKING:
    from vc10.core.scene import Scene

# Each command imports what it uses: `vc10 grade` (a parent that only starts the sandboxed child)
# loads neither numpy nor moderngl.


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 1200x900, not {text!r}") from None
    return w, h


def build_parser() -> argparse.ArgumentParser:
    from vc10.core.resources import SHADER_SETS  # the exercise's data: after `vc10 grade` has started its child

    ap = argparse.ArgumentParser(
        prog="vc10", description="Headless renderer and test harness for the lighting-and-shading exercise."
    )
    ap.add_argument("--version", action="version", version=f"vc10 {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    _add_render_parser(sub, SHADER_SETS)
    sub.add_parser("info", help="print the GL renderer, version, GL_MAX_SAMPLES, GLSL ES 1.00 support")
    _add_compare_parser(sub)
    _add_refs_parser(sub)
    add_grading_parsers(sub)
    _add_parity_parser(sub, SHADER_SETS)
    return ap


def _add_render_parser(sub: argparse._SubParsersAction, shader_sets: tuple[str, ...]) -> None:
    """``vc10 render``: a scene, drawn by vc10 or by the browser, to PNG."""
    r = sub.add_parser("render", help="render the scene to PNG (and .npy for float output)")
    r.add_argument("--no-cache", action="store_true", help="decode every asset again (no disk cache)")
    r.add_argument(
        "--backend",
        choices=("gl", "chromium"),
        default="gl",
        help="gl: vc10's EGL renderer (default); chromium: WebGL 1 in headless Chromium (the oracle)",
    )
    src = r.add_mutually_exclusive_group()
    src.add_argument(
        "--assets",
        type=Path,
        help="an exercise folder in the course's layout (decorations.obj, textures/, cubemaps/christmas_polyhaven/)",
    )
    src.add_argument("--scene", type=Path, help="a scene TOML file")
    r.add_argument(
        "--shaders",
        default="solution",
        help=f"the exercise's shader set to start from ({', '.join(shader_sets)} for the course's; default: solution)",
    )
    r.add_argument(
        "--exercise",
        help="the exercise: lighting (the course's, default), package.module:NAME or file.py:NAME (an Exercise)",
    )
    r.add_argument("--fragment", type=Path, help="bauble fragment shader (.js module or GLSL)")
    r.add_argument("--vertex", type=Path, help="bauble vertex shader (.js module or GLSL)")
    r.add_argument("--time", type=float, nargs="+", default=[0.0], metavar="T", help="time(s) in seconds (default 0)")
    r.add_argument("--size", type=_size, help="canvas WxH (default 1200x900)")
    r.add_argument(
        "--quality",
        choices=QUALITIES,
        default="default",
        help="fast: no AA; default: msaa4 (the browser's); exact: ssaa3 (docs/tradeoff.md)",
    )
    r.add_argument("--aa", choices=AA_MODES, help="antialiasing (overrides --quality)")
    r.add_argument("--format", choices=FORMATS, help="framebuffer format (default rgba8)")
    r.add_argument(
        "--out", type=Path, default=Path("frame.png"), help="output PNG; with several times, _t<T> is added to the name"
    )
    r.add_argument(
        "--coverage",
        action="store_true",
        help="also write <out>_baubles.png, white where a bauble is (a mask for compare)",
    )


def _add_compare_parser(sub: argparse._SubParsersAction) -> None:
    """``vc10 compare``: two images, by a tolerance, with a report or artifacts."""
    c = sub.add_parser("compare", help="compare two images: exit 0 match, 1 mismatch, 2 bad input")
    c.add_argument("expected", type=Path)
    c.add_argument("obtained", type=Path)
    c.add_argument(
        "--tolerance",
        default="default",
        help="'default', 'browser', or key=value pairs, e.g. threshold=8,max_failing=0.005,"
        "max_rms=1.5,max_mean_shift=1,window=0",
    )
    c.add_argument(
        "--mask", type=Path, help="PNG: compare only where it is not black (e.g. from vc10 render --coverage)"
    )
    c.add_argument("--invert-mask", action="store_true", help="compare only where the mask is black (the sky)")
    c.add_argument("--flip", action="store_true", help="also compute NVIDIA FLIP (about 2 s per megapixel)")
    c.add_argument("--report", type=Path, help="write a self-contained HTML report")
    c.add_argument("--artifacts", type=Path, help="write expected/obtained/diff/heat/side PNGs here")
    c.add_argument("--json", action="store_true", help="print the comparison record as JSON")


def _add_refs_parser(sub: argparse._SubParsersAction) -> None:
    """``vc10 refs``: the reference store's update, check and list."""
    refs = sub.add_parser("refs", help="the reference store (assets/references)")
    rsub = refs.add_subparsers(dest="refs_command", required=True)
    up = rsub.add_parser("update", help="re-render and rewrite references")
    up.add_argument("names", nargs="*", help="cases (default: all)")
    up.add_argument(
        "--quality",
        choices=QUALITIES,
        help="render with this preset's options instead of "
        "each case's own (recorded in the metadata; check renders the same way)",
    )
    up.add_argument(
        "--backend",
        choices=("gl", "chromium"),
        default="gl",
        help="chromium: the browser's frames (the metadata records its build)",
    )
    ck = rsub.add_parser("check", help="compare every reference with a fresh render")
    ck.add_argument("names", nargs="*", help="cases (default: all)")
    ck.add_argument("--artifacts", type=Path, help="write failure artifacts here")
    ck.add_argument("--report", type=Path, help="write a self-contained HTML report")
    ck.add_argument(
        "--assets",
        type=Path,
        help="also check the course scene against the browser frames in DIR/browser (an exercise folder)",
    )
    rsub.add_parser("list", help="list the reference cases")


def _add_parity_parser(sub: argparse._SubParsersAction, shader_sets: tuple[str, ...]) -> None:
    """``vc10 parity``: a scene drawn by vc10 and by Chromium's WebGL, how far apart."""
    p = sub.add_parser("parity", help="render a scene with vc10 and with Chromium's WebGL; how far apart")
    psrc = p.add_mutually_exclusive_group()
    psrc.add_argument("--assets", type=Path, help="an exercise folder in the course's layout")
    psrc.add_argument("--scene", type=Path, help="a scene TOML file")
    p.add_argument("--shaders", choices=sorted(shader_sets), default="solution")
    p.add_argument("--fragment", type=Path, help="a fragment shader (.js module or GLSL)")
    p.add_argument("--vertex", type=Path, help="a bauble vertex shader")
    p.add_argument("--time", type=float, nargs="+", default=[0.0, 3.0, 6.3])
    p.add_argument(
        "--aa",
        nargs="+",
        choices=("none", "msaa4"),
        default=["none", "msaa4"],
        help="none: the browser's antialias off; msaa4: against the browser's own antialiasing",
    )
    p.add_argument("--size", type=_size)
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.add_argument("--markdown", type=Path, help="also write the table as a Markdown file")
    p.add_argument("--report", type=Path, help="also write an HTML report (the two frames side by side)")


def add_grading_parsers(sub: argparse._SubParsersAction) -> None:
    from vc10.grading.commands import add_parsers

    add_parsers(sub, QUALITIES)


def scene_from_args(args: argparse.Namespace) -> Scene:
    from vc10.core.scene import course_scene, default_scene, load_scene
    from vc10.exercise.load import load_exercise

    exercise = load_exercise(getattr(args, "exercise", None))
    overrides: dict = {}
    if args.size:
        overrides["size"] = args.size
    if args.fragment:
        overrides["fragment_shader"] = args.fragment.resolve()
    if args.vertex:
        overrides["vertex_shader"] = args.vertex.resolve()
    if args.scene:
        scene = load_scene(args.scene)
        if getattr(args, "exercise", None):  # the command line's over the scene file's
            overrides["exercise"] = exercise
        return scene.with_(**overrides) if overrides else scene
    if args.assets:
        return course_scene(args.assets, shaders=args.shaders, exercise=exercise, **overrides)
    return default_scene(shaders=args.shaders, exercise=exercise, **overrides)


def output_paths(out: Path, times: Sequence[float]) -> list[Path]:
    if len(times) == 1:
        return [out]
    suffix = out.suffix or ".png"
    return [out.with_name(f"{out.stem}_t{t:g}{suffix}") for t in times]


def cmd_render(args: argparse.Namespace) -> int:
    if args.backend == "chromium":
        return _render_chromium(args)
    import numpy as np

    from vc10.core.context import create_context
    from vc10.core.images import save_npy, save_png, to_rgba8
    from vc10.core.presets import render_options
    from vc10.core.render import Renderer, RenderOptions

    scene = scene_from_args(args)
    preset = render_options(args.quality)
    options = RenderOptions(aa=args.aa or preset.aa, format=args.format or preset.format, trilinear=preset.trilinear)
    from vc10.core.diskcache import AssetCache, default_root, mesa_shader_cache_env

    root = None if args.no_cache else default_root()
    os.environ.update(mesa_shader_cache_env(root))  # before the context is made
    ctx = create_context()
    try:
        renderer = Renderer(ctx, disk=AssetCache(root) if root else None)
        for t, path in zip(args.time, output_paths(args.out, args.time)):
            frame = renderer.render(scene, t, options)
            if frame.dtype != np.uint8:
                save_npy(path.with_suffix(".npy"), frame)
                frame = to_rgba8(frame)
            save_png(path, frame)
            print(f"wrote {path} (t={t:g}, {scene.size[0]}x{scene.size[1]}, aa={options.aa})")
            if args.coverage:
                mask = renderer.coverage(scene, t)
                mask_png = np.where(mask[..., None], np.uint8(255), np.uint8(0)).repeat(4, axis=-1)
                mask_png[..., 3] = 255
                mask_path = save_png(path.with_name(f"{path.stem}_baubles.png"), mask_png)
                print(f"wrote {mask_path} ({100 * mask.mean():.1f} % baubles)")
        for w in renderer.warnings:
            print(f"warning: {w}", file=sys.stderr)
        renderer.release()
    finally:
        ctx.release()
    return 0


def _render_chromium(args: argparse.Namespace) -> int:
    from vc10.browser.chromium import BrowserRenderer
    from vc10.core.images import save_png
    from vc10.core.presets import render_options

    scene = scene_from_args(args)
    aa = args.aa or render_options(args.quality).aa
    if (args.format or "rgba8") != "rgba8" or args.coverage:
        raise InputError("--backend chromium draws RGBA8 frames only (no --format rgba32f, no --coverage)")
    with BrowserRenderer() as browser:
        for t, path in zip(args.time, output_paths(args.out, args.time)):
            save_png(path, browser.render(scene, t, antialias=aa != "none"))
            print(
                f"wrote {path} (t={t:g}, {scene.size[0]}x{scene.size[1]}, chromium, "
                f"antialias {'on' if aa != 'none' else 'off'}; {browser.info.renderer if browser.info else ''})"
            )
    return 0


def cmd_parity(args: argparse.Namespace) -> int:
    from vc10.browser.chromium import BrowserRenderer
    from vc10.core.context import create_context
    from vc10.core.render import Renderer
    from vc10.study import parity

    scene = scene_from_args(args)
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        frames: list | None = [] if args.report else None
        with BrowserRenderer() as browser:
            rows = parity.parity(scene, args.time, args.aa, browser, renderer, frames)
            engine = browser.info.renderer if browser.info else "?"
        if args.report:
            parity.write_html(args.report, frames or [], f"vc10 parity: {scene.name} against Chromium ({engine})")
        renderer.release()
    finally:
        ctx.release()
    if args.json:
        print(parity.as_json(rows))
    else:
        print(f"vc10 (EGL) against Chromium ({engine})")
        print(parity.text_table(rows))
    if args.markdown:
        from vc10.core.atomic import write_atomic

        write_atomic(args.markdown, parity.markdown_table(rows) + "\n")
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from vc10.core.context import context_info, create_context

    ctx = create_context()
    try:
        print("\n".join(context_info(ctx).lines()))
    finally:
        ctx.release()
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from vc10.compare.commands import compare_frames

    return compare_frames(args)


def cmd_refs(args: argparse.Namespace) -> int:
    from vc10.compare.commands import refs

    def open_browser():  # imported only for `refs update --backend chromium`
        from vc10.browser.chromium import BrowserRenderer

        return BrowserRenderer()

    return refs(args, open_browser)


def cmd_grade(args: argparse.Namespace) -> int:
    from vc10.grading.commands import grade

    return grade(args)


def cmd_grade_batch(args: argparse.Namespace) -> int:
    from vc10.grading.commands import grade_batch

    return grade_batch(args)


def cmd_gradescope(args: argparse.Namespace) -> int:
    from vc10.grading.commands import gradescope_build

    return gradescope_build(args)


def main(argv: Sequence[str] | None = None) -> int:
    words = list(sys.argv[1:] if argv is None else argv)
    try:
        if words[:1] == ["grade"]:
            # The sandboxed child first, before the parsing: it imports the grader meanwhile.
            from vc10.grading.sandbox.process import Prestart

            with Prestart() as prestart:
                args = build_parser().parse_args(words)
                args.prestart = prestart
                return _dispatch(args)
        return _dispatch(build_parser().parse_args(words))
    except BrokenPipeError:  # the output's reader left (`| head`): the files are written by then
        from vc10.core.console import SIGPIPE_EXIT, discard

        discard(sys.stdout)
        discard(sys.stderr)
        return SIGPIPE_EXIT


def _dispatch(args: argparse.Namespace) -> int:
    handlers = {
        "render": cmd_render,
        "info": cmd_info,
        "compare": cmd_compare,
        "refs": cmd_refs,
        "grade": cmd_grade,
        "grade-batch": cmd_grade_batch,
        "gradescope": cmd_gradescope,
        "parity": cmd_parity,
    }
    try:
        return handlers[args.command](args)
    except InputError as exc:
        print(f"vc10: error: {exc}", file=sys.stderr)
        return 2
    except GLFailure as exc:
        print(f"vc10: GL failure: {exc}", file=sys.stderr)
        return 3
    except Vc10Error as exc:
        print(f"vc10: {exc}", file=sys.stderr)
        return exc.exit_code
    except Exception as exc:
        mgl = sys.modules.get("moderngl")  # imported by the command that failed, if any
        if mgl is not None and isinstance(exc, mgl.Error):
            print(f"vc10: GL failure: {exc}", file=sys.stderr)
            return 3
        raise


if __name__ == "__main__":
    sys.exit(main())
