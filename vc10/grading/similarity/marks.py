"""What a pair's side-by-side page marks: the runs of tokens both regions hold alike (after names
and numbers are set aside), where such a run holds a fingerprint that counts, from that run's
first counting fingerprint to its last; so the template's text and the wording the class shares
stay unmarked at a run's ends, and a statement both wrote alike is marked whole, not only the
k-grams winnowing happened to pick. Statements in another order are other runs. Aligning the runs
costs the square of a region's length on repetitive text, so a region of more than ``MAX_ALIGNED``
tokens has only its counting fingerprints' own k-grams marked; no comment is ever marked."""

from __future__ import annotations

from difflib import SequenceMatcher

from vc10.grading.similarity.fingerprints import Fingerprinted, K

Span = tuple[int, int]
MAX_ALIGNED = 2000  # tokens: the course's regions have under 400


def _starts(found: Fingerprinted, counting: set[int]) -> list[int]:
    return sorted(at for h in counting for at in found.prints.get(h, []))


OPEN_END = ("(", ",", "{")  # a run that ends in one of these ends before it
CLOSED_START = (";", ",", ")", "}")  # a run that starts with one of these starts after it


def _runs(found: Fingerprinted, tokens: list[tuple[int, int]]) -> list[Span]:
    """Token runs ``[first, last)`` as text offsets, merged where they touch; the end of the
    statement before a run and the opening of the one after it are left out."""
    out: list[Span] = []
    for first, last in sorted(tokens):
        while last - first > 1 and found.words[first] in CLOSED_START:
            first += 1
        while last - first > 1 and found.words[last - 1] in OPEN_END:
            last -= 1
        lo, hi = found.spans[first][0], found.spans[last - 1][1]
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return _without_comments(out, found.comments)


def _without_comments(spans: list[Span], comments: list[Span]) -> list[Span]:
    """``spans`` split where a comment lies inside one: a comment is nobody's shared code."""
    out: list[Span] = []
    for lo, hi in spans:
        for c_lo, c_hi in comments:
            if c_hi <= lo or c_lo >= hi:
                continue
            if c_lo > lo:
                out.append((lo, c_lo))
            lo = max(lo, c_hi)
        if lo < hi:
            out.append((lo, hi))
    return [(lo, hi) for lo, hi in out if hi > lo]


def shared_spans(a: Fingerprinted, b: Fingerprinted, counting: set[int]) -> tuple[list[Span], list[Span]]:
    """The text to mark in ``a``'s and ``b``'s regions (offsets), ``counting`` being the shared
    fingerprints that weigh something."""
    in_a, in_b = _starts(a, counting), _starts(b, counting)
    marked_a: list[tuple[int, int]] = []
    marked_b: list[tuple[int, int]] = []
    seen_a: set[int] = set()
    seen_b: set[int] = set()
    long = max(len(a.words), len(b.words)) > MAX_ALIGNED
    blocks = [] if long else SequenceMatcher(None, a.words, b.words, autojunk=False).get_matching_blocks()
    for block in blocks:
        inside = [t for t in in_a if block.a <= t <= block.a + block.size - K]
        if not inside:
            continue
        lo, hi = inside[0] - block.a, inside[-1] - block.a + K  # first to last counting k-gram
        marked_a.append((block.a + lo, block.a + hi))
        marked_b.append((block.b + lo, block.b + hi))
        seen_a.update(t for t in in_a if block.a + lo <= t < block.a + hi)
        seen_b.update(t for t in in_b if block.b + lo <= t < block.b + hi)
    # a shared fingerprint outside the runs in order (statements reordered): its own k-gram
    marked_a += [(t, t + K) for t in in_a if t not in seen_a]
    marked_b += [(t, t + K) for t in in_b if t not in seen_b]
    return _runs(a, marked_a), _runs(b, marked_b)
