"""Moodle's grading worksheet as Moodle and Excel really write it (issue 30), filled with a class's
grades: a German-locale Moodle (decimal commas), German Excel (semicolons, cp1252), Excel's
"Unicode text" (UTF-16, tabs); a maximum vc10 cannot read is refused before anyone is graded, and
a graded student with no row is named. The fixtures are written byte for byte as those programs
write the worksheet Moodle documents (Grades > Offline grading worksheet: Identifier, Full name,
Email address, Status, Grade, Maximum Grade, Grade can be changed, Last modified (submission),
Last modified (grade), Feedback comments)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

from vc10.errors import InputError
from vc10.grading.classroom import worksheet

HEADER = [
    "Identifier",
    "Full name",
    "Email address",
    "Status",
    "Grade",
    "Maximum Grade",
    "Grade can be changed",
    "Last modified (submission)",
    "Last modified (grade)",
    "Feedback comments",
]


def row(ident: str, score: float, of: float = 100.0, name: str = "Ada Lovelace") -> dict:
    tests = {"Task 1: Phong": {"score": score / 4, "max_score": 25.0, "passed": score == of, "cause": ""}}
    return {
        "identifier": ident,
        "student": name,
        "submission": name,
        "folder": name.replace(" ", "_"),
        "score": score,
        "max_score": of,
        "exit": 0,
        "graders_fault": "",
        "human_look": "",
        "problem": "",
        "tests": tests,
    }


def german_moodle(path: Path) -> Path:
    """A German-locale Moodle's download: UTF-8 with a BOM, every field quoted, CRLF, and the
    maximum with a decimal comma."""
    lines = [HEADER] + [
        ["", "", "", "", "", "", "", "", "", ""],  # an empty record: kept as it is
        [
            "Teilnehmer/in 100001",
            "Ada Lovelace",
            "ada@example.edu",
            "Zur Bewertung abgegeben",
            "",
            "10,00",
            "Ja",
            "-",
            "-",
            "",
        ],
        ["Participant 100002", "Jörg Müller", "jm@example.edu", "Keine Abgabe", "", "10,00", "Ja", "-", "-", ""],
    ]
    buf = io.StringIO()
    csv.writer(buf, quoting=csv.QUOTE_ALL, lineterminator="\r\n").writerows(lines)
    path.write_bytes(b"\xef\xbb\xbf" + buf.getvalue().encode("utf-8"))
    return path


def german_excel(path: Path) -> Path:
    """The same worksheet saved by German Excel as "CSV (Trennzeichen-getrennt)": semicolons,
    cp1252, minimal quoting, CRLF."""
    lines = [HEADER] + [
        [
            "Participant 100001",
            "Ada Lovelace",
            "ada@example.edu",
            "Zur Bewertung abgegeben",
            "",
            "10,00",
            "Ja",
            "-",
            "-",
            "",
        ],
        ["Participant 100002", "Jörg Müller", "jm@example.edu", "Keine Abgabe", "", "10,00", "Ja", "-", "-", ""],
    ]
    buf = io.StringIO()
    csv.writer(buf, delimiter=";", lineterminator="\r\n").writerows(lines)
    path.write_bytes(buf.getvalue().encode("cp1252"))
    return path


def unicode_text(path: Path) -> Path:
    """Excel's "Unicode text": UTF-16 LE with a BOM, tab-separated."""
    lines = [HEADER, ["Participant 100001", "Ada Lovelace", "a@x", "-", "", "100.00", "Yes", "-", "-", ""]]
    buf = io.StringIO()
    csv.writer(buf, delimiter="\t", lineterminator="\r\n").writerows(lines)
    path.write_bytes(b"\xff\xfe" + buf.getvalue().encode("utf-16-le"))
    return path


def read_back(path: Path, encoding: str, delimiter: str) -> dict[str, dict[str, str]]:
    text = path.read_bytes().decode(encoding)
    table = list(csv.reader(io.StringIO(text), delimiter=delimiter))
    return {r[0]: dict(zip(table[0], r)) for r in table[1:] if r}


def test_a_german_moodle_worksheet_gets_scaled_grades_with_a_decimal_comma(tmp_path):
    src = german_moodle(tmp_path / "bewertungen.csv")
    n, unmatched = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0)])
    assert n == 1 and unmatched == []
    got = read_back(tmp_path / "out.csv", "utf-8-sig", ",")
    assert got["Teilnehmer/in 100001"]["Grade"] == "7,50"  # 75 of 100 points in a 10-point assignment
    assert got["Participant 100002"]["Grade"] == ""  # no submission: Moodle's "not graded"
    before, after = src.read_bytes().split(b"\r\n"), (tmp_path / "out.csv").read_bytes().split(b"\r\n")
    assert before[0] == after[0] and before[1] == after[1] and before[3] == after[3]  # untouched rows


def test_a_german_excel_worksheet_keeps_its_semicolons_and_encoding(tmp_path):
    src = german_excel(tmp_path / "bewertungen.csv")
    n, _ = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 100.0)])
    assert n == 1
    raw = (tmp_path / "out.csv").read_bytes()
    assert "Jörg Müller".encode("cp1252") in raw and b";" in raw.split(b"\r\n")[1]
    got = read_back(tmp_path / "out.csv", "cp1252", ";")
    assert got["Participant 100001"]["Grade"] == "10,00" and got["Participant 100001"]["Feedback comments"]


def test_excels_unicode_text_is_read_and_written_as_utf16(tmp_path):
    src = unicode_text(tmp_path / "grades.txt")
    worksheet.fill(src, tmp_path / "out.txt", [row("100001", 50.0)])
    raw = (tmp_path / "out.txt").read_bytes()
    assert raw.startswith(b"\xff\xfe")
    assert read_back(tmp_path / "out.txt", "utf-16", "\t")["Participant 100001"]["Grade"] == "50.00"


@pytest.mark.parametrize("maximum", ["", "zehn", None])
def test_a_maximum_grade_vc10_cannot_read_is_refused_before_grading(tmp_path, maximum):
    header = [h for h in HEADER if maximum is not None or h != "Maximum Grade"]
    record = (
        ["Participant 100001", "Ada", "a@x", "-", ""]
        + ([maximum] if maximum is not None else [])
        + ["Yes", "-", "-", ""]
    )
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows([header, record])
    src = tmp_path / "grades.csv"
    src.write_text(buf.getvalue(), encoding="utf-8")
    with pytest.raises(InputError, match="Maximum Grade"):
        worksheet.read(src)


def test_a_graded_student_with_no_row_is_named(tmp_path):
    src = german_moodle(tmp_path / "w.csv")
    _, unmatched = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0), row("100777", 50.0, name="Neu")])
    assert [r["student"] for r in unmatched] == ["Neu"]


@pytest.mark.parametrize(
    ("text", "value"), [("10", 10.0), ("10,00", 10.0), ("10.00", 10.0), ("1.000,50", 1000.5), ("x", None)]
)
def test_numbers_as_moodle_and_spreadsheets_write_them(text, value):
    assert worksheet.number(text) == value
