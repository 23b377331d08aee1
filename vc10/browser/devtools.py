"""Chromium driven over its DevTools pipe directly: no Playwright driver between vc10 and the browser.

The compile check asks the browser one thing (:data:`vc10.browser.verdicts.COMPILE_SCRIPT` on a
blank page), which needs none of Playwright's machinery; its driver is a Node.js process of its
own, started before Chromium and talking to it for us, and on a two-core machine its start
competes with the grade's child (scripts/bench_browser_launch.py measures both ways of starting).
Here Chromium is spawned with ``--remote-debugging-pipe``: it reads DevTools Protocol messages
(JSON, each ended by a NUL byte) on its file descriptor 3 and writes its answers on 4.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import signal
import tempfile
import time
from typing import Any

from vc10.browser.chromium import CHROMIUM_ARGS

# Three processes fewer, none of which the compile needs: the omnibox's pop-up, a WebUI page
# that Chromium preloads into a renderer of its own though headless shows no omnibox; the spare
# renderer kept ready for a next navigation (there is none); the network service in the browser's
# process instead of a utility process (the page is about:blank: nothing is fetched). Together a
# quarter to a third of the browser's CPU time from its spawn to the first verdict (0.92 -> 0.62 s
# and 0.98 -> 0.76 s in two runs at load 9-13 on two cores; scripts/bench_browser_launch.py,
# docs/performance.md). Nothing of the GPU process, of ANGLE or of the page's WebGL changes: the
# verdicts on all 122 shaders of scripts/webgl_judges.py are those without them and Playwright's,
# field by field. One --disable-features and one --enable-features each (Chromium reads only the
# last of a switch given twice); tests/test_devtools.py counts the processes a launch starts.
FEWER_PROCESSES_ARGS = [
    "--disable-features=WebUIOmniboxPopup,WebUIOmniboxAimPopup,SpareRendererForSitePerProcess",
    "--enable-features=NetworkServiceInProcess2",
]

# Playwright's own defaults that keep a headless start short (no first-run work, no background
# services), and the flags the course's frames were made with (CHROMIUM_ARGS).
LAUNCH_ARGS = [
    "--headless",
    "--no-sandbox",  # as Playwright starts it (its chromiumSandbox default): the grade runs as root on Gradescope
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-default-apps",
    "--disable-extensions",
    "--disable-sync",
    "--disable-breakpad",
    "--metrics-recording-only",
    "--password-store=basic",
    "--use-mock-keychain",
    "--mute-audio",
    # No GPU compositing: the page shows nothing, and without it the first WebGL context does not
    # wait for the compositor's GPU set-up (0.6-1.1 s against 4.7-6.7 s on a loaded two-core
    # machine; scripts/bench_browser_launch.py), with the same verdicts.
    "--disable-gpu-compositing",
    *FEWER_PROCESSES_ARGS,
    *CHROMIUM_ARGS,
]


class BrowserGone(RuntimeError):
    """Chromium closed its pipe or did not answer in time."""


class DevToolsBrowser:
    """One headless Chromium and one page of it, spoken to over the DevTools pipe.

    ``pid``: the browser's process, whose id is its session's and process group's (its zygotes,
    GPU process, renderers and utility processes run in that group); ``profile``: its profile
    folder, removed at the close."""

    def __init__(
        self, executable: str, env: dict[str, str], timeout: float = 60.0, args: tuple[str, ...] | None = None
    ) -> None:
        self._timeout = timeout
        self._closed = False
        self.profile = tempfile.mkdtemp(prefix="vc10-devtools-", dir=env.get("TMPDIR"))
        to_chrome, self._out = _pipe_pair()
        self._in, from_chrome = _pipe_pair()
        try:
            null = os.open(os.devnull, os.O_RDWR)
            try:
                actions = [
                    (os.POSIX_SPAWN_DUP2, null, 0),
                    (os.POSIX_SPAWN_DUP2, null, 1),
                    (os.POSIX_SPAWN_DUP2, null, 2),
                    (os.POSIX_SPAWN_DUP2, to_chrome, 3),
                    (os.POSIX_SPAWN_DUP2, from_chrome, 4),
                ]
                argv = [
                    executable,
                    *(LAUNCH_ARGS if args is None else args),
                    "--remote-debugging-pipe",
                    f"--user-data-dir={self.profile}",
                ]
                # a session and process group of its own, so that close() kills its helpers with it
                self.pid = os.posix_spawn(executable, [*argv, "about:blank"], env, file_actions=actions, setsid=True)
            finally:
                os.close(null)
                os.close(to_chrome)
                os.close(from_chrome)
        except BaseException:
            os.close(self._out)
            os.close(self._in)
            shutil.rmtree(self.profile, ignore_errors=True)
            raise
        self._buffer = b""
        self._id = 0
        self._session: str | None = None
        try:
            self.version = str(self.call("Browser.getVersion")["product"]).rsplit("/", 1)[-1]
        except BaseException:
            self.close()
            raise

    def call(self, method: str, params: dict[str, Any] | None = None, session: str | None = None) -> Any:
        """One DevTools command's result (raises :class:`BrowserGone`, or RuntimeError for its error)."""
        self._id += 1
        message: dict[str, Any] = {"id": self._id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        data = json.dumps(message).encode() + b"\0"
        try:
            while data:
                data = data[os.write(self._out, data) :]
        except OSError as exc:
            raise BrowserGone(f"Chromium closed its DevTools pipe ({exc})") from None
        deadline = time.monotonic() + self._timeout
        while True:
            reply = self._next(deadline)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error'].get('message', reply['error'])}")
                return reply.get("result", {})

    def _next(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._in], [], [], left)[0]:
                raise BrowserGone(f"Chromium did not answer within {self._timeout:.0f} s")
            chunk = os.read(self._in, 1 << 16)
            if not chunk:
                raise BrowserGone("Chromium closed its DevTools pipe (it exited)")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        reply: dict[str, Any] = json.loads(raw)
        return reply

    def evaluate(self, expression: str) -> Any:
        """``expression``'s value on the page (a fresh page where none is open)."""
        if self._session is None:
            self._session = self._attach()
        out = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True}, self._session)
        if "exceptionDetails" in out:
            raise RuntimeError(out["exceptionDetails"].get("text", "the page threw"))
        return out.get("result", {}).get("value")

    def fresh_page(self) -> None:
        """The next evaluation on a new page (the old one closed): a new WebGL context."""
        old, self._session = self._session, None
        if old is not None:
            try:
                self.call("Target.closeTarget", {"targetId": self._target})
            except RuntimeError:
                pass

    def _attach(self) -> str:
        pages = [t for t in self.call("Target.getTargets")["targetInfos"] if t.get("type") == "page"]
        self._target = (
            pages[0]["targetId"] if pages else self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        )
        return str(self.call("Target.attachToTarget", {"targetId": self._target, "flatten": True})["sessionId"])

    def close(self) -> None:
        """Chromium and every process of its group killed at once, its profile removed.

        Nothing of the browser's is kept (vc10 keeps the verdicts itself, the profile is thrown
        away), so a graceful ``Browser.close`` only costs: Chromium's shutdown writes out the
        profile that the next line removes, and a grade waits for it (0.34 against 0.23 s of
        wall time, 0.74 against 0.68 s of CPU from the launch, medians of 10 interleaved starts on
        a loaded two-core machine; docs/performance.md). Once only: the group's id may be
        another's after the browser was reaped."""
        if self._closed:
            return
        self._closed = True
        try:
            os.killpg(self.pid, signal.SIGKILL)  # its group: zygotes, GPU process, renderers, utilities
        except (ProcessLookupError, PermissionError):
            pass
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:  # reaped already
            pass
        for fd in (self._in, self._out):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)


def _pipe_pair() -> tuple[int, int]:
    """A pipe whose ends are above 4 (so that the spawn's dup2 to 3 and 4 never meets itself)."""
    import fcntl

    r, w = os.pipe()
    try:
        return fcntl.fcntl(r, fcntl.F_DUPFD_CLOEXEC, 10), fcntl.fcntl(w, fcntl.F_DUPFD_CLOEXEC, 10)
    finally:
        os.close(r)
        os.close(w)
