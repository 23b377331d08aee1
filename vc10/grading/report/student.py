"""What the student's report shows, test by test, from the grading child's outcome and the
results.json written from it: a headline, what to change, the counterexample as a table, the
test's own pictures, and how it was graded folded away. The page is the template's
(``templates/report.html.j2``, autoescaped); this module only decides what goes on it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vc10.compare.artifacts import diff_image, opaque_rgba8
from vc10.compare.report import data_uri, marked
from vc10.core import pages
from vc10.core.atomic import write_atomic
from vc10.core.images import load_frame
from vc10.grading import feedback
from vc10.grading.outcome import EvidenceRecord, Outcome, TaskOutcome

TEMPLATES = Path(__file__).resolve().parent / "templates"


@dataclass(frozen=True)
class Picture:
    alt: str  # what the picture shows, for a reader who cannot see it
    caption: str
    uri: str


@dataclass(frozen=True)
class Curve:
    """Task 1's plot: the specular against the angle between R and V, in SVG coordinates."""

    yours: list[tuple[float, float]]
    expected: list[tuple[float, float]]
    found: list[tuple[float, float]]  # the formula the feedback found for the specular ([] where none)
    width: int = 360
    height: int = 200
    x_ticks: list[tuple[float, str]] = field(default_factory=list)
    y_ticks: list[tuple[float, str]] = field(default_factory=list)


@dataclass
class Section:
    anchor: str
    name: str
    passed: bool
    points: str
    headline: str
    change: str = ""
    example: list[tuple[str, str]] = field(default_factory=list)  # (row, value): inputs, yours, expected
    notes: list[str] = field(default_factory=list)
    pictures: list[tuple[str, list[Picture]]] = field(default_factory=list)  # (what they show, pictures)
    wholes: list[Picture] = field(default_factory=list)
    curve: Curve | None = None
    formulas: list[tuple[str, str, str]] = field(default_factory=list)  # (what, yours as found, the exercise's)
    graded: list[str] = field(default_factory=list)  # region and method
    metrics: list[str] = field(default_factory=list)  # the instructor's figures


def _points(test: dict[str, Any] | None) -> str:
    if not test:
        return ""
    return f"{test.get('score', 0):g} / {test.get('max_score', 0):g}"


def _curve(points: Sequence[Sequence[float]]) -> Curve | None:
    if len(points) < 5:
        return None
    w, h, left, bottom, top, right = 360, 200, 44, 34, 10, 10
    xmax = max(40.0, max(p[0] for p in points))
    x = lambda a: left + (w - left - right) * a / xmax  # noqa: E731
    y = lambda s: top + (h - top - bottom) * (1 - max(0.0, min(1.0, s)))  # noqa: E731
    step = max(1, len(points) // 300)  # a few hundred marks at most
    yours = [(round(x(p[0]), 1), round(y(p[1]), 1)) for p in points[::step]]
    expected = [(round(x(p[0]), 1), round(y(p[2]), 1)) for p in points[::step]]
    found = [(round(x(p[0]), 1), round(y(p[3]), 1)) for p in points[::step] if len(p) > 3]
    x_ticks = [(round(x(a), 1), f"{a:g}") for a in range(0, int(xmax) + 1, 10)]
    y_ticks = [(round(y(s), 1), f"{s:g}") for s in (0, 0.5, 1)]
    return Curve(yours, expected, found, w, h, x_ticks, y_ticks)


def _frame(path: str) -> np.ndarray:
    """An evidence picture as the child saved it: RGBA8 ``.npy`` (the report encodes each picture
    itself, so a PNG the child wrote was encoded twice), or a PNG (a hand-built outcome)."""
    return opaque_rgba8(load_frame(path))


def _pictures(section: Section, evidence: list[EvidenceRecord]) -> None:
    for ev in evidence:
        exp, got = _frame(ev.expected), _frame(ev.obtained)
        label = ev.label
        if ev.kind == "sphere":
            section.pictures.append(
                (
                    label,
                    [
                        Picture(f"{label}: the course solution's shading", "course solution", data_uri(exp, 256)),
                        Picture(f"{label}: your shading", "yours", data_uri(got, 256)),
                        Picture(
                            f"{label}: the difference, 8 times brighter",
                            "difference x8",
                            data_uri(diff_image(exp, got), 256),
                        ),
                    ],
                )
            )
            section.curve = _curve(ev.curve)
            continue
        section.pictures.append(
            (
                label,
                [
                    Picture(
                        f"{label}: the course solution's picture, cropped", "course solution (crop)", data_uri(exp)
                    ),
                    Picture(f"{label}: your picture, cropped", "yours (crop)", data_uri(got)),
                    Picture(
                        f"{label}: the difference, 8 times brighter", "difference x8", data_uri(diff_image(exp, got))
                    ),
                ],
            )
        )
        if ev.full_expected:
            box = ev.box
            full_exp, full_got = _frame(ev.full_expected), _frame(ev.full_obtained)
            section.wholes += [
                Picture(
                    f"{label}: the course solution's whole frame, the crop marked by a magenta box",
                    "course solution, whole frame (the crop marked)",
                    data_uri(marked(full_exp, box)),
                ),
                Picture(
                    f"{label}: your whole frame, the crop marked by a magenta box",
                    "yours, whole frame (the crop marked)",
                    data_uri(marked(full_got, box)),
                ),
            ]


def section(task: TaskOutcome, test: dict[str, Any] | None) -> Section:
    """One test's section from the child's task record and its results.json test."""
    tag = task.tag or f"task{task.task}"
    s = Section(
        anchor=f"test-{tag}",
        name=task.name,
        passed=bool(test["score"] >= test["max_score"]) if test else task.passed,
        points=_points(test),
        headline=task.summary,
        change=task.change,
        formulas=[(str(a), str(b), str(c)) for a, b, c in task.formulas],
    )
    found = task.counterexample
    if found is not None:
        s.example = [("inputs", found.inputs), ("yours", found.yours), ("expected", found.expected)]
    shown = feedback.counterexample(found) if found is not None else None  # the table says it
    for line in task.output:
        if line != s.change and line != shown and not line.startswith(feedback.PICTURE_POINTER):
            s.notes.append(line)  # the pointer to the pictures is for results.json: here they are
    _pictures(s, task.evidence)
    if task.region:
        s.graded.append(f"Region: {task.region}")
    if task.method:
        s.graded.append(f"Graded by: {task.method}")
    s.metrics = list(task.details)
    return s


def sections(outcome: Outcome, res: dict[str, Any]) -> list[Section]:
    tests = {t.get("name"): t for t in res.get("tests", [])}
    return [section(t, tests.get(t.name)) for t in outcome.tasks]


def render(outcome: Outcome, res: dict[str, Any], who: str) -> str:
    """The whole page (one self-contained HTML file: pictures inline, no script, no fetch)."""
    graded = outcome.graded
    return pages.render(
        TEMPLATES,
        "report.html.j2",
        who=who,
        score=f"{res.get('score', 0):g}",
        max_score=f"{sum(t.get('max_score', 0) for t in res.get('tests', [])):g}",
        graded=graded,
        sections=sections(outcome, res) if graded else [],
        notes=list(outcome.notes) if graded else [],
        output=res.get("output", ""),
    )


def write(path: Path, outcome: Outcome, res: dict[str, Any], who: str) -> Path:
    return write_atomic(path, render(outcome, res, who))
