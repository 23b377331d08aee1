"""The tangent task's page as the course page runs it: ``ex11.js`` a real ES module, in jsdom's DOM.

The course page loads ``ex11.js`` with ``<script type="module">``; :class:`NodeChild` does the
same in Node (``vm.SourceTextModule``): V8 decides what parses (``return`` at the top level,
``export``, ``import.meta``, HTML comments, duplicate top-level functions), what throws (temporal
dead zones, strict mode, an import of a missing export) and when top-level ``await`` goes on.
Its imports are the hand-in's own modules (the shader modules beside ``ex11.js``, their own fate
deciding whether the page runs at all), else the course's shaders as modules. The browser globals
are jsdom's, built from the course's ``index.html`` (``index.html`` here: the course's, less the
1.7 MB OBJ text that costs 0.7 s of parsing and that ``page.js``'s mesh loader never reads);
``page.js`` adds what jsdom has not: WebGL 1, OBJ.Mesh (vc10's decoded mesh), the first animation
frame, alert; ``@ungap/structured-clone`` gives ``structuredClone`` (docs/grading.md lists why each).

jsdom's realm is not a sandbox (its objects are Node's: a student's code can reach ``process``),
so Node runs under its permission model: it reads only the files it starts with and has no
network, child process, worker, add-on or inspector (Node 25 or later: ``--allow-net`` is absent
before); the watchdog of :class:`vc10.grading.sandbox.pageloop.V8Child` holds it to its time and
resident memory. Where no such Node or no jsdom is found, :func:`page_child` gives mini-racer's
child (the file as a function body, ``page.js``'s own globals) and the grade says so.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
from pathlib import Path

from vc10.core.jsmodule import decode
from vc10.exercise.model import JSTask
from vc10.grading.sandbox.jsdombundle import BUNDLE_RSS_MB, LOADER, NODE_FLAGS, PageBundle, find_bundle, node_versions
from vc10.grading.sandbox.pageloop import LoopFailure, LoopRun, V8Child
from vc10.grading.sandbox.pagescript import PAGE_JS, SOURCE, Program

HARNESS = Path(__file__).with_name("modulepage.mjs")
INDEX_HTML = Path(__file__).with_name("index.html")
NODE_MAJOR = 25  # the first Node whose permission model holds the network (--allow-net)
MAX_MODULES = 64  # a hand-in's JavaScript files offered to its imports
NO_NODE = (
    "no Node.js 25 or later with jsdom was found (Playwright's own Node, VC10_NODE, or node on PATH; "
    "npm ci for jsdom), so the file ran as the body of a strict async function with vc10's own "
    "browser globals, not as the page's module"
)


def _major(node: str) -> int:
    """Node's major version (0: not a Node); a timeout is raised (:func:`node_versions`)."""
    m = re.match(r"v(\d+)\.", node_versions(node))
    return int(m.group(1)) if m else 0


def node_path() -> str | None:
    """A Node whose permission model holds the network: ``VC10_NODE``, else Playwright's own
    (the autograder installs Playwright for Chromium), else ``node`` on PATH."""
    found = [os.environ.get("VC10_NODE")]
    spec = importlib.util.find_spec("playwright")
    if spec is not None and spec.origin:
        found.append(str(Path(spec.origin).parent / "driver" / "node"))
    found.append(shutil.which("node"))
    for n in found:
        try:
            if n and Path(n).is_file() and _major(n) >= NODE_MAJOR:
                return n
        except subprocess.TimeoutExpired:
            continue
    return None


def node_modules(gl_matrix: Path) -> Path | None:
    """The npm folder gl-matrix came from, where jsdom and @ungap/structured-clone lie beside it:
    ``gl_matrix``'s own, else (the grading child has a copy of gl-matrix in its scratch folder)
    the one vc10 finds gl-matrix in; None where this account cannot read it."""
    from vc10.browser.glmatrix import gl_matrix_path, has_page_globals

    found = gl_matrix_path()
    for path in (gl_matrix, found) if found is not None else (gl_matrix,):
        folder = next((f for f in path.resolve().parents if f.name == "node_modules"), None)
        if folder is not None and has_page_globals(folder):
            return folder
    return None


