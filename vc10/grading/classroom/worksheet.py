"""Moodle's offline grading worksheet, as Moodle and a spreadsheet write it, filled with a class's
grades.

Moodle writes it as UTF-8 CSV (with a BOM or not); a German-locale Moodle writes decimal commas
(``Maximum Grade`` = ``10,00``); Excel saving it back writes semicolons (German Excel), cp1252,
or UTF-16 with tabs ("Unicode text"). The worksheet is read before anyone is graded, so a file
vc10 cannot fill right (no ``Identifier``, ``Grade``, ``Feedback comments`` or ``Maximum Grade``
column, a maximum that is no number) is refused at once: never a raw score into a scaled grade.
Filled rows keep the worksheet's own encoding, delimiter, decimal separator, quoting and line
ends; every other row keeps every byte. A student with no submission keeps an empty grade
(Moodle reads an empty grade as "not graded", not as 0).
"""

from __future__ import annotations

import csv
import hashlib
import html
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

from vc10.core.atomic import write_atomic
from vc10.errors import InputError
from vc10.grading.spreadsheet import cell

NEED = ("Identifier", "Grade", "Feedback comments", "Maximum Grade")
# "Participant 123456"; a Moodle in another language writes its own word ("Teilnehmer/in 123456")
PARTICIPANT = re.compile(r"\s*[^\W\d][^\d]*?\s*(\d+)\s*")
ALIASES = {"ID": "Identifier"}  # the German language pack's name of Identifier (assign's 'recordid')
NOT_GRADED = ("no submission", "not started (stopped)")


@dataclass(frozen=True)
class Worksheet:
    bom: bytes
    encoding: str
    delimiter: str
    records: list[str]  # raw, each with its line end (a quoted field may hold newlines)
    index: dict[str, int]  # column -> position
    decimal_comma: bool
    participants: dict[str, str]  # participant number -> full name
    maxima: dict[str, float]  # participant number -> Maximum Grade


def _records(text: str) -> list[str]:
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


def _decode(data: bytes) -> tuple[bytes, str, str]:
    """(the BOM, the encoding to write back with, the text)."""
    for bom, enc in ((b"\xef\xbb\xbf", "utf-8"), (b"\xff\xfe", "utf-16-le"), (b"\xfe\xff", "utf-16-be")):
        if data.startswith(bom):
            return bom, enc, data[len(bom) :].decode(enc)
    for enc in ("utf-8", "cp1252", "latin-1"):
        try:
            return b"", enc, data.decode(enc)
        except UnicodeDecodeError:
            continue
    raise AssertionError("latin-1 decodes every byte")


def number(text: str) -> float | None:
    """A grade as Moodle or a spreadsheet writes it: ``10``, ``10.00``, ``10,00`` (None if none)."""
    t = text.strip().replace("\u00a0", "").replace(" ", "")
    if re.fullmatch(r"[+-]?\d+(?:[.,]\d+)?", t):
        return float(t.replace(",", "."))
    if re.fullmatch(r"[+-]?\d{1,3}(?:\.\d{3})+,\d+", t):  # 1.000,00
        return float(t.replace(".", "").replace(",", "."))
    if re.fullmatch(r"[+-]?\d{1,3}(?:,\d{3})+\.\d+", t):  # 1,000.00
        return float(t.replace(",", ""))
    return None


def read(src: Path) -> Worksheet:
    """The worksheet, checked as :func:`fill` needs it (:class:`InputError` naming the problem)."""
    try:
        data = src.read_bytes()
    except OSError as exc:
        raise InputError(f"{src}: the Moodle worksheet cannot be read ({exc.strerror or exc})") from None
    bom, encoding, text = _decode(data)
    records = _records(text)
    if not records:
        raise InputError(f"{src}: an empty worksheet")
    header, delimiter = [], ","
    for d in (",", ";", "\t"):
        header = next(csv.reader([records[0]], delimiter=d))
        if {"Identifier", "ID"} & {h.strip() for h in header}:
            delimiter = d
            break
    index = {ALIASES.get(h.strip(), h.strip()): k for k, h in enumerate(header)}
    for need in NEED:
        if need not in index:
            raise InputError(
                f"{src}: no `{need}` column (read as {encoding}, separated by {delimiter!r}); "
                "is this Moodle's grading worksheet?"
            )
    participants, maxima, comma = {}, {}, False
    for line, rec in enumerate(records[1:], start=2):
        fields = next(csv.reader([rec], delimiter=delimiter), [])
        if not fields or not "".join(fields).strip():
            continue
        m = PARTICIPANT.fullmatch(fields[index["Identifier"]]) if len(fields) > index["Identifier"] else None
        if not m:
            continue
        k = index["Maximum Grade"]
        raw = fields[k] if k < len(fields) else ""
        top = number(raw)
        if top is None or top <= 0:
            raise InputError(
                f"{src}, line {line}: Maximum Grade {raw!r} is no number; vc10 scales each score to it, so it grades "
                "nobody into this worksheet"
            )
        comma = comma or ("," in raw and "." not in raw)
        maxima[m.group(1)] = top
        name = fields[index["Full name"]] if "Full name" in index and index["Full name"] < len(fields) else ""
        participants[m.group(1)] = name
    return Worksheet(bom, encoding, delimiter, records, index, comma, participants, maxima)


