"""What the page's child runs for the tangent task: the student's whole main JavaScript file as the
page runs it.

The page loads ``ex11.js`` as a module. Where Node and jsdom are here (``modulepage``), the file is
that module, unchanged but for the recorder (:func:`module_program`). Else mini-racer runs it as
strict code, ``await`` a reserved word everywhere in it, its four ``import`` lines the shader
modules' strings, in the page's realm (``page.js``: the canvas, the WebGL 1 context, OBJ.Mesh, the
browser's globals) (:func:`page_program`):

1. the **module check**: the file, every ``function`` made ``async``, inside an ``async`` function,
   compiled and not run, so ``await`` used as a name anywhere fails as the module fails
   ("Unexpected reserved word");
2. the **page**: the file inside a strict ``async`` function (top-level ``await`` as in a module),
   its imports made ``const`` declarations on the same lines, run to its end (``main()`` with the
   loop, the sums, the uploads), then the first animation frame (``render``: ``drawElements``);
3. what the first ``drawElements`` drew with (``aVertexTangent``, ``aVertexBitangent``), and what
   the student's region computed for each triangle: a recorder spliced in where the region ends,
   under a name drawn at random for each run, writes ``tang``/``bitang`` into a Float64Array made
   before the student's code runs.

A region handed in without its file (tests, the extremes study) runs inside the course's loop
over the triangles (:data:`TEMPLATE_LOOP`, as EXERCISE.md describes it) with the page's two helpers.
Each program keeps the file's line numbers: V8's line N is the file's line N - 1.
"""

from __future__ import annotations

import re
import secrets
from dataclasses import dataclass
from pathlib import Path

from vc10.core.jsmodule import blank_js

PAGE_JS = Path(__file__).with_name("page.js")
SOURCE = "vc10-student-page.js"  # the programs' sourceURL: their frames in V8's stack traces
_NAMED = f"\n//# sourceURL={SOURCE}\n"


@dataclass(frozen=True)
class PageLoop:
    code: str  # the student's triangle loop, verbatim
    first_line: int  # its file line
    region_end: int  # offset in ``code`` where the recorder goes


@dataclass(frozen=True)
class Program:
    """One run's JavaScript: ``setup`` (the harness's own, before the student's code), ``check``
    (compiled only) and ``code`` (run), whose line 2 is the file's line ``first_line``; the page's
    first frame where ``frame``; ``collect`` returns the Float64Array of :func:`layout`."""

    setup: str
    check: str | None
    code: str
    frame: bool
    collect: str
    first_line: int
    lines: int  # the file's (or loop's) lines: V8 lines past them are the harness's
    triangles: int
    vertices: int  # 0 where the program draws nothing (a region alone)
    head: int = 1  # V8's lines before the file's (or loop's) first: the wrapper's; 0 for a module
    module: bool = False  # ``code`` is the file as an ES module (``modulepage``), not a script
    imports: tuple[tuple[str, str], ...] = ()  # a module's: what its imports load (URL path -> source)


def layout(n: int, v: int) -> int:
    """The Float64Array's length: per triangle tang (3n), bitang (3n) and a recorded flag (n);
    the loop's end (1); the draw's flags (1), its tangents (3v) and bitangents (3v)."""
    return 7 * n + 2 + 6 * v


# The course page's loop over the triangles, as EXERCISE.md describes it ("The JavaScript tangent
# task"), for a region handed in without its file (tests, the extremes study).
TEMPLATE_LOOP = """for (var i = 0; i < mesh.indices.length/3; i++) {
    var v0 = vec3FromArray(mesh.vertices, mesh.indices[3*i+0]);
    var v1 = vec3FromArray(mesh.vertices, mesh.indices[3*i+1]);
    var v2 = vec3FromArray(mesh.vertices, mesh.indices[3*i+2]);
    var a = vec3.create();
    vec3.subtract(a, v1, v0);
    var b = vec3.create();
    vec3.subtract(b, v2, v0);
    var n = vec3.create();
    vec3.cross(n, a, b);
    vec3.normalize(n, n);
    var t0 = vec2FromArray(mesh.textures, mesh.indices[3*i+0]);
    var t1 = vec2FromArray(mesh.textures, mesh.indices[3*i+1]);
    var t2 = vec2FromArray(mesh.textures, mesh.indices[3*i+2]);
    var ta = vec2.create();
    vec3.subtract(ta, t1, t0);
    var tb = vec2.create();
    vec3.subtract(tb, t2, t0);
    var M = mat2.create();
    M[0] = ta[0];
    M[1] = ta[1];
    M[2] = tb[0];
    M[3] = tb[1];
    var M_inv = mat2.create();
    mat2.invert(M_inv, M);
    var tang = vec3.create();
    var bitang = vec3.create();
%s
    for (var j = 0; j < 3; j++) {
      var vIndex = mesh.indices[3*i+j];
      for (var k = 0; k < 3; k++) {
        mesh.vertexNormals[3*vIndex+k] += n[k];
        mesh.tangents[3*vIndex+k] += tang[k];
        mesh.bitangents[3*vIndex+k] += bitang[k];
      }
    }
  }"""


