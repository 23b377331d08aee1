"""The tangent task (3a) run as the course page runs it, in a V8 child the grader cannot be hurt by.

What runs is :mod:`vc10.grading.sandbox.pagescript`'s program: the student's whole main
JavaScript file as module code in the page's realm (``page.js``), or a region alone inside the
course's loop. The child starts V8 with gl-matrix 2.8.1 and the page's realm loaded before anything
of the student's is known (:class:`V8Child`), then takes the mesh and the program. What the page
did comes back as the bytes of a Float64Array made before the student's code ran (no
``JSON.stringify`` or other global the student could replace): per triangle what the region left
in ``tang``/``bitang``, per vertex what the first ``drawElements`` drew with. V8 runs with a time
limit, V8's heap limit and a resident-memory limit watched from outside (ArrayBuffers live outside
V8's heap), so no student file can hang or exhaust the grader.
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

from vc10.core.jsmodule import CHILD_WRITE_ALL
from vc10.errors import MachineError, killed_from_outside
from vc10.grading.sandbox.pagescript import PAGE_JS, SOURCE, Program, layout
from vc10.grading.sandbox.stopping import RunningTime

if TYPE_CHECKING:  # numpy on use: the prestarted child starts V8 from here before its imports
    import numpy as np

BASE_RSS_MB = 192  # the child's own interpreter, V8 and the mesh literals, above the JS heap limit


def _literal(values: np.ndarray) -> str:
    import numpy as np

    if values.dtype.kind in "iu":
        return "[" + ",".join(map(str, values.ravel().tolist())) + "]"
    return "[" + ",".join(format(float(v), ".9g") for v in values.astype(np.float32).ravel()) + "]"


def mesh_literal(positions: np.ndarray, uvs: np.ndarray, faces: np.ndarray) -> str:
    """The page's ``mesh`` data as a JavaScript object literal (float32 values, as uploaded)."""
    return f"{{vertices: {_literal(positions)}, textures: {_literal(uvs)}, indices: {_literal(faces)}}}"


