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
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0)])
    assert done.filled == 1 and done.unmatched == [] and done.notes == {}
    got = read_back(tmp_path / "out.csv", "utf-8-sig", ",")
    assert got["Teilnehmer/in 100001"]["Grade"] == "7,50"  # 75 of 100 points in a 10-point assignment
    assert got["Participant 100002"]["Grade"] == ""  # no submission: Moodle's "not graded"
    before, after = src.read_bytes().split(b"\r\n"), (tmp_path / "out.csv").read_bytes().split(b"\r\n")
    assert before[0] == after[0] and before[1] == after[1] and before[3] == after[3]  # untouched rows


def test_a_german_excel_worksheet_keeps_its_semicolons_and_encoding(tmp_path):
    src = german_excel(tmp_path / "bewertungen.csv")
    assert worksheet.fill(src, tmp_path / "out.csv", [row("100001", 100.0)]).filled == 1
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
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0), row("100777", 50.0, name="Neu")])
    assert [r["student"] for r in done.unmatched] == ["Neu"]


@pytest.mark.parametrize(
    ("text", "value"), [("10", 10.0), ("10,00", 10.0), ("10.00", 10.0), ("1.000,50", 1000.5), ("x", None)]
)
def test_numbers_as_moodle_and_spreadsheets_write_them(text, value):
    assert worksheet.number(text) == value


# --- a teaching assistant's own grades (issue 39) ------------------------------------------------


def entered(path: Path, grade: str, feedback: str = "late, see mail", maximum: str = "10.00") -> Path:
    """A worksheet downloaded again after a teaching assistant typed ``grade`` for Ada by hand."""
    lines = [
        HEADER,
        ["Participant 100001", "Ada Lovelace", "a@x", "-", grade, maximum, "Yes", "-", "-", feedback],
        ["Participant 100002", "Jörg Müller", "jm@x", "-", "", maximum, "Yes", "-", "-", ""],
    ]
    buf = io.StringIO()
    csv.writer(buf, quoting=csv.QUOTE_ALL, lineterminator="\r\n").writerows(lines)
    path.write_bytes(b"\xef\xbb\xbf" + buf.getvalue().encode("utf-8"))
    return path


def test_a_grade_the_ta_changed_since_the_earlier_run_is_kept_and_said(tmp_path):
    """vc10 wrote 7.00 last time; the worksheet now says 8.00: the TA's. vc10 now gives 7.50
    (75 of 100 points, 10 the maximum) and writes none of it: the record stays byte for byte."""
    src = entered(tmp_path / "w.csv", "8.00")
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0)], {"100001": {"grade": "7.00", "by": "vc10"}})
    assert done.notes == {"100001": "kept the grade you entered: 8.00; vc10 now gives 7.50"}
    assert done.grades["100001"] == {"grade": "8.00", "by": "you"} and done.filled == 0
    assert src.read_bytes() == (tmp_path / "out.csv").read_bytes()  # the feedback the TA wrote too


def test_a_grade_vc10_wrote_itself_is_updated_silently(tmp_path):
    src = entered(tmp_path / "w.csv", "7.00", feedback="vc10: 70 of 100 points.")
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0)], {"100001": {"grade": "7.00", "by": "vc10"}})
    got = read_back(tmp_path / "out.csv", "utf-8-sig", ",")["Participant 100001"]
    assert got["Grade"] == "7.50" and got["Feedback comments"].startswith("vc10: 75 of 100 points.")
    assert done.notes == {} and done.grades["100001"]["grade"] == "7.50" and done.grades["100001"]["by"] == "vc10"


def test_a_grade_kept_once_is_kept_again_in_the_next_round(tmp_path):
    """Round 2 kept the TA's 8.00 (and said so in summary.json); round 3 finds it unchanged."""
    src = entered(tmp_path / "w.csv", "8.00")
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 70.0)], {"100001": {"grade": "8.00", "by": "you"}})
    assert done.notes["100001"] == "kept the grade you entered: 8.00; vc10 now gives 7.00"
    assert read_back(tmp_path / "out.csv", "utf-8-sig", ",")["Participant 100001"]["Grade"] == "8.00"


def test_without_an_earlier_run_an_existing_grade_is_replaced_and_said(tmp_path):
    src = entered(tmp_path / "w.csv", "8,00", maximum="10,00")
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0)])
    assert read_back(tmp_path / "out.csv", "utf-8-sig", ",")["Participant 100001"]["Grade"] == "7,50"
    assert done.notes == {
        "100001": "replaced the worksheet's grade 8,00 with vc10's 7,50 (no earlier run to compare with)"
    }


def test_a_grade_that_is_already_vc10s_or_empty_says_nothing(tmp_path):
    for grade in ("7.50", "", "-"):
        src = entered(tmp_path / "w.csv", grade)
        done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0)])
        assert done.notes == {} and done.grades["100001"]["grade"] == "7.50", grade


def test_a_grade_the_ta_cleared_stays_empty_and_is_said(tmp_path):
    """vc10 wrote 7.50 last time, the TA blanked it: vc10 wrote 7.50 again, silently."""
    src = entered(tmp_path / "w.csv", "")
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 75.0)], {"100001": {"grade": "7.50", "by": "vc10"}})
    assert read_back(tmp_path / "out.csv", "utf-8-sig", ",")["Participant 100001"]["Grade"] == ""
    assert done.notes == {"100001": "kept the grade you cleared (empty; it was 7.50); vc10 now gives 7.50"}
    assert done.grades["100001"] == {"grade": "", "by": "you"}
    again = worksheet.fill(src, tmp_path / "out2.csv", [row("100001", 80.0)], done.grades)  # the next round
    assert again.grades["100001"] == {"grade": "", "by": "you"} and "cleared" in again.notes["100001"]


