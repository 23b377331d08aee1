"""The page decides: a shader the course page cannot compile or link earns no shader task.

The grading child judges with vc10's own rules (:mod:`vc10.grading.webgl`) and sends the GLSL
strings the page would hand WebGL (``Outcome.page_shaders``); where Chromium is installed,
the parent compiles them with the browser's own WebGL (:mod:`vc10.browser.webglcheck`), whose
verdict replaces the rules' (``Outcome.webgl.judge`` says which judged). A verdict the
browser gave once is kept on disk and never asked again (:mod:`vc10.browser.verdicts`). A batch
keeps one browser for every hand-in; a single grade starts it beside its child, unless the same
bytes were graded before. Playwright's sync API stays
on the thread that started it, so the browser lives on one worker thread of its own.
"""

from __future__ import annotations

import importlib.util
import threading
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import asdict
from pathlib import Path
from typing import Any

from vc10.browser.verdicts import COMPILE_SCRIPT, PageCompile, VerdictCache, browser_build, read_verdict
from vc10.errors import Diagnostic
from vc10.grading import feedback
from vc10.grading.outcome import Outcome

NO_BROWSER = "no Chromium or Playwright here, so vc10's rules judged (apt-get install chromium; pip install playwright)"
COMPILE_TIMEOUT_S = 60.0  # a compile, or the browser's start before the first one


def browser_available() -> bool:
    """Chromium and Playwright are both here (the autograder zip installs them)."""
    from vc10.browser.chromium import chromium_path

    return chromium_path() is not None and importlib.util.find_spec("playwright") is not None


class BrowserJudge:
    """The browser's WebGL compiler on a worker thread of its own, and its verdicts on disk.

    ``cache``: vc10's cache folder, where the browser's verdicts are kept by the exact shader
    pair (:mod:`vc10.browser.verdicts`): a pair found there is answered without the browser.
    ``start``: launch it now (beside the grade's child, its GPU process warmed); otherwise at the
    first pair the cache does not hold. ``launches`` counts the browsers this judge started."""

    def __init__(self, executable: str | None = None, cache: Path | None = None, start: bool = True) -> None:
        from vc10.browser.chromium import chromium_path

        self._exe = executable or chromium_path()
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="vc10-webgl")
        self._compiler: Future[Any] | None = None
        self.verdicts: VerdictCache | None = None
        if cache is not None and self._exe is not None:
            try:
                self.verdicts = VerdictCache(cache, browser_build(self._exe), COMPILE_SCRIPT)
            except OSError:  # the executable cannot be read: no cache, the browser says why
                pass
        self.launches = 0
        self._lock = threading.Lock()
        if start:
            self.start()

    def knows(self, digest: str | None) -> bool:
        """A hand-in with these bytes (:func:`vc10.browser.verdicts.hand_in_digest`) was judged
        before and its verdict is on disk: its grade needs no browser."""
        key = self.verdicts.hint(digest) if self.verdicts is not None and digest else None
        return key is not None and self.verdicts is not None and self.verdicts.has(key)

    def start(self) -> None:
        """The browser launched on the worker thread (once), its first WebGL context made."""
        with self._lock:  # a batch's jobs may both find a pair the cache lacks
            if self._compiler is None:
                self.launches += 1
                self._compiler = self._pool.submit(_warm_compiler, self._exe)

    def compile(self, vertex: str, fragment: str) -> PageCompile:
        """What the browser says of the pair (raises what the browser raised)."""
        said = self.verdicts.get(vertex, fragment) if self.verdicts is not None else None
        if said is not None:
            return read_verdict(said)
        self.start()
        compiler = self._compiler
        assert compiler is not None
        verdict: PageCompile = self._pool.submit(lambda: compiler.result().compile(vertex, fragment)).result(
            COMPILE_TIMEOUT_S
        )
        if self.verdicts is not None:
            self.verdicts.put(vertex, fragment, asdict(verdict))
        return verdict

    def remember(self, digest: str | None, vertex: str, fragment: str) -> None:
        """The hint that the hand-in with ``digest`` asks for this pair (its next grade starts no browser)."""
        if self.verdicts is not None and digest:
            self.verdicts.note_hint(digest, vertex, fragment)

    def close(self) -> None:
        compiler = self._compiler

        def stop() -> None:
            try:
                if compiler is not None:
                    compiler.result(COMPILE_TIMEOUT_S).close()
            except Exception:  # it never started: nothing to close
                pass

        try:
            self._pool.submit(stop).result(COMPILE_TIMEOUT_S)
        finally:
            self._pool.shutdown(wait=False)


def _warm_compiler(executable: str | None) -> Any:
    from vc10.browser.webglcheck import PageCompiler

    compiler = PageCompiler(executable)
    try:
        compiler.warm()
    except BaseException:  # the browser died at its start (a full disk, say): its scratch folder goes too
        compiler.close()
        raise
    return compiler


def judge_in_browser(outcome: Outcome, judge: BrowserJudge, hand_in: str | None = None) -> None:
    """The browser's verdict on the child's ``page_shaders`` in place of vc10's own rules'; where
    the browser cannot run, the rules' verdict stands and the checks say why. ``hand_in``: the
    hand-in's digest, remembered with the pair it asked for. A JavaScript test is touched by no
    shader verdict."""
    shaders = outcome.page_shaders
    if not outcome.graded or shaders is None:
        return
    web = outcome.webgl
    src = shaders.fragment
    try:
        verdict = judge.compile(shaders.vertex, src.text)
    except Exception as exc:
        web.checks.append(f"the browser's compiler could not run ({exc or type(exc).__name__}): vc10's rules decided")
        return
    judge.remember(hand_in, shaders.vertex, src.text)

    def where(line: int | None) -> int | None:
        return src.file_line(src.first_line + line - 1) if line else None

    if not verdict.vertex_ok:
        findings = [Diagnostic("the course's vertex shader", None, m) for _, m in verdict.errors]
    elif verdict.fragment_ok and not verdict.linked:
        findings = [Diagnostic(f"{src.label} with the course's vertex shader", None, m) for _, m in verdict.errors]
    else:
        findings = [Diagnostic(src.label, where(n), m) for n, m in verdict.errors]
    web.own_findings = web.refusals  # the rules' verdict, for the staff
    web.findings = findings + web.loops
    web.notes = web.notes + [
        f"{Diagnostic(src.label, where(n), m)} (a warning of the browser's)" for n, m in verdict.warnings
    ]
    web.judge = verdict.judge
    web.checks = ["compileShader and linkProgram with the course's vertex shader, as the page calls them"]
    web.alert = verdict.alert.split("\n")[0]
    if verdict.runs and outcome.compile_errors:
        # The page runs what vc10's renderer cannot compile: the grader's shortfall, never a 0.
        outcome.notes.append(feedback.RENDERER_STRICTER)
        for t in outcome.tasks:
            if not t.passed and not t.javascript:
                t.graders_fault = True
