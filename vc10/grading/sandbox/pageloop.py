"""The tangent task (3a) as the course page runs it: the student's own triangle loop, strict.

The page runs TASK 3a) as module code (strict mode) inside its loop over the mesh's triangles,
with the page's variables and helpers in scope. vc10 runs the same: the ``for`` statement of the
student's main JavaScript file that encloses the region, verbatim (the framework's lines around
the region included, so ``continue``, reassignments like ``tang = vec3.fromValues(...)``, the page's
``vec3FromArray`` and the student's own variables mean what they mean there), inside a strict
function with the page's ``mesh``, its two helpers, and the browser globals a region might look at
(``document``, ``window``, ``console``), in V8 with gl-matrix 2.8.1 loaded.

The harness the student cannot reach: one recorder is spliced in where the region ends, under a
name drawn at random for each run, and it writes ``tang``/``bitang`` into a Float64Array made
before the student's code runs; a second such function marks that the loop finished. The array
comes back as bytes (no ``JSON.stringify`` or other global the student could replace). V8 runs in
a child process with a time limit, V8's heap limit and a resident-memory limit watched from outside
(ArrayBuffers live outside V8's heap), so no region can hang or exhaust the grader.
"""

from __future__ import annotations

import json
import re
import secrets
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from vc10.core.jsmodule import CHILD_WRITE_ALL, blank_js
from vc10.errors import MachineError, killed_from_outside
from vc10.grading.sandbox.stopping import RunningTime

if TYPE_CHECKING:  # numpy on use: the prestarted child starts V8 from here before its imports
    import numpy as np

BASE_RSS_MB = 192  # the child's own interpreter, V8 and the mesh literals, above the JS heap limit


class PageLoopError(Exception):
    """The page's loop cannot be run as the page would (the message says why)."""


@dataclass(frozen=True)
class PageLoop:
    code: str  # the student's triangle loop, verbatim
    first_line: int  # its file line
    region_end: int  # offset in ``code`` where the recorder goes


_PAGE_HELPERS = """
  function vec3FromArray(vertices, index) {
    return vec3.fromValues(vertices[3*index+0], vertices[3*index+1], vertices[3*index+2]);
  }
  function vec2FromArray(texcoords, index) {
    return vec2.fromValues(texcoords[2*index+0], texcoords[2*index+1]);
  }
  for (var i = 0; i < mesh.vertices.length; i++) {
    mesh.vertexNormals[i] = 0;
    mesh.tangents[i] = 0;
    mesh.bitangents[i] = 0;
  }
"""
# What a browser page has that a bare V8 lacks, for code that looks (typeof document, console.log).
_BROWSER_GLOBALS = """
var window = this, self = this;
var console = {log: function () {}, warn: function () {}, error: function () {}, info: function () {}};
var document = {getElementById: function () { return null; }, createElement: function () { return {}; }};
function alert() {}
"""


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


def enclosing_loop(text: str, start: int, end: int) -> PageLoop:
    """The innermost ``for`` statement of ``text`` whose block holds [start, end) (the region)."""
    code = blank_js(text)
    best = None
    for m in re.finditer(r"(?<![\w$.])for\s*\(", code[:start]):
        open_paren = m.end() - 1
        close_paren = _match(code, open_paren, "(", ")")
        if close_paren is None or close_paren > start:
            continue
        brace = re.compile(r"\s*\{").match(code, close_paren + 1)
        if brace is None:
            continue
        close = _match(code, brace.end() - 1, "{", "}")
        if close is not None and close >= end and (best is None or m.start() > best[0]):
            best = (m.start(), close + 1)
    if best is None:
        raise PageLoopError(
            "the TASK 3a) region is not inside the page's loop over the triangles (`for (...) { ... }`)"
        )
    a, b = best
    return PageLoop(text[a:b], text.count("\n", 0, a) + 1, end - a)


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


def _literal(values: np.ndarray) -> str:
    import numpy as np

    if values.dtype.kind in "iu":
        return "[" + ",".join(map(str, values.ravel().tolist())) + "]"
    return "[" + ",".join(format(float(v), ".9g") for v in values.astype(np.float32).ravel()) + "]"


def mesh_literal(positions: np.ndarray, uvs: np.ndarray, faces: np.ndarray) -> str:
    """The page's ``mesh`` data as a JavaScript object literal (float32 values, as uploaded)."""
    return f"{{vertices: {_literal(positions)}, textures: {_literal(uvs)}, indices: {_literal(faces)}}}"