def feedback(r: dict) -> str:
    """A row's Feedback comments: its score, and each test's points and cause (the row's fields)."""
    lines = [f"vc10: {r['score']:g} of {r['max_score']:g} points."]
    for name, t in r["tests"].items():
        lines.append(f"{name}: {t['score']:g}/{t['max_score']:g}" + (f". {t['cause']}" if t["cause"] else ""))
    return cell("\n".join(lines))


def graded_rows(rows: list[dict]) -> dict[str, dict]:
    """The rows whose score goes into a worksheet, by participant number."""
    return {
        r["identifier"]: r for r in rows if r["identifier"] and not r["graders_fault"] and r["exit"] not in NOT_GRADED
    }


@dataclass
class Filled:
    """What :func:`fill` did: how many rows it wrote, the graded rows no worksheet row matched,
    the grade each matched student has in the written worksheet (``by``: ``vc10``, or ``you``
    where the grade entered by hand was kept; summary.json keeps it for the next run), and a
    sentence for every grade in the worksheet that vc10 kept or replaced."""

    filled: int = 0
    unmatched: list[dict] = field(default_factory=list)
    grades: dict[str, dict[str, str]] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)  # participant number -> sentence


def scaled(r: dict, maximum: float) -> str:
    """A row's score scaled to the worksheet's ``Maximum Grade``, as vc10 writes it (``7.50``)."""
    return f"{float(r.get('score') or 0) / float(r['max_score']) * maximum:.2f}"


def same_grade(entered: str, value: float | None) -> bool:
    """Whether the grade ``entered`` is ``value`` as written to its digits: within half its last
    digit (a spreadsheet or Moodle that wrote vc10's 7.25 back as 7.3 changed nobody's grade)."""
    mine = number(entered)
    if mine is None or value is None:
        return False
    digits = re.search(r"[.,](\d+)\s*$", entered.strip())
    return abs(mine - value) <= 0.5 * 10.0 ** -(len(digits.group(1)) if digits else 0) + 1e-9


def digest(text: str) -> str:
    """A short hash of a feedback comment as a person reads it (tags, entities, line ends and runs
    of spaces set aside: what Moodle or a spreadsheet may change of it on the way back)."""
    plain = " ".join(html.unescape(re.sub(r"<[^>]+>", " ", text)).split())
    return hashlib.blake2b(plain.encode(), digest_size=8).hexdigest()


@dataclass(frozen=True)
class Decision:
    """What becomes of a worksheet row: kept as the TA left it (``keep``) or vc10's grade written,
    and the sentence for changes.csv and the overview (``""``: nothing worth saying)."""

    keep: bool
    note: str = ""


def _decide(entered: str, comment: str, new: str, earlier: dict[str, dict] | None, ident: str) -> Decision:
    """Whose the worksheet's grade ``entered`` (and feedback ``comment``) is. ``earlier``: the
    grades of the run compared with (``--compare-with``, each ``{"grade", "by"}`` and the digest
    of the feedback vc10 wrote), None without one; a student it holds no grade of has a grade
    only the TA can have entered."""
    before = None if earlier is None else earlier.get(ident)
    told = f"vc10 now gives {new}"
    if not entered.strip() or entered.strip() == "-":
        if before is not None and before.get("by") == "you":
            return Decision(True, f"kept the grade you cleared (empty); {told}")
        if before is not None and number(str(before.get("grade", ""))) is not None:
            return Decision(True, f"kept the grade you cleared (empty; it was {before['grade']}); {told}")
        return Decision(False)
    kept = Decision(
        True, "" if same_grade(entered, number(new)) else f"kept the grade you entered: {entered.strip()}; {told}"
    )
    if number(entered) is None:  # text vc10 never writes ("8 (late)")
        return kept
    if before is None:
        if earlier is not None:  # an earlier run without this student: nobody but the TA wrote it
            return kept
        if same_grade(entered, number(new)):
            return Decision(False)
        return Decision(
            False,
            f"replaced the worksheet's grade {entered.strip()} with vc10's {new} (no earlier run to compare with)",
        )
    if before.get("by") == "you" or not same_grade(entered, number(str(before.get("grade", ""))) or -1.0):
        return kept
    if before.get("feedback") and before["feedback"] != digest(comment):
        return Decision(True, f"kept the feedback comments you changed, and the grade {entered.strip()}; {told}")
    return Decision(False)  # vc10's own grade of the earlier run, replaced by today's


