"""A task region as fingerprints: pygments' GLSL or JavaScript tokens with comments and
whitespace dropped, identifiers and numbers normalised, k-grams of tokens hashed, and winnowing
(Schleimer, Wilkerson and Aiken, SIGMOD 2003) keeping the smallest hash of every window.

Renaming a variable, reformatting, other comments and other constants change no fingerprint;
the language's own words stay (``clamp`` is not ``max``, ``reflect`` is not written out), and so
do the names after a ``.`` (a swizzle, gl-matrix's ``vec3.scaleAndAdd``). A k-gram of the
template's own region text is boilerplate: it is no fingerprint of anyone's.

Why not copydetect (0.5.0, the well-kept Python tool this follows): its k-grams are of filtered
*characters*, numbers kept as written; its hashes are Python's ``hash()``, salted per process, so
two runs pick other fingerprints; it has no document frequency, which the short task regions
need most (every correct hand-in writes ``normalize(lightPos - position)``); and it compares files
two at a time and pulls in matplotlib. Winnowing itself is the few lines below.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Any

K = 5  # tokens in a k-gram: `max ( dot ( V` is one
WINDOW = 4  # k-grams in a winnowing window: a shared run of K + WINDOW - 1 = 8 tokens is always found

# GLSL ES 1.00's built-in functions (the spec's chapter 8) and the names a shader reads from the
# language: kept as written, since `clamp` and `max`, `reflect` and its formula, are not renames.
GLSL_BUILTINS = frozenset(
    "radians degrees sin cos tan asin acos atan pow exp log exp2 log2 sqrt inversesqrt abs sign floor "
    "ceil fract mod min max clamp mix step smoothstep length distance dot cross normalize faceforward "
    "reflect refract matrixCompMult lessThan lessThanEqual greaterThan greaterThanEqual equal notEqual "
    "any all not texture2D texture2DProj texture2DLod texture2DProjLod textureCube textureCubeLod "
    "gl_FragColor gl_FragCoord gl_FragData gl_FrontFacing gl_PointCoord discard".split()
)
JS_BUILTINS = frozenset("Math vec2 vec3 vec4 mat2 mat3 mat4 Float32Array Array".split())


@dataclass
class Tokens:
    """A region's normalised tokens and where each starts and ends in the region's text."""

    words: list[str] = field(default_factory=list)
    spans: list[tuple[int, int]] = field(default_factory=list)
    comments: list[tuple[int, int]] = field(default_factory=list)  # each comment's text offsets


@dataclass
class Fingerprinted:
    """A region's fingerprints (hash -> the k-grams it stands for) and its tokens."""

    prints: dict[int, list[int]]
    spans: list[tuple[int, int]]  # each token's text offsets
    words: list[str] = field(default_factory=list)  # each token as normalised
    comments: list[tuple[int, int]] = field(default_factory=list)  # text offsets: never marked shared


def _kind(kind: Any) -> str:
    """What a pygments token type becomes: "" (dropped), "#" (a comment: dropped, its place kept),
    "V", "N", "S", or "=" (as written)."""
    from pygments.token import Comment, Literal, Name, Number, String, Whitespace

    if kind in Comment:
        return "#"
    if kind in Whitespace:
        return ""
    if kind in Number:
        return "N"
    if kind in String or kind in Literal.String:
        return "S"
    if kind in Name.Builtin:
        return "="
    return "V" if kind in Name else "="


class Tokenizer:
    """pygments' GLSL and JavaScript lexers, made once for a class (making one takes 0.1 s)."""

    def __init__(self) -> None:
        from pygments.lexers import get_lexer_by_name

        self.lexers = {name: get_lexer_by_name(name, stripnl=False, ensurenl=False) for name in ("glsl", "javascript")}
        self.kinds: dict[Any, str] = {}

    def tokens(self, text: str, language: str) -> Tokens:
        """``text`` as the words fingerprints are made of: ``V`` for an identifier, ``N`` for a
        number, ``S`` for a string, everything else (keywords, operators, built-ins) as written."""
        builtins = GLSL_BUILTINS if language == "glsl" else JS_BUILTINS
        out = Tokens()
        after_dot = False
        for start, kind, value in self.lexers[language].get_tokens_unprocessed(text):
            what = self.kinds.get(kind)
            if what is None:
                what = self.kinds[kind] = _kind(kind)
            if what == "#":
                out.comments.append((start, start + len(value)))
                continue
            if not what or not value.strip():
                continue
            if what == "V":
                word = value if after_dot or value in builtins else "V"
            else:
                word = value.strip() if what == "=" else what
            after_dot = word == "."
            out.words.append(word)
            out.spans.append((start, start + len(value)))
        return out

    def fingerprint(self, text: str, language: str, boilerplate: frozenset[int] = frozenset()) -> Fingerprinted:
        """``text``'s fingerprints, less those of ``boilerplate`` (the template's k-gram hashes)."""
        toks = self.tokens(text, language)
        # the template's k-grams left out before winnowing: a window the template's hash won
        # would otherwise leave the student's k-grams beside it with no fingerprint
        picked = winnow(kgram_hashes(toks.words), skip=boilerplate)
        return Fingerprinted(picked, toks.spans, toks.words, toks.comments)

    def boilerplate(self, text: str, language: str) -> frozenset[int]:
        """Every k-gram hash of the template's region (all of them, not only the winnowed ones)."""
        return frozenset(kgram_hashes(self.tokens(text, language).words))


def kgram_hashes(words: list[str], k: int = K) -> list[int]:
    """A stable 64-bit hash of every k-gram (the same in every run, unlike ``hash()``)."""
    return [
        int.from_bytes(hashlib.blake2b("\x1f".join(words[i : i + k]).encode(), digest_size=8).digest(), "big")
        for i in range(len(words) - k + 1)
    ]


def winnow(hashes: list[int], window: int = WINDOW, skip: frozenset[int] = frozenset()) -> dict[int, list[int]]:
    """Robust winnowing: in every window of ``window`` consecutive hashes (those in ``skip`` left
    out first) the smallest (the rightmost of equals) is a fingerprint. Returns each
    fingerprint's k-gram positions in ``hashes``."""
    picked: dict[int, list[int]] = {}
    kept = [(at, h) for at, h in enumerate(hashes) if h not in skip]
    if not kept:
        return picked
    width = min(window, len(kept))  # a region shorter than one window: its smallest hash
    last = -1
    for lo in range(len(kept) - width + 1):
        part = [h for _, h in kept[lo : lo + width]]
        low = min(part)
        k = lo + width - 1 - part[::-1].index(low)  # the rightmost smallest
        if k != last:
            picked.setdefault(low, []).append(kept[k][0])
            last = k
    return picked
