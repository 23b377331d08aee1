"""GLSL sources: reading the course's ``.js`` modules or plain files, compiling, and diagnostics.

The course ships each shader as a JavaScript module, ``export default /*glsl*/`...`;``, with no
``#version`` line (WebGL 1 compiles it as GLSL ES 1.00). vc10 compiles the same text as
``#version 100`` followed by a ``#line`` directive, so the driver's line numbers are the lines of
the student's own file (the ``.js`` wrapper's lines count), and turns driver logs into
``file:line: message`` diagnostics.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from vc10.core.angleints import as_angle_reads, highp_ints
from vc10.core.glsltext import COMMENTS, blank_comments
from vc10.errors import Diagnostic, ShaderCompileError, ShaderError, ShaderInterfaceError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise

if TYPE_CHECKING:  # compiling needs it; reading and splicing sources does not
    import moderngl

MAX_SHADER_BYTES = 1024 * 1024

REFERENCE_LINE_BASE = 2_000_000
"""Spliced sources number the reference shader's lines from here (a 1 MiB file has fewer lines),
the student's with their own numbers."""
# A desktop browser's WebGL computes every float precision in 32 bits (ANGLE on a desktop GL or
# D3D drops the qualifiers); Mesa's llvmpipe computes mediump in 16, so `precision mediump float`
# would make vc10's picture, and its probes, what no desktop student sees. A phone's GPU does
# compute mediump in 16 bits (docs/grading.md).
DESKTOP_PRECISION = "#define mediump highp\n#define lowp highp\n"
_VERSION = re.compile(r"\A(?:\s|//[^\n]*\n|/\*.*?\*/)*#\s*version\b", re.S)


@dataclass(frozen=True)
class ShaderSource:
    """GLSL text and where it came from; ``first_line`` is the file line of its first line."""

    text: str
    label: str
    first_line: int = 1
    strings: tuple[str, ...] = ()  # labels of the parts of a spliced source: (reference, student)
    # the file line of each GLSL line (0-based from first_line) where they are not first_line + k:
    # a module whose `\n` escapes make two GLSL lines of one file line (vc10.core.jsmodule)
    line_map: tuple[int, ...] = ()
    map_first: int = 0  # the GLSL line that line_map[0] is (a splice keeps the student's numbering)

    def file_line(self, line: int) -> int:
        """The student's file line of GLSL line ``line`` (numbered from ``first_line``)."""
        k = line - (self.map_first or self.first_line)
        return self.line_map[k] if self.line_map and 0 <= k < len(self.line_map) else line

    def locate(self, string_number: int, line: int) -> tuple[str, int]:
        """Which file and line a driver's (source string, line) is: in a spliced source, lines
        from REFERENCE_LINE_BASE are the reference's (Mesa ignores #line's source-string number)."""
        if len(self.strings) > 1:
            if line >= REFERENCE_LINE_BASE:
                return self.strings[0], line - REFERENCE_LINE_BASE
            return self.strings[1], self.file_line(line)
        return self.label, self.file_line(line)

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    def glsl_body(self) -> str:
        """The text with directives that keep its line numbers, but no #version (a file of it
        compiles to the same program through :meth:`glsl`)."""
        return f"#line {self.first_line}\n{self.text}" if self.first_line != 1 else self.text

    def glsl(self) -> str:
        """The text the driver compiles: ``#version 100`` unless the source has its own, mediump
        and lowp made highp (:data:`DESKTOP_PRECISION`) and ints 32 bits, as a desktop browser
        computes them (:func:`vc10.core.angleints.highp_ints`)."""
        m = _VERSION.match(self.text)
        if m:
            # A #version must come first: pad with blank lines so the numbering still matches.
            padded = "\n" * (self.first_line - 1) + self.text
            end = padded.find("\n", len("\n" * (self.first_line - 1)) + m.end())
            if end < 0:
                return padded
            line = padded.count("\n", 0, end) + 2  # the number of the line after #version
            ints, rest = highp_ints(padded[end + 1 :], line)
            return f"{padded[: end + 1]}{DESKTOP_PRECISION}{ints}#line {line}\n{rest}"
        ints, text = highp_ints(self.text, self.first_line)
        return f"#version 100\n{DESKTOP_PRECISION}{ints}#line {self.first_line}\n{text}"