# The child: V8, gl-matrix and the page's realm first (started early: before the grading child's
# own imports where it can, else while the shader tasks render), then from stdin the mesh's file
# (loaded under a name drawn at random, as a global lexical binding: no property of the global
# object) and the program (:class:`vc10.grading.sandbox.pagescript.Program`). It answers with one
# JSON line (the first error, if any) and the Float64Array's bytes.
_CHILD = (
    r"""
import json, os, sys, time
from py_mini_racer import MiniRacer
"""
    + CHILD_WRITE_ALL
    + r"""
ctx = MiniRacer()
ctx.eval(open(sys.argv[1], encoding="utf-8").read())
ctx.eval("const " + sys.argv[3] + " = " + open(sys.argv[4], encoding="utf-8").read() + "(this);")
text = sys.stdin.read()
if not text:
    os._exit(0)  # closed unused
req = json.loads(text)
ctx.eval("const " + sys.argv[2] + " = " + open(req["mesh"], encoding="utf-8").read() + ";")
ctx.eval(req["setup"])
deadline = time.monotonic() + req["timeout_s"]
left = lambda: max(0.05, deadline - time.monotonic())
err = None

def said(exc):
    lines = [l for l in str(exc).strip().splitlines() if l.strip()]
    first = next((l for l in lines if "Error" in l), lines[0] if lines else type(exc).__name__)
    return {"error": first.strip(), "kind": type(exc).__name__, "text": str(exc)[:4000]}

def run(code):
    r = ctx.eval(code, timeout_sec=left(), max_memory=req["memory"])
    if hasattr(r, "get"):
        r.get(timeout=left())

try:
    if req["check"]:
        ctx.eval(req["check"], timeout_sec=left(), max_memory=req["memory"])
    run(req["code"])
except Exception as exc:
    err = said(exc)
if req["frame"] and (err is None or err["kind"] in ("JSPromiseError", "JSEvalException")):
    try:
        run(sys.argv[3] + ".frame()")
    except Exception as exc:
        err = err or said(exc)
try:
    out = ctx.eval(req["collect"], timeout_sec=5)
    data = bytes(memoryview(out)) if isinstance(out, memoryview) else b""
except Exception:
    data = b""
head = json.dumps(err).encode()
write_all(b"OK" + len(head).to_bytes(4, "little") + head + data)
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
        self.page_name = f"webgl_vc10_page_{secrets.token_hex(8)}"
        self.proc = subprocess.Popen(
            self._command(),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            preexec_fn=v8_room,
        )
        self._watch: threading.Thread | None = None
        self._out: dict = {}
        self._killed = ""
        self._program: Program | None = None

    base_rss_mb = BASE_RSS_MB
    startup_s = 0.0  # what the child may still spend starting (its own clock starts at the request)
    modules = False  # runs a whole file as a module (:class:`vc10.grading.sandbox.modulepage.NodeChild`)

    def _command(self) -> list[str]:
        return [sys.executable, "-c", _CHILD, str(self.gl_matrix), self.mesh_name, self.page_name, str(PAGE_JS)]

    def _request(self, program: Program, mesh_js: Path, timeout_s: float, memory_mb: int) -> dict:
        return {
            "mesh": str(mesh_js),
            "setup": program.setup,
            "check": program.check,
            "code": program.code,
            "frame": program.frame,
            "collect": program.collect,
            "timeout_s": timeout_s,
            "memory": memory_mb * 1024 * 1024,
        }

    def submit(self, program: Program, mesh_js: Path, timeout_s: float = 10.0, memory_mb: int = 128) -> None:
        """Start ``program`` (built for this child's names: :attr:`mesh_name`, :attr:`page_name`)
        over the mesh of ``mesh_js`` (once per child)."""
        self._program = program
        data = json.dumps(self._request(program, mesh_js, timeout_s, memory_mb)).encode()
        limit_kb = (memory_mb + self.base_rss_mb) * 1024
        budget = RunningTime(timeout_s + 15 + self.startup_s, step=0.02)  # V8's own limit first; this one if V8 hangs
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
        assert self._watch is not None and self._program is not None, "submit() first"
        self._watch.join()
        if self._killed:
            raise LoopFailure(self._killed)
        killed = killed_from_outside(self.proc.returncode)
        if killed:  # not the student's loop: the machine's
            raise MachineError(
                f"the tangent test's V8 process was {killed} (the system's out-of-memory killer, with too many "
                "--jobs for this machine's memory?); grade this submission again"
            )
        return self._outcome(self._out.get("out") or b"", self._out.get("err") or b"", self._program)

    def _outcome(self, out: bytes, err: bytes, program: Program) -> LoopRun:
        return _outcome(out, err, program)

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
    """What the page did: per triangle, what the region left in ``tang``/``bitang``; per vertex,
    what the first ``drawElements`` drew with (a whole file only)."""

    tang: np.ndarray  # (F, 3) float64, NaN where nothing was recorded
    bitang: np.ndarray
    recorded: np.ndarray  # (F,) bool: the page reached the end of the region for this triangle
    finished: bool  # the loop ended (no early return from the page's main)
    drawn: bool = False  # the page called drawElements (a whole file: False means no bauble)
    uploaded_tang: np.ndarray | None = None  # (V, 3) what aVertexTangent drew with; None: no buffer
    uploaded_bitang: np.ndarray | None = None
    error: LoopFailure | None = None  # thrown after the first draw (the page shows one frame)


class LoopFailure(Exception):
    """The page hung, threw or ran out of memory: ``kind`` says which (``timeout``, ``memory``,
    ``throws``, ``crash``), ``message`` what V8 said, ``line`` the file's line (None: the harness's
    or the libraries'), ``parse``: the file does not parse as a module, or ``await`` is a name."""

    def __init__(self, kind: str, message: str = "", line: int | None = None, parse: bool = False) -> None:
        super().__init__(message)
        self.kind, self.message, self.line, self.parse = kind, message, line, parse


def run(
    program: Program,
    positions: np.ndarray,
    uvs: np.ndarray,
    faces: np.ndarray,
    gl_matrix: Path,
    timeout_s: float = 10.0,
    memory_mb: int = 128,
    child: V8Child | None = None,
) -> LoopRun:
    """Run ``program`` (made for ``child``'s names) in a child of its own (the grader starts one
    early: :class:`V8Child`)."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="vc10-v8-") as tmp:
        mesh_js = Path(tmp) / "mesh.js"
        mesh_js.write_text(mesh_literal(positions, uvs, faces), encoding="utf-8")
        child = child or V8Child(gl_matrix)
        try:
            child.submit(program, mesh_js, timeout_s, memory_mb)
            return child.result()
        finally:
            child.close()


_AT = re.compile(r"(<anonymous>|" + re.escape(SOURCE) + r"):(\d+):\s*")


def _failure(info: dict, program: Program) -> LoopFailure:
    """V8's words for the first error, its line the file's (V8's line N is the file's line
    N - 1 - head + first_line)."""
    kind = info.get("kind", "")
    if "Timeout" in kind:
        return LoopFailure("timeout")
    if "OOM" in kind:
        return LoopFailure("memory")
    msg, text = info.get("error", "error"), info.get("text", "")
    msg = re.sub(r"^JavaScript rejected promise with reason:\s*", "", msg)
    at = _AT.match(msg)
    v8_line = None
    if at:  # where it was thrown: the student's program (or, parsing, the script being parsed)
        if at.group(1) == SOURCE or kind == "JSParseException":
            v8_line = int(at.group(2))
        msg = msg[at.end() :]
    frame = re.search(re.escape(SOURCE) + r":(\d+):\d+", text)
    if v8_line is None and frame:  # thrown in a library the student's code called
        v8_line = int(frame.group(1))
    parse = kind == "JSParseException"
    if parse and program.head and v8_line is not None and v8_line > program.lines + 1 and "Unexpected token" in msg:
        # the file left a brace, bracket or parenthesis open and took the harness's closing one:
        # the page, parsing the file alone, reaches its end first
        msg, v8_line = "SyntaxError: Unexpected end of input", program.lines + 1
    line = None
    if v8_line is not None and program.head < v8_line <= program.lines + program.head:
        line = program.first_line + v8_line - 1 - program.head
    return LoopFailure("throws", msg, line, parse=parse)


def _outcome(out: bytes, err: bytes, program: Program) -> LoopRun:
    """What the child wrote: the first error, and the Float64Array's bytes."""
    import numpy as np

    if not out.startswith(b"OK") or len(out) < 6:
        raise LoopFailure("crash", err.decode("utf-8", errors="replace")[-300:])
    size = int.from_bytes(out[2:6], "little")
    info = json.loads(out[6 : 6 + size].decode("utf-8", errors="replace"))
    data_bytes = out[6 + size :]
    n, v = program.triangles, program.vertices
    failure = _failure(info, program) if info else None
    if len(data_bytes) != 8 * layout(n, v):
        raise failure or RuntimeError(f"the V8 child's answer has {len(data_bytes)} bytes, not {8 * layout(n, v)}")
    data = np.frombuffer(data_bytes, np.float64).copy()
    flags = int(data[7 * n + 1]) if v else 0
    drawn = bool(flags & 1)
    if failure is not None and (failure.kind != "throws" or not drawn):
        raise failure
    recorded = data[6 * n : 7 * n] == 1
    tang = data[: 3 * n].reshape(n, 3).copy()
    bitang = data[3 * n : 6 * n].reshape(n, 3).copy()
    tang[~recorded] = np.nan
    bitang[~recorded] = np.nan
    at = 7 * n + 2
    up_t = data[at : at + 3 * v].reshape(v, 3).copy() if flags & 2 else None
    up_b = data[at + 3 * v : at + 6 * v].reshape(v, 3).copy() if flags & 4 else None
    return LoopRun(tang, bitang, recorded, bool(data[7 * n] == 1), drawn, up_t, up_b, failure)


def _rss_kb(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/status", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0
