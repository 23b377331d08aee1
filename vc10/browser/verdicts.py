"""The browser's compile verdicts kept on disk: a shader pair the browser judged is never asked again.

Starting Chromium and its GPU process is most of what the page's judge costs a grade (about a
second; ``docs/performance.md``), and the verdict is a function of the two GLSL strings and the
browser alone. An entry is keyed by the sha256 of the exact strings the page hands
``gl.shaderSource``, the compile script of :mod:`vc10.browser.webglcheck`, the browser's flags
and its build, and holds what the browser said (each status and info log, the judge in words);
the findings are read off the logs again on every use, so a newer vc10 reads an old entry as it
reads a fresh answer.

The build is the executable's identity on disk, read without starting it: its resolved path,
size, mtime and inode (an upgrade or reinstall writes new files: a new inode and mtime, and every
verdict is asked again). Entries live under ``<cache>/page-compile/`` (vc10's disk cache folder,
:func:`vc10.core.diskcache.default_root`), written atomically; a damaged or unreadable entry is a
miss, and an unwritable cache only means the browser is asked again.

A *hint* says that a hand-in's bytes were graded before and which entry their shaders found: the
grade that sees one starts no browser beside its child, and asks the browser only where the
entry it then looks up by the exact strings is not there after all.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vc10.core.atomic import write_atomic

FOLDER = "page-compile"
# What the page asks: its initShaderProgram, on one context kept for the next question.
COMPILE_SCRIPT = """([vertex, fragment]) => {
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
FIELDS = ("vertex_ok", "vertex_log", "fragment_ok", "fragment_log", "linked", "link_log", "judge")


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


def read_verdict(said: dict[str, Any]) -> PageCompile:
    """A :class:`PageCompile` from what the browser said (each status and log, the judge): the
    errors and warnings read off the logs, for a fresh answer and a cached one alike."""
    verdict = PageCompile(**{k: said[k] for k in FIELDS})
    log = verdict.fragment_log if verdict.vertex_ok else verdict.vertex_log
    verdict.errors, verdict.warnings = parse_log(log)
    if verdict.vertex_ok and verdict.fragment_ok and not verdict.linked:
        verdict.errors += [(None, m) for _, m in parse_log(verdict.link_log)[0]] or [(None, verdict.link_log)]
    return verdict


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


def browser_build(executable: str) -> str:
    """The browser's build as its files on disk say it (nothing is started): the resolved
    executable's path, size, mtime and inode."""
    real = os.path.realpath(executable)
    st = os.stat(real)
    return f"{real}:{st.st_size}:{st.st_mtime_ns}:{st.st_ino}"


class VerdictCache:
    """Browser verdicts by the exact shader pair, for one browser build and compile script."""

    def __init__(self, root: Path, build: str, script: str) -> None:
        self.folder = Path(root) / FOLDER
        self._salt = hashlib.sha256(f"vc10 page compile 1\0{build}\0{script}".encode()).hexdigest()
        self.hits = 0
        self.misses = 0

    def key(self, vertex: str, fragment: str) -> str:
        h = hashlib.sha256(self._salt.encode())
        for text in (vertex, fragment):
            data = text.encode("utf-8", errors="surrogatepass")
            h.update(len(data).to_bytes(8, "little") + data)
        return h.hexdigest()[:40]

    def get(self, vertex: str, fragment: str) -> dict[str, Any] | None:
        """What the browser said of this pair (the fields of ``FIELDS``), or None."""
        found = self._read(self.folder / f"{self.key(vertex, fragment)}.json")
        if found is None:
            self.misses += 1
        else:
            self.hits += 1
        return found

    def put(self, vertex: str, fragment: str, said: dict[str, Any]) -> None:
        key = self.key(vertex, fragment)
        entry = {"key": key, **{f: said[f] for f in FIELDS}}
        try:
            write_atomic(self.folder / f"{key}.json", json.dumps(entry))
        except OSError:
            pass  # a read-only or full cache: the browser is asked again next time

    def has(self, key: str) -> bool:
        return self._read(self.folder / f"{key}.json") is not None

    def hint(self, digest: str) -> str | None:
        """The entry key that the hand-in whose bytes have ``digest`` found last time."""
        try:
            key = (self.folder / f"hint-{self._hinted(digest)}").read_text(encoding="ascii").strip()
        except (OSError, UnicodeDecodeError):
            return None
        return key if len(key) == 40 and key.isalnum() else None

    def note_hint(self, digest: str, vertex: str, fragment: str) -> None:
        try:
            write_atomic(self.folder / f"hint-{self._hinted(digest)}", self.key(vertex, fragment))
        except OSError:
            pass

    def _hinted(self, digest: str) -> str:
        return hashlib.sha256(f"{self._salt}\0{digest}".encode()).hexdigest()[:40]

    def _read(self, path: Path) -> dict[str, Any] | None:
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(entry, dict) or entry.get("key") != path.stem:
            return None
        ok = all(isinstance(entry.get(f), bool) for f in ("vertex_ok", "fragment_ok", "linked"))
        if not ok or not all(isinstance(entry.get(f), str) for f in FIELDS[1::2] + ("judge",)):
            return None
        return {f: entry[f] for f in FIELDS}


def hand_in_digest(path: Path, limit: int = 8 << 20) -> str | None:
    """sha256 of a hand-in's bytes (a file, or a folder's files by relative path), or None where
    it cannot be read or passes ``limit`` bytes (its grade then starts the browser at once)."""
    h = hashlib.sha256()
    total = 0
    try:
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        for p in files:
            total += p.stat().st_size
            if total > limit:  # known before anything is read (a link to a large file among them)
                return None
            data = p.read_bytes()
            name = str(p.relative_to(path)) if p != path else p.name
            h.update(name.encode("utf-8", errors="surrogateescape") + b"\0" + len(data).to_bytes(8, "little") + data)
    except (OSError, ValueError):
        return None
    return h.hexdigest() if files else None