def load_shader(path: str | Path) -> ShaderSource:
    """Read a ``.js`` module or a ``.glsl``/``.vert``/``.frag`` file, as the browser reads it: UTF-8
    with bad bytes replaced, and a module's default export evaluated by JavaScript's rules
    (``vc10.core.jsmodule``)."""
    from vc10.core.jsmodule import decode, module_string, utf16_reason

    path = Path(path)
    try:
        if path.stat().st_size > MAX_SHADER_BYTES:
            raise ShaderError(f"{path}: larger than {MAX_SHADER_BYTES} bytes; not a shader")
        data = path.read_bytes()
        why = utf16_reason(data) if path.suffix in (".js", ".mjs") else None
        if why:
            raise ShaderError(f"{path}: {why}")
        raw = decode(data)
    except FileNotFoundError:
        raise ShaderError(f"{path}: no such shader file") from None
    except IsADirectoryError:
        raise ShaderError(f"{path}: is a folder, not a shader file") from None
    except OSError as exc:
        raise ShaderError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    label = str(path)
    if path.suffix in (".js", ".mjs"):
        m = module_string(raw, label)
        return ShaderSource(text=m.text, label=label, first_line=m.first_line, line_map=m.line_map)
    return ShaderSource(text=raw, label=label)


def extract_js_module(text: str, label: str) -> tuple[str, int]:
    """The GLSL a course shader module exports and the line its first character is on."""
    from vc10.core.jsmodule import module_string

    m = module_string(text, label)
    return m.text, m.first_line


# --- diagnostics ------------------------------------------------------------------------------

_MESA = re.compile(r"^\s*(\d+):(\d+)\((\d+)\):\s*(.*)$")  # 0:33(12): error: ...
_NVIDIA = re.compile(r"^\s*(\d+)\((\d+)\)\s*:\s*(.*)$")  # 0(33) : error C1008: ...
_SECTION = re.compile(r"^(vertex_shader|fragment_shader)\s*$")


def diagnostics(log: str, sources: dict[str, ShaderSource]) -> list[Diagnostic]:
    """Turn a moderngl/driver log into diagnostics (file, line, message): the one place its lines are read.

    ``sources`` maps moderngl's section names (``vertex_shader``, ``fragment_shader``) to the
    source compiled there; lines outside any section are attributed to the only source, if one.
    """
    out: list[Diagnostic] = []
    current = next(iter(sources.values())) if len(sources) == 1 else None
    for line in log.splitlines():
        section = _SECTION.match(line.strip())
        if section:
            current = sources.get(section.group(1), current)
            continue
        m = _MESA.match(line)
        n = _NVIDIA.match(line)
        if m is not None:
            string, lineno, message = int(m.group(1)), int(m.group(2)), m.group(4)
        elif n is not None:
            string, lineno, message = int(n.group(1)), int(n.group(2)), n.group(3)
        else:
            continue
        label, lineno = current.locate(string, lineno) if current else ("shader", lineno)
        note = ""
        if current is not None and current.line_map.count(lineno) > 1 and label == current.label:
            note = " (a `\\n` escape on this line of your file starts a new GLSL line: the browser compiles it as two)"
        out.append(Diagnostic(label, lineno, f"{message.strip()}{note}"))
    return out


_INCLUDE_DIRECTIVE = re.compile(r"^[ \t]*#[ \t]*include\b", re.M)


def _reject_include(source: ShaderSource) -> None:
    """``#include`` is no GLSL ES 1.00 directive (a browser rejects it); say so at its line
    rather than let moderngl's own include resolver fail on it."""
    for m in _INCLUDE_DIRECTIVE.finditer(blank_comments(source.text)):
        label, line = source.locate(0, source.first_line + source.text.count("\n", 0, m.start()))
        diag = Diagnostic(label, line, "error: #include is not part of GLSL ES 1.00 (WebGL 1 rejects it)")
        raise ShaderCompileError(f"{label}: GLSL compile failed\n{diag}", diagnostics=[diag])


def _hide_include(text: str) -> str:
    """moderngl replaces every ``#include "name"`` it sees, even in a comment, and raises for an
    unknown name; in the comments that are all that is left, a space keeps it from matching."""
    return re.sub(r"#([ \t]*)include", r"# \1include", text)


MAX_LINE_CHARS = 100_000
MAX_SHADER_TOKENS = 100_000
MAX_MACRO_TOKENS = 1_000_000
_DEFINE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+(\w+)(\([^)]*\))?(.*)$", re.M)
_WORD = re.compile(r"[A-Za-z_]\w*|\S")


# GLSL ES 1.00's source character set (section 3.1), which WebGL enforces after comments are
# stripped (WebGL 1.0, section 6.18: any character may stand in a comment).
GLSL_CHARACTERS = frozenset(
    "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.+-/*%<>[](){}^|&~=!:;,?# \t\v\f\r\n"
)


