"""WebGL 1's rules that Mesa does not enforce, read from the source as Chromium's ANGLE applies them.

Mesa compiles GLSL ES 1.00 more permissively than a browser: it takes ``while`` loops, loop bounds
that are variables, ``1.0f``, names with ``__`` or ``webgl_``, indices that are not constant and
the derivative functions; ANGLE (the compiler behind WebGL in Chromium, Firefox and Safari) refuses
each, and the course page then alerts and draws nothing. These rules are vc10's judge where no
Chromium is installed; ``tests/test_page_semantics.py`` holds them against the browser's compiler
on every construct, both ways (what ANGLE refuses is refused, what it takes is taken: a loop bound
``const int count``, ``1 + 1``, ``abs(-3.0)``; a macro named ``SPEC__POWER``, a warning there).

Each rule returns ``(offset, message)`` pairs on comment-blanked text; :mod:`vc10.grading.webgl`
turns offsets into the student's file lines.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from vc10.core.angleints import UINT_MAX, literal_value, overflowing_literals

Finding = tuple[int, str]

_IDENT = re.compile(r"\b[A-Za-z_]\w*")
_DEFINE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+(\w+)", re.M)
_DIRECTIVE = re.compile(r"^[ \t]*#.*$", re.M)
_FOR = re.compile(r"\bfor\s*\(([^;]*);([^;]*);([^)]*)\)")
_FLOAT_SUFFIX = re.compile(r"(?<![\w.])(\d+\.\d*|\.\d+|\d+(?=[eE]))([eE][+-]?\d+)?[fF]\b")
_CONST_DECL = re.compile(r"\bconst\s+(?:(?:highp|mediump|lowp)\s+)?\w+\s+(\w+)")
MAX_NAME = 256  # ANGLE's limit on an identifier's length (WebGL 1 spec, section 6.24)

# Names GLSL ES 1.00 gives a fragment shader: types, qualifiers, built-in functions and variables.
TYPES = frozenset(
    "void bool int float vec2 vec3 vec4 bvec2 bvec3 bvec4 ivec2 ivec3 ivec4 mat2 mat3 mat4 sampler2D samplerCube".split()
)
BUILTIN_FUNCTIONS = frozenset(
    """radians degrees sin cos tan asin acos atan pow exp log exp2 log2 sqrt inversesqrt abs sign
    floor ceil fract mod min max clamp mix step smoothstep length distance dot cross normalize
    faceforward reflect refract matrixCompMult lessThan lessThanEqual greaterThan greaterThanEqual
    equal notEqual any all not texture2D texture2DProj textureCube""".split()
)
BUILTIN_VARIABLES = frozenset(
    """gl_FragColor gl_FragData gl_FragCoord gl_FrontFacing gl_PointCoord gl_MaxVertexAttribs
    gl_MaxVertexUniformVectors gl_MaxVaryingVectors gl_MaxVertexTextureImageUnits
    gl_MaxCombinedTextureImageUnits gl_MaxTextureImageUnits gl_MaxFragmentUniformVectors
    gl_MaxDrawBuffers gl_DepthRange gl_DepthRangeParameters""".split()
)
PREDEFINED_MACROS = frozenset({"__LINE__", "__FILE__", "__VERSION__", "GL_ES", "GL_FRAGMENT_PRECISION_HIGH"})
DERIVATIVES = ("dFdx", "dFdy", "fwidth")  # OES_standard_derivatives: the page enables no extension
VERTEX_ONLY = ("texture2DLod", "texture2DProjLod", "textureCubeLod")


def _code(text: str) -> str:
    """``text`` with its preprocessor lines blanked (same offsets): the rules on names read code."""
    return _DIRECTIVE.sub(lambda m: " " * len(m.group(0)), text)


def macro_names(text: str) -> set[str]:
    return set(_DEFINE.findall(text))


def const_names(text: str) -> set[str]:
    """Names a constant expression may use: ``const`` variables, macros, built-in functions and
    constructors (ANGLE folds ``abs(-3.0)`` and ``int(3.0)``)."""
    return set(_CONST_DECL.findall(text)) | macro_names(text) | BUILTIN_FUNCTIONS | TYPES | PREDEFINED_MACROS


def _not_constant(expr: str, allowed: set[str]) -> list[str]:
    return [n for n in _IDENT.findall(expr) if n not in allowed and not n.startswith("gl_Max")]


def loop_rules(text: str) -> Iterator[Finding]:
    """Appendix A's for loop: ``for (type i = constant; i op constant; i++ / i-- / i += constant)``,
    and the index never assigned in the body; no ``while`` or ``do``."""
    code = _code(text)
    consts = const_names(text)
    for m in re.finditer(r"\b(while|do)\b", code):
        yield (
            m.start(),
            (f"`{m.group(1)}` loops are not allowed in WebGL 1 (Appendix A): use a for loop with a constant bound"),
        )
    for m in _FOR.finditer(code):
        init, cond, step = (p.strip() for p in m.groups())
        im = re.match(r"(?:(?:highp|mediump|lowp)\s+)?(int|float)\s+(\w+)\s*=(.*)$", init, re.S)
        if not im:
            yield m.start(), "the for loop must declare its index (`for (int i = 0; ...`)"
            continue
        idx = im.group(2)
        if _not_constant(im.group(3), consts):
            yield m.start(), f"WebGL 1 needs the loop index `{idx}` to start at a constant, not `{im.group(3).strip()}`"
        cm = re.match(rf"{idx}\s*(<=|>=|<|>|==|!=)(.+)$", cond, re.S)
        if not cm or _not_constant(cm.group(2), consts):
            yield m.start(), f"WebGL 1 needs `{idx} < constant` as the loop condition, not `{cond}`"
        sm = re.match(rf"^(?:{idx}\s*(?:\+\+|--)|(?:\+\+|--)\s*{idx}|{idx}\s*[+-]=(.+))$", step, re.S)
        if not sm or (sm.group(1) is not None and _not_constant(sm.group(1), consts)):
            yield (
                m.start(),
                (f"WebGL 1 needs `{idx}++`, `{idx}--` or `{idx} += constant` as the loop step, not `{step}`"),
            )
        body = _loop_body(code, m.end())
        assigned = re.search(
            rf"(?<![\w.])(?:{idx}\s*(?:[-+*/]?=(?!=)|\+\+|--)|(?:\+\+|--)\s*{idx}\b)", code[m.end() : body]
        )
        if not assigned:
            outs = "|".join(out_functions(code)) or r"(?!)"
            assigned = re.search(rf"\b(?:{outs})\s*\([^;]*?(?<![\w.]){idx}\b", code[m.end() : body])
        if assigned:
            yield (
                m.end() + assigned.start(),
                (f"the loop index `{idx}` is assigned in the loop's body, which WebGL 1 does not allow"),
            )


def out_functions(code: str) -> list[str]:
    """Functions with an ``out`` or ``inout`` parameter: passing a loop index to one assigns it."""
    return re.findall(r"\b(\w+)\s*\([^()]*\b(?:out|inout)\b[^()]*\)\s*\{", code)


def _loop_body(code: str, start: int) -> int:
    """Where the statement after a for's header ends: its braces matched, or the next ``;``."""
    k = start
    while k < len(code) and code[k].isspace():
        k += 1
    if k < len(code) and code[k] == "{":
        depth = 0
        for j in range(k, len(code)):
            depth += {"{": 1, "}": -1}.get(code[j], 0)
            if depth == 0:
                return j + 1
        return len(code)
    end = code.find(";", k)
    return len(code) if end < 0 else end + 1


