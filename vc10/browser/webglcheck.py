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

import json
import os
import shutil
import tempfile
import time
from typing import Any

from vc10.browser.chromium import INSTALL_HINT, BrowserUnavailable, chromium_path, launch
from vc10.browser.devtools import BrowserGone, DevToolsBrowser
from vc10.browser.verdicts import COMPILE_SCRIPT, PageCompile, read_verdict

LAUNCHERS = ("devtools", "playwright")
"""How the browser is started: over its DevTools pipe (:mod:`vc10.browser.devtools`, the
default: measured the quicker by scripts/bench_browser_launch.py, with the same verdicts), or
through Playwright's driver."""
_WARM = "(() => { window.vc10gl = document.createElement('canvas').getContext('webgl'); return !!window.vc10gl; })()"


def _remove(folder: str, within_s: float = 2.0) -> None:
    """``folder`` removed, again while it is still there: Chromium's helper processes outlive the
    browser's own by a moment and write into it (its scratch files on a full disk), so one
    ``rmtree`` can leave it behind."""
    end = time.monotonic() + within_s
    while True:
        shutil.rmtree(folder, ignore_errors=True)
        if not os.path.exists(folder) or time.monotonic() > end:
            return
        time.sleep(0.05)


class PageCompiler:
    """One headless Chromium whose WebGL compiles and links programs as the course page does."""

    def __init__(
        self, executable: str | None = None, launcher: str = "devtools", args: tuple[str, ...] | None = None
    ) -> None:
        """``args``: Chromium's flags over the DevTools pipe (default ``devtools.LAUNCH_ARGS``)."""
        # Chromium's scratch files in a folder of this object's, removed at close whatever
        # Chromium left there (on a full disk it leaves its profile behind).
        if launcher not in LAUNCHERS:
            raise ValueError(f"launcher {launcher!r}: one of {', '.join(LAUNCHERS)}")
        self._tmp = tempfile.mkdtemp(prefix="vc10-webgl-")
        try:
            env = {**os.environ, "TMPDIR": self._tmp}
            self._driver: _Driver = (
                _DevTools(executable, env, args) if launcher == "devtools" else _Playwright(executable, env)
            )
        except BaseException:
            _remove(self._tmp)
            raise

    def compile(self, vertex: str, fragment: str) -> PageCompile:
        """``vertex`` and ``fragment`` compiled and linked as ``initShaderProgram`` does."""
        out: dict[str, Any] = {"lost": True}
        for _ in range(2):  # a context lost to an earlier shader gets one fresh page
            try:
                out = self._driver.ask(vertex, fragment) or {"lost": True}
            except BrowserGone:
                raise
            except Exception:
                out = {"lost": True}
            if not out.get("lost"):
                break
            self._driver.fresh_page()
        if out.get("lost"):
            raise RuntimeError("the browser lost its WebGL context twice while compiling the shader")
        return read_verdict(
            {
                "vertex_ok": out["vOk"],
                "vertex_log": out["vLog"],
                "fragment_ok": out["fOk"],
                "fragment_log": out["fLog"],
                "linked": out["linked"],
                "link_log": out["linkLog"],
                "judge": f"Chromium {self._driver.version}'s WebGL compiler",
            }
        )

    def warm(self) -> None:
        """The page and its WebGL context made now (the GPU process starts with the first
        context: most of a first compile's time), while the grade's child runs."""
        try:
            self._driver.evaluate(_WARM)
        except BrowserGone:
            raise
        except Exception:
            self._driver.fresh_page()  # the first compile makes a fresh page

    def close(self) -> None:
        try:
            self._driver.close()
        finally:
            _remove(self._tmp)

    def __enter__(self) -> PageCompiler:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _Driver:
    version: str

    def evaluate(self, expression: str) -> Any:
        raise NotImplementedError

    def ask(self, vertex: str, fragment: str) -> Any:
        return self.evaluate(f"({COMPILE_SCRIPT})({json.dumps([vertex, fragment])})")

    def fresh_page(self) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError


class _DevTools(_Driver):
    def __init__(self, executable: str | None, env: dict[str, str], args: tuple[str, ...] | None) -> None:
        exe = executable or chromium_path()
        if exe is None:
            raise BrowserUnavailable(f"the browser's shader check needs Chromium: {INSTALL_HINT}")
        try:
            self._browser = DevToolsBrowser(exe, env, args=args)
        except (OSError, BrowserGone) as exc:
            raise BrowserUnavailable(f"Chromium ({exe}) did not start: {exc}") from None
        self.version = self._browser.version

    def evaluate(self, expression: str) -> Any:
        return self._browser.evaluate(expression)

    def fresh_page(self) -> None:
        self._browser.fresh_page()

    def close(self) -> None:
        self._browser.close()


class _Playwright(_Driver):
    def __init__(self, executable: str | None, env: dict[str, str]) -> None:
        self._pw, self._browser, _ = launch("the browser's shader check", executable, env)
        self.version = str(self._browser.version)
        self._page: Any = None

    def _open(self) -> Any:
        if self._page is None:
            page = self._browser.new_page()
            page.route(
                "http://vc10.invalid/**",
                lambda route: route.fulfill(status=200, content_type="text/html", body="<!doctype html><body></body>"),
            )
            page.goto("http://vc10.invalid/compile.html")
            self._page = page
        return self._page

    def evaluate(self, expression: str) -> Any:
        return self._open().evaluate(expression)

    def ask(self, vertex: str, fragment: str) -> Any:
        return self._open().evaluate(COMPILE_SCRIPT, [vertex, fragment])

    def fresh_page(self) -> None:
        if self._page is not None:
            try:
                self._page.close()
            except Exception:
                pass
        self._page = None

    def close(self) -> None:
        try:
            self._browser.close()
        finally:
            self._pw.stop()
