"""GLSL text as a compiler's preprocessor sees it: comments found and blanked, offsets kept.

Below both :mod:`vc10.core.shaders` (its hazards and interface checks) and
:mod:`vc10.core.angleints` (the literals ANGLE reads): one definition of what a comment is."""

from __future__ import annotations

import functools
import re

COMMENTS = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.S)
"""A line comment, or a block comment (one left open runs to the end, as a compiler reads it)."""


_NOT_NEWLINE = re.compile(r"[^\n]")


@functools.lru_cache(maxsize=32)
def blank_comments(text: str) -> str:
    """``text`` with every comment turned into spaces (newlines kept): same offsets, same lines.

    Kept for the last texts (a pure function of its text): a grade's ten compiles checked the
    same vertex shader and each fragment shader four times over (hazards, #include, ANGLE's
    literals), 0.3 ms each."""
    return COMMENTS.sub(lambda m: _NOT_NEWLINE.sub(" ", m.group(0)), text)
