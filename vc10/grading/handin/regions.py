"""The exercise's tasks in a student's file: where their regions are, and how each was found.

The course marks each task's code with comment lines such as ``// ======== TASK 2b) ========`` and
``// ======== END TASK 2b) ========`` (EXERCISE.md, "What students hand in"). :func:`find_regions`
reads those markers leniently (any run of ``=``, a missing ``)`` or letter, other case, extra
words after the label, vc10's older ``// TASK 2: Texture``) and, where a marker is missing,
repeated or damaged, locates the region by what it must define (the function or the declaration
of the task's border name) between the template's own statements, as the exercise's
:class:`~vc10.exercise.model.Fallback` describes them. Every region says how it was found. The
tasks, markers and known mistakes are the exercise's data (``vc10.exercise.lighting``).

Splicing the regions into the shader each task is graded with is ``vc10.grading.handin.splicing``'s
job; their code as tokens, ``vc10.grading.handin.tokens``'.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from vc10.core.glsltext import blank_comments
from vc10.core.shaders import ShaderSource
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
    result = RegionMap(source, exercise=exercise)
    found = markers(source.text, source.first_line)
    damaged: dict[int, list[str]] = {}
    own: dict[int, tuple[Marker | None, Marker | None]] = {}
    for task in exercise.tasks:
        n = task.number
        begins = [m for m in found if m.task == n and not m.end]
        ends = [m for m in found if m.task == n and m.end]
        if len(begins) == 1 and len(ends) == 1 and begins[0].line_end <= ends[0].line_start:
            result.regions[n] = _marked_region(task, begins[0], ends[0])
        else:
            damaged[n] = _marker_problems(task, begins, ends)
            swapped = len(begins) == 1 and len(ends) == 1  # END before TASK: neither bounds anything
            own[n] = (
                begins[0] if len(begins) == 1 and not swapped else None,
                ends[0] if len(ends) == 1 and not swapped else None,
            )
    if damaged:
        _locate_damaged(result, damaged, own)
    return result


def _marked_region(task: Task, begin: Marker, end: Marker) -> Region:
    """The region between a task's intact markers (a letter other than the course's is said)."""
    n = task.number
    problems = (
        []
        if begin.letter in ("", task.label[1])
        else [f"the marker says TASK {n}{begin.letter}), the course's label is {task.label})"]
    )
    return Region(n, begin.line_end, end.line_start, begin.line + 1, "markers", tuple(problems))


def _marker_problems(task: Task, begins: list[Marker], ends: list[Marker]) -> list[str]:
    """What is wrong with a task's markers: missing, repeated, or END before TASK."""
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
    return why


def _shares_slot(a: Task, b: Task) -> bool:
    """Two declarations the template puts between the same two statements."""
    return (
        a.kind == b.kind == "variable"
        and a.fallback is not None
        and b.fallback is not None
        and (a.fallback.after, a.fallback.before) == (b.fallback.after, b.fallback.before)
    )


class _Slots:
    """Where the template puts each task's code, in one source: a function by its definition, a
    declaration between the template's statements inside ``main``, never inside a region that
    its markers bound (``own``: a damaged task's single TASK or END marker that still bounds it)."""

    def __init__(
        self, source: ShaderSource, marked: list[Region], own: dict[int, tuple[Marker | None, Marker | None]]
    ) -> None:
        self.text = source.text
        self.code = blank_comments(source.text)
        self.main = _MAIN.search(self.code)
        self.marked = sorted(marked, key=lambda r: r.start)
        self.own = own

    def fenced(self, lo: int, hi: int, want: re.Pattern[str] | None = None) -> tuple[int, int]:
        """The part of [lo, hi) that overlaps no region found by its markers (nor its markers):
        where such regions cut it in pieces, the first piece that holds ``want`` (the task's
        declaration: a task whose own markers are swapped, below another task's intact region)."""
        text = self.text
        pieces = [(lo, hi)]
        for r in self.marked:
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
        return next((p for p in pieces if want is not None and want.search(self.code, *p)), pieces[0])

    def function(self, task: Task) -> tuple[int, int] | None:
        """The whole lines of the function ``task`` defines, before ``main``."""
        text, code, main = self.text, self.code, self.main
        m = _function(task.defines).search(code, 0, main.start() if main else len(code))
        if not m:
            return None
        brace = code.find("{", m.end())
        close = _matching_brace(code, brace) if brace >= 0 else -1
        if close < 0:
            return None
        return _line_start(text, m.start()), _next_line(text, close)

    def slot(self, task: Task) -> tuple[int, int] | None:
        """Where ``task``'s code is, by the template's statements around it (None: not there)."""
        fb = task.fallback
        if fb is None:
            return None
        if task.kind == "function":
            return self.function(task)
        text, code, main = self.text, self.code, self.main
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
        begin, end = self.own[task.number]
        if begin is not None and lo <= begin.line_start < hi:
            lo = begin.line_end
        if end is not None and lo <= end.line_start < hi:
            hi = end.line_start
        return self.fenced(lo, hi, _decl(task.defines) if task.kind == "variable" else None)


def _locate_damaged(
    result: RegionMap, damaged: dict[int, list[str]], own: dict[int, tuple[Marker | None, Marker | None]]
) -> None:
    """The regions of the tasks in ``damaged`` (each with what is wrong with its markers), by what
    they define, into ``result``; a task not found there is missing, with why."""
    source = result.source
    slots = _Slots(source, list(result.regions.values()), own)
    text, code = slots.text, slots.code
    by_number = {t.number: t for t in result.exercise.tasks}
    for n in sorted(damaged):
        task = by_number[n]
        bounds = slots.slot(task)
        what = f"the function {task.defines}" if task.kind == "function" else f"its declaration of `{task.defines}`"
        if bounds is None or bounds[0] >= bounds[1]:
            result.missing[n] = "; ".join(damaged[n]) + f", and {what} is not where the course's template has it"
            continue
        lo, hi = bounds
        decl = _decl(task.defines).search(code, lo, hi) if task.kind == "variable" else True
        if not decl:
            result.missing[n] = "; ".join(damaged[n]) + f", and {what} was not found between the template's statements"
            continue
        later = [by_number[k] for k in sorted(damaged) if k > n and _shares_slot(task, by_number[k])]
        if later:  # two tasks share a slot: the first ends with its last use of its name
            nxt = _decl(later[0].defines).search(code, lo, hi)
            uses = [
                m.end()
                for m in re.finditer(r"\b" + re.escape(task.defines) + r"\b[^;]*;", code[: nxt.start() if nxt else hi])
                if m.start() >= lo
            ]
            hi = _next_line(text, uses[-1] - 1) if uses else hi
        for k, earlier in result.regions.items():
            if k < n and not earlier.by_markers and _shares_slot(by_number[k], task):
                lo = max(lo, earlier.end)
        result.regions[n] = Region(
            n,
            lo,
            hi,
            source.first_line + text.count("\n", 0, lo),
            f"{what} (the markers are damaged)",
            tuple(damaged[n]),
        )
