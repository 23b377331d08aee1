"""The exercise's tasks in a student's file: finding their regions, splicing them, known mistakes.

The course marks each task's code with comment lines such as ``// ======== TASK 2b) ========`` and
``// ======== END TASK 2b) ========`` (EXERCISE.md, "What students hand in"). :func:`find_regions`
reads those markers leniently (any run of ``=``, a missing ``)`` or letter, other case, extra
words after the label, vc10's older ``// TASK 2: Texture``) and, where a marker is missing,
repeated or damaged, locates the region by what it must define (the function
``computeDiffuseSpecIntens``; the declarations of ``txtColor``, ``normal``, ``colReflected``)
between the template's own statements. Every region says how it was found.

Grading task n keeps the student's file, their helpers and names, and replaces the *other* tasks'
regions with the reference's (:func:`splice_own_file`), so a wrong Phong cannot cost the texture
task its credit while code outside the regions still shows in every render. The reference's
regions have their local names prefixed (``vc10_ref_``) so they never collide with the student's.
Fallback, when that does not compile: the student's region inside the course's structure
(:func:`splice_into_reference`). Student lines keep their own numbers; the reference's lines are
numbered from ``REFERENCE_LINE_BASE`` (Mesa ignores ``#line``'s source-string number), so a
diagnostic names the right file and line either way.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from typing import Literal

from .shaders import REFERENCE_LINE_BASE, ShaderSource, blank_comments


@dataclass(frozen=True)
class Task:
    """One task of the exercise's fragment shader, as the course's template lays it out."""

    number: int
    name: str  # the test's name in results.json
    label: str  # the course's marker label
    defines: str  # the one name that crosses the region's border
    kind: Literal["function", "variable"]


SHADER_TASKS: tuple[Task, ...] = (
    Task(1, "Task 1: Phong", "1a", "computeDiffuseSpecIntens", "function"),
    Task(2, "Task 2: Texture", "2b", "txtColor", "variable"),
    Task(3, "Task 3: Normal mapping", "3a", "normal", "variable"),
    Task(4, "Task 4: Reflection", "4a", "colReflected", "variable"),
)
TASKS: dict[int, str] = {t.number: t.name for t in SHADER_TASKS}
BY_NUMBER: dict[int, Task] = {t.number: t for t in SHADER_TASKS}
JS_TASK = "Task 3: Tangents (JavaScript)"
JS_LABEL = "3a"
TEST_NAMES: tuple[str, ...] = (TASKS[1], TASKS[2], TASKS[3], JS_TASK, TASKS[4])
"""Every test of results.json, in the order a student reads them."""
TEST_TAGS: dict[str, str] = {TASKS[1]: "task1", TASKS[2]: "task2", TASKS[3]: "task3", JS_TASK: "task3-js",
                             TASKS[4]: "task4"}

# A marker line: a comment holding only '=' (or '-', '*', '~', '#') runs, an optional END, TASK, a
# number with an optional letter, then anything (a ')', '=' runs, extra words).
_MARKER = re.compile(
    r"^[ \t]*(?://|/\*)[ \t=~*#-]*(?:(?P<end>END)(?:[ \t]+OF)?[ \t=~*#-]*|(?:BEGIN|START)[ \t]+)?"
    r"TASK[ \t]*(?P<n>\d)(?:[ \t]*(?P<letter>[a-z])(?![a-z0-9]))?[^\n]*$", re.I | re.M)


@dataclass(frozen=True)
class Marker:
    task: int
    letter: str
    end: bool
    line_start: int  # character offsets of the marker's line
    line_end: int  # just after its newline
    line: int  # file line


@dataclass(frozen=True)
class Region:
    """A task's code: whole lines from ``start`` to ``end`` (character offsets) of the source."""

    task: int
    start: int
    end: int
    first_line: int  # file line of the first line of the body
    how: str  # "markers" or what located it
    problems: tuple[str, ...] = ()  # what was wrong with the markers

    def body(self, source: ShaderSource) -> str:
        return source.text[self.start:self.end]

    @property
    def by_markers(self) -> bool:
        return self.how == "markers"

    def last_line(self, source: ShaderSource) -> int:
        return self.first_line + max(0, source.text.count("\n", self.start, self.end) - 1)

    def describe(self, source: ShaderSource) -> str:
        lines = f"lines {self.first_line}-{self.last_line(source)}"
        text = f"found by its markers ({lines})" if self.by_markers else f"found by {self.how} ({lines})"
        return text + ("; " + "; ".join(self.problems) if self.problems else "")


@dataclass
class RegionMap:
    """Where each task's region is in one source, and why the missing ones are missing."""

    source: ShaderSource
    regions: dict[int, Region] = field(default_factory=dict)
    missing: dict[int, str] = field(default_factory=dict)

    def describe(self, task: int) -> str:
        if task in self.regions:
            return self.regions[task].describe(self.source)
        return f"not found: {self.missing.get(task, 'no markers and no definition')}"