def scaled_grades(rows: list[dict], ws: Worksheet) -> dict[str, dict[str, str]]:
    """The grades an earlier run's rows scale to in ``ws`` (for ``--compare-with`` a run that kept
    no record of the worksheet it wrote: one without ``--moodle-worksheet``, or an older vc10's).
    A student it did not grade (no submission) has no grade of vc10's in it."""
    grades = {}
    for r in rows:
        ident = str(r.get("identifier") or "") if isinstance(r, dict) else ""
        if ident in ws.maxima and r.get("max_score") and not r.get("graders_fault") and r.get("exit") not in NOT_GRADED:
            grades[ident] = {"grade": scaled(r, ws.maxima[ident]), "by": "vc10"}
    return grades


def fill(src: Path, dst: Path, rows: list[dict], earlier: dict[str, dict] | None = None) -> Filled:
    """A copy of the worksheet with ``Grade`` (the score scaled to the row's Maximum Grade, in the
    worksheet's decimal separator) and ``Feedback comments`` filled for every student graded,
    matched by ``Identifier`` = ``Participant <the export folder's number>``.

    A grade already in the worksheet that differs from the one vc10 wrote in the earlier run
    (``earlier``: participant number -> ``{"grade", "by", "feedback"}``, from ``--compare-with``),
    one the earlier run did not write at all, a grade cleared since, or feedback changed since, was
    the TA's: that row is kept as it is, and said (:func:`_decide`). Without an earlier run, a
    grade vc10 changes is written, and said too."""
    ws = read(src)
    all_quoted = ws.records[0].lstrip().startswith('"') and ws.records[0].rstrip("\r\n").endswith('"')
    graded = graded_rows(rows)
    done = Filled()
    out = [ws.records[0]]
    for rec in ws.records[1:]:
        fields = next(csv.reader([rec], delimiter=ws.delimiter), [])
        k_id = ws.index["Identifier"]
        m = PARTICIPANT.fullmatch(fields[k_id]) if len(fields) > k_id else None
        r = graded.get(m.group(1)) if m else None
        if r is None or not r["max_score"]:
            out.append(rec)
            continue
        ident = r["identifier"]
        grade = scaled(r, ws.maxima[ident])
        grade = grade.replace(".", ",") if ws.decimal_comma else grade
        k_grade, k_feedback = ws.index["Grade"], ws.index["Feedback comments"]
        entered = fields[k_grade] if k_grade < len(fields) else ""
        comment = fields[k_feedback] if k_feedback < len(fields) else ""
        decided = _decide(entered, comment, grade, earlier, ident)
        if decided.note:
            done.notes[ident] = decided.note
        if decided.keep:  # the teaching assistant's own grade: the whole record as they left it
            done.grades[ident] = {"grade": entered.strip(), "by": "you"}
            out.append(rec)
            continue
        fields[k_grade] = grade
        fields[k_feedback] = feedback(r)
        done.grades[ident] = {"grade": grade, "by": "vc10", "feedback": digest(fields[k_feedback])}
        end = "\r\n" if rec.endswith("\r\n") else "\n" if rec.endswith("\n") else ""
        buf = io.StringIO()
        csv.writer(
            buf,
            delimiter=ws.delimiter,
            quoting=csv.QUOTE_ALL if all_quoted else csv.QUOTE_MINIMAL,
            lineterminator=end,
        ).writerow(fields)
        out.append(buf.getvalue())
        done.filled += 1
    write_atomic(dst, ws.bom + "".join(out).encode(ws.encoding))
    done.unmatched = [r for i, r in graded.items() if i not in done.grades]
    return done
