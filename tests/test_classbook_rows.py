"""summary.csv's rows from fields: each failed test's cause and the grade's problem are what
the grade said first (:class:`vc10.grading.platforms.results_json.Said`, from the outcome's fields,
or a kept grade's record), never a line read back out of results.json's output.

The oracle is the rule the class book used before (each test's output's first line, the overall
output's first line after the line that names the student), applied to results.json as
:func:`to_results` and the student's line make it: on every kind of outcome the two agree byte
for byte, and where a record says otherwise than an output's first line, the record wins.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vc10.errors import Diagnostic
from vc10.exercise.lighting import LIGHTING
from vc10.grading.classroom import classbook
from vc10.grading.feedback import overall
from vc10.grading.handin.exports import Entry
from vc10.grading.outcome import Cause, Outcome, Status, TaskOutcome, WebGLVerdict, write_causes
from vc10.grading.platforms.results_json import Said, recorded, said, to_results

NAMES = list(LIGHTING.test_names)
JS = LIGHTING.javascript.name if LIGHTING.javascript is not None else ""


def _old_row_words(e: Entry, res: dict, exit: object) -> tuple[dict[str, str], str]:
    """The causes and the problem as the class book read them out of results.json before."""
    causes = {}
    for t in res.get("tests", []):
        first = (t.get("output") or "").split("\n", 1)[0].strip()
        causes[t["name"]] = "" if t.get("status") == "passed" else first
    output = res.get("output", "")
    student = res.get("extra_data", {}).get("student")
    if student:
        output = output.removeprefix(overall.graded_for(student) + "\n")
    problem = e.problem or (output.split("\n", 1)[0] if exit not in (0, "skipped (already graded)") else "")
    return causes, problem


def _task(name: str, **kw: object) -> TaskOutcome:
    number = int(name.split()[1].rstrip(":"))
    return TaskOutcome(task=number, name=name, max_score=25.0, javascript=name == JS, **kw)  # type: ignore[arg-type]


def _graded(refused: bool) -> Outcome:
    tasks = [
        _task(NAMES[0], passed=True, summary="Right.", region="found by its markers"),
        _task(NAMES[1], summary="Your texture looks flipped vertically.", output=["  a line"], method="renders"),
        _task(NAMES[2], output=["  only output, indented ", "more"], details=["rms 3"]),
        _task(NAMES[3], passed=refused, summary="Two lines\nof summary.", cause=Cause("differs", text="x")),
        _task(NAMES[4]),  # failed, and says nothing at all
    ]
    webgl = WebGLVerdict(findings=[Diagnostic("f.js", 3, "'x' : undeclared")] if refused else [], judge="Chromium 1")
    return Outcome(Status.GRADED, source="f.js", javascript="ex11.js", tasks=tasks, webgl=webgl)


OUTCOMES = {
    "graded": _graded(False),
    "refused by the page": _graded(True),
    "timed out": Outcome(Status.TIMEOUT, "the grade ran past its 60 s"),
    "a bad hand-in, two lines": Outcome(Status.INPUT, "f.js: no such file\n(second line)"),
    "the grader's set-up": Outcome(Status.SETUP, "gl-matrix is missing", setup_problems=["gl-matrix"]),
    "vc10's error, no message": Outcome(Status.ERROR, ""),
    "stopped": Outcome(Status.STOPPED, "stopped by SIGINT", signal=2),
    # the problem cell kept a line's trailing space and CR as the summary always wrote them
    "a bad hand-in, a trailing space": Outcome(Status.INPUT, "f.js: unsafe \nmore"),
    "a bad hand-in, CRLF": Outcome(Status.INPUT, "line one\r\nline two"),
}


@pytest.mark.parametrize("student", ["", "Ada Lovelace"])
@pytest.mark.parametrize("case", sorted(OUTCOMES))
def test_a_row_read_from_fields_is_the_row_read_from_the_output_before(case, student):
    outcome = OUTCOMES[case]
    res, code = to_results(outcome, {n: 25.0 for n in NAMES}, 1.0, exercise=LIGHTING)
    if student:  # as autograde's _write adds the student's line for a platform that names them
        res["output"] = overall.graded_for(student) + "\n" + res["output"]
        res["extra_data"]["student"] = student
    e = Entry("ada", Path("ada"), student=student)
    row = classbook.row(e, res, code, said(outcome, LIGHTING))
    causes, problem = _old_row_words(e, res, code)
    assert {n: t["cause"] for n, t in row["tests"].items()} == causes
    assert row["problem"] == problem
    if case == "graded":  # the cases reach every branch of a test's first line
        assert causes[NAMES[0]] == "" and causes[NAMES[1]] == "Your texture looks flipped vertically."
        assert causes[NAMES[2]] == "only output, indented" and causes[NAMES[3]] == "Two lines"
        assert causes[NAMES[4]] == ""
    elif outcome.graded:  # the page's refusal leads every shader test; the JavaScript one passed
        assert causes[NAMES[0]].startswith("No points: ") and "region itself" in causes[NAMES[0]]
        assert causes[NAMES[1]] == causes[NAMES[4]] != causes[NAMES[0]] and causes[NAMES[3]] == ""
    else:
        assert problem.startswith("Not graded: ") == bool(code), problem


def test_the_cause_is_the_records_not_the_outputs_first_line():
    """A row built from a record that says otherwise than results.json's output: the record's
    words, and the student's line never taken for the problem."""
    res, _ = to_results(OUTCOMES["graded"], {}, 1.0, exercise=LIGHTING)
    res["output"] = overall.graded_for("Ada") + "\n" + res["output"]  # no extra_data.student
    told = Said({NAMES[1]: "What the record says.", NAMES[2]: "", NAMES[3]: "Another."}, "The problem.")
    row = classbook.row(Entry("ada", Path("ada")), res, 3, told)
    first_lines = {t["name"]: t["output"].split("\n", 1)[0] for t in res["tests"]}
    assert row["tests"][NAMES[1]]["cause"] == "What the record says." != first_lines[NAMES[1]]
    assert row["tests"][NAMES[2]]["cause"] == "" and row["tests"][NAMES[4]]["cause"] == ""  # none said
    assert row["tests"][NAMES[0]]["cause"] == ""  # it passed: whatever a record says
    assert row["problem"] == "The problem."
    assert (
        classbook.row(Entry("ada", Path("ada"), problem="holds no files"), res, 2, told)["problem"] == "holds no files"
    )


