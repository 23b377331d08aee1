"""GLSL text as a compiler's preprocessor sees it: comments found and blanked, offsets kept.

Below both :mod:`vc10.core.shaders` (its hazards and interface checks) and
:mod:`vc10.core.angleints` (the literals ANGLE reads): one definition of what a comment is."""

from __future__ import annotations

import re

COMMENTS = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.S)
"""A line comment, or a block comment (one left open runs to the end, as a compiler reads it)."""


def blank_comments(text: str) -> str:
    """``text`` with every comment turned into spaces (newlines kept): same offsets, same lines."""
    return COMMENTS.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)
