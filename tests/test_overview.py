"""The class overview's causes per test: grouped by the kind each grade recorded, not by their words."""

from __future__ import annotations

from pathlib import Path

from vc10.grading.classroom.overview import test_stats as stats_of
from vc10.grading.outcome import DIFFERS, Cause, write_causes

TEST = "Task 1: Phong"


def hand_in(out: Path, folder: str, said: str, cause: Cause | None) -> dict:
    """A graded row whose ``TEST`` failed saying ``said``, its record of ``cause`` beside it."""
    (out / folder).mkdir()
    if cause is not None:
        write_causes(out / folder, {TEST: cause})
    test = {"score": 0.0, "max_score": 25.0, "passed": False, "cause": said}
    return {"submission": folder, "folder": folder, "student": folder.title(), "tests": {TEST: test}}


def causes(out: Path, rows: list[dict]) -> list[tuple[list[str], list[str], bool]]:
    return [(c.texts, [name for name, _ in c.students], c.other) for c in stats_of(out, rows, TEST).causes]


def test_one_kind_in_other_words_is_one_row_and_two_kinds_are_two(tmp_path):
    nan = "Your texture writes NaN or Inf at {} pixels at t = {} (the canvas shows them as black)."
    rows = [
        hand_in(tmp_path, "ada", nan.format(4120, 0), Cause("nan")),
        hand_in(tmp_path, "bob", nan.format(849, 3), Cause("nan")),  # other numbers: the same cause
        hand_in(tmp_path, "cy", "Your Phong is wrong: L reversed.", Cause("mistake:light vector reversed")),
    ]
    assert causes(tmp_path, rows) == [
        ([nan.format(4120, 0), nan.format(849, 3)], ["Ada", "Bob"], False),  # one row, each wording once
        (["Your Phong is wrong: L reversed."], ["Cy"], False),
    ]


def test_a_description_of_one_kind_with_other_parameters_is_another_row(tmp_path):
    formula = "Your specular is {}, where the exercise's is clamp(R.V, 0, 1)^50."
    rows = [
        hand_in(tmp_path, "ada", formula.format("pow(R.V, 40)"), Cause("behaviour:formula", {"specular": "40"})),
        hand_in(tmp_path, "bob", formula.format("pow(R.V, 40)"), Cause("behaviour:formula", {"specular": "40"})),
        hand_in(tmp_path, "cy", formula.format("N.H^50"), Cause("behaviour:formula", {"specular": "N.H^50"})),
    ]
    assert causes(tmp_path, rows) == [
        ([formula.format("pow(R.V, 40)")], ["Ada", "Bob"], False),
        ([formula.format("N.H^50")], ["Cy"], False),
    ]


def test_a_cause_that_only_says_it_differs_is_other_and_comes_last(tmp_path):
    rows = [
        hand_in(tmp_path, "ada", "Your texture differs from the course solution at t = 0.", Cause(DIFFERS)),
        hand_in(tmp_path, "bob", "Your texture differs from the course solution at t = 3.", Cause(DIFFERS)),
        hand_in(tmp_path, "cy", "Your Phong is wrong: L reversed.", Cause("mistake:light vector reversed")),
    ]
    rows_seen = causes(tmp_path, rows)
    assert [students for _, students, _ in rows_seen] == [["Cy"], ["Ada", "Bob"]]
    assert [other for *_, other in rows_seen] == [False, True]


def test_a_hand_in_graded_without_the_record_is_grouped_by_its_sentence(tmp_path):
    # a results folder an earlier version wrote: no record of the kinds, so the words decide
    rows = [
        hand_in(tmp_path, "ada", "Your Phong is wrong: L reversed.", None),
        hand_in(tmp_path, "bob", "Your Phong is wrong: L reversed.", None),
        hand_in(tmp_path, "cy", "Your Phong is wrong: R reversed.", None),
    ]
    assert causes(tmp_path, rows) == [
        (["Your Phong is wrong: L reversed."], ["Ada", "Bob"], False),
        (["Your Phong is wrong: R reversed."], ["Cy"], False),
    ]