def harness(loop: PageLoop, n: int, mesh_name: str) -> tuple[str, int]:
    """The program V8 runs over ``n`` triangles of the mesh the child holds as ``mesh_name``, and
    the line of the harness on which the student's loop begins."""
    token = secrets.token_hex(8)
    rec, done = f"webgl_vc10_rec_{token}", f"webgl_vc10_done_{token}"
    student = loop.code[: loop.region_end] + f"{rec}(i, tang, bitang);" + loop.code[loop.region_end :]
    head = (
        f"(function () {{\n  const out = new Float64Array({7 * n + 1});\n"
        + f"  const {rec} = function (i, t, b) {{\n"
        + f"    if (typeof i !== 'number' || !(i >= 0 && i < {n}) || (i | 0) !== i) return;\n"
        + "    for (let k = 0; k < 3; k++) { out[3*i+k] = t[k]; out["
        + str(3 * n)
        + "+3*i+k] = b[k]; }\n"
        + f"    out[{6 * n}+i] = 1;\n  }};\n"
        + f"  const {done} = function () {{ out[{7 * n}] = 1; }};\n"
        + f"  const mesh = {{vertices: {mesh_name}.vertices, textures: {mesh_name}.textures, "
        + f"indices: {mesh_name}.indices}};\n"
        + "  mesh.vertexNormals = new Array(mesh.vertices.length).fill(0);\n"
        + "  mesh.tangents = new Array(mesh.vertices.length).fill(0);\n"
        + "  mesh.bitangents = new Array(mesh.vertices.length).fill(0);\n"
        + f"  (function (mesh, {rec}, {done}) {{\n  'use strict';\n"
        + _PAGE_HELPERS
    )
    body_line = head.count("\n") + 1
    tail = f"\n  {done}();\n  }})(mesh, {rec}, {done});\n  return out;\n}})()\n"
    return head + student + tail, body_line


# The child: V8, gl-matrix and the browser globals first (started early: before the grading
# child's own imports where it can, else while the shader tasks render), then from stdin the
# mesh's file (loaded under a name drawn at random, as a global lexical binding: no property of
# the global object) and the program; the Float64Array's bytes or one error line on stdout.
_CHILD = (
    r"""
import json, os, sys
from py_mini_racer import MiniRacer
"""
    + CHILD_WRITE_ALL
    + r"""
ctx = MiniRacer()
ctx.eval(open(sys.argv[1], encoding="utf-8").read())
ctx.eval(sys.argv[3])
text = sys.stdin.read()
if not text:
    os._exit(0)  # closed unused
req = json.loads(text)
ctx.eval("const " + sys.argv[2] + " = " + open(req["mesh"], encoding="utf-8").read() + ";")
try:
    out = ctx.eval(req["code"], timeout_sec=req["timeout_s"], max_memory=req["memory"])
    data = bytes(memoryview(out)) if isinstance(out, memoryview) else None
    if data is None:
        raise TypeError("the harness returned " + type(out).__name__)
    write_all(b"OK" + data)
except Exception as exc:
    lines = [l for l in str(exc).strip().splitlines() if l.strip()]
    first = next((l for l in lines if "Error" in l), lines[0] if lines else type(exc).__name__)
    write_all(b"ER" + json.dumps({"error": first.strip(), "kind": type(exc).__name__}).encode())
os._exit(0)
"""
)


