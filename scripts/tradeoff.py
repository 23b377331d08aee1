#!/usr/bin/env python3
"""The speed/accuracy trade-off study: time per frame and error against the best reference.

    python scripts/tradeoff.py [--assets ../shared/exercise] [--repeat 5] [--out docs]

Writes ``tradeoff.md`` (tables and the front), ``tradeoff.csv`` and ``tradeoff.png`` (error
against milliseconds, the Pareto front highlighted) into --out. Needs matplotlib
(``pip install 'vc10[study]'``).

- Analytic scene (vc10.study.analytic spheres with the default textures and cube map): error against
  the float64 reference (vc10.study.raycast, 4x4 supersampled) at the same resolution, for every
  resolution scale x antialiasing x format x 2D filtering x tessellation.
- Course scene (when --assets exists): error against the best GL render available (ssaa3, float,
  trilinear), for every resolution scale x antialiasing x format x filtering.
- Timings are medians of --repeat warm frames; each is also a ratio to the `exact` preset's
  configuration measured in the same run. Grading's sample count multiplies the frame time by the
  number of times t (1, 3, 5): its column is reported per preset in docs/tradeoff.md.
- "Model only what a scene requires": cold (new process) and warm time and GPU bytes of a
  template frame without skybox, against the same frame with every resource forced on.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _bench import median_ms

import vc10
from vc10.core.images import load_cubemap, load_rgba
from vc10.core.render import RenderOptions
from vc10.core.resources import asset_path
from vc10.study import analytic
from vc10.study import raycast as reference

REPO = Path(__file__).resolve().parents[1]
T = 6.3
BASE = (600, 450)
SCALES = (0.5, 1.0)
AAS = ("none", "msaa4", "ssaa2", "ssaa3")
FORMATS = ("rgba8", "rgba32f")
FILTERS = (False, True)
TESSELLATIONS = (16, 32, 64)


def rms(frame: np.ndarray, ref: np.ndarray) -> float:
    f = frame.astype(np.float64) / (255.0 if frame.dtype == np.uint8 else 1.0)
    d = (np.clip(f[..., :3], 0, 1) - np.clip(ref[..., :3], 0, 1)) * 255
    return float(np.sqrt((d**2).mean()))


def front(rows: list[dict]) -> set[int]:
    """Indices of the Pareto-optimal rows (no other row is both faster and more accurate)."""
    keep = set()
    for i, r in enumerate(rows):
        if not any(
            o["ms"] <= r["ms"] and o["rms"] <= r["rms"] and (o["ms"] < r["ms"] or o["rms"] < r["rms"]) for o in rows
        ):
            keep.add(i)
    return keep


def study_analytic(renderer, tmp: Path, repeat: int) -> list[dict]:
    base = load_rgba(asset_path("textures/base_color.png"))
    nrm = load_rgba(asset_path("textures/normal.png"))
    cube = load_cubemap(asset_path("cubemap")).faces
    rows = []
    for scale in SCALES:
        size = (int(BASE[0] * scale), int(BASE[1] * scale))
        t0 = time.perf_counter()
        ref = reference.render(reference.AnalyticScene(base, nrm, cube, size=size), T, supersample=4)
        print(f"  float64 reference {size[0]}x{size[1]}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
        for tess in TESSELLATIONS:
            obj = analytic.spheres_obj(tmp / f"spheres{tess}.obj", tess, 2 * tess)
            scene = vc10.default_scene(mesh=obj, size=size)
            for aa, fmt, tri in itertools.product(AAS, FORMATS, FILTERS):
                opts = RenderOptions(aa=aa, format=fmt, trilinear=tri)  # type: ignore[arg-type]
                frame = renderer.render(scene, T, opts)
                rows.append(
                    {
                        "scene": "analytic",
                        "scale": scale,
                        "aa": aa,
                        "format": fmt,
                        "filtering": "trilinear" if tri else "course",
                        "tessellation": f"{tess}x{2 * tess}",
                        "ms": median_ms(lambda scene=scene, opts=opts: renderer.render(scene, T, opts), repeat),
                        "rms": rms(frame, ref),
                    }
                )
    return rows


def study_course(renderer, assets: Path, repeat: int) -> list[dict]:
    """The course mesh has no closed form: its reference is GL at twice the size with ssaa3
    (36 samples per output pixel, each clamped as the canvas clamps), box-filtered down."""
    from vc10.core.render import box_downsample

    scene = vc10.course_scene(assets)
    w, h = scene.size
    big = renderer.render(scene.with_(size=(2 * w, 2 * h)), T, RenderOptions(aa="ssaa3"))
    rows = []
    for scale in SCALES:
        sc = scene.with_(size=(int(w * scale), int(h * scale)))
        ref_s = box_downsample(big, int(round(2 / scale))).astype(np.float64) / 255.0
        for aa, fmt, tri in itertools.product(AAS, FORMATS, FILTERS):
            opts = RenderOptions(aa=aa, format=fmt, trilinear=tri)  # type: ignore[arg-type]
            frame = renderer.render(sc, T, opts)
            rows.append(
                {
                    "scene": "course",
                    "scale": scale,
                    "aa": aa,
                    "format": fmt,
                    "filtering": "trilinear" if tri else "course",
                    "tessellation": "course mesh",
                    "ms": median_ms(lambda sc=sc, opts=opts: renderer.render(sc, T, opts), repeat),
                    "rms": rms(frame, ref_s),
                }
            )
    return rows


BROWSER_SECTION = "\n## The browser (Chromium's WebGL on SwiftShader): the most accurate, most expensive point\n"


def browser_section(assets: Path, repeat: int) -> str:
    """vc10's WebGL page in headless Chromium (vc10.browser.chromium) beside vc10's own renderer on the
    course scene at t = T: cold (a new browser and its first frame) and warm (later frames, each a
    new page), and its error against the course page's own frame and vc10's `exact` reference."""
    from vc10.browser.chromium import BrowserRenderer, BrowserUnavailable
    from vc10.compare.metrics import pixel_stats
    from vc10.core.render import box_downsample

    scene = vc10.course_scene(assets)
    frame_png = assets / "browser" / f"solution_aa0_t{T:g}.png"
    try:
        t0 = time.perf_counter()
        browser = BrowserRenderer()
        web = browser.render(scene, T)
        cold = time.perf_counter() - t0
    except BrowserUnavailable as exc:
        return BROWSER_SECTION + f"\nNot measured: {exc}\n"
    warm = median_ms(lambda: browser.render(scene, T), max(3, repeat // 2))
    engine = browser.info.renderer if browser.info else "?"
    browser.close()
    ctx = vc10.create_context()
    renderer = vc10.Renderer(ctx)
    gl_ms = median_ms(lambda: renderer.render(scene, T, RenderOptions(aa="none")), repeat)
    gl = renderer.render(scene, T, RenderOptions(aa="none"))
    w, h = scene.size
    exact = box_downsample(renderer.render(scene.with_(size=(2 * w, 2 * h)), T, RenderOptions(aa="ssaa3")), 2)
    renderer.release()
    ctx.release()
    page = load_rgba(frame_png) if frame_png.is_file() else None
    rows = [
        ("Chromium, vc10's page, antialias off", cold, warm, web),
        ("vc10 (EGL, llvmpipe), aa none", None, gl_ms, gl),
    ]
    out = [
        BROWSER_SECTION,
        f"Course scene, 1200x900, t = {T}; the browser: {engine}.\n",
        "| backend | cold s | warm ms | x vc10 warm | RMS against the course page's frame | "
        "RMS against vc10's exact reference |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for label_, c, ms, f in rows:
        vs_page = f"{pixel_stats(page, f).rms:.3f}" if page is not None else "-"
        out.append(
            f"| {label_} | {'-' if c is None else f'{c:.2f}'} | {ms:.0f} | {ms / gl_ms:.1f} | {vs_page} | "
            f"{rms(f, exact.astype(np.float64) / 255.0):.3f} |"
        )
    out.append(
        "\nThe browser is the oracle of what a student sees (it matches the course page's own frame to "
        "RMS 0.002); at about 70x vc10's warm frame it is for checking vc10, not for grading every "
        "submission.\n"
    )
    return "\n".join(out)


def needs_study(repeat: int) -> dict:
    """Template frame without skybox: what vc10 builds, against everything forced on."""
    code = (
        "import json, sys, time, vc10\nfrom vc10.core.render import RenderOptions\nt0 = time.perf_counter()\n"
        "ctx = vc10.create_context(); r = vc10.Renderer(ctx)\n"
        "lean = sys.argv[1] == 'lean'\n"
        "s = vc10.default_scene('template' if lean else 'solution', skybox=not lean)\n"
        "r.render(s, 0.0, RenderOptions(trilinear=not lean))\n"
        "print(json.dumps({'cold_s': time.perf_counter() - t0, 'created': dict(r.cache.created),"
        " 'bytes': r.cache.bytes}))\n"
    )
    out = {}
    for mode in ("lean", "full"):
        runs = [
            json.loads(
                subprocess.run([sys.executable, "-c", code, mode], capture_output=True, text=True, check=True).stdout
            )
            for _ in range(3)
        ]
        out[mode] = {
            "cold_s": statistics.median(r["cold_s"] for r in runs),
            "created": runs[0]["created"],
            "bytes": runs[0]["bytes"],
        }
    ctx = vc10.create_context()
    r = vc10.Renderer(ctx)
    lean = vc10.default_scene("template", skybox=False)
    full = vc10.default_scene("solution")
    out["lean"]["warm_ms"] = median_ms(lambda: r.render(lean, 0.0), repeat)
    out["full"]["warm_ms"] = median_ms(lambda: r.render(full, 0.0, RenderOptions(trilinear=True)), repeat)
    r.release()
    ctx.release()
    return out


def plot(rows: list[dict], keep: set[int], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for scene, marker in (("analytic", "o"), ("course", "s")):
        idx = [i for i, r in enumerate(rows) if r["scene"] == scene]
        if not idx:
            continue
        ax.scatter(
            [rows[i]["ms"] for i in idx],
            [rows[i]["rms"] for i in idx],
            marker=marker,
            s=18,
            alpha=0.35,
            label=f"{scene} scene",
        )
        f = sorted((i for i in idx if i in keep), key=lambda i: rows[i]["ms"])
        ax.plot(
            [rows[i]["ms"] for i in f],
            [rows[i]["rms"] for i in f],
            marker=marker,
            lw=1.5,
            label=f"{scene}: Pareto front",
        )
    ax.axhline(2.0, color="grey", ls=":", lw=1)
    ax.text(ax.get_xlim()[1], 2.0, " 2/255", va="center", ha="left", color="grey", fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("milliseconds per frame (median, warm)")
    ax.set_ylabel("RMS error against the reference (0-255)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def label(r: dict) -> str:
    return f"{r['scene']} scale {r['scale']:g}, {r['aa']}, {r['format']}, {r['filtering']}" + (
        f", {r['tessellation']}" if r["scene"] == "analytic" else ""
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", type=Path, default=REPO.parent / "shared" / "exercise")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", type=Path, default=REPO / "docs")
    ap.add_argument(
        "--browser-only",
        action="store_true",
        help="measure only the browser point and rewrite its section of --out/tradeoff.md",
    )
    args = ap.parse_args()
    if args.browser_only:
        md = args.out / "tradeoff.md"
        text = md.read_text(encoding="utf-8")
        text = text.split(BROWSER_SECTION)[0].rstrip("\n") + "\n" + browser_section(args.assets, args.repeat)
        md.write_text(text, encoding="utf-8")
        print(text.split(BROWSER_SECTION)[1])
        return
    ctx = vc10.create_context()
    info = vc10.context_info(ctx)
    renderer = vc10.Renderer(ctx)
    with tempfile.TemporaryDirectory() as tmp:
        rows = study_analytic(renderer, Path(tmp), args.repeat)
        if (args.assets / "decorations.obj").is_file():
            rows += study_course(renderer, args.assets, args.repeat)
    renderer.release()
    ctx.release()
    needs = needs_study(args.repeat)
    lines = [
        "# Speed against accuracy\n",
        f"Generated by `python scripts/tradeoff.py` on {info.renderer} "
        f"({info.version}); t = {T}; times are medians of {args.repeat} warm frames.\n",
    ]
    for scene in ("analytic", "course"):
        sel = [r for r in rows if r["scene"] == scene]
        if not sel:
            continue
        exact = next(
            r
            for r in sel
            if r["scale"] == 1.0
            and r["aa"] == "ssaa3"
            and r["format"] == "rgba8"
            and r["filtering"] == "course"
            and (scene == "course" or r["tessellation"] == "64x128")
        )
        for r in sel:
            r["x_exact"] = r["ms"] / exact["ms"]
        keep = front(sel)
        within = [r for r in sel if r["rms"] <= 2.0]
        fastest = min(within, key=lambda r: r["ms"]) if within else None
        ref_name = (
            "the float64 reference (4x4 supersampled)"
            if scene == "analytic"
            else "GL at twice the size with ssaa3, box-filtered down (36 samples a pixel)"
        )
        lines += [
            f"\n## {scene.capitalize()} scene ({len(sel)} configurations; error against {ref_name})\n",
            f"`exact` configuration: {label(exact)}: {exact['ms']:.1f} ms, RMS {exact['rms']:.3f}.\n",
        ]
        if fastest:
            lines.append(
                f"**Fastest within 2/255 RMS:** {label(fastest)}: {fastest['ms']:.1f} ms, RMS "
                f"{fastest['rms']:.3f}, **x{exact['ms'] / fastest['ms']:.1f} faster than exact**.\n"
            )
        lines += ["Pareto front:\n", "| configuration | ms | x exact | RMS |", "| --- | --- | --- | --- |"]
        for i in sorted(keep, key=lambda i: sel[i]["ms"]):
            r = sel[i]
            lines.append(f"| {label(r)} | {r['ms']:.1f} | {r['x_exact']:.3f} | {r['rms']:.3f} |")
    lines += [
        "\n## Grading: sample count\n",
        "Grading renders each task at every rubric time, so its cost is the frame time times the "
        "number of times t (1, 3 or 5); the presets' verdicts on the corpus are compared in "
        "docs/presets.md.\n",
        "\n## Model only what a scene requires\n",
        "| frame | cold (new process) s | warm ms | GPU bytes built | built |",
        "| --- | --- | --- | --- | --- |",
    ]
    for mode, what in (
        ("lean", "template, no skybox (what it uses)"),
        ("full", "solution + skybox + 2D mipmaps (everything)"),
    ):
        n = needs[mode]
        lines.append(
            f"| {what} | {n['cold_s']:.2f} | {n['warm_ms']:.1f} | {n['bytes']:,} | "
            f"{', '.join(f'{k} {v}' for k, v in sorted(n['created'].items()))} |"
        )
    saved = needs["full"]["bytes"] - needs["lean"]["bytes"]
    lines.append(
        f"\nBuilding only what the template frame uses saves {saved:,} bytes of GPU memory, "
        f"{needs['full']['cold_s'] - needs['lean']['cold_s']:.2f} s cold and "
        f"{needs['full']['warm_ms'] - needs['lean']['warm_ms']:.1f} ms per warm frame.\n"
    )
    if (args.assets / "decorations.obj").is_file():
        lines.append(browser_section(args.assets, args.repeat))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "tradeoff.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    with open(args.out / "tradeoff.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    keep_all = set()
    for scene in ("analytic", "course"):
        idx = [i for i, r in enumerate(rows) if r["scene"] == scene]
        sub = front([rows[i] for i in idx])
        keep_all |= {idx[j] for j in sub}
    plot(rows, keep_all, args.out / "tradeoff.png", f"vc10 speed against accuracy ({info.renderer})")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
