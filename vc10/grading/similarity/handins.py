"""The task regions of a hand-in, as the similarity pass reads them: the shader's four (found as
the grader finds them, ``vc10.grading.handin.regions``) and the JavaScript task's region of the
main JavaScript file, each with the file lines its text is on, so that a shared passage is named
by the lines the student sees. Only text is read here: nothing of a hand-in runs."""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from vc10.core.resources import shader_path
from vc10.core.shaders import ShaderSource, load_shader
from vc10.errors import InputError
from vc10.exercise.model import Exercise, JSTask
from vc10.grading.handin.javascript import MAX_JS_BYTES, JSRegion, js_region
from vc10.grading.handin.regions import find_regions, markers
from vc10.grading.handin.submission import read_submission

# No region written by hand is this long (the course's are under 2 kB): a longer one is compared
# with nobody, which keeps a hostile region (a repeated passage: marking two copies of one costs
# the square of its length) from costing the pass seconds. A shader module longer than
# MAX_SHADER_CHARS (the course's is 14 kB) is not searched for regions at all (finding them in 1 MB
# took 2.2 s).
MAX_REGION_CHARS = 8 * 1024
MAX_SHADER_CHARS = 256 * 1024


@dataclass(frozen=True)
class RegionText:
    """One task's region: its text, its language and the file line of each of its lines."""

    task: str  # the test's name: "Task 1: Phong", "Task 3: Tangents (JavaScript)"
    text: str
    language: str  # "glsl" or "javascript"
    lines: tuple[int, ...]  # file line of the text's line k
    file: str  # the file as the hand-in names it

    def line_of(self, offset: int) -> int:
        k = self.text.count("\n", 0, offset)
        return self.lines[k] if k < len(self.lines) else (self.lines[-1] if self.lines else 1)


def _shader_regions(source: ShaderSource, exercise: Exercise) -> list[RegionText]:
    if len(source.text) > MAX_SHADER_CHARS:
        return []
    found = find_regions(source, exercise)
    out = []
    for task in exercise.tasks:
        region = found.regions.get(task.number)
        if region is None or region.end - region.start > MAX_REGION_CHARS:
            continue
        body = region.body(source)
        lines = tuple(source.file_line(region.first_line + k) for k in range(body.count("\n") + 1))
        out.append(RegionText(task.name, body, "glsl", lines, source.label))
    return out


def regions_of(path: Path, scratch: Path, exercise: Exercise) -> list[RegionText]:
    """Every task region of the hand-in at ``path`` (a folder, a zip, a shader module) that can be
    found; a hand-in that cannot be read has none (its grade says why). ``scratch``: where a zip
    is extracted, removed after."""
    try:
        sub = read_submission(path, scratch, exercise)
        out = _shader_regions(sub.fragment, exercise)
        js = exercise.javascript
        if js is None or sub.javascript is None or sub.javascript.stat().st_size > MAX_JS_BYTES:
            return out
        text = sub.javascript.read_text(encoding="utf-8", errors="replace")
        try:
            region, first = _js_region(text, sub.javascript_label, js)
        except InputError:  # no JavaScript region: the shader's regions still count
            return out
        if len(region.body) > MAX_REGION_CHARS:
            return out
        lines = tuple(first + k for k in range(region.body.count("\n") + 1))
        return out + [RegionText(js.name, region.body, "javascript", lines, sub.javascript_label)]
    except Exception:  # noqa: BLE001  a hand-in that cannot be read (a broken zip, bad bytes, a
        # reader's error on hostile text) has nothing to compare; its grade says why, and the
        # similarity pass, which decides no grade, never stops the batch
        return []
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _js_region(text: str, label: str, js: JSTask) -> tuple[JSRegion, int]:
    """The JavaScript task's region and the file line of its first line. Where its two markers
    are intact, read from the lines between them alone: finding the region scans the whole file
    for comments and strings (27 ms for the course's ex11.js, most of a hand-in's reading), and
    only a marker inside a string literal that spans it would read otherwise, which the grade
    (reading the whole file) then says."""
    found = [m for m in markers(text) if m.task == js.number]
    begins, ends = [m for m in found if not m.end], [m for m in found if m.end]
    if len(begins) == 1 and len(ends) == 1 and begins[0].line_end <= ends[0].line_start:
        lo, hi = begins[0].line_start, ends[0].line_end
        region = js_region(text[lo:hi], label, js)
        return region, region.first_line + begins[0].line - 1
    region = js_region(text, label, js)
    return region, region.first_line


def template_regions(exercise: Exercise) -> dict[str, RegionText]:
    """The template's own regions, by task: their text is everyone's, so it never counts."""
    template = exercise.shader_sets.get("template")
    if template is None:
        return {}
    try:
        source = load_shader(shader_path(template.fragment, exercise))
    except InputError:  # an exercise that ships no template: nothing is boilerplate
        return {}
    return {r.task: r for r in _shader_regions(source, exercise)}
