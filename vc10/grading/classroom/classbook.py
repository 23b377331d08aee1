"""What a class's grades become: rows per student, summary.csv/.json, Moodle's grading worksheet
filled in, and the changes against an earlier run. Everything here is read by people in a
spreadsheet: a text that starts with ``=``, ``+``, ``-`` or ``@`` is written with a leading ``'``
so that it stays text (no formula), and untouched worksheet rows keep every byte.
"""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path
from typing import Any

from vc10.core.atomic import write_atomic
from vc10.errors import InputError
from vc10.grading.handin.exports import Entry
from vc10.grading.platforms import gradescope

FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def cell(value: Any) -> str:
    """A value as a spreadsheet cell that can never run as a formula."""
    text = value if isinstance(value, str) else f"{value:g}" if isinstance(value, float) else str(value)
    return "'" + text if text.startswith(FORMULA_START) and not _number(text) else text


def _number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def row(e: Entry, res: dict | None, exit: Any) -> dict:
    """One student's row: who, the score, how the grade ended, and each test's score and cause."""
    tests: dict[str, dict] = {}
    extra = (res or {}).get("extra_data", {})
    for t in (res or {}).get("tests", []):
        first = (t.get("output") or "").split("\n", 1)[0].strip()
        passed = t.get("status") == "passed"
        tests[t["name"]] = {
            "score": float(t.get("score") or 0.0),
            "max_score": float(t.get("max_score") or 0.0),
            "passed": passed,
            "cause": "" if passed else first,
        }
    return {
        "submission": e.key,
        "student": e.student,
        "identifier": e.identifier,
        "source": e.source,
        "score": float((res or {}).get("score") or 0.0),
        "max_score": sum(t["max_score"] for t in tests.values()),
        "exit": exit,
        "graders_fault": "yes" if extra.get("graders_fault") else "",
        "human_look": "; ".join(f"{n}: {why}" for n, why in (extra.get("human_look") or {}).items()),
        "problem": e.problem
        or ((res or {}).get("output", "").split("\n", 1)[0] if exit not in (0, "skipped (already graded)") else ""),
        "tests": tests,
    }


def write_summary(out_dir: Path, rows: list[dict], test_names: list[str], changes: list[dict] | None = None) -> None:
    fields = ["submission", "student", "identifier", "score", "max_score", "exit", "graders_fault", "human_look"]
    fields += [f for n in test_names for f in (n, f"{n}: cause")] + ["problem"]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(fields)
    for r in rows:
        per = [x for n in test_names for x in _test_cells(r, n)]
        w.writerow([cell(r[f]) for f in fields[:8]] + per + [cell(r.get("problem", ""))])
    write_atomic(out_dir / "summary.csv", buf.getvalue())
    summary: dict[str, Any] = {"tests": test_names, "submissions": rows}
    if changes is not None:
        summary["changes"] = changes
    gradescope.write_json_atomic(out_dir / "summary.json", summary)


def _test_cells(r: dict, name: str) -> list[str]:
    t = r["tests"].get(name)
    return ["", ""] if t is None else [cell(t["score"]), cell(t["cause"])]


# --- Moodle's offline grading worksheet ------------------------------------------------------------


def _records(text: str) -> list[str]:
    """The worksheet's raw records, each with its line end (a quoted field may hold newlines)."""
    out, start, quoted = [], 0, False
    for k, c in enumerate(text):
        if c == '"':
            quoted = not quoted
        elif c == "\n" and not quoted:
            out.append(text[start : k + 1])
            start = k + 1
    if start < len(text):
        out.append(text[start:])
    return out


def feedback(r: dict) -> str:
    lines = [f"vc10: {r['score']:g} of {r['max_score']:g} points."]
    for name, t in r["tests"].items():
        lines.append(f"{name}: {t['score']:g}/{t['max_score']:g}" + (f". {t['cause']}" if t["cause"] else ""))
    return cell("\n".join(lines))