class V8Child:
    """One run of the page's loop in a V8 child: started with gl-matrix already loaded (as early
    as the grading child can: it needs nothing of the student's), the mesh (``mesh_js``,
    :func:`mesh_literal`'s text) and the loop handed over by :meth:`submit` as soon as they are
    known (it then runs beside the shader tasks' renders), its outcome collected by
    :meth:`result`. From the submission on, a watchdog thread holds the child to its time and
    resident-memory limits; one never submitted is ended by :meth:`close`."""

    def __init__(self, gl_matrix: Path) -> None:
        from vc10.core.jsmodule import v8_room

        self.gl_matrix = gl_matrix
        self.mesh_name = f"webgl_vc10_mesh_{secrets.token_hex(8)}"
        self.proc = subprocess.Popen(
            [sys.executable, "-c", _CHILD, str(gl_matrix), self.mesh_name, _BROWSER_GLOBALS],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            preexec_fn=v8_room,
        )
        self._watch: threading.Thread | None = None
        self._out: dict = {}
        self._killed = ""
        self._loop: PageLoop | None = None
        self._body_line = 0
        self._n = 0

    def submit(self, loop: PageLoop, n: int, mesh_js: Path, timeout_s: float = 10.0, memory_mb: int = 128) -> None:
        """Start ``loop`` over the ``n`` triangles of ``mesh_js`` (once per child)."""
        code, self._body_line = harness(loop, n, self.mesh_name)
        self._loop, self._n = loop, n
        req = {"mesh": str(mesh_js), "code": code, "timeout_s": timeout_s, "memory": memory_mb * 1024 * 1024}
        data = json.dumps(req).encode()
        limit_kb = (memory_mb + BASE_RSS_MB) * 1024
        budget = RunningTime(timeout_s + 15, step=0.02)  # V8's own limit first; this one if V8 hangs
        proc, out = self.proc, self._out

        def talk() -> None:
            out["out"], out["err"] = proc.communicate(data)

        def watch() -> None:
            thread = threading.Thread(target=talk, daemon=True)
            thread.start()
            while thread.is_alive():
                thread.join(budget.next_wait())
                if _rss_kb(proc.pid) > limit_kb:
                    self._killed = "memory"
                elif budget.spent():
                    self._killed = "timeout"
                if self._killed:
                    proc.kill()
                    thread.join()
                    return

        self._watch = threading.Thread(target=watch, daemon=True)
        self._watch.start()

    def result(self) -> LoopRun:
        """Wait for the submitted loop; :class:`LoopFailure` where it hung, threw or ran out of memory."""
        assert self._watch is not None and self._loop is not None, "submit() first"
        self._watch.join()
        if self._killed:
            raise LoopFailure(self._killed)
        killed = killed_from_outside(self.proc.returncode)
        if killed:  # not the student's loop: the machine's
            raise MachineError(
                f"the tangent test's V8 process was {killed} (the system's out-of-memory killer, with too many "
                "--jobs for this machine's memory?); grade this submission again"
            )
        return _outcome(self._out.get("out") or b"", self._out.get("err") or b"", self._loop, self._body_line, self._n)

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        if self._watch is not None:
            self._watch.join()
        for pipe in (self.proc.stdin, self.proc.stdout, self.proc.stderr):
            if pipe is not None and not pipe.closed:
                pipe.close()


@dataclass(frozen=True)
class LoopRun:
    tang: np.ndarray  # (F, 3) float64, NaN where nothing was recorded
    bitang: np.ndarray
    recorded: np.ndarray  # (F,) bool: the page reached the end of the region for this triangle
    finished: bool  # the loop ended (no early return from the page's main)


class LoopFailure(Exception):
    """The page's loop hung, threw or ran out of memory: ``kind`` says which, ``message`` what V8 said."""

    def __init__(self, kind: str, message: str = "", line: int | None = None) -> None:
        super().__init__(message)
        self.kind, self.message, self.line = kind, message, line


def run(
    loop: PageLoop,
    positions: np.ndarray,
    uvs: np.ndarray,
    faces: np.ndarray,
    gl_matrix: Path,
    timeout_s: float = 10.0,
    memory_mb: int = 128,
) -> LoopRun:
    """Run the loop in a child of its own (the grader starts one early: :class:`V8Child`)."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="vc10-v8-") as tmp:
        mesh_js = Path(tmp) / "mesh.js"
        mesh_js.write_text(mesh_literal(positions, uvs, faces), encoding="utf-8")
        child = V8Child(gl_matrix)
        try:
            child.submit(loop, len(faces), mesh_js, timeout_s, memory_mb)
            return child.result()
        finally:
            child.close()


def _outcome(out: bytes, err: bytes, loop: PageLoop, body_line: int, n: int) -> LoopRun:
    """What the child wrote: the Float64Array's bytes, or the error V8 reported."""
    import numpy as np

    if out.startswith(b"ER"):
        info = json.loads(out[2:].decode("utf-8", errors="replace"))
        kind = info.get("kind", "")
        if "Timeout" in kind:
            raise LoopFailure("timeout")
        if "OOM" in kind:
            raise LoopFailure("memory")
        msg = info.get("error", "error")
        at = re.match(r"<anonymous>:(\d+):\s*", msg)
        line = None
        if at:
            k = int(at.group(1)) - body_line
            line = loop.first_line + k if 0 <= k <= loop.code.count("\n") else None
            msg = msg[at.end() :]
        raise LoopFailure("throws", msg, line)
    if not out.startswith(b"OK"):
        raise LoopFailure("crash", err.decode("utf-8", errors="replace")[-300:])
    if len(out) != 2 + 8 * (7 * n + 1):  # the harness always returns 7n+1 numbers: a fault of vc10's
        raise RuntimeError(f"the V8 child's answer has {len(out) - 2} bytes, not {8 * (7 * n + 1)}")
    data = np.frombuffer(out[2:], np.float64).copy()
    recorded = data[6 * n : 7 * n] == 1
    tang = data[: 3 * n].reshape(n, 3).copy()
    bitang = data[3 * n : 6 * n].reshape(n, 3).copy()
    tang[~recorded] = np.nan
    bitang[~recorded] = np.nan
    return LoopRun(tang, bitang, recorded, bool(data[7 * n] == 1))


def _rss_kb(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/status", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0
