"""overview.html: a class at a glance, self-contained (pictures inline, like the report), for the
teaching assistant: a Jinja2 template with autoescaping (``templates/overview.html.j2``).

The distribution of totals (axes labelled, full marks in a bar of their own); per test, as
Gradescope's question statistics: mean points, pass rate, the distribution of points, and the
causes its feedback named with the students behind each (failures only a counterexample explains
together as "other"); the hand-ins to look at, and why (left out where there are none); the
students with no submission, apart from the graded and out of every number; and a gallery of every
graded student's render beside the solution's, labelled, larger on a click. Every number is
summary.csv's.
"""

from __future__ import annotations

import base64
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from vc10.core import pages
from vc10.core.atomic import write_atomic
from vc10.grading.outcome import DIFFERS, read_causes

BINS = 10
TEMPLATES = Path(__file__).resolve().parent / "templates"
NO_SUBMISSION = "no submission"
OTHER = "other"


def _uri(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii") if path.is_file() else ""


def _folder(r: dict) -> str:
    return r.get("folder") or r["submission"]


def _link(out_dir: Path, r: dict) -> str:
    for name in ("report.html", "results.json"):
        if (out_dir / _folder(r) / name).is_file():
            return f"{_folder(r)}/{name}"
    return ""


def who(r: dict) -> str:
    return r["student"] or r["submission"]


def submitted(r: dict) -> bool:
    """A row with a grade: handed in, and graded (not the grader's own failure)."""
    return r["exit"] != NO_SUBMISSION and not r["graders_fault"]


@dataclass
class Bar:
    label: str
    count: int
    x: float
    height: float


@dataclass
class CauseRow:
    """One kind of cause and the students whose test failed of it, with what their feedback said
    (each wording once, the most said first); ``other``: said only by a counterexample or a picture."""

    texts: list[str]
    students: list[tuple[str, str]]  # (name, link)
    other: bool = False


@dataclass
class TestStats:
    name: str
    max_points: float
    mean: float
    passed: int
    of: int
    points: list[tuple[str, int]]  # (points, students)
    causes: list[CauseRow] = field(default_factory=list)

    @property
    def rate(self) -> float:
        return 100 * self.passed / self.of if self.of else 0.0


def histogram(scores: list[float], top: float) -> list[Bar]:
    """Bins of a tenth of the maximum, and full marks in a bar of their own."""
    counts = [0] * (BINS + 1)
    for s in scores:
        counts[BINS if s >= top else min(BINS - 1, int(BINS * s / top))] += 1
    peak = max(counts + [1])
    step = top / BINS
    labels = [f"{k * step:g}-{(k + 1) * step - (1 if step >= 2 else 0):g}" for k in range(BINS)] + [f"{top:g}"]
    return [Bar(label, c, 50 + k * 46, 120 * c / peak) for k, (label, c) in enumerate(zip(labels, counts))]


def test_stats(out_dir: Path, rows: list[dict], name: str) -> TestStats:
    done = [r for r in rows if name in r["tests"]]
    top = max((r["tests"][name]["max_score"] for r in done), default=0.0)
    passed = sum(r["tests"][name]["passed"] for r in done)
    mean = sum(r["tests"][name]["score"] for r in done) / len(done) if done else 0.0
    points = sorted(Counter(f"{r['tests'][name]['score']:g}" for r in done).items(), key=lambda kv: -float(kv[0]))
    by: dict[str, list[dict]] = defaultdict(list)
    for r in done:
        t = r["tests"][name]
        if not t["passed"]:
            by[kind_of(out_dir, r, name)].append(r)
    causes = [_cause_row(out_dir, name, kind, rs) for kind, rs in by.items()]
    causes.sort(key=lambda c: (c.other, -len(c.students), c.texts))
    return TestStats(name, top, mean, passed, len(done), points, causes)


def kind_of(out_dir: Path, r: dict, name: str) -> str:
    """What ``r``'s failed test ``name`` is grouped by: the kind of its cause and its parameters, as
    the grade recorded them (:func:`vc10.grading.outcome.read_causes`), whatever the words; a
    hand-in graded without that record, by its sentence; ``other`` where only a counterexample or
    the picture says how it differs."""
    cause = read_causes(out_dir / _folder(r)).get(name)
    if cause is None:
        return r["tests"][name]["cause"] or OTHER
    if cause.kind == DIFFERS:
        return OTHER
    return cause.kind + "".join(f"\0{k}={v}" for k, v in sorted(cause.params.items()))


def _cause_row(out_dir: Path, name: str, kind: str, rs: list[dict]) -> CauseRow:
    said = Counter(r["tests"][name]["cause"] for r in rs if r["tests"][name]["cause"])
    texts = [text for text, _ in sorted(said.items(), key=lambda kv: (-kv[1], kv[0]))]
    return CauseRow(texts, [(who(r), _link(out_dir, r)) for r in sorted(rs, key=who)], kind == OTHER)


def similar_sections(similarity: dict | None, test_names: list[str]) -> list[dict]:
    """The overview's "Similar hand-ins": per task, how many hand-ins were compared and the pairs
    at or above the threshold (each its sentence and its side-by-side page)."""
    if not similarity or similarity.get("error"):
        return []
    return [
        {
            "task": name,
            "compared": similarity["compared"].get(name, 0),
            "unweighed": name in similarity.get("unweighed", []),
            "pairs": [p for p in similarity["pairs"] if p["task"] == name],
        }
        for name in test_names
    ]


def write_overview(
    out_dir: Path,
    rows: list[dict],
    test_names: list[str],
    scene: str = "",
    absent: list[dict] | None = None,
    time: float | None = None,
    changes: list[dict] | None = None,
    similarity: dict | None = None,
) -> Path:
    """``absent``: worksheet participants with no row in the export (no submission either);
    ``time``: the rubric time the gallery's renders show; ``changes``: classbook's, for the
    worksheet grades kept or replaced; ``similarity``: what ``vc10.grading.similarity.output``
    wrote (the pairs at or above its threshold, by task)."""
    graded = [r for r in rows if submitted(r)]
    top = max([r["max_score"] for r in graded] + [1.0])
    missing = [
        (who(r), "handed in nothing" + (f": {r['problem']}" if r.get("problem") else ""))
        for r in rows
        if r["exit"] == NO_SUBMISSION
    ]
    missing += [
        (a["student"] or f"Participant {a['identifier']}", "in the worksheet, not in the export") for a in absent or []
    ]
    look = [
        (who(r), _link(out_dir, r), "the grader could not grade it: " + (r["problem"] or str(r["exit"])))
        for r in rows
        if r["graders_fault"]
    ]
    look += [(who(r), _link(out_dir, r), r["human_look"]) for r in graded if r["human_look"]]
    solution = next(
        (
            _uri(out_dir / _folder(r) / "solution.png")
            for r in rows
            if (out_dir / _folder(r) / "solution.png").is_file()
        ),
        "",
    )
    cards = [
        {
            "who": who(r),
            "score": f"{r['score']:g}",
            "max": f"{r['max_score']:g}",
            "link": _link(out_dir, r),
            "picture": _uri(out_dir / _folder(r) / "student.png"),
        }
        for r in sorted(graded, key=lambda r: (-r["score"], who(r)))
    ]
    page = pages.render(
        TEMPLATES,
        "overview.html.j2",
        n_rows=len(rows),
        n_graded=len(graded),
        n_missing=len(missing),
        n_empty=sum(1 for r in rows if r["exit"] == NO_SUBMISSION),
        n_absent=len(absent or []),
        n_faults=sum(1 for r in rows if r["graders_fault"]),
        mean=f"{sum(r['score'] for r in graded) / len(graded):.1f}" if graded else "-",
        top=f"{top:g}",
        scene=scene,
        bars=histogram([r["score"] for r in graded], top),
        tests=[test_stats(out_dir, graded, n) for n in test_names],
        look=look,
        missing=missing,
        cards=cards,
        solution=solution,
        time="" if time is None else f"{time:g}",
        grades=[(c["student"] or c["submission"], c["worksheet"]) for c in changes or [] if c.get("worksheet")],
        similar=similar_sections(similarity, test_names),
        similar_threshold=f"{100 * similarity['threshold']:.0f}" if similarity else "",
        similar_refs=similarity["references"] if similarity else [],
        similar_small=f"{100 * similarity.get('small_threshold', 0):.0f}" if similarity else "",
        similar_error=(similarity or {}).get("error", ""),
    )
    return write_atomic(out_dir / "overview.html", page)
