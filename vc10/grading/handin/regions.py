"""The exercise's tasks in a student's file: finding their regions and splicing them.

The course marks each task's code with comment lines such as ``// ======== TASK 2b) ========`` and
``// ======== END TASK 2b) ========`` (EXERCISE.md, "What students hand in"). :func:`find_regions`
reads those markers leniently (any run of ``=``, a missing ``)`` or letter, other case, extra
words after the label, vc10's older ``// TASK 2: Texture``) and, where a marker is missing,
repeated or damaged, locates the region by what it must define (the function or the declaration
of the task's border name) between the template's own statements, as the exercise's
:class:`~vc10.exercise.model.Fallback` describes them. Every region says how it was found. The
tasks, markers and known mistakes are the exercise's data (``vc10.exercise.lighting``).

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

import bisect
import difflib
import re
from dataclasses import dataclass, field

from vc10.core.shaders import REFERENCE_LINE_BASE, ShaderSource, blank_comments
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise, Task

# A marker line: a comment holding only '=' (or '-', '*', '~', '#') runs, an optional END, TASK, a
# number with an optional letter, then anything (a ')', '=' runs, extra words).
_MARKER = re.compile(
    r"^[ \t]*(?://|/\*)[ \t=~*#-]*(?:(?P<end>END)(?:[ \t]+OF)?[ \t=~*#-]*|(?:BEGIN|START)[ \t]+)?"
    r"TASK[ \t]*(?P<n>\d)(?:[ \t]*(?P<letter>[a-z])(?![a-z0-9]))?[^\n]*$",
    re.I | re.M,
)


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
        return source.text[self.start : self.end]

    @property
    def by_markers(self) -> bool:
        return self.how == "markers"

    def last_line(self, source: ShaderSource) -> int:
        return self.first_line + max(0, source.text.count("\n", self.start, self.end) - 1)

    def describe(self, source: ShaderSource) -> str:
        lines = f"lines {source.file_line(self.first_line)}-{source.file_line(self.last_line(source))}"
        text = f"found by its markers ({lines})" if self.by_markers else f"found by {self.how} ({lines})"
        return text + ("; " + "; ".join(self.problems) if self.problems else "")


@dataclass
class RegionMap:
    """Where each task's region is in one source, and why the missing ones are missing."""

    source: ShaderSource
    regions: dict[int, Region] = field(default_factory=dict)
    missing: dict[int, str] = field(default_factory=dict)
    exercise: Exercise = LIGHTING

    @property
    def numbers(self) -> tuple[int, ...]:
        """The exercise's task numbers."""
        return tuple(t.number for t in self.exercise.tasks)

    def describe(self, task: int) -> str:
        if task in self.regions:
            return self.regions[task].describe(self.source)
        return f"not found: {self.missing.get(task, 'no markers and no definition')}"


def markers(text: str, first_line: int = 1) -> list[Marker]:
    out = []
    for m in _MARKER.finditer(text):
        end = m.end() + 1 if m.end() < len(text) else m.end()
        out.append(
            Marker(
                int(m.group("n")),
                (m.group("letter") or "").lower(),
                bool(m.group("end")),
                m.start(),
                end,
                first_line + text.count("\n", 0, m.start()),
            )
        )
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
_TYPE = r"(?:(?:highp|mediump|lowp)\s+)?(?:float|int|bool|[bi]?vec[234]|mat[234])"


def _function(name: str) -> re.Pattern[str]:
    return re.compile(r"\b" + _TYPE + r"\s+" + re.escape(name) + r"\s*\(")


def _decl(name: str) -> re.Pattern[str]:
    return re.compile(r"\b" + _TYPE + r"\s+" + re.escape(name) + r"\b")