def markers(text: str, first_line: int = 1) -> list[Marker]:
    out = []
    for m in _MARKER.finditer(text):
        end = m.end() + 1 if m.end() < len(text) else m.end()
        out.append(Marker(int(m.group("n")), (m.group("letter") or "").lower(), bool(m.group("end")),
                          m.start(), end, first_line + text.count("\n", 0, m.start())))
    return out


def _line_start(text: str, pos: int) -> int:
    return text.rfind("\n", 0, pos) + 1


def _next_line(text: str, pos: int) -> int:
    """The offset of the line after the one holding ``pos``."""
    nl = text.find("\n", pos)
    return len(text) if nl < 0 else nl + 1


def _matching_brace(code: str, open_at: int) -> int:
    depth = 0
    for i in range(open_at, len(code)):
        if code[i] == "{":
            depth += 1
        elif code[i] == "}":
            depth -= 1
            if depth == 0:
                return i
    return -1


_MAIN = re.compile(r"\bvoid\s+main\s*\(\s*(?:void)?\s*\)\s*\{")
_FUNC = re.compile(r"\bvec2\s+computeDiffuseSpecIntens\s*\(")
# The template's statements outside the regions that bound them (EXERCISE.md).
_AFTER_FLOATS = re.compile(r"\bfloat\s+(?:ambient|diffuse|specular)\s*=[^;]*;")
_PHONG_CALL = re.compile(r"\bvec2\s+\w+\s*=\s*computeDiffuseSpecIntens\b")
_ALPHA = re.compile(r"\bvColor\s*(?:\[\s*3\s*\]|\.a|\.w)\s*=[^;]*;")
_FRAG = re.compile(r"\bgl_FragColor\s*=")


def _decl(name: str) -> re.Pattern[str]:
    return re.compile(r"\b(?:(?:highp|mediump|lowp)\s+)?(?:vec[234])\s+" + re.escape(name) + r"\b")


def find_regions(source: ShaderSource) -> RegionMap:
    """Every task's region: by its markers where they are intact, else by its definition."""
    text = source.text
    code = blank_comments(text)
    result = RegionMap(source)
    found_markers = markers(text, source.first_line)
    damaged: dict[int, list[str]] = {}
    own: dict[int, tuple[Marker | None, Marker | None]] = {}
    for task in SHADER_TASKS:
        n = task.number
        begins = [m for m in found_markers if m.task == n and not m.end]
        ends = [m for m in found_markers if m.task == n and m.end]
        if len(begins) == 1 and len(ends) == 1 and begins[0].line_end <= ends[0].line_start:
            b, e = begins[0], ends[0]
            problems = [] if b.letter in ("", task.label[1]) else [
                f"the marker says TASK {n}{b.letter}), the course's label is {task.label})"]
            result.regions[n] = Region(n, b.line_end, e.line_start, b.line + 1, "markers", tuple(problems))
            continue
        why = []
        if not begins:
            why.append(f"no TASK {task.label}) marker")
        elif len(begins) > 1:
            why.append(f"TASK {task.label}) marker repeated (lines {', '.join(str(m.line) for m in begins)})")
        if not ends:
            why.append(f"no END TASK {task.label}) marker")
        elif len(ends) > 1:
            why.append(f"END TASK {task.label}) marker repeated (lines {', '.join(str(m.line) for m in ends)})")
        if len(begins) == 1 and len(ends) == 1:
            why.append("the END marker comes before the TASK marker")
        damaged[n] = why
        own[n] = (begins[0] if len(begins) == 1 else None, ends[0] if len(ends) == 1 else None)
    if not damaged:
        return result

    main = _MAIN.search(code)
    marked = sorted(result.regions.values(), key=lambda r: r.start)

    def fenced(lo: int, hi: int) -> tuple[int, int]:
        """Shrink [lo, hi) so that it overlaps no region found by its markers (nor its markers)."""
        for r in marked:
            r_lo, r_hi = _line_start(text, max(0, r.start - 1)), _next_line(text, r.end)
            if r_hi <= lo or r_lo >= hi:
                continue
            if r_lo <= lo:
                lo = max(lo, r_hi)
            else:
                hi = min(hi, r_lo)
        return lo, hi

    def slot(n: int) -> tuple[int, int] | None:
        if n == 1:
            m = _FUNC.search(code, 0, main.start() if main else len(code))
            if not m:
                return None
            brace = code.find("{", m.end())
            close = _matching_brace(code, brace) if brace >= 0 else -1
            if close < 0:
                return None
            return _line_start(text, m.start()), _next_line(text, close)
        if main is None:
            return None
        body_end = _matching_brace(code, main.end() - 1)
        body_end = len(code) if body_end < 0 else body_end
        if n in (2, 3):
            floats = list(_AFTER_FLOATS.finditer(code, main.end(), body_end))
            lo = _next_line(text, floats[-1].end() - 1) if floats else _next_line(text, main.end() - 1)
            call = _PHONG_CALL.search(code, lo, body_end)
            hi = _line_start(text, call.start()) if call else None
        else:
            alpha = list(_ALPHA.finditer(code, main.end(), body_end))
            lo = _next_line(text, alpha[-1].end() - 1) if alpha else None
            frag = _FRAG.search(code, lo or 0, body_end)
            hi = _line_start(text, frag.start()) if frag else None
        if lo is None or hi is None:
            return None
        begin, end = own[n]
        if begin is not None and lo <= begin.line_start < hi:
            lo = begin.line_end
        if end is not None and lo <= end.line_start < hi:
            hi = end.line_start
        return fenced(lo, hi)

    for n in sorted(damaged):
        task = BY_NUMBER[n]
        bounds = slot(n)
        what = "the function computeDiffuseSpecIntens" if n == 1 else f"its declaration of `{task.defines}`"
        if bounds is None or bounds[0] >= bounds[1]:
            result.missing[n] = "; ".join(damaged[n]) + f", and {what} is not where the course's template has it"
            continue
        lo, hi = bounds
        decl = _decl(task.defines).search(code, lo, hi) if n > 1 else True
        if not decl:
            result.missing[n] = "; ".join(damaged[n]) + f", and {what} was not found between the template's statements"
            continue
        if n == 2 and 3 in damaged:  # the two share a slot: task 2 ends with its last use of txtColor
            normal = _decl("normal").search(code, lo, hi)
            uses = [m.end() for m in re.finditer(r"\btxtColor\b[^;]*;", code[:normal.start() if normal else hi])
                    if m.start() >= lo]
            hi = _next_line(text, uses[-1] - 1) if uses else hi
        if n == 3 and 2 in result.regions and not result.regions[2].by_markers:
            lo = max(lo, result.regions[2].end)
        result.regions[n] = Region(n, lo, hi, source.first_line + text.count("\n", 0, lo),
                                   f"{what} (the markers are damaged)", tuple(damaged[n]))
    return result


