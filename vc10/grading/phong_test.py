"""Task 1's test: the student's ``computeDiffuseSpecIntens`` run over the probe's inputs
(``vc10.grading.probe``) against float64 for every variant the rubric accepts; the causes are
``vc10.grading.probes.phong``'s, the words ``vc10.grading.feedback``'s."""

from __future__ import annotations

from typing import TYPE_CHECKING

from vc10.errors import ShaderCompileError
from vc10.grading import feedback, probe
from vc10.grading.probes import phong as phong_causes
from vc10.grading.results import TaskResult
from vc10.grading.tasks import RegionMap

if TYPE_CHECKING:
    from vc10.grading.grader import Grader


def grade_phong(self: Grader, regions: RegionMap, tr: TaskResult) -> None:
    """Task 1: the student's Phong function on the probe's cases, against every accepted variant."""
    rb = self.rubric
    variants = {}
    for e in rb.exponents:
        variants[f"exponent {e:g}, specular not gated"] = probe.phong_reference(self.cases, e)
        if rb.accept_gated:
            variants[f"exponent {e:g}, specular gated by N.L > 0"] = probe.phong_reference(self.cases, e, gated=True)
    function = self.exercise.task(tr.task).defines
    subject, how = self._subject(regions, tr.task)
    try:
        out = probe.run_probe(self.ctx, subject, self.cases, function)
    except ShaderCompileError as exc:
        # ``subject`` compiles as the render draws it: the harness is what failed, not the student
        tr.details.append(f"function-level harness: {exc.diagnostics[0] if exc.diagnostics else exc}")
        self._grade_render(regions, tr.task, tr)
        tr.output.insert(0, feedback.probe_could_not_run(function))
        tr.human_look = feedback.HUMAN_LOOK_PROBE_FAILED
        return
    v = probe.judge(out, self.cases, variants, rb.phong_tolerance, rb.phong_relative, rb.phong_min_share)
    tr.method = f"function-level test of {function}, from {how}"
    tr.passed = v.passed
    n = len(self.cases.position)
    if v.passed:
        tr.summary = feedback.phong_passed(function, v.variant)
        tr.details.append(f"agrees with the float64 reference on {100 * v.share_ok:.1f} % of {n} inputs")
        return
    hints = []
    known = phong_causes.cause(
        out,
        self.cases,
        probe.phong_reference(self.cases, rb.exponents[0]),
        rb.exponents[0],
        rb.phong_tolerance,
        rb.phong_relative,
    )
    by_name = {m.name: m.hint for m in self.exercise.mistakes if m.task == tr.task}
    if known in by_name:
        hints.append(by_name[known])
    hints += [h for h in phong_causes.read_off(out, self.cases, v, rb, by_name) if h not in hints]
    if hints:
        tr.summary = feedback.phong_cause(hints[0])
        if v.worst:
            tr.output.append(feedback.counterexample(v.worst))
    else:  # no known cause fits: the counterexample itself leads
        tr.summary = feedback.phong_counterexample(
            function, v.worst or "it returns other values than the course's Phong model"
        )
    if v.nonfinite:
        tr.output.append(feedback.phong_nonfinite(v.nonfinite))
    tr.output += [feedback.also(h) for h in hints[1:]]
    tr.details.append(f"agrees on only {100 * v.share_ok:.1f} % of {n} inputs (closest accepted answer: {v.variant})")