class NodeChild(V8Child):
    """:class:`V8Child`'s protocol, limits and watchdog, run by Node and ``modulepage.mjs``."""

    modules = True
    base_rss_mb = 256  # Node, jsdom and its DOM: 120 MB at rest; the mesh and its arrays
    startup_s = 60.0  # loading jsdom and the DOM (1 s; far more on a busy machine) before the request

    def __init__(self, gl_matrix: Path, node: str, npm: Path, bundle: PageBundle | None = None) -> None:
        self.node, self.npm, self.bundle = node, npm, bundle
        if bundle is not None:  # the bundle's source and code cache stay resident: the student's room is kept
            self.base_rss_mb = NodeChild.base_rss_mb + BUNDLE_RSS_MB
        super().__init__(gl_matrix)

    def _command(self) -> list[str]:
        reads = [HARNESS, self.npm, self.gl_matrix, PAGE_JS, INDEX_HTML]
        made = [self.bundle.script, self.bundle.code_cache] if self.bundle is not None else []
        return [
            self.node,
            *NODE_FLAGS,  # the code cache's (made with the same)
            "--permission",
            *(f"--allow-fs-read={p.resolve()}" for p in [*reads, LOADER, *made]),
            str(HARNESS),
            *(str(p.resolve()) for p in reads[1:]),
            self.mesh_name,
            self.page_name,
            SOURCE,
            *(str(p.resolve()) for p in made),
        ]

    def _request(self, program: Program, mesh_js: Path, timeout_s: float, memory_mb: int) -> dict:
        req = super()._request(program, mesh_js, timeout_s, memory_mb)
        req.update(mesh=mesh_js.read_text(encoding="ascii"), module=program.module, modules=dict(program.imports))
        return req

    def _outcome(self, out: bytes, err: bytes, program: Program) -> LoopRun:
        if not out.startswith(b"OK") and re.search(rb"heap out of memory|Reached heap limit", err):
            raise LoopFailure("memory")
        return super()._outcome(out, err, program)


def page_child(gl_matrix: Path, cache_root: Path | None = None) -> V8Child:
    """The page's child: Node with jsdom where both are here (jsdom from its bundle in vc10's disk
    cache ``cache_root`` where the grading parent made one), else mini-racer's (:data:`NO_NODE`)."""
    node, npm = node_path(), node_modules(gl_matrix)
    if not node or not npm:
        return V8Child(gl_matrix)
    return NodeChild(gl_matrix, node, npm, find_bundle(cache_root, node, npm))


def _course_module(name: str, glsl: str | None = None) -> str:
    from importlib.resources import files

    text = glsl if glsl is not None else (files("vc10._shaders") / name).read_text(encoding="utf-8")
    return "export default " + _js_string(text) + ";\n"


def _js_string(text: str) -> str:
    import json

    return json.dumps(text, ensure_ascii=True)


def page_modules(js: JSTask, js_file: Path | None = None, fragment: str | None = None) -> tuple[tuple[str, str], ...]:
    """What the page's imports can load (URL path -> source): the JavaScript files of the hand-in's
    folder around ``js_file`` as the browser decodes them, else vc10's copies of the course's
    shaders the exercise names (``js.page_modules``; ``fragment``: the hand-in's GLSL where its
    module is not there)."""
    found: dict[str, str] = {}
    if js_file is not None:
        root = js_file.parent
        files = sorted(p for p in root.rglob("*") if p.suffix in (".js", ".mjs") and "node_modules" not in p.parts)
        for p in files[:MAX_MODULES]:
            try:
                if p.is_file() and p.resolve().is_relative_to(root.resolve()) and p.stat().st_size <= 1 << 20:
                    found["/" + p.relative_to(root).as_posix()] = decode(p.read_bytes())
            except OSError:
                continue
    for path, name in js.page_modules:
        if path not in found:
            found[path] = _course_module(name, fragment if path == js.fragment_module else None)
    return tuple(sorted(found.items()))
