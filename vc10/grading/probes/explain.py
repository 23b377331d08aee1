"""How a render-graded task's probe explains its verdict: the probe the exercise names for the
task, run on the student's region (their own file with the solution's other regions, else their
region in the course's structure), and the known mistakes' hints for what it recognised."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from vc10.errors import ShaderCompileError
from vc10.exercise.model import Exercise
from vc10.grading.probes import harness
from vc10.grading.probes.harness import Finding
from vc10.grading.results import TaskResult
from vc10.grading.tasks import RegionMap, splice_into_reference, splice_own_file

if TYPE_CHECKING:
    from vc10.grading.grader import Grader


def explain(self: Grader, regions: RegionMap, task: int, tr: TaskResult) -> Finding | None:
    """The task's probe run on the student's region (their own file with the solution's
    other regions, else their region in the course's structure); None where it has none or
    it cannot run (said in the details)."""
    name = self.exercise.task(task).explained_by
    if not name:
        return None

    module = importlib.import_module(f"vc10.grading.probes.{name}")
    capture = harness.capture_line(module.CAPTURE)
    sources = [
        splice_own_file(regions, self.ref_regions, task, capture),
        splice_into_reference(regions, self.ref_regions, task, capture),
    ]
    for source in sources:
        if source is None:
            continue
        try:
            finding = module.probe(self.ctx, source, self.exercise)
        except ShaderCompileError:
            continue
        tr.details.append(
            "function-level probe: "
            + (
                "agrees with the course formula on every case"
                if finding.passed
                else f"agrees on {100 * finding.share_ok:.1f} % of its cases"
                + (f"; matches the known mistake '{finding.cause}'" if finding.cause else "")
            )
        )
        return finding
    tr.details.append("function-level probe: could not run on this region (it needs code from elsewhere)")
    return None


def hints(exercise: Exercise, task: int, finding: Finding) -> list[str]:
    """The known mistakes' hints for what the probe recognised, in its order."""
    by_name = {m.name: m.hint for m in exercise.mistakes if m.task == task}
    return [by_name[c] for c in (finding.cause, *finding.also) if c and c in by_name]