# --- splicing ---------------------------------------------------------------------------------

_LOCAL = re.compile(r"\b(?:const\s+)?(?:(?:highp|mediump|lowp)\s+)?(?:float|int|bool|[bi]?vec[234]|mat[234])\s+"
                    r"(\w+)\s*(?=[=;,\[])")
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
    return (_line_directive(REFERENCE_LINE_BASE + region.first_line) + body
            + ("" if body.endswith("\n") or not body else "\n"))


def _replace_regions(student: RegionMap, reference: RegionMap, tasks: tuple[int, ...]) -> ShaderSource | None:
    """The student's file with the regions ``tasks`` replaced by the reference's (None when one
    of them is missing from either file)."""
    src, ref = student.source, reference.source
    if any(n not in student.regions or n not in reference.regions for n in tasks):
        return None
    pieces, pos = [], 0
    for n in sorted(tasks, key=lambda n: student.regions[n].start):
        r = student.regions[n]
        pieces += [src.text[pos:r.start], _ref_insert(ref, reference.regions[n], BY_NUMBER[n]),
                   _line_directive(src.first_line + src.text.count("\n", 0, r.end))]
        pos = r.end
    pieces.append(src.text[pos:])
    return ShaderSource(text="".join(pieces), label=src.label, first_line=src.first_line,
                        strings=(ref.label, src.label))


def splice_own_file(student: RegionMap, reference: RegionMap, task: int) -> ShaderSource | None:
    """The student's file with every region but ``task``'s replaced by the reference's
    (None when ``task``'s region or one to replace is missing: the caller falls back)."""
    if task not in student.regions:
        return None
    return _replace_regions(student, reference, tuple(n for n in TASKS if n != task))


def outside_only(student: RegionMap, reference: RegionMap) -> ShaderSource | None:
    """The student's file with all four regions the reference's: what the student wrote outside
    the regions, alone (None unless every region was found)."""
    return _replace_regions(student, reference, tuple(TASKS))


def splice_into_reference(student: RegionMap, reference: RegionMap, task: int) -> ShaderSource | None:
    """The reference shader (the course's structure) with ``task``'s region the student's."""
    src, ref = student.source, reference.source
    if task not in student.regions or task not in reference.regions:
        return None
    r, s = reference.regions[task], student.regions[task]
    body = s.body(src)
    text = (_line_directive(REFERENCE_LINE_BASE + ref.first_line) + ref.text[:r.start]
            + _line_directive(s.first_line) + body + ("" if body.endswith("\n") or not body else "\n")
            + _line_directive(REFERENCE_LINE_BASE + ref.first_line + ref.text.count("\n", 0, r.end))
            + ref.text[r.end:])
    return ShaderSource(text=text, label=src.label, first_line=1, strings=(ref.label, src.label))


