"""What a grade is made of: one test's result (a plain sentence first, then what the student can
act on, then how it was graded and the figures for the instructor), and the whole submission's."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vc10.errors import Diagnostic
from vc10.grading.outcome import Cause, Counterexample, WebGLVerdict, earns


@dataclass
class Evidence:
    """An image pair for the report: where the student's frame differs most."""

    label: str
    expected: np.ndarray
    obtained: np.ndarray
    kind: str = "render"  # "render": frames to crop; "sphere": task 1's pictures, shown whole
    curve: list[tuple[float, ...]] = field(default_factory=list)  # (angle, yours, expected[, the found formula's])


@dataclass
class TaskResult:
    """One test of results.json: a plain sentence first, then what the student can act on,
    then how it was graded and the figures for the instructor."""

    task: int
    name: str
    max_score: float
    tag: str = ""  # results.json's tag (the exercise's)
    passed: bool = False
    summary: str = ""
    change: str = ""  # what to change, where the summary says what the code does (also in output)
    formulas: list[tuple[str, str, str]] = field(default_factory=list)  # (what, the formula found, the exercise's)
    output: list[str] = field(default_factory=list)
    region: str = ""
    method: str = ""
    details: list[str] = field(default_factory=list)
    evidence: list[Evidence] = field(default_factory=list)
    graders_fault: bool = False  # not run for the grader's reason (set-up): never the student's score
    human_look: str = ""  # why the course staff should look (the probe and the render disagree)
    javascript: bool = False  # a JavaScript task: a shader the page cannot compile does not touch it
    counterexample: Counterexample | None = None  # the one the output shows (the report's table)
    cause: Cause | None = None  # what the summary says, as a kind (the class overview groups by it)

    def show(self, found: Counterexample) -> None:
        """``found`` as this test's counterexample: its fields for the report, its lines in the output."""
        from vc10.grading import feedback

        self.counterexample = found
        self.output.append(feedback.counterexample(found))


@dataclass
class GradeResult:
    """The whole submission's, as the grader found it (the child turns it into an
    :class:`~vc10.grading.outcome.Outcome`, which is what counts)."""

    tasks: list[TaskResult]
    notes: list[str] = field(default_factory=list)
    compile_errors: list[Diagnostic] = field(default_factory=list)
    regions: dict[str, str] = field(default_factory=dict)
    webgl: WebGLVerdict = field(default_factory=WebGLVerdict)

    def counts(self, task: TaskResult) -> bool:
        """Whether ``task``'s pass counts by this result's judge (the rules'; the browser's
        replaces it in the outcome), by the one scoring rule (:func:`~vc10.grading.outcome.earns`)."""
        return earns(task.passed, task.javascript, self.webgl)
