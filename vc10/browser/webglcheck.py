"""The browser's own WebGL compiler as the judge of a hand-in's shaders.

The course page compiles the student's fragment shader with the course's vertex shader
(``initShaderProgram`` in ``ex11.js``: ``compileShader``, then ``linkProgram``) and, where either
fails, alerts the info log and draws nothing. :class:`PageCompiler` does exactly those calls on a
``webgl`` context of a page in headless Chromium (ANGLE, as the course's frames were made), one
browser for many hand-ins (``grade-batch`` keeps it running). Only GLSL strings reach it, the
ones vc10 read from the student's module (``tests/test_page_semantics.py`` holds that reading
against what the page hands ``gl.shaderSource``): no student JavaScript runs here.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from typing import Any

from vc10.browser.chromium import launch
from vc10.browser.verdicts import COMPILE_SCRIPT, PageCompile, read_verdict


class PageCompiler:
    """One headless Chromium whose WebGL compiles and links programs as the course page does."""

    def __init__(self, executable: str | None = None) -> None:
        # Chromium's scratch files in a folder of this object's, removed at close whatever
        # Chromium left there (on a full disk it leaves its profile behind).
        self._tmp = tempfile.mkdtemp(prefix="vc10-webgl-")
        try:
            env = {**os.environ, "TMPDIR": self._tmp}
            self._pw, self._browser, _ = launch("the browser's shader check", executable, env)
        except BaseException:
            shutil.rmtree(self._tmp, ignore_errors=True)
            raise
        self._page: Any = None

    def _fresh_page(self) -> Any:
        if self._page is not None:
            try:
                self._page.close()
            except Exception:
                pass
        page = self._browser.new_page()
        page.route(
            "http://vc10.invalid/**",
            lambda route: route.fulfill(status=200, content_type="text/html", body="<!doctype html><body></body>"),
        )
        page.goto("http://vc10.invalid/compile.html")
        self._page = page
        return page

    def compile(self, vertex: str, fragment: str) -> PageCompile:
        """``vertex`` and ``fragment`` compiled and linked as ``initShaderProgram`` does."""
        out: dict[str, Any] = {"lost": True}
        for _ in range(2):  # a context lost to an earlier shader gets one fresh page
            page = self._page or self._fresh_page()
            try:
                out = page.evaluate(COMPILE_SCRIPT, [vertex, fragment])
            except Exception:
                out = {"lost": True}
            if not out.get("lost"):
                break
            self._page = None
        if out.get("lost"):
            raise RuntimeError("the browser lost its WebGL context twice while compiling the shader")
        judge = f"Chromium {self._browser.version}'s WebGL compiler"
        return read_verdict(
            {
                "vertex_ok": out["vOk"],
                "vertex_log": out["vLog"],
                "fragment_ok": out["fOk"],
                "fragment_log": out["fLog"],
                "linked": out["linked"],
                "link_log": out["linkLog"],
                "judge": judge,
            }
        )

    def warm(self) -> None:
        """The page and its WebGL context made now (the GPU process starts with the first
        context: most of a first compile's time), while the grade's child runs."""
        page = self._page or self._fresh_page()
        try:
            page.evaluate(
                "() => { const c = document.createElement('canvas'); window.vc10gl = c.getContext('webgl'); }"
            )
        except Exception:
            self._page = None  # the first compile makes a fresh page

    def close(self) -> None:
        try:
            self._browser.close()
        finally:
            self._pw.stop()
            shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> PageCompiler:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