def outside_character_set(source: ShaderSource, code: str | None = None) -> list[Diagnostic]:
    """``file:line`` errors for characters WebGL refuses: outside GLSL ES's set, not in a comment
    (``code``: the text with its comments blanked, where the caller has it)."""
    code = blank_comments(source.text) if code is None else code
    if GLSL_CHARACTERS.issuperset(code):  # the common case, decided in C
        return []
    for k, c in enumerate(code):
        if c not in GLSL_CHARACTERS:
            label, n = source.locate(0, source.first_line + code.count("\n", 0, k))
            shown = "U+FFFD, a byte that is not UTF-8" if c == "\ufffd" else f"`{c}` (U+{ord(c):04X})"
            if _is_control(c):
                shown = f"a control character (U+{ord(c):04X}){_column(source, k)}"
            return [
                Diagnostic(
                    label,
                    n,
                    f"error: {shown} is outside GLSL ES's character set; WebGL accepts such characters only inside comments",
                )
            ]
    return []


def _is_control(c: str) -> bool:
    return ord(c) < 0x20 or 0x7F <= ord(c) < 0xA0


def _column(source: ShaderSource, k: int) -> str:
    """`` at column C`` of the file for offset ``k`` of the GLSL text, where it is known: not on a
    module's first GLSL line (the ``export default`...`` before it) nor on a file line that an
    escape made two GLSL lines of."""
    start = source.text.rfind("\n", 0, k) + 1
    line = source.first_line + source.text.count("\n", 0, k)
    in_module = source.label.endswith((".js", ".mjs")) or len(source.strings) > 1
    if (start == 0 and in_module) or source.line_map.count(source.file_line(line)) > 1:
        return ""
    return f" at column {k - start + 1}"


def nul_characters(source: ShaderSource) -> list[Diagnostic]:
    """A NUL anywhere in the GLSL, a comment included: the browser's WebGL reads a shader only up
    to it (measured in Chromium: "Missing main()", or a syntax error where it sits in a comment),
    and the driver would too (vc10 hands it C strings)."""
    k = source.text.find("\0")
    if k < 0:
        return []
    label, n = source.locate(0, source.first_line + source.text.count("\n", 0, k))
    return [
        Diagnostic(
            label,
            n,
            f"error: a NUL character (U+0000){_column(source, k)}: the browser's WebGL reads "
            "a shader only up to its first NUL, even in a comment, so the page cannot compile it; remove it",
        )
    ]


def comment_characters_blanked(text: str) -> str:
    """``text`` with the characters outside GLSL ES's set that stand in comments made spaces: WebGL
    ignores them, and so must the driver (a backslash ending a `//` comment would otherwise
    continue it onto the next line in a C preprocessor)."""
    if GLSL_CHARACTERS.issuperset(text):
        return text
    return COMMENTS.sub(lambda m: _NOT_GLSL.sub(" ", m.group(0)), text)


def hazards(source: ShaderSource) -> list[Diagnostic]:
    """``file:line`` diagnostics for input that crashes shader compilers (Mesa's among them, by
    SIGSEGV) and that a browser's compiler rejects too: a huge line, a macro that expands to a
    huge number of tokens; a NUL anywhere; and characters WebGL refuses outside comments."""
    out = nul_characters(source)
    if out:
        return out
    code = blank_comments(source.text)
    out = outside_character_set(source, code)
    if out:
        return out

    for i, line in enumerate(source.text.split("\n")):
        if len(line) > MAX_LINE_CHARS:
            label, n = source.locate(0, source.first_line + i)
            out.append(
                Diagnostic(
                    label,
                    n,
                    f"error: this line is {len(line):,} characters long (vc10 accepts "
                    f"{MAX_LINE_CHARS:,}); a browser's shader compiler rejects an expression this large too",
                )
            )
            break
    if out:
        return out
    tokens = _WORD.finditer(code)
    for k, m in enumerate(tokens):
        if k == MAX_SHADER_TOKENS:  # Mesa needs more than the grader's memory for such a program
            label, n = source.locate(0, source.first_line + code.count("\n", 0, m.start()))
            return [
                Diagnostic(
                    label,
                    n,
                    f"error: the shader has more than {MAX_SHADER_TOKENS:,} tokens here (the course's has "
                    "about 1,500); vc10 grades shaders up to that size, whatever its caches hold",
                )
            ]
    bodies = {m.group(1): (_WORD.findall(m.group(3)), m.start()) for m in _DEFINE.finditer(code)}
    sizes: dict[str, float] = {}

    def size(name: str, depth: int = 0) -> float:
        if name in sizes:
            return sizes[name]
        sizes[name] = 1.0  # a macro that names itself is not expanded again
        total = sum(size(t, depth + 1) if t in bodies and depth < 64 else 1.0 for t in bodies[name][0])
        sizes[name] = max(1.0, total)
        return sizes[name]

    for name, (_, at) in bodies.items():
        if size(name) > MAX_MACRO_TOKENS:
            label, n = source.locate(0, source.first_line + code.count("\n", 0, at))
            out.append(
                Diagnostic(
                    label,
                    n,
                    f"error: the macro `{name}` expands to about {size(name):.3g} tokens; "
                    "a browser's shader compiler rejects such an expansion too",
                )
            )
            break
    return out


