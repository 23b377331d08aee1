"""`vc10 parity`: one scene drawn by vc10 (EGL) and by Chromium's WebGL, and how far apart they are.

For each time and antialiasing mode: the share of pixels within 8/255 and the RMS (the brief's
two numbers, :func:`vc10.compare.metrics.pixel_stats`), the largest difference, and where the pixels
that differ by more than 8/255 lie: on silhouettes (within 2 pixels of a bauble's edge), inside
the baubles (normal-map glitter, highlights), or in the sky. vc10's ``msaa4`` is set against the
browser's own antialiasing (``antialias: true``), ``none`` against ``antialias: false``.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from vc10.compare.metrics import pixel_stats
from vc10.core.render import RenderOptions

if TYPE_CHECKING:
    from vc10.browser.chromium import BrowserRenderer
    from vc10.core.render import Renderer
    from vc10.core.scene import Scene


@dataclass(frozen=True)
class ParityRow:
    scene: str
    t: float
    aa: str
    within8: float  # share of pixels, 0..1
    rms: float
    max_abs: float
    silhouette: float  # share of all pixels that differ by more than 8/255 there
    interior: float
    sky: float
    browser_ms: float
    gl_ms: float


def _grow(mask: np.ndarray, steps: int) -> np.ndarray:
    out = mask.copy()
    for _ in range(steps):
        out = out | np.roll(out, 1, 0) | np.roll(out, -1, 0) | np.roll(out, 1, 1) | np.roll(out, -1, 1)
    return out


def where_they_differ(a: np.ndarray, b: np.ndarray, baubles: np.ndarray) -> tuple[float, float, float]:
    """Shares of all pixels differing by more than 8/255 on silhouettes, inside baubles, in the sky."""
    bad = np.abs(a[..., :3].astype(np.int16) - b[..., :3].astype(np.int16)).max(-1) > 8
    edge = _grow(baubles, 2) & _grow(~baubles, 2)
    n = bad.size
    return (
        float((bad & edge).sum()) / n,
        float((bad & baubles & ~edge).sum()) / n,
        float((bad & ~baubles & ~edge).sum()) / n,
    )


def parity(
    scene: Scene,
    times: list[float],
    aas: list[str],
    browser: BrowserRenderer,
    renderer: Renderer,
    frames: list | None = None,
) -> list[ParityRow]:
    """One row per (AA mode, time); ``frames`` (a list) also receives (row, browser frame, vc10 frame)."""
    rows = []
    for aa in aas:
        for t in times:
            t0 = time.perf_counter()
            web = browser.render(scene, t, antialias=aa != "none")
            t1 = time.perf_counter()
            gl = renderer.render(scene, t, RenderOptions(aa=aa))  # type: ignore[arg-type]
            t2 = time.perf_counter()
            stats = pixel_stats(web, gl)
            sil, inner, sky = where_they_differ(web, gl, renderer.coverage(scene, t))
            rows.append(
                ParityRow(
                    scene.name,
                    t,
                    aa,
                    stats.within8,
                    stats.rms,
                    max(stats.max_abs),
                    sil,
                    inner,
                    sky,
                    1000 * (t1 - t0),
                    1000 * (t2 - t1),
                )
            )
            if frames is not None:
                frames.append((rows[-1], web, gl))
    return rows


def write_html(path, frames: list, title: str) -> None:
    """The rows as vc10's self-contained HTML report: the browser's frame (expected) beside vc10's."""
    from vc10.compare.metrics import compare
    from vc10.compare.report import ReportCase, write_report
    from vc10.compare.tolerance import BROWSER_TOLERANCE

    cases = []
    for row, web, gl in frames:
        comp = compare(web, gl, BROWSER_TOLERANCE)
        text = (
            f"{100 * row.within8:.3f} % within 8/255, RMS {row.rms:.3f}, max {row.max_abs:g}; off by more "
            f"than 8/255: {100 * row.silhouette:.3f} % on silhouettes, {100 * row.interior:.3f} % inside, "
            f"{100 * row.sky:.3f} % sky"
        )
        cases.append(
            ReportCase(f"{row.scene} t={row.t:g} {row.aa}", "pass" if comp.passed else "fail", text, comp, web, gl)
        )
    write_report(path, cases, title=title)


HEADER = (
    "scene",
    "t",
    "AA",
    "within 8/255",
    "RMS",
    "max",
    "off: silhouettes",
    "inside",
    "sky",
    "browser ms",
    "vc10 ms",
)


def _cells(r: ParityRow) -> tuple[str, ...]:
    aa = "msaa4 / browser AA" if r.aa != "none" else "none"
    return (
        r.scene,
        f"{r.t:g}",
        aa,
        f"{100 * r.within8:.3f} %",
        f"{r.rms:.3f}",
        f"{r.max_abs:g}",
        f"{100 * r.silhouette:.3f} %",
        f"{100 * r.interior:.3f} %",
        f"{100 * r.sky:.3f} %",
        f"{r.browser_ms:.0f}",
        f"{r.gl_ms:.0f}",
    )


def text_table(rows: list[ParityRow]) -> str:
    cells = [HEADER] + [_cells(r) for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(HEADER))]
    return "\n".join("  ".join(c[i].ljust(widths[i]) for i in range(len(HEADER))) for c in cells)


def markdown_table(rows: list[ParityRow]) -> str:
    lines = ["| " + " | ".join(HEADER) + " |", "|" + " --- |" * len(HEADER)]
    lines += ["| " + " | ".join(_cells(r)) + " |" for r in rows]
    return "\n".join(lines)


def as_json(rows: list[ParityRow]) -> str:
    return json.dumps([asdict(r) for r in rows], indent=2)