def template_loop(body: str, first_line: int) -> PageLoop:
    """``body`` (a region alone) inside the course page's loop; its lines keep ``first_line``."""
    before = TEMPLATE_LOOP.split("%s")[0]
    code = TEMPLATE_LOOP % body.rstrip("\n")
    return PageLoop(code, first_line - before.count("\n"), len(before) + len(body.rstrip("\n")))


def enclosing_loop(text: str, start: int, end: int, code: str | None = None) -> tuple[int, int] | None:
    """The offsets of the innermost ``for`` statement of ``text`` whose block holds [start, end)
    (``code``: ``blank_js(text)``, where the caller has it)."""
    code = blank_js(text) if code is None else code
    best = None
    for m in re.finditer(r"(?<![\w$.])for\s*\(", code[:start]):
        close_paren = _match(code, m.end() - 1, "(", ")")
        if close_paren is None or close_paren > start:
            continue
        brace = re.compile(r"\s*\{").match(code, close_paren + 1)
        if brace is None:
            continue
        close = _match(code, brace.end() - 1, "{", "}")
        if close is not None and close >= end and (best is None or m.start() > best[0]):
            best = (m.start(), close + 1)
    return best


def _match(code: str, at: int, open_: str, close: str) -> int | None:
    depth = 0
    for k in range(at, len(code)):
        c = code[k]
        if c == open_:
            depth += 1
        elif c == close:
            depth -= 1
            if depth == 0:
                return k
    return None


@dataclass(frozen=True)
class _Names:
    out: str
    rec: str
    done: str
    page: str


def _names(page: str) -> _Names:
    token = secrets.token_hex(8)
    return _Names(f"webgl_vc10_out_{token}", f"webgl_vc10_rec_{token}", f"webgl_vc10_done_{token}", page)


def _setup(names: _Names, n: int, v: int, mesh_name: str) -> str:
    """The recorder (per triangle) and the loop's end marker, as global lexical bindings."""
    return (
        f"const {names.out} = new Float64Array({layout(n, v)});\n"
        f"const {names.rec} = function (i, t, b) {{\n"
        f"  if (typeof i !== 'number' || !(i >= 0 && i < {n}) || (i | 0) !== i) return;\n"
        f"  for (let k = 0; k < 3; k++) {{ {names.out}[3*i+k] = t[k]; {names.out}[{3 * n}+3*i+k] = b[k]; }}\n"
        f"  {names.out}[{6 * n}+i] = 1;\n}};\n"
        f"const {names.done} = function () {{ {names.out}[{7 * n}] = 1; }};\n"
        + (f"{names.page}.setMesh({mesh_name});\n" if names.page else "")
    )


def _record(names: _Names) -> str:
    # where tang/bitang are not variables there (a student's own names), nothing is recorded
    return f"try {{ {names.rec}(i, tang, bitang); }} catch ({names.rec}_) {{}}"


def loop_program(loop: PageLoop, n: int, mesh_name: str) -> Program:
    """``loop`` over the ``n`` triangles of the mesh the child holds as ``mesh_name``."""
    names = _names("")
    student = loop.code[: loop.region_end] + _record(names) + loop.code[loop.region_end :]
    code = (
        f"(function (mesh) {{ 'use strict';\n{student}\n{names.done}();\n"
        "function vec3FromArray(vertices, index) {\n"
        "  return vec3.fromValues(vertices[3*index+0], vertices[3*index+1], vertices[3*index+2]);\n}\n"
        "function vec2FromArray(texcoords, index) {\n"
        "  return vec2.fromValues(texcoords[2*index+0], texcoords[2*index+1]);\n}\n"
        f"}})({{vertices: {mesh_name}.vertices, textures: {mesh_name}.textures, indices: {mesh_name}.indices, "
        f"vertexNormals: new Array({mesh_name}.vertices.length).fill(0), "
        f"tangents: new Array({mesh_name}.vertices.length).fill(0), "
        f"bitangents: new Array({mesh_name}.vertices.length).fill(0)}});" + _NAMED
    )
    return Program(
        _setup(names, n, 0, mesh_name),
        None,
        code,
        False,
        names.out,
        loop.first_line,
        loop.code.count("\n") + 1,
        n,
        0,
    )


