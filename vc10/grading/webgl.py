"""Where a browser's WebGL 1 would reject GLSL that Mesa accepts.

vc10 compiles with Mesa, which is more permissive than WebGL 1 (GLSL ES 1.00 plus Appendix A's
restrictions). These checks read the source (comments stripped) and, where Debian's
``glslang-tools`` is installed, also run ``glslangValidator`` on it as GLSL ES 1.00. The result
says which checks ran, so "no findings" is never mistaken for "checked everything".
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from vc10.core.shaders import ShaderSource, blank_comments, comment_characters_blanked

_FOR = re.compile(r"\bfor\s*\(([^;]*);([^;]*);([^)]*)\)")


ENDLESS = "endless loop"
"""The word every finding of a loop that never ends carries: the grader credits no such task."""


def _never_ends(op: str, step: str) -> bool:
    """A for loop whose index moves away from its bound (or cannot step past ``!=``/``==``)."""
    up = "++" in step or re.search(r"\+=\s*[\d.]*[1-9]", step) is not None
    down = "--" in step or re.search(r"-=\s*[\d.]*[1-9]", step) is not None
    return (up and op in (">", ">=")) or (down and op in ("<", "<="))


@dataclass
class WebGLReport:
    findings: list[str] = field(default_factory=list)
    checks: list[str] = field(default_factory=list)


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


def check_webgl1(source: ShaderSource, glslang: bool = True, run: GlslangRun | None = None) -> WebGLReport:
    text = blank_comments(source.text)
    rep = WebGLReport(checks=["source rules (#version, texture(), in/out, while, for-loop form)"])
    where = lambda pos: f"{source.label}:{_line(text, pos, source)}"  # noqa: E731
    m = re.search(r"^\s*#\s*version\s+(\d+)(\s+es)?", text, re.M)
    if m and m.group(1) != "100":
        rep.findings.append(
            f"{where(m.start())}: `#version {m.group(1)}{m.group(2) or ''}`: WebGL 1 compiles "
            "GLSL ES 1.00 only; remove the line"
        )
    for m in re.finditer(r"\btexture\s*\(", text):
        rep.findings.append(
            f"{where(m.start())}: texture() is GLSL ES 3.00; WebGL 1 needs texture2D() or textureCube()"
        )
    for m in re.finditer(r"^\s*(in|out)\s+\w+\s+\w+\s*;", text, re.M):
        rep.findings.append(f"{where(m.start())}: `{m.group(1)}` declarations are GLSL ES 3.00; use varying")
    for m in re.finditer(r"\b(while|do)\b", text):
        rep.findings.append(
            f"{where(m.start())}: `{m.group(1)}` loops are not allowed in WebGL 1 (Appendix A): "
            "use a for loop with a constant bound"
        )
    for m in _FOR.finditer(text):
        init, cond, step = (p.strip() for p in m.groups())
        im = re.match(r"(int|float)\s+(\w+)\s*=", init)
        if not im:
            rep.findings.append(f"{where(m.start())}: the for loop must declare its index (`for (int i = 0; ...`)")
            continue
        idx = im.group(2)
        cm = re.match(rf"{idx}\s*(<=|>=|<|>|==|!=)\s*([\w.]+)$", cond)
        if not cm or not re.match(r"^[\d.]+$|^[A-Z_][A-Z0-9_]*$", cm.group(2)):
            rep.findings.append(
                f"{where(m.start())}: WebGL 1 needs `{idx} < constant` as the loop condition, not `{cond}`"
            )
        if not re.match(rf"^({idx}\s*(\+\+|--|[+-]=\s*[\d.]+)|(\+\+|--)\s*{idx})$", step):
            rep.findings.append(
                f"{where(m.start())}: WebGL 1 needs `{idx}++`, `{idx}--` or `{idx} += constant` "
                f"as the loop step, not `{step}`"
            )
        elif cm and _never_ends(cm.group(1), step):
            rep.findings.append(
                f"{where(m.start())}: {ENDLESS}: `for ({init}; {cond}; {step})` never reaches its "
                "bound; a browser would hang or lose the WebGL context (llvmpipe silently stops "
                "such loops, so the picture vc10 renders is not what a student sees)"
            )
    for m in re.finditer(r"\bwhile\s*\(\s*(true|1)\s*\)", text):
        rep.findings.append(
            f"{where(m.start())}: {ENDLESS}: `while ({m.group(1)})` never ends; a browser would "
            "hang or lose the WebGL context"
        )
    if run is None and glslang:
        run = start_glslang(source)
    if run is not None:
        rep.checks.append("glslangValidator (GLSL ES 1.00)")
        for line in run.output().splitlines():
            mm = re.match(r"ERROR: \d+:(\d+): (.*)", line)
            if mm:
                rep.findings.append(f"{source.label}:{source.file_line(int(mm.group(1)))}: glslang: {mm.group(2)}")
    else:
        rep.checks.append("glslangValidator not installed (apt-get install glslang-tools): skipped")
    return rep
