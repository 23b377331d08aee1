"""What the similarity pass writes: similarity.csv (a row per pair at or above the threshold:
the task, the two hand-ins or a hand-in and a reference, the share, the shared file lines) and a
side-by-side page per pair (``similar/pair-N.html``, an autoescaped template, self-contained)
with the shared text marked; and what summary.json and the overview say of them. The words are
neutral: two regions *share* a passage, nobody is said to have copied it."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vc10.core import pages
from vc10.core.atomic import write_atomic
from vc10.grading.handin.tokens import format_ranges
from vc10.grading.similarity.classwide import SMALL_THRESHOLD, UNWEIGHED, ClassSimilarity, Doc, Pair
from vc10.grading.spreadsheet import cell

TEMPLATES = Path(__file__).resolve().parent / "templates"
FIELDS = ("task", "a", "a_student", "b", "b_student", "b_is", "share_percent", "a_lines", "b_lines", "page", "note")


def sentence(p: Pair) -> str:
    """What the overview says of a pair: neutral, the numbers only, and how they were weighed."""
    other = f"the reference {p.b.who}" if p.b.reference else p.b.who
    how = "uncommon code, weighted by rarity" if p.weighed else "all their code, not weighted: too few hand-ins"
    return f"{p.a.who} and {other} are {100 * p.share:.0f} % alike in their {p.task} region ({how})"


@dataclass
class Line:
    """A line of a region on the pair page: its file line and its pieces of text, shared or not."""

    line: int | str
    pieces: list[tuple[str, bool]]


def _side(doc: Doc, spans: list[tuple[int, int]]) -> list[Line]:
    """The region's lines, with the ``spans`` both regions share marked (disjoint, as
    ``marks.shared_spans`` gives them: each line looks only at the marks that reach it)."""
    text, at = doc.region.text, 0
    out: list[Line] = []
    marks = sorted(spans)
    first = 0  # the first mark that does not end before this line: each line looks at its own
    for k, line in enumerate(text.split("\n")):
        lo, hi = at, at + len(line)
        pieces: list[tuple[str, bool]] = []
        pos = lo
        while first < len(marks) and marks[first][1] <= lo:
            first += 1
        for m in range(first, len(marks)):
            a, b = marks[m]
            if a >= hi:
                break
            a, b = max(a, lo), min(b, hi)
            if a >= b:
                continue
            if a > pos:
                pieces.append((text[pos:a], False))
            pieces.append((text[a:b], True))
            pos = b
        if pos < hi or not pieces:
            pieces.append((text[pos:hi], False))
        out.append(Line(doc.region.lines[k] if k < len(doc.region.lines) else "", pieces))
        at = hi + 1
    while out and not "".join(t for t, _ in out[-1].pieces).strip():
        out.pop()  # the region's last newline
    return out


def _page(p: Pair, threshold: float) -> str:
    sides = [
        {"who": d.who, "file": d.region.file, "reference": d.reference, "lines": _side(d, s)}
        for d, s in ((p.a, p.a_spans), (p.b, p.b_spans))
    ]
    least = threshold if p.weighed else max(threshold, SMALL_THRESHOLD)
    return pages.render(
        TEMPLATES, "pair.html.j2", sentence=sentence(p), task=p.task, sides=sides, threshold=f"{100 * least:.0f}",
        weighed=p.weighed,
    )  # fmt: skip


PAGES = "_similar"
"""The pair pages' folder in a batch's output: no hand-in's folder can take the name (a results
folder's key never begins with ``_``, :func:`vc10.grading.handin.exports.safe_key`)."""


def write(out_dir: Path, found: ClassSimilarity, rows: list[dict]) -> dict[str, Any]:
    """similarity.csv and the pair pages; returns what summary.json and the overview say."""
    student = {r["folder"]: r["student"] for r in rows}
    folder = out_dir / PAGES
    if folder.is_dir():  # an earlier run's pages: a pair that is no longer listed has no page
        for old in folder.glob("pair-*.html"):
            old.unlink()
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(FIELDS)
    listed = []
    for n, p in enumerate(found.pairs, start=1):
        page = f"{PAGES}/pair-{n}.html"
        write_atomic(out_dir / page, _page(p, found.threshold))
        a_lines, b_lines = format_ranges(p.lines(p.a, p.a_spans)), format_ranges(p.lines(p.b, p.b_spans))
        w.writerow(
            [
                cell(v)
                for v in (
                    p.task,
                    p.a.key,
                    student.get(p.a.key, ""),
                    p.b.key,
                    "" if p.b.reference else student.get(p.b.key, ""),
                    "reference" if p.b.reference else "hand-in",
                    round(100 * p.share, 1),
                    a_lines,
                    b_lines,
                    page,
                    "" if p.weighed else UNWEIGHED,
                )
            ]
        )
        listed.append(
            {
                "task": p.task,
                "a": p.a.key,
                "b": p.b.key,
                "reference": p.b.reference,
                "share": round(p.share, 3),
                "a_lines": a_lines,
                "b_lines": b_lines,
                "page": page,
                "sentence": sentence(p),
                "weighed": p.weighed,
            }
        )
    write_atomic(out_dir / "similarity.csv", buf.getvalue())
    return {
        "threshold": found.threshold,
        "references": found.references,
        "compared": found.compared,
        "unweighed": found.unweighed,
        "small_threshold": SMALL_THRESHOLD,
        "error": found.error,
        "pairs": listed,
    }