_IMPORT = re.compile(r"(?<![\w$.])import\s*(?=[\w$*{'\"])")
_FUNCTION = re.compile(r"(?<![\w$.])(async\s+)?function(?![\w$])")


def _imports(text: str, code: str) -> list[tuple[int, int, str]]:
    """The file's ``import`` declarations as ``const`` declarations on the same lines: a default
    import is the module's string (``""``), a namespace or named import an empty object."""
    out = []
    for m in _IMPORT.finditer(code):
        line_start = code.rfind("\n", 0, m.start()) + 1
        if code[line_start : m.start()].strip():
            continue  # `import(...)` or `x.import` mid-expression: not a declaration
        end = code.find(";", m.end())
        newline = code.find("\n", m.end())
        stop = end + 1 if end != -1 else len(code)
        if newline != -1 and (end == -1 or newline < end) and re.search(r"['\"]\s*$", text[m.end() : newline]):
            stop = newline  # no semicolon: the line ends the declaration
        decl = text[m.end() : stop]
        spec = re.match(r"\s*([\w$]+)?\s*,?\s*(\*\s*as\s+[\w$]+|\{[^}]*\})?\s*from\s*['\"]", decl)
        if spec is None:  # `import './x.js';`
            new = ";"
        else:
            parts = []
            if spec.group(1):
                parts.append(f'{spec.group(1)} = ""')
            if spec.group(2) and spec.group(2).startswith("*"):
                parts.append(f"{spec.group(2).split()[-1]} = {{}}")
            elif spec.group(2):
                inner = re.sub(r"\bas\b", ":", spec.group(2))
                parts.append(f"{inner} = {{}}")
            new = "const " + ", ".join(parts) + ";"
        out.append((m.start(), stop, new + "\n" * text.count("\n", m.start(), stop)))
    return out


def _spliced(text: str, edits: list[tuple[int, int, str]]) -> str:
    for start, stop, new in sorted(edits, reverse=True):
        text = text[:start] + new + text[stop:]
    return text


def page_program(text: str, region_start: int, region_end: int, n: int, v: int, mesh_name: str, page: str) -> Program:
    """The whole file ``text``, its TASK 3a) region at [region_start, region_end), over the mesh
    the child holds as ``mesh_name`` (``n`` triangles, ``v`` vertices), in the page's realm
    ``page`` (the handle ``page.js`` returned)."""
    code = blank_js(text)
    names = _names(page)
    imports = _imports(text, code)
    marks, setup = _marks(text, code, region_start, region_end, names, n, v, mesh_name)
    body = _spliced(text, imports + marks)
    asyncs = [(m.start(), m.start(), "async ") for m in _FUNCTION.finditer(code) if not m.group(1)]
    check = "(async function () { 'use strict';\n" + _spliced(text, imports + asyncs) + "\n})" + _NAMED
    return Program(
        setup,
        check,
        "(async function () { 'use strict';\n" + body + "\n})()" + _NAMED,
        True,
        f"{names.page}.collect({names.out}, {7 * n + 1}, {v})",
        1,
        text.count("\n") + 1,
        n,
        v,
    )


def _marks(
    text: str, code: str, region_start: int, region_end: int, names: _Names, n: int, v: int, mesh_name: str
) -> tuple[list[tuple[int, int, str]], str]:
    """The recorder where the region ends and the end marker after the loop around it (edits of
    ``text``), and the setup that defines them (where no loop holds the region, it has ended)."""
    edits = [(region_end, region_end, _record(names))]
    loop = enclosing_loop(text, region_start, region_end, code)
    if loop is not None:
        edits.append((loop[1], loop[1], f"{names.done}();"))
    return edits, _setup(names, n, v, mesh_name) + ("" if loop is not None else f"{names.done}();\n")


def module_program(
    text: str,
    region_start: int,
    region_end: int,
    counts: tuple[int, int],
    names: tuple[str, str],
    imports: tuple[tuple[str, str], ...],
) -> Program:
    """The whole file ``text`` as the ES module the page loads (run by
    :mod:`vc10.grading.sandbox.modulepage`): nothing rewritten, only the recorder and the loop's
    end marker added, each on the line it follows, so V8's line N is the file's line N.
    ``counts``: the mesh's triangles and vertices; ``names``: the child's mesh and page handles;
    ``imports``: what the file's imports load."""
    (n, v), (mesh_name, page) = counts, names
    handles = _names(page)
    marks, setup = _marks(text, blank_js(text), region_start, region_end, handles, n, v, mesh_name)
    return Program(
        setup,
        None,
        _spliced(text, marks),
        True,
        f"{handles.page}.collect({handles.out}, {7 * n + 1}, {v})",
        1,
        text.count("\n") + 1,
        n,
        v,
        head=0,
        module=True,
        imports=imports,
    )