def compile_program(ctx: moderngl.Context, vertex: ShaderSource, fragment: ShaderSource) -> moderngl.Program:
    """Compile and link; a failure raises :class:`ShaderCompileError` with file:line diagnostics."""
    import moderngl

    for source in (vertex, fragment):
        _reject_include(source)
        found = hazards(source)
        if found:
            raise ShaderCompileError(
                f"{found[0].file}: GLSL compile refused\n" + "\n".join(map(str, found)), diagnostics=found
            )
    with ctx:
        try:
            return ctx.program(
                vertex_shader=_hide_include(as_angle_reads(comment_characters_blanked(vertex.glsl()))),
                fragment_shader=_hide_include(as_angle_reads(comment_characters_blanked(fragment.glsl()))),
            )
        except moderngl.Error as exc:
            log = str(exc)
    stage = "link" if "Linker" in log else "compile"
    diags = diagnostics(log, {"vertex_shader": vertex, "fragment_shader": fragment})
    where = (
        f"{vertex.label} + {fragment.label}"
        if stage == "link"
        else (diags[0].file if diags else f"{vertex.label} or {fragment.label}")
    )
    detail = "\n".join(map(str, diags)) if diags else log.strip()
    raise ShaderCompileError(f"{where}: GLSL {stage} failed\n{detail}", diagnostics=diags, log=log)


# --- the exercise's interface -----------------------------------------------------------------

_NOT_GLSL = re.compile("[^" + re.escape("".join(sorted(GLSL_CHARACTERS))) + "]")


_DECL = re.compile(
    r"\b(attribute|uniform|varying)\s+(?:(?:highp|mediump|lowp)\s+)?(\w+)\s+"
    r"([\w\s,\[\]]+?);"
)


def declarations(source: ShaderSource) -> dict[str, tuple[str, str]]:
    """``name -> (qualifier, type)`` for every attribute, uniform and varying declared."""
    text = blank_comments(source.text)
    found: dict[str, tuple[str, str]] = {}
    for qualifier, typ, names in _DECL.findall(text):
        for name in names.split(","):
            name = name.split("[")[0].strip()
            if name:
                found[name] = (qualifier, typ)
    return found


def check_interface(source: ShaderSource, role: str, exercise: Exercise = LIGHTING) -> list[str]:
    """Raise :class:`ShaderInterfaceError` for a missing or mistyped contract name of ``role``
    (``bauble.vert``, ``bauble.frag``, ``skybox.vert``, ``skybox.frag``) in ``exercise``.

    Returns warnings: uniforms that the exercise's framework never sets (they read as zero).
    """
    contract = exercise.interfaces[role]
    expected = contract.declared()
    declared = declarations(source)
    problems: list[str] = []
    for qualifier, names in expected.items():
        for name, typ in names.items():
            if name not in declared:
                if name in contract.required:
                    problems.append(f"missing `{qualifier} {typ} {name};`")
                continue
            got_q, got_t = declared[name]
            if (got_q, got_t) != (qualifier, typ):
                problems.append(f"`{name}` is declared `{got_q} {got_t}`, the exercise has `{qualifier} {typ}`")
    if problems:
        raise ShaderInterfaceError(
            f"{source.label}: does not match the exercise's {role} interface: " + "; ".join(problems)
        )
    # Uniforms belong to the program: what the framework sets for the other stage counts too.
    stage_pass = role.split(".")[0]
    known = {n for names in expected.values() for n in names} | contract.declared_unused
    known |= {n for n, u in exercise.uniforms(stage_pass).items() if u.value is not None} | set(
        exercise.samplers(stage_pass)
    )
    return [
        f"{source.label}: uniform `{name}` is not set by the exercise's framework (it reads 0)"
        for name, (q, _) in declared.items()
        if q == "uniform" and name not in known
    ]
