"""Chromium over its DevTools pipe: the processes ``LAUNCH_ARGS`` starts, and none left after the close.

The launch's flags (``devtools.FEWER_PROCESSES_ARGS``) name Chromium features; a Chromium that
renamed one would start its process again without a word, so the processes are counted here from
``/proc`` (each one's ``--type``), and the close is held to leave none of them running.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import pytest

from vc10.browser.devtools import LAUNCH_ARGS, DevToolsBrowser

WARM = "(() => !!document.createElement('canvas').getContext('webgl'))()"


def _session(sid: int) -> dict[int, str]:
    """The running processes of session ``sid`` (zombies left out), each with its command line."""
    out = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            cmdline = Path(f"/proc/{entry}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:  # gone meanwhile
            continue
        if int(fields[3]) == sid and fields[0] != "Z":
            out[int(entry)] = cmdline
    return out


def _kind(cmdline: str) -> str:
    words = cmdline.split()
    kind = next((w.removeprefix("--type=") for w in words if w.startswith("--type=")), "browser")
    sub = next((w.removeprefix("--utility-sub-type=") for w in words if w.startswith("--utility-sub-type=")), "")
    return f"{kind} {sub}".strip()


@pytest.fixture()
def browser(chromium):
    """A browser whose scratch folder has a short path, as PageCompiler's has (a socket's path
    in it must fit 108 bytes: a worker's tmp_path does not)."""
    with tempfile.TemporaryDirectory(prefix="vc10-devtools-test-") as tmp:
        b = DevToolsBrowser(chromium, {**os.environ, "TMPDIR": tmp}, args=tuple(LAUNCH_ARGS))
        yield b
        b.close()


def test_the_launch_starts_one_renderer_and_no_network_process_or_browser_ui(browser):
    """A WebGL context made: the GPU process and one renderer (the page's); no spare renderer,
    no network service of its own, no preloaded pop-up of the omnibox (a ``browser_ui`` target)."""
    assert browser.evaluate(WARM) is True
    kinds = sorted(_kind(c) for c in _session(browser.pid).values())
    assert "browser" in kinds and "gpu-process" in kinds, kinds
    assert kinds.count("renderer") == 1, kinds
    assert not [k for k in kinds if "NetworkService" in k], kinds
    targets = browser.call("Target.getTargets", {"filter": [{}]})["targetInfos"]  # every type of target
    assert [t["type"] for t in targets if t["type"] != "tab"] == ["page"], targets


def test_the_close_leaves_no_process_of_the_browser_and_no_profile(browser):
    """The close kills the browser's group at once (no graceful shutdown: its profile is thrown
    away). The crash handlers start sessions of their own and end with their client."""
    assert browser.evaluate(WARM) is True
    pid, profile = browser.pid, Path(browser.profile)
    running = _session(pid)
    assert len(running) >= 4 and profile.is_dir(), running  # the browser, zygotes, GPU process, renderer
    browser.close()
    assert not profile.exists()
    end = time.monotonic() + 30.0  # a bound for a failure only: a killed process is gone once the kernel has run it
    while _session(pid) and time.monotonic() < end:
        time.sleep(0.01)
    assert _session(pid) == {}
