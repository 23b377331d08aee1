"""The student's code outside the task regions: the lines that differ from the template, whether
they change the picture (the student's file with every region the course solution's must draw
the solution's), and the compile errors that lie in no region."""

from __future__ import annotations

from dataclasses import dataclass

from vc10.compare.general import Comparison
from vc10.compare.metrics import compare
from vc10.errors import Diagnostic, ShaderCompileError
from vc10.grading.handin.regions import RegionMap
from vc10.grading.handin.splicing import outside_only
from vc10.grading.handin.tokens import format_ranges, outside_differences
from vc10.grading.workbench import Workbench


@dataclass
class Outside:
    """What the student's code outside the regions does to the picture."""

    lines: str = ""  # line ranges that differ from the template ("" when none)
    harmful: bool = False
    comparison: Comparison | None = None
    checked: bool = False


def check(bench: Workbench, regions: RegionMap, broken: bool) -> Outside:
    """Render the student's file with all four regions the solution's: it must draw the
    solution's picture; the lines that differ from the template are named either way."""
    out = Outside()
    if len(regions.regions) == len(bench.exercise.tasks):
        out.lines = format_ranges(outside_differences(regions, bench.template))
    if broken or not out.lines:
        return out
    source = outside_only(regions, bench.ref_regions)
    if source is None:
        return out
    try:
        bench.compiles(source)
    except ShaderCompileError:
        return out  # the outside code needs the student's own regions: graded per task instead
    out.checked = True
    worst = None
    for t in bench.rubric.times:
        c = compare(bench.reference_frame(t), bench.frame(source, t, "real"), bench.rubric.tolerance)
        if not c.passed and (worst is None or c.rms > worst.rms):
            worst = c
    out.harmful, out.comparison = worst is not None, worst
    return out


def errors_outside_tasks(regions: RegionMap, diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """The compile and link errors that lie in none of the student's task regions (all of them
    if the file has no regions, or the line cannot be read: "lacks main", say)."""
    student = regions.source
    spans = [
        (student.file_line(r.first_line), student.file_line(r.last_line(student))) for r in regions.regions.values()
    ]
    out = []
    for d in diagnostics:
        if "error" not in str(d).lower():
            continue
        if not any(d.within(student.label, a, b) for a, b in spans):
            out.append(d)
    return out