def replace_region(reference: RegionMap, task: int, body: str, label: str) -> ShaderSource:
    """The reference with a task's region replaced by ``body`` (for known mistakes)."""
    ref = reference.source
    r = reference.regions[task]
    return ShaderSource(text=ref.text[:r.start] + body + ref.text[r.end:], label=label, first_line=ref.first_line)


# --- code outside the regions -----------------------------------------------------------------

_TOKEN = re.compile(r"[A-Za-z_]\w*|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|\S")


def outside_tokens(regions: RegionMap) -> list[tuple[str, int]]:
    """(token, file line) of everything outside the regions, comments and whitespace ignored."""
    src = regions.source
    code = blank_comments(src.text)
    spans = sorted((r.start, r.end) for r in regions.regions.values())
    out, pos = [], 0
    for lo, hi in spans + [(len(code), len(code))]:
        for m in _TOKEN.finditer(code, pos, lo):
            out.append((m.group(0), src.first_line + code.count("\n", 0, m.start())))
        pos = hi
    return out


def outside_differences(student: RegionMap, template: RegionMap) -> list[tuple[int, int]]:
    """Line ranges of the student's file, outside the regions, that differ from the template's
    code outside its regions (comments and whitespace ignored)."""
    a, b = outside_tokens(template), outside_tokens(student)
    sm = difflib.SequenceMatcher(None, [t for t, _ in a], [t for t, _ in b], autojunk=False)
    lines: set[int] = set()
    for op, _i1, _i2, j1, j2 in sm.get_opcodes():
        if op == "equal":
            continue
        if j2 > j1:
            lines.update(b[j][1] for j in range(j1, j2))
        elif b:
            lines.add(b[min(j1, len(b) - 1)][1])
    ranges: list[tuple[int, int]] = []
    for line in sorted(lines):
        if ranges and line == ranges[-1][1] + 1:
            ranges[-1] = (ranges[-1][0], line)
        else:
            ranges.append((line, line))
    return ranges


def format_ranges(ranges: list[tuple[int, int]]) -> str:
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in ranges)


# --- known mistakes ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Mistake:
    """A typical wrong answer: the region that produces it and what to tell the student."""

    task: int
    name: str
    body: str
    hint: str


MISTAKES: tuple[Mistake, ...] = (
    Mistake(2, "texture flipped in v",
            "    vec4 txtColor = texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y));\n",
            "your texture looks flipped vertically: WebGL does not flip images on upload, so look the "
            "texture up at texCoord as it is (no 1.0 - v)"),
    Mistake(2, "u and v swapped", "    vec4 txtColor = texture2D(uSamplerTexture, texCoord.yx);\n",
            "your texture looks transposed: are u and v swapped?"),
    Mistake(2, "vertex colour kept", "    vec4 txtColor = color;\n",
            "your baubles still show the vertex colour: txtColor should come from uSamplerTexture"),
    Mistake(3, "normal map ignored", "    vec3 normal = normalize(world_normal.xyz);\n",
            "the normal map has no effect: perturb the normal with the normal-map texel in the T, B, N frame"),
    Mistake(3, "texel not mapped to [-1, 1]",
            "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
            "    vec3 B = normalize(world_bitang.xyz);\n"
            "    vec3 nm = normalize(texture2D(uSamplerNormalMap, texCoord).xyz);\n"
            "    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);\n",
            "your normals lean to one side: map the normal-map texel c to 2c - 1 before using it"),
    Mistake(4, "incident vector reversed",
            "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
            "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
            "    vec3 r = reflect(normalize(uCameraPos.xyz - world_pos.xyz), normal);\n"
            "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
            "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
            "your reflection looks mirrored: reflect() wants the incident vector, from the camera to the "
            "surface (position - cameraPos)"),
    Mistake(4, "skybox rotation ignored",
            "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
            "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
            "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
            "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
            "your reflection does not turn with the skybox (right at t = 0, wrong later): rotate the "
            "reflected direction by uViewSkyboxMatrix"),
    Mistake(4, "no reflection", "    vec4 colReflected = vec4(0.0);\n",
            "there is no reflection at all: look the reflected view vector up in uSamplerEnvMap"),
    Mistake(4, "no Fresnel-like factor",
            "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
            "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
            "    vec4 colReflected = textureCube(uSamplerEnvMap, r);\n",
            "your reflection is as strong facing the camera as at grazing angles: weight it by "
            "k = 1 - clamp(V.N, 0, 1)"),
)
