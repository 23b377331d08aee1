"""Splicing a student's regions and the reference's: the shader each task is graded with.

Grading task n keeps the student's file, their helpers and names, and replaces the *other* tasks'
regions with the reference's (:func:`splice_own_file`), so a wrong Phong cannot cost the texture
task its credit while code outside the regions still shows in every render. The reference's
regions have their local names prefixed (``vc10_ref_``) so they never collide with the student's.
Fallback, when that does not compile: the student's region inside the course's structure
(:func:`splice_into_reference`). Student lines keep their own numbers; the reference's lines are
numbered from ``REFERENCE_LINE_BASE`` (Mesa ignores ``#line``'s source-string number), so a
diagnostic names the right file and line either way. Where the regions are is
``vc10.grading.handin.regions``' job.
"""

from __future__ import annotations

import re

from vc10.core.glsltext import blank_comments
from vc10.core.shaders import REFERENCE_LINE_BASE, ShaderSource
from vc10.exercise.model import Task
from vc10.grading.handin.regions import Region, RegionMap

_LOCAL = re.compile(
    r"\b(?:const\s+)?(?:(?:highp|mediump|lowp)\s+)?(?:float|int|bool|[bi]?vec[234]|mat[234])\s+"
    r"(\w+)\s*(?=[=;,\[])"
)
REF_PREFIX = "vc10_ref_"


def collision_proof(body: str, keep: str) -> str:
    """A reference region with its own local names prefixed, all but the border name ``keep``.

    Token-bounded renaming of vc10's own reference code (never a student's): the names cannot
    collide with anything a student declares, since no student writes ``vc10_ref_``.
    """
    names = {m.group(1) for m in _LOCAL.finditer(blank_comments(body))} - {keep}
    if not names:
        return body
    pattern = re.compile(r"\b(" + "|".join(sorted(map(re.escape, names))) + r")\b")
    return pattern.sub(lambda m: REF_PREFIX + m.group(1), body)


def _line_directive(line: int) -> str:
    return f"#line {line}\n"


def _ref_insert(reference: ShaderSource, region: Region, task: Task) -> str:
    body = region.body(reference)
    body = collision_proof(body, task.defines) if task.kind == "variable" else body
    return (
        _line_directive(REFERENCE_LINE_BASE + region.first_line)
        + body
        + ("" if body.endswith("\n") or not body else "\n")
    )


def _replace_regions(
    student: RegionMap, reference: RegionMap, tasks: tuple[int, ...], capture: tuple[int, str] | None = None
) -> ShaderSource | None:
    """The student's file with the regions ``tasks`` replaced by the reference's (None when one
    of them is missing from either file). ``capture`` = (task, code): ``code`` goes right after
    that task's own (kept) region, on a line of its own (a probe's read-out)."""
    src, ref = student.source, reference.source
    if any(n not in student.regions or n not in reference.regions for n in tasks):
        return None
    cuts = [(student.regions[n].start, student.regions[n].end, n) for n in tasks]
    if capture is not None:
        end = student.regions[capture[0]].end
        cuts.append((end, end, -1))
    pieces, pos = [], 0
    for start, end, n in sorted(cuts):
        insert = (
            _ref_insert(ref, reference.regions[n], reference.exercise.task(n))
            if n >= 0
            else ("" if src.text[:start].endswith("\n") or not start else "\n") + capture[1] + "\n"  # type: ignore[index]
        )
        pieces += [src.text[pos:start], insert, _line_directive(src.first_line + src.text.count("\n", 0, end))]
        pos = end
    pieces.append(src.text[pos:])
    return ShaderSource(
        text="".join(pieces),
        label=src.label,
        first_line=src.first_line,
        strings=(ref.label, src.label),
        line_map=src.line_map,
        map_first=src.map_first or src.first_line,
    )


def splice_own_file(
    student: RegionMap, reference: RegionMap, task: int, capture: str | None = None
) -> ShaderSource | None:
    """The student's file with every region but ``task``'s replaced by the reference's
    (None when ``task``'s region or one to replace is missing: the caller falls back);
    ``capture`` is code run right after the student's region (a probe's read-out)."""
    if task not in student.regions:
        return None
    others = tuple(n for n in student.numbers if n != task)
    return _replace_regions(student, reference, others, (task, capture) if capture is not None else None)


def outside_only(student: RegionMap, reference: RegionMap) -> ShaderSource | None:
    """The student's file with all its regions the reference's: what the student wrote outside
    the regions, alone (None unless every region was found)."""
    return _replace_regions(student, reference, student.numbers)


def splice_into_reference(
    student: RegionMap, reference: RegionMap, task: int, capture: str | None = None
) -> ShaderSource | None:
    """The reference shader (the course's structure) with ``task``'s region the student's
    (and ``capture`` right after it, as in :func:`splice_own_file`)."""
    src, ref = student.source, reference.source
    if task not in student.regions or task not in reference.regions:
        return None
    r, s = reference.regions[task], student.regions[task]
    body = s.body(src)
    text = (
        _line_directive(REFERENCE_LINE_BASE + ref.first_line)
        + ref.text[: r.start]
        + _line_directive(s.first_line)
        + body
        + ("" if body.endswith("\n") or not body else "\n")
        + (capture + "\n" if capture is not None else "")
        + _line_directive(REFERENCE_LINE_BASE + ref.first_line + ref.text.count("\n", 0, r.end))
        + ref.text[r.end :]
    )
    return ShaderSource(
        text=text,
        label=src.label,
        first_line=1,
        strings=(ref.label, src.label),
        line_map=src.line_map,
        map_first=src.map_first or src.first_line,
    )


def replace_region(reference: RegionMap, task: int, body: str, label: str) -> ShaderSource:
    """The reference with a task's region replaced by ``body`` (for known mistakes)."""
    ref = reference.source
    r = reference.regions[task]
    return ShaderSource(text=ref.text[: r.start] + body + ref.text[r.end :], label=label, first_line=ref.first_line)
