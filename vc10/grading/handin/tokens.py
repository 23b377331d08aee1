"""A shader's code as tokens (comments and whitespace ignored): a region's, and what lies outside
the regions, with the lines of it that differ from the template's."""

from __future__ import annotations

import bisect
import difflib
import re

from vc10.core.glsltext import blank_comments
from vc10.grading.handin.regions import RegionMap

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
