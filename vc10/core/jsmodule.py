"""The string a course shader module hands WebGL: its default export, by JavaScript's rules.

The page loads ``shaders/fragmentShader.js`` as a module (``<script type="module">``), so the
shader is whatever the default export evaluates to: escapes such as ``\\n`` are characters, a
``String.raw`` template keeps its backslashes, ``+`` concatenates. vc10 takes it the same way:

- **the course's own form** (``export default /*glsl*/`...`;``, one template literal without
  ``${``) is cooked here exactly as ECMAScript cooks a template (its "TV"), with a map from each
  GLSL line to the file line it came from (a ``\\n`` escape makes two GLSL lines of one file line);
  ``tests/test_jsmodule.py`` checks this against V8 on every escape and on random strings;
- **any other module** (``String.raw``, concatenation, constants, interpolation) is evaluated in
  V8 (mini-racer, the engine vc10 already ships for the tangent task), in a child process with a
  time and a memory limit, as strict code with no imports, no file system and no network.

What the browser refuses (a syntax error, an invalid escape, an import, a default export that is
no string) is refused with the reason. Files are decoded as the browser decodes module scripts:
UTF-8, a BOM dropped, invalid bytes replaced by U+FFFD.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from dataclasses import dataclass

from vc10.errors import MachineError, ShaderError, killed_from_outside

EVAL_TIMEOUT_S = 2.0
EVAL_MEMORY_MB = 64
_EXPORT = re.compile(r"export\s+default\b")
_CODE_STOP = re.compile(r"//|/\*|['\"`]")  # where code ends: a comment, a string or a template
_TEMPLATE_STOP = re.compile(r"[\\`]|\$\{|\}")  # what a template's scan acts on
_SIMPLE_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "b": "\b", "f": "\f", "v": "\v"}


def decode(data: bytes) -> str:
    """Bytes as a browser decodes a module script: UTF-8, BOM dropped, bad bytes replaced."""
    return data.decode("utf-8", errors="replace").removeprefix("\ufeff")


def utf16_reason(data: bytes) -> str | None:
    """Why a browser cannot load ``data`` as a module where it is UTF-16 text (a UTF-16 BOM, or
    a NUL at nearly every other byte: Notepad's "Unicode"), else None. A module script is
    decoded as UTF-8 whatever its BOM says: Chromium stops at a SyntaxError and never loads it
    (tests/test_page_semantics.py), so the page draws nothing."""
    head = data[:4096]
    halves = (head[0::2], head[1::2])
    if head[:2] not in (b"\xff\xfe", b"\xfe\xff") and not any(
        len(h) >= 4 and h.count(0) >= 0.8 * len(h) for h in halves
    ):
        return None
    return (
        'is saved as UTF-16 (Notepad\'s "Unicode"), but a browser reads a JavaScript module as UTF-8: '
        "the page stops at a SyntaxError and draws nothing. Save it as UTF-8"
    )


@dataclass(frozen=True)
class ModuleString:
    text: str  # the GLSL WebGL receives
    first_line: int  # the file line of its first line
    line_map: tuple[int, ...] = ()  # GLSL line k (0-based) -> file line; () when line k is first_line + k
    how: str = "template"  # "template" (cooked here), "v8" (evaluated), "v8-raw" (a String.raw literal)


# --- a scanner that knows where JavaScript's strings, templates and comments are --------------------


@dataclass(frozen=True)
class _Template:
    start: int  # offset of the opening backtick
    end: int  # offset just past the closing backtick
    interpolated: bool


def _scan(text: str) -> tuple[list[_Template], list[tuple[int, int]]]:
    """Top-level template literals and the spans of code outside strings/comments (enough to find
    ``export default`` and ``import`` as tokens; regex literals are not expected in a shader module).
    The code between is skipped by regular expression to the next character that matters (a
    character-by-character loop took 26 ms of a grade's CPU per main file)."""
    templates: list[_Template] = []
    code: list[tuple[int, int]] = []
    i, n, seg = 0, len(text), 0
    while i < n:
        m = _CODE_STOP.search(text, i)
        if m is None:
            break
        i = m.start()
        c = text[i]
        if c == "/":
            code.append((seg, i))
            j = text.find("\n" if text[i + 1] == "/" else "*/", i + 2)
            i = seg = n if j < 0 else (j if text[i + 1] == "/" else j + 2)
        elif c in "'\"":
            code.append((seg, i))
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            i = seg = j + 1
        else:  # a template: its interpolations' braces counted, nothing else inside them
            code.append((seg, i))
            j, interp, depth = i + 1, False, 0
            while True:
                t = _TEMPLATE_STOP.search(text, j)
                if t is None:
                    j = max(j, n)  # unclosed (past the end where its last character escapes nothing)
                    break
                j = t.start()
                if text[j] == "\\":
                    j += 2
                elif text[j] == "$":
                    interp, depth = True, depth + 1
                    j += 2
                elif text[j] == "}":
                    depth -= 1 if depth else 0
                    j += 1
                elif not depth:  # its closing backtick
                    break
                else:
                    j += 1
            templates.append(_Template(i, j + 1, interp))
            i = seg = j + 1
    code.append((seg, n))
    return templates, code


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


# --- the course's form: one template literal, cooked as ECMAScript does ----------------------------


def cook(body: str, first_line: int, label: str) -> tuple[str, tuple[int, ...]]:
    """A template literal's cooked value (ECMAScript's TV) and the file line of each of its lines.
    Line terminators in the source (CR, CRLF) become LF, as in the TRV/TV; an invalid escape is
    a SyntaxError in an untagged template, and so an error here."""
    out: list[str] = []
    lines = [first_line]
    line = first_line
    i, n = 0, len(body)

    def emit(s: str) -> None:
        out.append(s)
        for _ in range(s.count("\n")):
            lines.append(line)

    while i < n:
        c = body[i]
        if c == "\r":
            i += 2 if body.startswith("\r\n", i) else 1
            line += 1
            emit("\n")
            lines[-1] = line
            continue
        if c == "\n":
            line += 1
            emit("\n")
            lines[-1] = line
            i += 1
            continue
        if c != "\\":
            out.append(c)
            i += 1
            continue
        e = body[i + 1] if i + 1 < n else ""
        if e in _SIMPLE_ESCAPES:
            emit(_SIMPLE_ESCAPES[e])
            i += 2
        elif e == "0" and not (i + 2 < n and body[i + 2].isdigit()):
            out.append("\0")
            i += 2
        elif e.isdigit():
            raise ShaderError(
                f"{label}:{line}: `\\{e}` is not allowed in a template literal (a SyntaxError in the browser)"
            )
        elif e == "x":
            hx = body[i + 2 : i + 4]
            if not re.fullmatch(r"[0-9A-Fa-f]{2}", hx):
                raise ShaderError(f"{label}:{line}: `\\x` needs two hex digits (a SyntaxError in the browser)")
            emit(chr(int(hx, 16)))
            i += 4
        elif e == "u":
            m = re.match(r"u\{([0-9A-Fa-f]+)\}|u([0-9A-Fa-f]{4})", body[i + 1 :])
            if not m or (m.group(1) is not None and int(m.group(1), 16) > 0x10FFFF):
                raise ShaderError(f"{label}:{line}: an invalid `\\u` escape (a SyntaxError in the browser)")
            emit(chr(int(m.group(1) or m.group(2), 16)))
            i += 1 + m.end()
        elif e in ("\n", "\r", "\u2028", "\u2029"):  # a line continuation: nothing, next file line
            i += 3 if body.startswith("\r\n", i + 1) else 2
            line += 1
        elif e == "":
            raise ShaderError(f"{label}:{line}: the template literal ends in a lone backslash")
        else:  # \` \$ \\ and any other character stand for themselves
            emit(e)
            i += 2
    return "".join(out), tuple(lines)


def module_string(raw: str, label: str) -> ModuleString:
    """The string the module's default export evaluates to (see the module docstring)."""
    templates, code = _scan(raw)
    exports = [(a + m.start(), a + m.end()) for a, b in code for m in _EXPORT.finditer(raw, a, b)]
    imports = [a + m.start() for a, b in code for m in re.finditer(r"(?<![\w$.])import\b", raw[a:b])]
    if imports:
        raise ShaderError(
            f"{label}:{_line(raw, imports[0])}: the shader module imports another module; vc10 reads a shader "
            "module on its own (keep the GLSL in this file)"
        )
    if not exports:
        raise ShaderError(
            f"{label}: no `export default`; a course shader module looks like: export default /*glsl*/`...`;"
        )
    if len(exports) > 1:
        raise ShaderError(
            f"{label}:{_line(raw, exports[1][0])}: a second `export default` (a SyntaxError in the browser)"
        )
    start, end = exports[0]
    unclosed = [t for t in templates if t.end > len(raw) or raw[t.end - 1] != "`"]
    if unclosed:
        raise ShaderError(
            f"{label}: the template literal that starts on line {_line(raw, unclosed[0].start)} is never closed"
        )
    after = [t for t in templates if t.start >= end]
    t = after[0] if after else None
    course_form = (
        t is not None and not t.interpolated and _only_comments(raw[:start]) and _only_comments(raw[end : t.start])
    )
    if course_form and t is not None:
        rest = re.sub(r"//[^\n]*|/\*.*?\*/", "", raw[t.end :], flags=re.S).strip()
        if rest in ("", ";"):
            body_line = _line(raw, t.start + 1)
            text, lines = cook(raw[t.start + 1 : t.end - 1], body_line, label)
            plain = all(ln == body_line + k for k, ln in enumerate(lines))
            return ModuleString(text, body_line, () if plain else lines)
    try:
        value = evaluate(raw, label)
    except ShaderError as exc:
        if course_form and t is not None and "SyntaxError" in str(exc):
            raise ShaderError(
                f"{label}:{_line(raw, t.end - 1)}: the shader's template literal ends at a backtick (`) on this "
                "line, and the rest of the file is not JavaScript; the browser would not load this module. "
                "A backtick inside the GLSL (in a comment, say) must be removed or escaped as \\`"
            ) from None
        raise
    return _located(value, raw, templates, label)


def _only_comments(s: str) -> bool:
    return re.sub(r"//[^\n]*|/\*.*?\*/", "", s, flags=re.S).strip() == ""


def _located(value: str, raw: str, templates: list[_Template], label: str) -> ModuleString:
    """Where an evaluated string's lines come from: a template it equals cooked or raw (String.raw),
    else numbered from the module's first line."""
    for t in templates:
        if t.interpolated:
            continue
        body = raw[t.start + 1 : t.end - 1]
        body_line = _line(raw, t.start + 1)
        if body.replace("\r\n", "\n").replace("\r", "\n") == value:
            return ModuleString(value, body_line, how="v8-raw")
        try:
            text, lines = cook(body, body_line, label)
        except ShaderError:
            continue
        if text == value:
            plain = all(ln == body_line + k for k, ln in enumerate(lines))
            return ModuleString(value, body_line, () if plain else lines, how="v8")
    return ModuleString(value, 1, how="v8")


# --- V8, for every other module ---------------------------------------------------------------------

# How a V8 child writes its answer to its pipe: all of it. A write blocked on a full pipe returns
# short when a stop signal interrupts it (Ctrl-Z and `fg`, a debugger, a sampling profiler), and
# Python's buffered stdout then drops the rest (measured: 64 KiB of 1.1 MB arrived, exit code 0).
CHILD_WRITE_ALL = r"""
def write_all(data):
    view = memoryview(data)
    while view:
        view = view[os.write(1, view):]
"""

# The child prints one JSON line and leaves at once (os._exit): an isolate stopped by its time limit
# can keep the interpreter's shutdown waiting.
_CHILD = (
    r"""
import json, os, sys
from py_mini_racer import MiniRacer
"""
    + CHILD_WRITE_ALL
    + r"""
src, timeout_s, memory = json.loads(sys.stdin.read())
ctx = MiniRacer()
try:
    v = ctx.eval(src, timeout_sec=timeout_s, max_memory=memory)
    out = {"ok": v if isinstance(v, str) else None, "type": type(v).__name__}
except Exception as exc:
    lines = [l for l in str(exc).strip().splitlines() if l.strip()]
    first = next((l for l in lines if "Error" in l), lines[0] if lines else type(exc).__name__)
    out = {"error": first.strip(), "kind": type(exc).__name__}
write_all((json.dumps(out) + "\n").encode())
os._exit(0)
"""
)


def evaluate(raw: str, label: str) -> str:
    """Evaluate the module in V8 (a child process, strict code, limits) and return its default
    export, which must be a string."""
    code = _as_function(raw)
    try:
        done = subprocess.run(
            [sys.executable, "-c", _CHILD],
            preexec_fn=v8_room,
            input=json.dumps([code, EVAL_TIMEOUT_S, EVAL_MEMORY_MB * 1024 * 1024]),
            capture_output=True,
            text=True,
            timeout=EVAL_TIMEOUT_S + 20,
        )
    except subprocess.TimeoutExpired:
        raise ShaderError(f"{label}: evaluating the shader module did not finish (an endless loop?)") from None
    killed = killed_from_outside(done.returncode)
    if killed:  # the machine's, not the module's
        raise MachineError(
            f"{label}: the V8 process evaluating the shader module was {killed} (the system's out-of-memory killer?)"
        )
    try:
        out = json.loads(done.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        raise ShaderError(f"{label}: the shader module could not be evaluated ({done.stderr.strip()[-300:]})") from None
    if "error" in out:
        if "Timeout" in out.get("kind", ""):
            raise ShaderError(
                f"{label}: evaluating the shader module took longer than {EVAL_TIMEOUT_S:g} s (an endless loop?)"
            )
        msg = re.sub(r"^<anonymous>:\d+:\s*", "", out["error"])
        raise ShaderError(f"{label}: the browser would not load this module: {msg}")
    if out["ok"] is None:
        raise ShaderError(
            f"{label}: the module's default export is a {out['type']}, not a string: the page would hand WebGL no shader"
        )
    return out["ok"]


def v8_room() -> None:
    """V8 (and Chromium) reserve far more address space than they use and abort under a tight
    RLIMIT_DATA (the grading sandbox's): lift the soft limit to the hard one, which the sandbox
    leaves room for. Run in V8's child process (``preexec_fn``), or before Chromium starts; the
    code is held by V8's own heap and time limits."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
    if soft != hard:
        resource.setrlimit(resource.RLIMIT_DATA, (hard, hard))


def _as_function(raw: str) -> str:
    """The module as the body of a strict function whose return value is its default export:
    ``export default`` becomes ``return`` and ``export`` before a declaration is dropped (module
    code is strict, and its top-level names are its own, as a function's are)."""
    _, code = _scan(raw)
    out, pos = [], 0
    for a, b in code:
        seg = raw[a:b]
        seg = _EXPORT.sub("return", seg)
        seg = re.sub(r"(?<![\w$.])export\s+(?=(?:const|let|var|function|class)\b)", "", seg)
        out += [raw[pos:a], seg]
        pos = b
    out.append(raw[pos:])
    return '(function () {"use strict";\n' + "".join(out) + "\n})()"


def comment_starts(text: str) -> set[int]:
    """The offsets where JavaScript's comments begin (``//``, ``/*``): not inside a string or template."""
    _, code = _scan(text)
    return {b for _, b in code if text.startswith(("//", "/*"), b)}


def lone_cr_as_lf(text: str) -> str:
    """CR alone as LF: JavaScript ends a line at either (a classic-Mac file's CR-only line ends), a
    raw CR cannot stand in a string literal and a template's CR is cooked to LF, so the meaning is kept."""
    return re.sub(r"\r(?!\n)", "\n", text)


def blank_js(text: str) -> str:
    """``text`` with JavaScript's strings, templates and comments made spaces (newlines kept):
    same offsets, same lines, so braces and keywords can be found in the code alone."""
    _, code = _scan(text)
    out = []
    pos = 0
    for a, b in code:
        out.append(re.sub(r"[^\n]", " ", text[pos:a]))
        out.append(text[a:b])
        pos = b
    out.append(re.sub(r"[^\n]", " ", text[pos:]))
    return "".join(out)