def find_regions(source: ShaderSource, exercise: Exercise = LIGHTING) -> RegionMap:
    """Every task's region: by its markers where they are intact, else by what it defines,
    where the exercise's template has it (:class:`~vc10.exercise.model.Fallback`)."""
    text = source.text
    code = blank_comments(text)
    result = RegionMap(source, exercise=exercise)
    found_markers = markers(text, source.first_line)
    damaged: dict[int, list[str]] = {}
    own: dict[int, tuple[Marker | None, Marker | None]] = {}
    by_number = {t.number: t for t in exercise.tasks}
    for task in exercise.tasks:
        n = task.number
        begins = [m for m in found_markers if m.task == n and not m.end]
        ends = [m for m in found_markers if m.task == n and m.end]
        if len(begins) == 1 and len(ends) == 1 and begins[0].line_end <= ends[0].line_start:
            b, e = begins[0], ends[0]
            problems = (
                []
                if b.letter in ("", task.label[1])
                else [f"the marker says TASK {n}{b.letter}), the course's label is {task.label})"]
            )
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
        swapped = len(begins) == 1 and len(ends) == 1  # END before TASK: neither bounds anything
        own[n] = (
            begins[0] if len(begins) == 1 and not swapped else None,
            ends[0] if len(ends) == 1 and not swapped else None,
        )
    if not damaged:
        return result

    main = _MAIN.search(code)
    marked = sorted(result.regions.values(), key=lambda r: r.start)

    def fenced(lo: int, hi: int, want: re.Pattern[str] | None = None) -> tuple[int, int]:
        """The part of [lo, hi) that overlaps no region found by its markers (nor its markers):
        where such regions cut it in pieces, the first piece that holds ``want`` (the task's
        declaration: a task whose own markers are swapped, below another task's intact region)."""
        pieces = [(lo, hi)]
        for r in marked:
            r_lo, r_hi = _line_start(text, max(0, r.start - 1)), _next_line(text, r.end)
            cut = []
            for a, b in pieces:
                if r_hi <= a or r_lo >= b:
                    cut.append((a, b))
                    continue
                if a < r_lo:
                    cut.append((a, r_lo))
                if r_hi < b:
                    cut.append((r_hi, b))
            pieces = cut
        if not pieces:
            return lo, lo
        return next((p for p in pieces if want is not None and want.search(code, *p)), pieces[0])

    def shares_slot(a: Task, b: Task) -> bool:
        return (
            a.kind == b.kind == "variable"
            and a.fallback is not None
            and b.fallback is not None
            and (a.fallback.after, a.fallback.before) == (b.fallback.after, b.fallback.before)
        )

    def slot(task: Task) -> tuple[int, int] | None:
        fb = task.fallback
        if fb is None:
            return None
        if task.kind == "function":
            m = _function(task.defines).search(code, 0, main.start() if main else len(code))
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
        after = list(re.finditer(fb.after, code[:body_end])) if fb.after else []
        after = [m for m in after if m.start() >= main.end()]
        if after:
            lo: int | None = _next_line(text, after[-1].end() - 1)
        else:
            lo = None if fb.after_required else _next_line(text, main.end() - 1)
        before = re.compile(fb.before).search(code, lo or 0, body_end) if fb.before else None
        hi = _line_start(text, before.start()) if before else None
        if lo is None or hi is None:
            return None
        begin, end = own[task.number]
        if begin is not None and lo <= begin.line_start < hi:
            lo = begin.line_end
        if end is not None and lo <= end.line_start < hi:
            hi = end.line_start
        return fenced(lo, hi, _decl(task.defines) if task.kind == "variable" else None)

    for n in sorted(damaged):
        task = by_number[n]
        bounds = slot(task)
        what = f"the function {task.defines}" if task.kind == "function" else f"its declaration of `{task.defines}`"
        if bounds is None or bounds[0] >= bounds[1]:
            result.missing[n] = "; ".join(damaged[n]) + f", and {what} is not where the course's template has it"
            continue
        lo, hi = bounds
        decl = _decl(task.defines).search(code, lo, hi) if task.kind == "variable" else True
        if not decl:
            result.missing[n] = "; ".join(damaged[n]) + f", and {what} was not found between the template's statements"
            continue
        later = [by_number[k] for k in sorted(damaged) if k > n and shares_slot(task, by_number[k])]
        if later:  # two tasks share a slot: the first ends with its last use of its name
            nxt = _decl(later[0].defines).search(code, lo, hi)
            uses = [
                m.end()
                for m in re.finditer(r"\b" + re.escape(task.defines) + r"\b[^;]*;", code[: nxt.start() if nxt else hi])
                if m.start() >= lo
            ]
            hi = _next_line(text, uses[-1] - 1) if uses else hi
        for k, earlier in result.regions.items():
            if k < n and not earlier.by_markers and shares_slot(by_number[k], task):
                lo = max(lo, earlier.end)
        result.regions[n] = Region(
            n,
            lo,
            hi,
            source.first_line + text.count("\n", 0, lo),
            f"{what} (the markers are damaged)",
            tuple(damaged[n]),
        )
    return result


