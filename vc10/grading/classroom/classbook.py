"""What a class's grades become: rows per student, summary.csv/.json, and the changes against an
earlier run (Moodle's grading worksheet: ``vc10.grading.classroom.worksheet``). Everything here is read by people in a
spreadsheet: a text that starts with ``=``, ``+``, ``-``, ``@``, a tab or a carriage return is
written with a leading ``'`` so that it stays text (no formula; :func:`cell`), and untouched worksheet rows keep every byte.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

from vc10.core.atomic import write_atomic
from vc10.errors import InputError
from vc10.grading.handin.exports import Entry
from vc10.grading.outcome import read_causes
from vc10.grading.platforms import gradescope
from vc10.grading.platforms.results_json import Said, recorded
from vc10.grading.spreadsheet import cell


def row(e: Entry, res: dict | None, exit: Any, said: Said | None = None) -> dict:
    """One student's row: who (the entry), the score and each test's points (results.json's
    numbers), how the grade ended, and what the grade said first (``said``: each failed test's
    cause, the problem; empty where None, a grade never started)."""
    said = said or Said()
    tests: dict[str, dict] = {}
    extra = (res or {}).get("extra_data", {})
    for t in (res or {}).get("tests", []):
        passed = t.get("status") == "passed"
        tests[t["name"]] = {
            "score": float(t.get("score") or 0.0),
            "max_score": float(t.get("max_score") or 0.0),
            "passed": passed,
            "cause": "" if passed else said.tests.get(t["name"], ""),
        }
    return {
        "submission": e.name or e.key,  # as written
        "folder": e.key,  # its results folder: file-safe
        "student": e.student,
        "identifier": e.identifier,
        "source": e.source,
        "score": float((res or {}).get("score") or 0.0),
        "max_score": sum(t["max_score"] for t in tests.values()),
        "exit": exit,
        "graders_fault": "yes" if extra.get("graders_fault") else "",
        "human_look": "; ".join(f"{n}: {why}" for n, why in (extra.get("human_look") or {}).items()),
        "problem": e.problem or said.problem,
        "tests": tests,
    }


def kept(folder: Path, res: dict, before: dict | None) -> Said:
    """What a grade kept from an earlier run (``res``, its results.json in ``folder``) said first:
    the causes of the row that run wrote for it (``before``, from the summary.json it left) where
    that row's points are these; else the causes the grade recorded (causes.json, said as
    :func:`vc10.grading.platforms.results_json.recorded` says them), and no cause for a failed test
    it recorded none of (a grade by a version before causes.json, a run stopped before its
    summary that failed a test without naming a cause: its results.json and report say why;
    ``--force`` grades it again). Its problem column stays empty, as it always did for a kept
    grade, whatever it ended with (a kept bad hand-in, time-out or crash as well)."""
    if before is not None and _same_points(before, res):
        return Said({n: t["cause"] for n, t in before["tests"].items() if not t["passed"]})
    judge = str(res.get("extra_data", {}).get("webgl_judge") or "")
    return recorded(read_causes(folder), judge)


def _same_points(before: dict, res: dict) -> bool:
    """Whether an earlier row is the row of this results.json: the same score, the same tests,
    each with the same points and verdict, and a cause for each."""
    tests = before.get("tests")
    if not isinstance(tests, dict) or before.get("score") != float(res.get("score") or 0.0):
        return False
    ours = {t["name"]: (float(t.get("score") or 0.0), t.get("status") == "passed") for t in res.get("tests", [])}
    theirs = {
        n: (t.get("score"), t.get("passed"))
        for n, t in tests.items()
        if isinstance(t, dict) and isinstance(t.get("cause"), str)
    }
    return ours == theirs


def write_summary(
    out_dir: Path, rows: list[dict], test_names: list[str], changes: list[dict] | None = None, **extra: Any
) -> None:
    """summary.csv and summary.json (``extra``: more of the run for summary.json: the scene, the
    worksheet's unmatched students)."""
    fields = ["submission", "folder", "student", "identifier", "score", "max_score", "exit", "graders_fault"]
    fields += ["human_look"] + [f for n in test_names for f in (n, f"{n}: cause")] + ["problem"]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(fields)
    for r in rows:
        per = [x for n in test_names for x in _test_cells(r, n)]
        w.writerow([cell(r[f]) for f in fields[:9]] + per + [cell(r.get("problem", ""))])
    write_atomic(out_dir / "summary.csv", buf.getvalue())
    summary: dict[str, Any] = {"tests": test_names, "submissions": rows, **extra}
    if changes is not None:
        summary["changes"] = changes
    gradescope.write_json_atomic(out_dir / "summary.json", summary)


def _test_cells(r: dict, name: str) -> list[str]:
    t = r["tests"].get(name)
    return ["", ""] if t is None else [cell(t["score"]), cell(t["cause"])]


# --- against an earlier run ------------------------------------------------------------------------


def earlier_rows(out_dir: Path) -> dict[str, dict]:
    """The rows of the summary.json an earlier run left in ``out_dir``, by results folder (none
    where it left none, or none that can be read)."""
    try:
        old = earlier_run(out_dir)
    except InputError:
        return {}
    return {r["folder"]: r for r in old if isinstance(r, dict) and isinstance(r.get("folder"), str)}


def earlier_run(old_out: Path) -> list[dict]:
    """The rows of an earlier run's summary.json (``--compare-with``), read before anyone is
    graded: a folder that holds none is said at once (:class:`InputError`), not after the batch."""
    try:
        old = json.loads((old_out / "summary.json").read_text(encoding="utf-8"))["submissions"]
        if not isinstance(old, list):
            raise TypeError("its submissions are not a list")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(
            f"--compare-with {old_out}: no summary of an earlier grade-batch there ({exc}); "
            "name an earlier run's --out folder"
        ) from None
    return old


def earlier_grades(old_out: Path) -> dict[str, dict] | None:
    """The worksheet grades an earlier run wrote or kept (summary.json's ``worksheet.grades``:
    participant number -> ``{"grade", "by"}``), None where it kept no record of any."""
    try:
        grades = json.loads((old_out / "summary.json").read_text(encoding="utf-8"))["worksheet"]["grades"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return {str(k): v for k, v in grades.items() if isinstance(v, dict)} if isinstance(grades, dict) else None


def compare(old: list[dict], rows: list[dict], test_names: list[str]) -> list[dict]:
    """The students whose score changed since the run whose rows are ``old`` (:func:`earlier_run`),
    by how much and in which test."""
    before = {r.get("folder", r.get("submission")): r for r in old if isinstance(r, dict) and "submission" in r}
    changes = []
    for r in rows:
        o = before.get(r["folder"])
        if o is None or float(o.get("score", 0)) == r["score"]:
            continue
        tests = []
        for name in test_names:
            a = (o.get("tests") or {}).get(name, {}).get("score")
            b = r["tests"].get(name, {}).get("score")
            if a != b:
                tests.append(f"{name}: {a if a is not None else '-'} -> {b if b is not None else '-'}")
        changes.append(
            {
                "submission": r["folder"],
                "student": r["student"],
                "old": float(o.get("score", 0)),
                "new": r["score"],
                "delta": r["score"] - float(o.get("score", 0)),
                "tests": "; ".join(tests),
            }
        )
    return changes


def with_worksheet(changes: list[dict], rows: list[dict], notes: dict[str, str]) -> list[dict]:
    """``changes`` with what happened to each student's grade in the worksheet (``notes``, by
    participant number: a grade entered by hand and kept, or replaced): a row of its own where
    the score did not change."""
    out = [dict(c, worksheet="") for c in changes]
    by_folder = {c["submission"]: c for c in out}
    for r in rows:
        note = notes.get(r["identifier"]) if r["identifier"] else None
        if not note:
            continue
        if r["folder"] in by_folder:
            by_folder[r["folder"]]["worksheet"] = note
            continue
        out.append(
            {
                "submission": r["folder"],
                "student": r["student"],
                "old": r["score"],
                "new": r["score"],
                "delta": 0.0,
                "tests": "",
                "worksheet": note,
            }
        )
    return out


CHANGE_FIELDS = ("submission", "student", "old", "new", "delta", "tests", "worksheet")


def write_changes(path: Path, changes: list[dict]) -> None:
    """changes.csv: the students whose score changed, and whose worksheet grade vc10 kept or replaced."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(CHANGE_FIELDS)
    for c in changes:
        w.writerow([cell(c.get(k, "")) for k in CHANGE_FIELDS])
    write_atomic(path, buf.getvalue())