def _results(outcome: Outcome) -> dict:
    return to_results(outcome, {n: 25.0 for n in NAMES}, 1.0, exercise=LIGHTING)[0]


def test_a_kept_grade_keeps_the_causes_of_the_row_its_run_wrote(tmp_path):
    outcome = OUTCOMES["graded"]
    res = _results(outcome)
    before = classbook.row(Entry("ada", Path("ada")), res, 0, Said({NAMES[1]: "As the row said."}))
    assert classbook.kept(tmp_path, res, before).tests[NAMES[1]] == "As the row said."
    other = json.loads(json.dumps(before))
    other["tests"][NAMES[1]]["score"] = 25.0  # another grade's row: its words are not this grade's
    write_causes(tmp_path, {NAMES[1]: Cause("mistake:flipped", text="Flipped, as recorded.\nMore.")})
    assert classbook.kept(tmp_path, res, other).tests == {NAMES[1]: "Flipped, as recorded."}
    assert classbook.kept(tmp_path / "graded-by-an-earlier-version", res, None).tests == {}


def test_a_kept_grade_without_its_row_says_its_recorded_causes_as_a_fresh_grade_does():
    """Where each failed test recorded a cause whose sentence leads its output (as every test
    that names a cause does), the record says what the outcome said; a refusal, without whether
    the region itself was right."""
    outcome = Outcome(
        Status.GRADED,
        tasks=[
            _task(NAMES[0], summary="L reversed.", cause=Cause("mistake:light", text="L reversed.")),
            _task(NAMES[2], passed=True, summary="Right."),
            _task(JS, summary="Tangents swapped.", cause=Cause("mistake:swap", {"a": "T"}, "Tangents swapped.")),
        ],
        webgl=WebGLVerdict(findings=[Diagnostic("f.js", 3, "refused")], judge="Chromium 1"),
    )
    judge = _results(outcome)["extra_data"]["webgl_judge"]
    fresh = said(outcome, LIGHTING).tests
    kept = recorded(outcome.causes(NAMES), judge).tests
    assert kept[NAMES[0]] == fresh[NAMES[0]] and kept[JS] == fresh[JS] == "Tangents swapped."
    assert kept[NAMES[2]] != fresh[NAMES[2]] and "(your region itself computes the right thing)" in fresh[NAMES[2]]
    assert kept[NAMES[2]] == fresh[NAMES[2]].replace(" (your region itself computes the right thing)", "")
    stopped = OUTCOMES["timed out"]
    assert recorded(stopped.causes(NAMES), "").tests == said(stopped, LIGHTING).tests
