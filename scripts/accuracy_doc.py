#!/usr/bin/env python3
"""Write docs/accuracy.md with `vc10 parity`'s tables (not by hand).

    python scripts/accuracy_doc.py [--assets ../shared/exercise]

Runs `vc10 parity` on the course scene (when its folder is given) and on vc10's default scene,
at t = 0, 3, 6.3, without antialiasing and with it (vc10's msaa4 against the browser's own), and
checks the provided browser frames against vc10's page in Chromium.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def parity(*args: str) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        md = Path(tmp) / "t.md"
        out = subprocess.run(
            [sys.executable, "-m", "vc10.cli", "parity", *args, "--markdown", str(md)],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        return out.splitlines()[0] + "\n\n" + md.read_text()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", type=Path)
    args = ap.parse_args()
    import vc10
    from vc10.browser.chromium import BrowserRenderer
    from vc10.compare.metrics import pixel_stats
    from vc10.core.images import load_rgba

    parts = [
        "# Accuracy: vc10 against the browser\n",
        "Written by `python scripts/accuracy_doc.py --assets ../shared/exercise`, from `vc10 parity`'s "
        "tables (vc10's EGL renderer, llvmpipe, against vc10's WebGL 1 page in headless Chromium on "
        "SwiftShader, `vc10/browser/chromium.py`). Columns: the share of pixels within 8/255 and the RMS "
        "(0-255), the largest difference, and where the pixels more than 8/255 apart lie, as shares "
        "of all pixels; the time each backend took for that frame. Rasterizers and mesh modes: "
        "docs/rasterizers.md.\n",
    ]
    if args.assets:
        lines = [
            "## The provided browser frames against vc10's page\n",
            "The course page's own frames (`../shared/exercise/browser/`, Chromium 156, SwiftShader) "
            "against the same scene drawn by vc10's page in this machine's Chromium, and against "
            "vc10's EGL renderer:\n",
            "| frame | page: within 8/255 | page: RMS | page: max | EGL: within 8/255 | EGL: RMS |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        ctx = vc10.create_context()
        renderer = vc10.Renderer(ctx)
        with BrowserRenderer() as browser:
            for png in sorted((args.assets / "browser").glob("*.png")):
                shaders, aa, t = png.stem.split("_")
                scene = vc10.course_scene(args.assets, shaders=shaders)
                time_, on = float(t[1:]), aa == "aa1"
                ref = load_rgba(png)
                web = pixel_stats(ref, browser.render(scene, time_, antialias=on))
                gl = pixel_stats(ref, renderer.render(scene, time_, vc10.RenderOptions(aa="msaa4" if on else "none")))
                lines.append(
                    f"| {png.stem} | {100 * web.within8:.3f} % | {web.rms:.3f} | {max(web.max_abs):g} | "
                    f"{100 * gl.within8:.3f} % | {gl.rms:.3f} |"
                )
        renderer.release()
        ctx.release()
        parts.append("\n".join(lines) + "\n")
        parts.append("## The course scene\n\n" + parity("--assets", str(args.assets)))
    parts.append("## vc10's default scene\n\n" + parity())
    (REPO / "docs" / "accuracy.md").write_text("\n".join(parts), encoding="utf-8")
    print(f"wrote {REPO / 'docs' / 'accuracy.md'}")


if __name__ == "__main__":
    main()
