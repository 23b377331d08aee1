"""The course's own page as the oracle: what it hands WebGL, and the tangents it uploads.

The course page (``index.html``, ``ex11.js`` and the shader modules, EXERCISE.md) is loaded in
headless Chromium with a student's files in place of the page's own (their main JavaScript file
and ``shaders/fragmentShader.js``), gl-matrix 2.8.1 served for the CDN address the page names
(byte-identical to the npm file, so the page's integrity check passes), and the course's textures
and cube map where an exercise folder is given. A script that runs before the page's records
every string passed to ``gl.shaderSource`` and the data uploaded for ``aVertexTangent`` and
``aVertexBitangent``; the page's own errors and its alerts (a shader that does not compile) are
collected. vc10's readings of the same files
(``vc10.core.jsmodule``, ``vc10.grading.sandbox.pageloop``) are tested against this.
"""

from __future__ import annotations

import json
import mimetypes
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vc10.browser.chromium import launch

ORIGIN = "http://course.invalid"
GL_MATRIX_URL = "https://cdnjs.cloudflare.com/ajax/libs/gl-matrix/2.8.1/gl-matrix-min.js"
_HTML = {"Content-Type": "text/html"}

# Runs before the page's scripts. The result leaves by one POST whose functions are captured here,
# before any script of the student's could replace them; a page that hangs posts nothing. It is
# posted once the first animation frame after the page's upload of the tangents has run its every
# callback, the page's render among them: the page's ``requestAnimationFrame`` is wrapped to know
# which callbacks that frame holds (those asked for before it began, less those asked for by a
# callback of it, which are the next frame's) and the POST leaves in a microtask of the last one,
# after an error it threw was reported. Where an error comes before the upload, it is posted after
# the frame that follows the error, if the page has not uploaded by then. It holds the uploads,
# whether the page drew (``drawElements``) between the upload and the POST (``drew``: in its first
# frame, as ``vc10/grading/sandbox/page.js`` reads it, where the page uploads in ``main()`` and draws
# in ``render``), and the uncaught errors until then (vc10 keeps the first of its file's and its
# first frame's). QUIET (a run of the recorder alone, ``CoursePage.run(textures=False)``): the draw
# calls after the upload are recorded, not drawn.
_RECORDER = """
(() => {
  const stringify = JSON.stringify, post = window.fetch.bind(window), micro = window.queueMicrotask.bind(window);
  const raf = window.requestAnimationFrame.bind(window), caf = window.cancelAnimationFrame.bind(window);
  const later = window.setTimeout.bind(window);
  const rec = {shaders: [], tangents: null, bitangents: null, errors: [], drew: false};
  let uploaded = false, sent = false;
  const send = () => { if (!sent) { sent = true; post("/__vc10/result", {method: "POST", body: stringify(rec)}); } };
  const failed = () => { if (!uploaded) raf(() => later(() => { if (!uploaded) send(); }, 0)); };
  window.addEventListener("error", (e) => { rec.errors.push(String(e.message)); failed(); });
  window.addEventListener("unhandledrejection", (e) => { rec.errors.push(String(e.reason)); failed(); });
  // the page's frame callbacks: id -> the frame time of the callback that asked for it (null: asked
  // outside a frame); the ids of the watched frame still to run, once it has begun
  const asked = new Map();
  let running = null, watched = null;
  const ran = (id) => { asked.delete(id); if (watched !== null && watched.delete(id) && watched.size === 0) micro(send); };
  window.requestAnimationFrame = function requestAnimationFrame(cb) {
    if (typeof cb !== "function") return raf(cb);  // the browser's own TypeError
    const id = raf(function (t) {
      const outer = running; running = t;
      try { return cb.call(this, t); } finally { running = outer; ran(id); }
    });
    asked.set(id, running);
    return id;
  };
  window.cancelAnimationFrame = function cancelAnimationFrame(id) { caf(id); if (asked.has(id)) ran(id); };
  const watch = (t) => {  // the frame after the upload has begun: its callbacks are the ones asked before it
    watched = new Set([...asked].filter(([, at]) => at !== t).map(([id]) => id));
    if (watched.size === 0) micro(send);
  };
  const P = WebGLRenderingContext.prototype;
  const types = new WeakMap(), data = new WeakMap(), names = {};
  let bound = null;
  const wrap = (name, f) => { const orig = P[name]; P[name] = function (...args) { return f.call(this, orig, ...args); }; };
  wrap("createShader", function (orig, type) { const s = orig.call(this, type); types.set(s, type); return s; });
  wrap("shaderSource", function (orig, s, src) {
    rec.shaders.push({type: types.get(s) === this.FRAGMENT_SHADER ? "fragment" : "vertex", source: String(src)});
    return orig.call(this, s, src);
  });
  wrap("bindBuffer", function (orig, target, b) { if (target === this.ARRAY_BUFFER) bound = b; return orig.call(this, target, b); });
  wrap("bufferData", function (orig, target, d, usage) {
    if (target === this.ARRAY_BUFFER && bound && d && typeof d.length === "number") data.set(bound, Array.from(d));
    return orig.call(this, target, d, usage);
  });
  wrap("getAttribLocation", function (orig, p, name) { const l = orig.call(this, p, name); names[l] = name; return l; });
  wrap("vertexAttribPointer", function (orig, loc, ...rest) {
    const name = names[loc];
    if (uploaded) return orig.call(this, loc, ...rest);  // the first upload is the page's (page.js keeps the same)
    if (name === "aVertexTangent") rec.tangents = data.get(bound) || null;
    if (name === "aVertexBitangent") {
      rec.bitangents = data.get(bound) || null; uploaded = true;
      raf(watch);  // asked for now, inside main(): before the page's render is asked for
    }
    return orig.call(this, loc, ...rest);
  });
  wrap("drawElements", function (orig, ...args) {
    if (!uploaded) return orig.call(this, ...args);
    rec.drew = true;
    if (!QUIET) return orig.call(this, ...args);
  });
  wrap("drawArrays", function (orig, ...args) { if (!(uploaded && QUIET)) return orig.call(this, ...args); });
})();
"""


