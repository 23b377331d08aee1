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
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from typing import Any

from vc10.browser.chromium import launch

_COMPILE = """([vertex, fragment]) => {
  const gl = window.vc10gl || (window.vc10gl = document.createElement("canvas").getContext("webgl"));
  if (!gl || gl.isContextLost()) return {lost: true};
  const shader = (type, src) => {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    return [s, gl.getShaderParameter(s, gl.COMPILE_STATUS), gl.getShaderInfoLog(s) || ""];
  };
  const [vs, vOk, vLog] = shader(gl.VERTEX_SHADER, vertex);
  const [fs, fOk, fLog] = shader(gl.FRAGMENT_SHADER, fragment);
  let linked = false, linkLog = "";
  if (vOk && fOk) {
    const p = gl.createProgram();
    gl.attachShader(p, vs); gl.attachShader(p, fs); gl.linkProgram(p);
    linked = !!gl.getProgramParameter(p, gl.LINK_STATUS); linkLog = gl.getProgramInfoLog(p) || "";
    gl.deleteProgram(p);
  }
  gl.deleteShader(vs); gl.deleteShader(fs);
  return {vOk, vLog, fOk, fLog, linked, linkLog, version: gl.getParameter(gl.VERSION)};
}"""

_LOG_LINE = re.compile(r"^(ERROR|WARNING): \d+:(\d+): (.*)$")


@dataclass
class PageCompile:
    """What the page's ``initShaderProgram`` got: each shader's status and info log, the link's."""

    vertex_ok: bool
    vertex_log: str
    fragment_ok: bool
    fragment_log: str
    linked: bool
    link_log: str
    judge: str  # the browser, in words
    errors: list[tuple[int | None, str]] = field(default_factory=list)  # (GLSL line, message)
    warnings: list[tuple[int | None, str]] = field(default_factory=list)

    @property
    def runs(self) -> bool:
        return self.vertex_ok and self.fragment_ok and self.linked

    @property
    def alert(self) -> str:
        """The page's alert for this program ('' where it compiles and links)."""
        if not self.vertex_ok:
            return f"An error occurred compiling the shaders: {self.vertex_log}"
        if not self.fragment_ok:
            return f"An error occurred compiling the shaders: {self.fragment_log}"
        if not self.linked:
            return f"Unable to initialize the shader program: {self.link_log}"
        return ""


def parse_log(log: str) -> tuple[list[tuple[int | None, str]], list[tuple[int | None, str]]]:
    """ANGLE's info log as (line, message) errors and warnings; a line without a place keeps None."""
    errors: list[tuple[int | None, str]] = []
    warnings: list[tuple[int | None, str]] = []
    for raw in log.replace("\x00", "").splitlines():
        raw = raw.strip()
        m = _LOG_LINE.match(raw)
        if m:
            (errors if m.group(1) == "ERROR" else warnings).append((int(m.group(2)), m.group(3).strip()))
        elif raw.startswith("ERROR:"):
            errors.append((None, raw.removeprefix("ERROR:").strip()))
        elif raw:
            (errors if raw.startswith(("error", "Error")) else warnings).append((None, raw))
    return errors, warnings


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
                out = page.evaluate(_COMPILE, [vertex, fragment])
            except Exception:
                out = {"lost": True}
            if not out.get("lost"):
                break
            self._page = None
        if out.get("lost"):
            raise RuntimeError("the browser lost its WebGL context twice while compiling the shader")
        judge = f"Chromium {self._browser.version}'s WebGL compiler"
        verdict = PageCompile(out["vOk"], out["vLog"], out["fOk"], out["fLog"], out["linked"], out["linkLog"], judge)
        log = verdict.fragment_log if verdict.vertex_ok else verdict.vertex_log
        verdict.errors, verdict.warnings = parse_log(log)
        if verdict.vertex_ok and verdict.fragment_ok and not verdict.linked:
            verdict.errors += [(None, m) for _, m in parse_log(verdict.link_log)[0]] or [(None, verdict.link_log)]
        return verdict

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