def index_rules(text: str) -> Iterator[Finding]:
    """An index into an array, vector or matrix in a fragment shader may hold only constants and
    loop indices (Appendix A, as ANGLE applies it: uniform arrays too)."""
    code = _code(text)
    allowed = const_names(text) | set(re.findall(r"\bfor\s*\(\s*(?:\w+\s+)?(?:int|float)\s+(\w+)", code))
    sizes = {m.end() for m in re.finditer(rf"\b(?:{'|'.join(TYPES)})\s+\w+\s*\[", code)}
    for m in re.finditer(r"(\w|\])\s*\[", code):
        if m.end() in sizes:
            continue  # a declaration's size
        expr = code[m.end() : _matching(code, m.end() - 1, "[", "]")]
        bad = _not_constant(expr, allowed)
        if bad:
            yield (
                m.end(),
                (
                    f"the index `{expr.strip()}` uses `{bad[0]}`, which is neither a constant nor a loop index: "
                    "WebGL 1 indexes arrays, vectors and matrices only so"
                ),
            )


def _matching(code: str, start: int, open_: str, close: str) -> int:
    depth = 0
    for j in range(start, len(code)):
        if code[j] == open_:
            depth += 1
        elif code[j] == close:
            depth -= 1
            if depth == 0:
                return j
    return len(code)