@dataclass
class PageRun:
    """What the course page did with a student's files."""

    fragment_sources: list[str] = field(default_factory=list)  # what gl.shaderSource received
    tangents: list[float] | None = None  # the per-vertex data uploaded for aVertexTangent
    bitangents: list[float] | None = None
    errors: list[str] = field(default_factory=list)  # uncaught exceptions of the page
    alerts: list[str] = field(default_factory=list)  # what the page's alert() showed (a shader that fails)
    hung: bool = False  # no result in time: the page did not upload, or never ran a frame after it
    drew: bool = False  # the page called drawElements between its upload and the result (its first frame)
    served: list[str] = field(default_factory=list)  # the files it asked for and was given, by their path in the page
    refused: list[str] = field(default_factory=list)  # the files it asked for and got a 404 for
    kept: bool = False  # run in the page an earlier run left (CoursePage's ``keep``), not a new context

    def recorded(self) -> tuple[object, ...]:
        """What the recorder and the page's dialogs said: every field but the files'."""
        return self.fragment_sources, self.tangents, self.bitangents, self.errors, self.alerts, self.hung, self.drew


class CoursePage:
    """One headless Chromium for many runs of the course page.

    ``keep`` (the default): a run that ended as a page ends (its result posted, no window
    opened) leaves its page for the next run of the same kind (``textures``), which navigates
    it to the page again: a new document in a renderer that stays warm, with the GPU process's
    SwiftShader and V8's compiled scripts: ``scripts/bench_coursepage.py`` measured a run's
    machine CPU 2.43 -> 1.32 s (0.54) and its wall 1.23 -> 0.77 s (0.63). Between the two runs
    the page is taken to an empty document of the page's own origin (the same site, so the same
    renderer: the run's document, its timers and its pending requests end there), ``window.name``
    is emptied and the origin's storage cleared (cookies, local and session storage, IndexedDB). What still differs from a
    new context is the tab's ``history.length``, which grows by two a run; neither the course's
    page nor any case here reads it. A run that hung, failed or opened a window closes its
    context, and the next run starts a new one. tests/test_page_semantics.py holds a kept page's
    result equal to a new browser's after a run that left state of each kind behind."""

    def __init__(
        self, page_dir: Path, assets: Path | None = None, executable: str | None = None, keep: bool = True
    ) -> None:
        self.page_dir, self.assets, self.keep = page_dir, assets, keep
        self._pw, self._browser, self._gl_matrix = launch("the course page", executable)
        self._kept: dict[bool, tuple[Any, Any]] = {}  # textures -> (context, page) of the last run that ended

    def close(self) -> None:
        self._browser.close()
        self._pw.stop()

    def __enter__(self) -> CoursePage:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _file(self, rel: str, overrides: dict[str, bytes], textures: bool = True) -> bytes | None:
        """An override's bytes, else the page's or (``textures``) the assets' file. (A route's
        ``path=`` would cost the same: Playwright's Python client reads the file and sends it
        base64-encoded as it sends ``body=``; the page stays on its own origin, which a server on
        127.0.0.1, a secure context, would not be.)"""
        if rel in overrides:
            return overrides[rel]
        for root in (self.page_dir, self.assets if textures else None):
            if root is not None and (root / rel).is_file() and (root / rel).resolve().is_relative_to(root.resolve()):
                return (root / rel).read_bytes()
        return None

    def _page(self, textures: bool) -> tuple[Any, Any, bool]:
        """The kept context and page for runs of this kind (and True), else new ones with the recorder."""
        if textures in self._kept:
            return (*self._kept.pop(textures), True)
        context = self._browser.new_context(viewport={"width": 1200, "height": 900})
        page = context.new_page()
        page.add_init_script(_RECORDER.replace("QUIET", "false" if textures else "true"))
        return context, page, False

    def _keep(self, textures: bool, context: Any, page: Any) -> bool:
        """``page`` made ready for the next run and kept: its document ended, ``window.name``
        emptied, its origin's storage cleared. False (kept not) where the run opened a window or a
        step fails (a page that hangs after its result: its renderer never commits the blank)."""
        if not self.keep or len(context.pages) != 1:
            return False
        blank = f"{ORIGIN}/__vc10/blank"

        def between(route: Any) -> None:  # registered last, so it answers before the run's route
            if route.request.url == blank:
                route.fulfill(status=200, body="", headers=_HTML)
            else:
                route.fulfill(status=404, body="")  # the old document's late requests

        try:
            page.route("**/*", between)
            page.goto(blank, wait_until="commit", timeout=5000)  # the same site: the same renderer
            page.unroute_all(behavior="ignoreErrors")
            page.evaluate("window.name = ''")
            cdp = context.new_cdp_session(page)
            cdp.send("Storage.clearDataForOrigin", {"origin": ORIGIN, "storageTypes": "all"})
            cdp.detach()
        except Exception:
            return False
        self._kept[textures] = (context, page)
        return True

    def run(self, overrides: dict[str, bytes], timeout_s: float = 20.0, textures: bool = True) -> PageRun:
        """The page with ``overrides`` (path in the page folder -> bytes) in place of its files.
        ``textures=False`` runs it for what the recorder records alone: the assets' files (its
        textures and cube map) are answered 404 and the draw calls after the upload are not
        drawn. The uploads are made within ``main()``, synchronously, and a texture's load only
        calls ``texImage2D`` (tests/test_page_semantics.py holds the two runs equal); it spares
        Chromium fetching and decoding 13 MB of images and SwiftShader its frames, about 1 s of
        CPU of a run's 3.5. The tangents and bitangents are the first upload's; the result is
        the recorder's one POST (:data:`_RECORDER`)."""
        out = PageRun()
        got: dict[str, str] = {}
        context, page, out.kept = self._page(textures)

        def serve(route: Any) -> None:
            url = route.request.url
            if url == f"{ORIGIN}/__vc10/result":
                got.setdefault("result", route.request.post_data)  # the recorder posts once
                route.fulfill(status=204, body="")
                return
            if url == GL_MATRIX_URL:
                route.fulfill(
                    status=200,
                    body=self._gl_matrix,
                    headers={"Content-Type": "text/javascript", "Access-Control-Allow-Origin": "*"},
                )
                return
            if not url.startswith(ORIGIN + "/"):
                route.fulfill(status=404, body="")
                return
            rel = url[len(ORIGIN) + 1 :].split("?")[0]
            body = self._file(rel, overrides, textures)
            if body is None:
                out.refused.append(rel)
                route.fulfill(status=404, body="")
                return
            out.served.append(rel)
            kind = "text/javascript" if rel.endswith((".js", ".mjs")) else mimetypes.guess_type(rel)[0]
            route.fulfill(status=200, body=body, headers={"Content-Type": kind or "application/octet-stream"})

        def alert(dialog: Any) -> None:
            out.alerts.append(dialog.message)
            dialog.dismiss()

        ended = False
        try:
            page.on("dialog", alert)
            page.route("**/*", serve)
            page.goto(f"{ORIGIN}/index.html", wait_until="commit")
            waited = 0.0
            while "result" not in got and waited < timeout_s:
                page.wait_for_timeout(50)  # client-side: returns even while the page's script hangs
                waited += 0.05
            if "result" not in got:
                out.hung = True
            else:
                rec = json.loads(got["result"])
                out.fragment_sources = [s["source"] for s in rec["shaders"] if s["type"] == "fragment"]
                out.tangents, out.bitangents, out.errors = rec["tangents"], rec["bitangents"], rec["errors"]
                out.drew = rec["drew"]
                page.remove_listener("dialog", alert)  # a dialog after the result is not this run's
                ended = self._keep(textures, context, page)
        finally:
            if not ended:  # a page that hangs, a run that failed or was not kept: nothing of it is used again
                try:
                    context.close()
                except Exception:
                    pass
        return out