def test_a_student_new_in_the_second_round_keeps_the_grade_the_ta_entered(tmp_path):
    """The earlier run had no row of Ada (she handed in late): the 9.00 in the worksheet is the
    TA's. It was overwritten with 5.00, and said to have "no earlier run to compare with"."""
    src = entered(tmp_path / "w.csv", "9.00")
    earlier = {"100002": {"grade": "6.00", "by": "vc10"}}
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 50.0)], earlier)
    assert read_back(tmp_path / "out.csv", "utf-8-sig", ",")["Participant 100001"]["Grade"] == "9.00"
    assert done.notes == {"100001": "kept the grade you entered: 9.00; vc10 now gives 5.00"}
    assert worksheet.fill(src, tmp_path / "o.csv", [row("100001", 50.0)], {}).grades["100001"]["by"] == "you"


def test_a_ta_grade_equal_to_vc10s_stays_the_tas_in_the_next_round(tmp_path):
    """vc10 wrote 7.00, the TA typed 8.00, vc10 now also gives 8.00: still the TA's (it became
    vc10's, and the round after replaced the TA's 8.00 with 7.00 silently)."""
    src = entered(tmp_path / "w.csv", "8.00")
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 80.0)], {"100001": {"grade": "7.00", "by": "vc10"}})
    assert done.grades["100001"] == {"grade": "8.00", "by": "you"} and done.notes == {}
    later = worksheet.fill(src, tmp_path / "out2.csv", [row("100001", 70.0)], done.grades)
    assert read_back(tmp_path / "out2.csv", "utf-8-sig", ",")["Participant 100001"]["Grade"] == "8.00"
    assert later.notes == {"100001": "kept the grade you entered: 8.00; vc10 now gives 7.00"}


def test_feedback_the_ta_changed_keeps_the_row(tmp_path):
    """Round one wrote 7.00 and its feedback; the TA changed only the comment: the row is kept.
    Where the comment is vc10's as written (line ends aside), the grade is updated."""
    first = worksheet.fill(entered(tmp_path / "w.csv", ""), tmp_path / "r1.csv", [row("100001", 70.0)])
    written = read_back(tmp_path / "r1.csv", "utf-8-sig", ",")["Participant 100001"]["Feedback comments"]
    src = entered(tmp_path / "w2.csv", "7.00", feedback=written + "\nWell done on the specular term.")
    done = worksheet.fill(src, tmp_path / "r2.csv", [row("100001", 75.0)], first.grades)
    assert src.read_bytes() == (tmp_path / "r2.csv").read_bytes()
    assert done.notes == {"100001": "kept the feedback comments you changed, and the grade 7.00; vc10 now gives 7.50"}
    same = entered(tmp_path / "w3.csv", "7.00", feedback=written.replace("\n", "\r\n"))
    assert (
        worksheet.fill(same, tmp_path / "r3.csv", [row("100001", 75.0)], first.grades).grades["100001"]["by"] == "vc10"
    )


@pytest.mark.parametrize(("entered_grade", "theirs"), [("7.3", False), ("7", False), ("7.30", True), ("7.4", True)])
def test_a_grade_rounded_on_the_way_back_is_still_vc10s(tmp_path, entered_grade, theirs):
    """vc10 wrote 7.25; Moodle's download says 7.3: vc10's, within half the last digit written."""
    src = entered(tmp_path / "w.csv", entered_grade)
    done = worksheet.fill(src, tmp_path / "out.csv", [row("100001", 80.0)], {"100001": {"grade": "7.25", "by": "vc10"}})
    assert (done.grades["100001"]["by"] == "you") is theirs, done.notes


def test_an_earlier_run_without_a_worksheet_record_is_scaled_from_its_scores(tmp_path):
    ws = worksheet.read(entered(tmp_path / "w.csv", "8.00"))
    assert worksheet.scaled_grades([row("100001", 70.0), row("", 10.0)], ws) == {
        "100001": {"grade": "7.00", "by": "vc10"}
    }


def test_an_earlier_runs_student_with_no_submission_had_no_grade_of_vc10s(tmp_path):
    """Jörg handed in nothing last time (vc10 wrote no grade, his 0.00 is no grade of vc10's);
    the 6.00 in the worksheet now is the TA's."""
    ws = worksheet.read(entered(tmp_path / "w.csv", "8.00"))
    nothing = dict(row("100002", 0.0, name="Jörg Müller"), exit="no submission")
    assert worksheet.scaled_grades([row("100001", 70.0), nothing], ws) == {"100001": {"grade": "7.00", "by": "vc10"}}


def test_changes_csv_lists_a_kept_grade_beside_the_score_changes(tmp_path):
    from vc10.grading.classroom import classbook

    rows = [row("100001", 75.0), dict(row("100002", 50.0, name="Jörg Müller"))]
    changes = [
        {"submission": "Jorg_Muller", "student": "Jörg Müller", "old": 40.0, "new": 50.0, "delta": 10.0, "tests": "x"}
    ]
    merged = classbook.with_worksheet(
        changes, rows, {"100001": "kept the grade you entered: 8.00; vc10 now gives 7.50"}
    )
    classbook.write_changes(tmp_path / "changes.csv", merged)
    table = list(csv.DictReader(io.StringIO((tmp_path / "changes.csv").read_text(encoding="utf-8"))))
    assert [(r["student"], r["delta"], r["worksheet"]) for r in table] == [
        ("Jörg Müller", "10", ""),
        ("Ada Lovelace", "0", "kept the grade you entered: 8.00; vc10 now gives 7.50"),
    ]