# --- splicing ---------------------------------------------------------------------------------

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


# --- code outside the regions -----------------------------------------------------------------

_TOKEN = re.compile(r"[A-Za-z_]\w*|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|\S")


def outside_tokens(regions: RegionMap) -> list[tuple[str, int]]:
    """(token, file line) of everything outside the regions, comments and whitespace ignored."""
    src = regions.source
    code = blank_comments(src.text)
    spans = sorted((r.start, r.end) for r in regions.regions.values())
    newlines = [m.start() for m in re.finditer("\n", code)]  # a line number is a bisection, not a count
    out, pos = [], 0
    for lo, hi in spans + [(len(code), len(code))]:
        for m in _TOKEN.finditer(code, pos, lo):
            out.append((m.group(0), src.first_line + bisect.bisect_left(newlines, m.start())))
        pos = hi
    return out


def region_tokens(regions: RegionMap, task: int) -> list[str]:
    """The tokens of ``task``'s region, comments and whitespace ignored ([] where it has none)."""
    region = regions.regions.get(task)
    if region is None:
        return []
    return _TOKEN.findall(blank_comments(regions.source.text)[region.start : region.end])


MAX_DIFF_CELLS = 4_000_000  # tokens x tokens that a fine diff may compare; beyond, the changed stretch is named whole


def outside_differences(student: RegionMap, template: RegionMap) -> list[tuple[int, int]]:
    """Line ranges of the student's file, outside the regions, that differ from the template's
    code outside its regions (comments and whitespace ignored)."""
    a, b = outside_tokens(template), outside_tokens(student)
    # the common head and tail first (linear): the diff proper runs on what is left between them
    head = 0
    while head < min(len(a), len(b)) and a[head][0] == b[head][0]:
        head += 1
    tail = 0
    while tail < min(len(a), len(b)) - head and a[-1 - tail][0] == b[-1 - tail][0]:
        tail += 1
    mid_a, mid_b = a[head : len(a) - tail], b[head : len(b) - tail]
    lines: set[int] = set()
    if len(mid_a) * len(mid_b) > MAX_DIFF_CELLS:  # a file far from the template: its stretch, whole
        lines.update(line for _, line in mid_b)
        if not mid_b and b:
            lines.add(b[min(head, len(b) - 1)][1])
        opcodes: list = []
    else:
        sm = difflib.SequenceMatcher(None, [t for t, _ in mid_a], [t for t, _ in mid_b], autojunk=False)
        opcodes = sm.get_opcodes()
    for op, _i1, _i2, j1, j2 in opcodes:
        if op == "equal":
            continue
        if j2 > j1:
            lines.update(mid_b[j][1] for j in range(j1, j2))
        elif b:
            lines.add(b[min(head + j1, len(b) - 1)][1])
    ranges: list[tuple[int, int]] = []
    for line in sorted(lines):
        if ranges and line == ranges[-1][1] + 1:
            ranges[-1] = (ranges[-1][0], line)
        else:
            ranges.append((line, line))
    return ranges


def format_ranges(ranges: list[tuple[int, int]]) -> str:
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in ranges)
