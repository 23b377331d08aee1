"""Integers as Chromium's WebGL (ANGLE) reads them, written so that Mesa reads them alike.

Measured in headless Chromium (ANGLE on SwiftShader, the course's frames' browser) against Mesa's
llvmpipe, on the same GLSL ES 1.00 fragment shaders (``tests/test_angleints.py``,
``tests/test_page_semantics.py``):

- **Precision.** A fragment shader's ints are ``mediump`` unless declared otherwise (GLSL ES 1.00,
  section 4.5.3). ANGLE on a desktop computes every int in 32 bits; llvmpipe computes a mediump
  int in 16, so ``int big = 2147483648;`` is INT_MIN in the browser and 0 in Mesa. vc10 declares
  ``precision highp int;`` before the student's first line (after their ``#extension`` lines,
  which must come first), as :data:`vc10.core.shaders.DESKTOP_PRECISION` does for floats.
- **Literals past 32 bits** (ANGLE's lexer, ``int_constant``: the digits read as an unsigned
  32-bit int, clamped to UINT_MAX where they overflow, then cast to int): ``2147483648`` is
  -2147483648 and ``4294967295`` is -1 in both compilers; ``4294967296`` and beyond are -1 in
  ANGLE (with a warning, "Integer overflow") and their low 32 bits in Mesa (0). vc10 hands Mesa
  ``(-1)`` for such a literal.
- **``#if`` and ``#elif``.** ANGLE's preprocessor evaluates in 32-bit ints (``#if 2147483648 > 0``
  is false) and refuses a literal past UINT_MAX; Mesa's evaluates in 64 bits (true). vc10 hands
  Mesa each literal past INT_MAX there as the 32-bit value ANGLE reads (``(-2147483647-1)``).
  Arithmetic that overflows 32 bits inside an ``#if`` (``2147483647 + 1``) is still Mesa's.

Every rewrite stays on its line, so the driver's line numbers are the student's; what a student
reads (their report, their code) is their own text.
"""

from __future__ import annotations

import re

from vc10.core.glsltext import blank_comments

INT_MAX = 2**31 - 1
UINT_MAX = 2**32 - 1
HIGHP_INT = "precision highp int;"

_INT_LITERAL = re.compile(r"(?<![\w.])(0[xX][0-9a-fA-F]+|\d+)(?![\w.])")
_DIRECTIVE = re.compile(r"^[ \t]*#[ \t]*(\w*)[^\n]*", re.M)
_EXTENSION = re.compile(r"^[ \t]*#[ \t]*extension\b[^\n]*$", re.M)


def literal_value(literal: str) -> int:
    """The value a decimal, hex (``0x``) or octal (leading ``0``) int literal's digits spell."""
    if literal[:2] in ("0x", "0X"):
        return int(literal, 16)
    if literal.startswith("0") and len(literal) > 1:
        return int(literal, 8) if literal.isdigit() and "8" not in literal and "9" not in literal else -1
    return int(literal)


def as_int32(value: int) -> int:
    """ANGLE's reading of digits worth ``value``: unsigned 32 bits, clamped, cast to int."""
    return (min(value, UINT_MAX) + 2**31) % 2**32 - 2**31


def _written(value: int) -> str:
    """``value`` as GLSL (and a C preprocessor) reads it as one primary expression."""
    if value >= 0:
        return str(value)
    return "(-2147483647-1)" if value == -(2**31) else f"({value})"


def overflowing_literals(text: str) -> list[tuple[int, str, bool]]:
    """``(offset, literal, in_if)`` for every int literal outside comments that ANGLE reads
    otherwise than its digits say (past INT_MAX); ``in_if``: inside an ``#if``/``#elif``."""
    code = blank_comments(text)
    conditions = {(m.start(), m.end()) for m in _DIRECTIVE.finditer(code) if m.group(1) in ("if", "elif")}
    found = []
    for m in _INT_LITERAL.finditer(code):
        value = literal_value(m.group(1))
        if value > INT_MAX:
            in_if = any(a <= m.start() < b for a, b in conditions)
            found.append((m.start(), m.group(1), in_if))
    return found


def as_angle_reads(text: str) -> str:
    """``text`` with every literal Mesa would read otherwise than ANGLE replaced, on its own line,
    by the value ANGLE reads: past UINT_MAX in code, past INT_MAX in an ``#if``/``#elif``."""
    found = [(at, lit) for at, lit, in_if in overflowing_literals(text) if in_if or literal_value(lit) > UINT_MAX]
    if not found:
        return text
    out, last = [], 0
    for at, lit in found:
        out += [text[last:at], _written(as_int32(literal_value(lit)))]
        last = at + len(lit)
    return "".join(out) + text[last:]


def highp_ints(text: str, first_line: int = 1) -> tuple[str, str]:
    """``(preamble, text)``: the ``precision highp int;`` that makes Mesa's ints the browser's 32
    bits, before the text, or (where the text has ``#extension`` lines, which must precede any
    statement) on a line of its own after the last of them, out of any ``#if`` block it sits in
    (an ``#ifdef`` that is false would skip it), followed by a ``#line`` that keeps the line
    numbers (``first_line``: the number of the text's first line)."""
    code = blank_comments(text).split("\n")
    last = max((i for i, ln in enumerate(code) if _EXTENSION.match(ln)), default=None)
    if last is None:
        return HIGHP_INT + "\n", text
    depth, at = 0, None
    for i, ln in enumerate(code):
        directive = re.match(r"[ \t]*#[ \t]*(\w+)", ln)
        word = directive.group(1) if directive else ""
        depth += word in ("if", "ifdef", "ifndef")
        depth -= word == "endif" and depth > 0
        if i < last:
            continue
        if depth == 0:
            at = i + 1  # after this line: the last #extension, or the #endif that closes its block
            break
        if i > last and not directive and ln.strip():
            at = i  # code inside the block: before it, where the block's code would run
            break
    lines = text.split("\n")
    at = len(lines) if at is None else at
    return "", "\n".join([*lines[:at], HIGHP_INT, f"#line {first_line + at}", *lines[at:]])
