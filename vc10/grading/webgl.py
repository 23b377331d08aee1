"""What a browser's WebGL 1 would refuse of GLSL that Mesa accepts: vc10's own judge.

vc10 renders with Mesa, which is more permissive than WebGL 1 (GLSL ES 1.00 plus Appendix A's
restrictions). Where Chromium is installed, the browser's own compiler judges a hand-in
(:mod:`vc10.browser.webglcheck`, in the parent process); elsewhere these checks do: the rules of
:mod:`vc10.grading.webglrules` on the source (comments stripped) and, where Debian's
``glslang-tools`` is installed, ``glslangValidator`` on it as GLSL ES 1.00. The result says which
judge and which checks ran, so "no findings" is never mistaken for "checked everything".
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from vc10.core.glsltext import blank_comments
from vc10.core.shaders import ShaderSource, comment_characters_blanked
from vc10.errors import Diagnostic
from vc10.grading import webglrules
from vc10.grading.outcome import WebGLVerdict

_FOR = re.compile(r"\bfor\s*\(([^;]*);([^;]*);([^)]*)\)")


def _never_ends(op: str, step: str) -> bool:
    """A for loop whose index moves away from its bound (or cannot step past ``!=``/``==``)."""
    up = "++" in step or re.search(r"\+=\s*[\d.]*[1-9]", step) is not None
    down = "--" in step or re.search(r"-=\s*[\d.]*[1-9]", step) is not None
    return (up and op in (">", ">=")) or (down and op in ("<", "<="))


OWN_JUDGE = "vc10's own WebGL 1 rules"

# glslangValidator's errors that ANGLE, the browser's compiler, does not make (it warns).
GLSLANG_NOT_ANGLE = (
    r"consecutive underscores are reserved",  # a macro's name: ANGLE warns
    r"literal too big",  # an int past 32 bits: ANGLE warns, and reads it as vc10.core.angleints says
    r"compilation terminated",
)


def _line(text: str, pos: int, source: ShaderSource) -> int:
    return source.file_line(source.first_line + text.count("\n", 0, pos))


class GlslangRun:
    """``glslangValidator`` started on a shader (GLSL ES 1.00), to be read by :func:`check_webgl1`:
    the grader starts it first, so that it runs beside the renders."""

    def __init__(self, exe: str, source: ShaderSource) -> None:
        self.tmp = tempfile.mkdtemp(prefix="vc10-glslang-")
        path = Path(self.tmp) / "student.frag"
        body = source.text if re.search(r"^\s*#\s*version", source.text, re.M) else source.glsl()
        path.write_text(comment_characters_blanked(body), encoding="utf-8")
        self.proc = subprocess.Popen(
            [exe, str(path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, errors="replace"
        )
        self._out: str | None = None

    def output(self, timeout: float = 30) -> str:
        """What it printed (waited for once; its folder removed)."""
        if self._out is not None:
            return self._out
        try:
            out, _ = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, _ = self.proc.communicate()
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)
        self._out = out or ""
        return self._out


def start_glslang(source: ShaderSource) -> GlslangRun | None:
    """``glslangValidator`` running on ``source`` (None where it is not installed)."""
    exe = shutil.which("glslangValidator")
    return GlslangRun(exe, source) if exe else None


def check_webgl1(source: ShaderSource, glslang: bool = True, run: GlslangRun | None = None) -> WebGLVerdict:
    """vc10's own judge of what a browser's WebGL 1 compiles: :mod:`vc10.grading.webglrules`
    and, where installed, glslangValidator (less its disagreements with ANGLE)."""
    text = blank_comments(source.text)
    rep = WebGLVerdict(
        checks=["vc10's WebGL 1 rules (loops, indices, reserved names, GLSL ES 3.00 spellings, extensions)"],
        judge=OWN_JUDGE,
    )
    line = lambda pos: _line(text, pos, source)  # noqa: E731
    found: list[tuple[int, str]] = [f for rule in webglrules.RULES for f in rule(text)]
    for pos, message in sorted(found):
        rep.findings.append(Diagnostic(source.label, line(pos), message))
    rep.findings += _endless_loops(text, source)
    if run is None and glslang:
        run = start_glslang(source)
    if run is not None:
        rep.checks.append("glslangValidator (GLSL ES 1.00)")
        for out in run.output().splitlines():
            mm = re.match(r"ERROR: \d+:(\d+): (.*)", out)
            if mm and not any(re.search(p, mm.group(2)) for p in GLSLANG_NOT_ANGLE):
                rep.findings.append(
                    Diagnostic(source.label, source.file_line(int(mm.group(1))), f"glslang: {mm.group(2)}")
                )
    else:
        rep.checks.append("glslangValidator not installed (apt-get install glslang-tools): skipped")
    return rep


def _endless_loops(text: str, source: ShaderSource) -> list[Diagnostic]:
    """The loops that never end (``text``: the source, comments blanked): a browser would hang."""
    found = []
    for m in _FOR.finditer(text):
        init, cond, step = (p.strip() for p in m.groups())
        im = re.match(r"(?:int|float)\s+(\w+)\s*=", init)
        cm = re.match(rf"{im.group(1)}\s*(<=|>=|<|>|==|!=)", cond) if im else None
        if cm and _never_ends(cm.group(1), step):
            found.append(
                Diagnostic(
                    source.label,
                    _line(text, m.start(), source),
                    f"endless loop: `for ({init}; {cond}; {step})` never reaches its "
                    "bound; a browser would hang or lose the WebGL context (llvmpipe silently stops "
                    "such loops, so the picture vc10 renders is not what a student sees)",
                    endless=True,
                )
            )
    for m in re.finditer(r"\bwhile\s*\(\s*(true|1)\s*\)", text):
        found.append(
            Diagnostic(
                source.label,
                _line(text, m.start(), source),
                f"endless loop: `while ({m.group(1)})` never ends; a browser would hang or lose the WebGL context",
                endless=True,
            )
        )
    return found
