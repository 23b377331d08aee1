"""overview.html: a class at a glance, self-contained (pictures inline, like the report).

The distribution of totals, each test's pass rate, the causes named most often with the students
behind each, the submissions to look at (the grader's own failures first, then the ones whose
probe and render disagree), and a gallery of every student's render at the first rubric time
beside the solution's, sorted by score, each linking to that student's report. Every name and text
is escaped; the numbers are summary.csv's.
"""

from __future__ import annotations

import base64
import html
from collections import defaultdict
from pathlib import Path

from vc10.core.atomic import write_atomic

BINS = 10


def _uri(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii") if path.is_file() else ""


def _link(out_dir: Path, r: dict) -> str:
    for name in ("report.html", "results.json"):
        if (out_dir / r["submission"] / name).is_file():
            return f"{r['submission']}/{name}"
    return ""


def _who(r: dict) -> str:
    return r["student"] or r["submission"]


def write_overview(out_dir: Path, rows: list[dict], test_names: list[str]) -> Path:
    e = html.escape
    graded = [r for r in rows if not r["graders_fault"]]
    top = max([r["max_score"] for r in rows] + [1.0])
    counts = [0] * BINS
    for r in graded:
        counts[min(BINS - 1, int(BINS * r["score"] / top))] += 1
    peak = max(counts + [1])
    bars = "".join(  # 16 px above the tallest bar for its count
        f'<g><rect x="{k * 44 + 4}" y="{146 - 120 * c / peak:.1f}" width="40" height="{120 * c / peak:.1f}" fill="#4a78b5"/>'
        f'<text x="{k * 44 + 24}" y="164" text-anchor="middle">{round(k * top / BINS):g}</text>'
        f'<text x="{k * 44 + 24}" y="{142 - 120 * c / peak:.1f}" text-anchor="middle" class="count">{c}</text></g>'
        for k, c in enumerate(counts)
    )
    histogram = f'<svg id="histogram" width="{BINS * 44 + 8}" height="172" role="img" aria-label="totals">{bars}</svg>'
    rates = []
    for name in test_names:
        done = [r for r in graded if name in r["tests"]]
        ok = sum(r["tests"][name]["passed"] for r in done)
        share = 100 * ok / len(done) if done else 0.0
        rates.append(
            f'<tr data-test="{e(name)}" data-passed="{ok}" data-of="{len(done)}"><td>{e(name)}</td>'
            f"<td>{ok} of {len(done)}</td><td>{share:.0f} %</td></tr>"
        )
    causes: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in graded:
        for name, t in r["tests"].items():
            if not t["passed"] and t["cause"]:
                causes[(name, t["cause"])].append(r)
    cause_rows = "".join(
        f'<tr data-count="{len(who)}"><td>{len(who)}</td><td>{e(name)}</td><td>{e(text)}</td><td>'
        + ", ".join(f'<a href="{e(_link(out_dir, r))}">{e(_who(r))}</a>' for r in who)
        + "</td></tr>"
        for (name, text), who in sorted(causes.items(), key=lambda kv: (-len(kv[1]), kv[0]))[:40]
    )
    look = [r for r in rows if r["graders_fault"]] + [r for r in rows if r["human_look"] and not r["graders_fault"]]
    look_rows = "".join(
        f'<tr class="{"fault" if r["graders_fault"] else "look"}"><td><a href="{e(_link(out_dir, r))}">{e(_who(r))}</a></td>'
        f"<td>{'the grader could not grade it: ' + e(r['problem'] or str(r['exit'])) if r['graders_fault'] else e(r['human_look'])}</td></tr>"
        for r in look
    )
    solution = next(
        (
            _uri(out_dir / r["submission"] / "solution_t0.png")
            for r in rows
            if (out_dir / r["submission"] / "solution_t0.png").is_file()
        ),
        "",
    )
    cards = []
    for r in sorted(rows, key=lambda r: (-r["score"], _who(r))):
        pic = _uri(out_dir / r["submission"] / "student_t0.png")
        img = f'<img alt="{e(_who(r))}, t = 0" src="{pic}">' if pic else '<div class="none">no picture</div>'
        sol = f'<img alt="the course solution, t = 0" src="{solution}">' if solution else ""
        cards.append(
            f'<figure class="card" data-score="{r["score"]:g}"><a href="{e(_link(out_dir, r))}">{img}{sol}</a>'
            f"<figcaption>{e(_who(r))}: {r['score']:g}/{r['max_score']:g}</figcaption></figure>"
        )
    mean = sum(r["score"] for r in graded) / len(graded) if graded else 0.0
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>vc10: class overview</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; color: #222; }}
table {{ border-collapse: collapse; margin: .5em 0 1.5em; }}
td, th {{ border: 1px solid #ccc; padding: .25em .6em; text-align: left; vertical-align: top; }}
svg text {{ font-size: 11px; }} svg text.count {{ fill: #333; }}
.gallery {{ display: flex; flex-wrap: wrap; gap: .8em; }}
.card {{ margin: 0; }} .card img {{ width: 160px; display: inline-block; margin-right: 2px; }}
.none {{ width: 160px; height: 120px; background: #eee; display: inline-block; }}
tr.fault td:first-child {{ color: #b00020; }}
</style></head><body>
<h1>Class overview</h1>
<p id="totals"><span id="n-submissions">{len(rows)}</span> submissions; <span id="n-graded">{len(graded)}</span> graded,
<span id="n-faults">{len(rows) - len(graded)}</span> not graded for the grader's own reasons; mean score
<span id="mean">{mean:.1f}</span> of {top:g}.</p>
<h2>Totals</h2>{histogram}
<h2>Tests</h2><table id="tests"><tr><th>test</th><th>passed</th><th>rate</th></tr>{"".join(rates)}</table>
<h2>Causes named most often</h2><table id="causes"><tr><th>students</th><th>test</th><th>cause</th><th>who</th></tr>{cause_rows}</table>
<h2>To look at</h2><table id="look"><tr><th>submission</th><th>why</th></tr>{look_rows}</table>
<h2>Renders at the first rubric time (each beside the course solution's), by score</h2>
<div class="gallery" id="gallery">{"".join(cards)}</div>
</body></html>
"""
    return write_atomic(out_dir / "overview.html", page)