def name_rules(text: str) -> Iterator[Finding]:
    """Names WebGL reserves: ``__`` anywhere (a macro's name only warns), the prefixes ``webgl_``,
    ``_webgl_`` and ``gl_`` (a macro's ``GL_``), and more than 256 characters."""
    macros = macro_names(text)
    for m in _DEFINE.finditer(text):
        name = m.group(1)
        if name.startswith("GL_") and name not in PREDEFINED_MACROS:
            yield m.start(1), f"`{name}`: macro names starting GL_ are reserved in WebGL"
        elif len(name) > MAX_NAME:
            yield m.start(1), f"a name of {len(name)} characters: WebGL allows at most {MAX_NAME}"
    seen: set[str] = set()
    for m in _IDENT.finditer(_code(text)):
        name = m.group(0)
        if name in seen or name in macros or name in PREDEFINED_MACROS:
            continue
        seen.add(name)
        if "__" in name:
            yield m.start(), f"`{name}`: names containing `__` are reserved in WebGL"
        elif name.startswith(("webgl_", "_webgl_")) or (name.startswith("gl_") and name not in BUILTIN_VARIABLES):
            yield m.start(), f"`{name}`: names starting {name.split('_')[0] or '_webgl'}_ are reserved in WebGL"
        elif len(name) > MAX_NAME:
            yield m.start(), f"a name of {len(name)} characters: WebGL allows at most {MAX_NAME}"


def feature_rules(text: str) -> Iterator[Finding]:
    """GLSL ES 3.00's spellings and what needs an extension the course page never enables."""
    code = _code(text)
    m = re.search(r"^\s*#\s*version\s+(\d+)(\s+es)?", text, re.M)
    if m and m.group(1) != "100":
        yield (
            m.start(),
            f"`#version {m.group(1)}{m.group(2) or ''}`: WebGL 1 compiles GLSL ES 1.00 only; remove the line",
        )
    for m in re.finditer(r"\btexture\s*\(", code):
        yield m.start(), "texture() is GLSL ES 3.00; WebGL 1 needs texture2D() or textureCube()"
    for m in re.finditer(r"^\s*(in|out)\s+\w+\s+\w+\s*;", code, re.M):
        yield m.start(), f"`{m.group(1)}` declarations are GLSL ES 3.00; use varying"
    for m in _FLOAT_SUFFIX.finditer(code):
        yield m.start(), f"`{m.group(0)}`: a float suffix is GLSL ES 3.00; write `{m.group(0)[:-1]}`"
    for m in re.finditer(r"^[ \t]*#[ \t]*extension[ \t]+(\w+)[ \t]*:[ \t]*require\b", text, re.M):
        yield (
            m.start(),
            (
                f"`#extension {m.group(1)} : require`: the course page enables no extension (it never calls getExtension)"
            ),
        )
    for m in re.finditer(rf"\b({'|'.join(DERIVATIVES)})\s*\(", code):
        yield (
            m.start(),
            (
                f"{m.group(1)}() needs OES_standard_derivatives, which the course page never enables "
                "(it calls no getExtension), so WebGL does not know it"
            ),
        )
    for m in re.finditer(rf"\b({'|'.join(VERTEX_ONLY)})\s*\(", code):
        yield m.start(), f"{m.group(1)}() exists in WebGL 1's vertex shaders only"


def preprocessor_int_rules(text: str) -> Iterator[Finding]:
    """An int literal past 32 bits in an ``#if`` or ``#elif``: ANGLE's preprocessor refuses it
    ("integer overflow"), where in code it only warns (:mod:`vc10.core.angleints`)."""
    for at, lit, in_if in overflowing_literals(text):
        if in_if and literal_value(lit) > UINT_MAX:
            yield at, f"`{lit}` in an #if does not fit in 32 bits: WebGL's preprocessor refuses it (integer overflow)"


RULES = (loop_rules, index_rules, name_rules, feature_rules, preprocessor_int_rules)
