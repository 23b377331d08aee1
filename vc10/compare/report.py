"""A self-contained HTML report (images inline as data URIs) of one or more comparisons."""

from __future__ import annotations

import base64
import html
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from vc10.compare.artifacts import diff_image, heat_image, opaque_rgba8
from vc10.compare.general import Comparison
from vc10.compare.tolerance import LIMITS
from vc10.core.atomic import write_atomic

THUMB_WIDTH = 360


@dataclass(frozen=True)
class ReportCase:
    name: str
    status: str  # pass, fail, stale, missing
    detail: str
    comparison: Comparison | None = None
    expected: np.ndarray | None = None
    obtained: np.ndarray | None = None
    # the whole frames the crops come from, and the crop (x, y, w, h): drawn on both
    whole: tuple[np.ndarray, np.ndarray, tuple[int, int, int, int]] | None = None
    counterexample: str = ""  # what a function-level test found, beside the pictures


def data_uri(frame: np.ndarray, width: int = THUMB_WIDTH) -> str:
    """The frame (shrunk to ``width``) as a PNG data URI. zlib level 3: a 360x270 frame in about
    11 ms and 68 KB, where Pillow's ``optimize=True`` took 140 ms for 54 KB; a report is opened
    once in a browser, and grade-batch writes one per submission (12 pictures where two tasks
    fail), so its encoding was most of a batch's own CPU time."""
    img = Image.fromarray(frame, "RGBA")
    if img.width > width:
        img = img.resize((width, max(1, round(img.height * width / img.width))), Image.Resampling.BOX)
    buf = io.BytesIO()
    img.save(buf, format="PNG", compress_level=3)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def marked(frame: np.ndarray, box: tuple[int, int, int, int]) -> np.ndarray:
    """The frame with the crop's rectangle drawn on it (3 px, magenta, visible on any scene)."""
    from PIL import ImageDraw

    img = Image.fromarray(opaque_rgba8(frame), "RGBA")
    x, y, w, h = box
    width = max(3, img.width // 240)
    ImageDraw.Draw(img).rectangle([x, y, x + w - 1, y + h - 1], outline=(255, 0, 255, 255), width=width)
    return np.asarray(img)


def _images(case: ReportCase) -> str:
    if case.expected is None or case.obtained is None:
        return ""
    items = []
    if case.whole is not None:
        full_exp, full_got, box = case.whole
        items += [
            ("course solution, whole frame (the crop marked)", marked(full_exp, box)),
            ("yours, whole frame (the crop marked)", marked(full_got, box)),
        ]
    items += [("expected (crop)" if case.whole else "expected", opaque_rgba8(case.expected))]
    items += [("obtained (crop)" if case.whole else "obtained", opaque_rgba8(case.obtained))]
    if case.expected.shape[:2] == case.obtained.shape[:2]:
        items += [
            ("difference x8", diff_image(case.expected, case.obtained)),
            ("heat (worst channel)", heat_image(case.expected, case.obtained)),
        ]
    figures = "".join(
        f'<figure><img alt="{html.escape(label)}" src="{data_uri(img)}">'
        f"<figcaption>{html.escape(label)}</figcaption></figure>"
        for label, img in items
    )
    if case.counterexample:
        figures += (
            '<figure class="counterexample"><figcaption>what your code computes (function-level test)</figcaption>'
            f"<p>{html.escape(case.counterexample)}</p></figure>"
        )
    return figures


def _metrics(c: Comparison | None) -> str:
    if c is None or not c.size_ok:
        return ""
    tol = c.tolerance
    rows = [
        (lim.label(tol), lim.shown(getattr(c, lim.metric)), f"&le; {lim.allowed(lim.bound(tol))}") for lim in LIMITS
    ]
    rows += [
        (f"over {tol.threshold:g}/255", f"{100 * c.over_threshold:.3f} %", ""),
        ("max |difference| (RGB)", ", ".join(f"{v:g}" for v in c.max_abs), ""),
        ("NaN/Inf pixels", str(c.nonfinite), "0"),
    ]
    if c.flip_mean is not None:
        rows.append(("FLIP mean", f"{c.flip_mean:.4f}", ""))
    body = "".join(f"<tr><td>{a}</td><td>{b}</td><td>{t}</td></tr>" for a, b, t in rows)
    return f'<table class="metrics"><tr><th>metric</th><th>value</th><th>allowed</th></tr>{body}</table>'


def render_html(cases: list[ReportCase], title: str = "vc10 comparison report") -> str:
    passed = sum(c.status == "pass" for c in cases)
    summary = "".join(
        f'<tr class="{html.escape(c.status)}"><td><a href="#{html.escape(c.name)}">{html.escape(c.name)}</a>'
        f"</td><td>{html.escape(c.status)}</td><td>{html.escape(c.detail)}</td></tr>"
        for c in cases
    )
    sections = "".join(
        f'<section id="{html.escape(c.name)}" class="{html.escape(c.status)}"><h2>{html.escape(c.name)} '
        f"&mdash; {html.escape(c.status)}</h2><p>{html.escape(c.detail)}</p>{_metrics(c.comparison)}"
        f'<div class="images">{_images(c)}</div></section>'
        for c in cases
    )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; color: #222; }}
table {{ border-collapse: collapse; margin: .5em 0; }}
td, th {{ border: 1px solid #ccc; padding: .25em .6em; text-align: left; }}
tr.pass td:nth-child(2), section.pass h2 {{ color: #186a1e; }}
tr.fail td:nth-child(2), tr.stale td:nth-child(2), tr.missing td:nth-child(2),
section.fail h2, section.stale h2, section.missing h2 {{ color: #b00020; }}
.images {{ display: flex; flex-wrap: wrap; gap: .6em; }}
figure {{ margin: 0; }} figcaption {{ font-size: .85em; color: #555; }}
figure.counterexample {{ max-width: 22em; border-left: 3px solid #b00020; padding-left: .6em; }}
</style></head><body>
<h1>{html.escape(title)}</h1>
<p id="totals">{passed} passed, {len(cases) - passed} failed</p>
<table id="summary"><tr><th>case</th><th>status</th><th>detail</th></tr>{summary}</table>
{sections}
</body></html>
"""


def write_report(path: Path, cases: list[ReportCase], title: str = "vc10 comparison report") -> Path:
    return write_atomic(path, render_html(cases, title))