def read_worksheet(src: Path) -> tuple[bool, str, list[str], dict[str, int]]:
    """Moodle's grading worksheet as :func:`fill_moodle_worksheet` rewrites it: whether it has a
    BOM, its encoding, its raw records and its columns. Read before anyone is graded, so that a
    wrong file is said at once (:class:`InputError`), not after the batch."""
    try:
        data = src.read_bytes()
    except OSError as exc:
        raise InputError(f"{src}: the Moodle worksheet cannot be read ({exc.strerror or exc})") from None
    bom = data.startswith(b"\xef\xbb\xbf")
    for encoding in ("utf-8-sig", "cp1252", "latin-1"):
        try:
            text = data.decode(encoding)
            break
        except UnicodeDecodeError:
            continue
    records = _records(text)
    if not records:
        raise InputError(f"{src}: an empty worksheet")
    header = next(csv.reader([records[0]]))
    index = {h.strip(): k for k, h in enumerate(header)}
    for need in ("Identifier", "Grade", "Feedback comments"):
        if need not in index:
            raise InputError(f"{src}: no `{need}` column; is this Moodle's grading worksheet?")
    return bom, encoding, records, index


def fill_moodle_worksheet(src: Path, dst: Path, rows: list[dict]) -> int:
    """A copy of Moodle's grading worksheet with ``Grade`` and ``Feedback comments`` filled for
    every student graded (matched by ``Identifier`` = ``Participant <number of the export's
    folder>``), in the worksheet's own encoding, line ends, quoting and column order; every other
    row byte for byte as it was. Returns how many rows were filled."""
    bom, encoding, records, index = read_worksheet(src)
    all_quoted = records[0].lstrip().startswith('"') and records[0].rstrip("\r\n").endswith('"')
    graded = {
        r["identifier"]: r
        for r in rows
        if r["identifier"] and not r["graders_fault"] and r["exit"] not in ("no submission", "not started (stopped)")
    }
    filled = 0
    out = [records[0]]
    for rec in records[1:]:
        fields = next(csv.reader([rec]), [])
        m = (
            re.fullmatch(r"\s*Participant\s+(\d+)\s*", fields[index["Identifier"]])
            if len(fields) > index["Identifier"]
            else None
        )
        r = graded.get(m.group(1)) if m else None
        if r is None:
            out.append(rec)
            continue
        grade = r["score"]
        k_max = index.get("Maximum Grade")
        if k_max is not None and k_max < len(fields) and _number(fields[k_max]) and r["max_score"]:
            grade = r["score"] / r["max_score"] * float(fields[k_max])
        fields[index["Grade"]] = f"{grade:.2f}"
        fields[index["Feedback comments"]] = feedback(r)
        end = "\r\n" if rec.endswith("\r\n") else "\n" if rec.endswith("\n") else ""
        buf = io.StringIO()
        csv.writer(buf, quoting=csv.QUOTE_ALL if all_quoted else csv.QUOTE_MINIMAL, lineterminator=end).writerow(fields)
        out.append(buf.getvalue())
        filled += 1
    body = "".join(out)
    write_atomic(dst, (b"\xef\xbb\xbf" if bom else b"") + body.encode("utf-8" if encoding == "utf-8-sig" else encoding))
    return filled


# --- against an earlier run ------------------------------------------------------------------------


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


def compare(old: list[dict], rows: list[dict], test_names: list[str]) -> list[dict]:
    """The students whose score changed since the run whose rows are ``old`` (:func:`earlier_run`),
    by how much and in which test."""
    before = {r["submission"]: r for r in old if isinstance(r, dict) and "submission" in r}
    changes = []
    for r in rows:
        o = before.get(r["submission"])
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
                "submission": r["submission"],
                "student": r["student"],
                "old": float(o.get("score", 0)),
                "new": r["score"],
                "delta": r["score"] - float(o.get("score", 0)),
                "tests": "; ".join(tests),
            }
        )
    return changes


def write_changes(path: Path, changes: list[dict]) -> None:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["submission", "student", "old", "new", "delta", "tests"])
    for c in changes:
        w.writerow([cell(c[k]) for k in ("submission", "student", "old", "new", "delta", "tests")])
    write_atomic(path, buf.getvalue())
