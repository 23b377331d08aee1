"""The JavaScript of a hand-in as the course's page loads it: which file is the exercise's main
JavaScript file (``ex11.js``, ...), and where in it the JavaScript task's region lies
(``// ==== TASK 3a) ====`` markers, else the framework's own statements around it: EXERCISE.md,
"The JavaScript tangent task"). Nothing here runs any of it (``vc10.grading.checks.jsrun`` does).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from vc10.core.jsmodule import comment_starts, lone_cr_as_lf
from vc10.errors import InputError
from vc10.exercise.lighting import JAVASCRIPT
from vc10.exercise.model import JSTask
from vc10.grading.handin.regions import markers

MAIN_JS_NAMES = JAVASCRIPT.main_files
MAX_JS_BYTES = 4 * 1024 * 1024  # the course's ex11.js is 25 kB; a shader has its own 1 MiB cap
JS_LABEL = JAVASCRIPT.label


class JSTaskError(InputError):
    """The JavaScript region cannot be found or run (the message says why, naming the file)."""


def find_main_js(folder: Path, js: JSTask = JAVASCRIPT) -> Path | None:
    """The exercise's main JavaScript file in a submission folder (never through a link)."""
    files = [
        p for p in sorted(folder.rglob("*.js")) if p.is_file() and not p.is_symlink() and "node_modules" not in p.parts
    ]
    for name in js.main_files:
        named = [p for p in files if p.name == name]
        if named:
            return min(named, key=lambda p: len(p.parts))
    tagged = [
        p
        for p in files
        if "shaders" not in p.relative_to(folder).parts[:-1]
        and p.stat().st_size < 4 * 1024 * 1024
        and _has_region(p.read_text(encoding="utf-8", errors="replace"), js)
    ]
    return tagged[0] if len(tagged) == 1 else None


def _has_region(text: str, js: JSTask) -> bool:
    return any(m.task == js.number for m in markers(text)) and re.search(r"\bbitang\b", text) is not None


@dataclass(frozen=True)
class JSRegion:
    body: str
    first_line: int
    how: str  # "markers" or what located it
    label: str
    text: str = ""  # the whole file it was found in ("" for a region handed in alone)
    start: int = 0  # the body's offsets in ``text``
    end: int = 0


_DECL_BITANG = re.compile(r"^[^\n]*\b(?:var|let|const)\s+bitang\b[^\n]*\n", re.M)
# The template's statement right after the region: the loop adding the triangle's vectors to
# its three vertices (EXERCISE.md); where the END marker is gone, the region ends there.
_VERTEX_SUMS = re.compile(r"^[^\n]*\bfor\s*\(\s*(?:var|let)\s+j\s*=\s*0\s*;\s*j\s*<\s*3\s*;", re.M)


def _comment_at(text: str, line_start: int) -> int:
    return line_start + len(text[line_start:]) - len(text[line_start:].lstrip(" \t"))


def js_region(text: str, label: str, js: JSTask = JAVASCRIPT) -> JSRegion:
    """Task 3a's region of the main JavaScript file: by its markers, else from the framework's
    ``var bitang = vec3.create();`` (or the TASK marker) to the template's own statement after
    the region, the loop that adds the vectors to the vertices (or the END marker)."""
    text = lone_cr_as_lf(text)
    comments = comment_starts(text)  # a marker's line inside a string or template is no marker
    found = [m for m in markers(text) if m.task == js.number and _comment_at(text, m.line_start) in comments]
    begins, ends = [m for m in found if not m.end], [m for m in found if m.end]
    if len(begins) == 1 and len(ends) == 1 and begins[0].line_end <= ends[0].line_start:
        a, b = begins[0].line_end, ends[0].line_start
        return JSRegion(text[a:b], begins[0].line + 1, "markers", label, text, a, b)
    decl = _DECL_BITANG.search(text)
    after = decl.end() if decl else (begins[0].line_end if len(begins) == 1 else -1)
    if len(begins) == 1 and after <= begins[0].line_start:
        after = begins[0].line_end
    sums = _VERTEX_SUMS.search(text, after) if after >= 0 else None
    if sums is not None:
        end = next((m.line_start for m in ends if after <= m.line_start < sums.start()), sums.start())
        return JSRegion(
            text[after:end],
            text.count("\n", 0, after) + 1,
            "the framework's `var bitang` and its loop over the triangle's vertices (the markers are damaged)",
            label,
            text,
            after,
            end,
        )
    raise JSTaskError(
        f"{label}: no `// ==== TASK {js.label}) ====` ... `// ==== END TASK {js.label}) ====` "
        "region, and the framework's `var bitang = vec3.create();` and the loop after it were not found"
    )
