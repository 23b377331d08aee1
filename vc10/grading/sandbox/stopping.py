"""Stopping a grading run: SIGTERM, SIGINT and SIGHUP raised as :class:`Stopped` in the main
thread, the sandboxed children running now (:class:`Children`, so that a stop kills every one,
their whole groups), and the outcome a stopped submission gets (it is graded again next time).
And the other way round, a run that is paused: a child's time limit counts only the time its
watcher was running (:class:`RunningTime`), so Ctrl-Z and `fg` cost no student a timeout."""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from vc10.grading.feedback import setup as words
from vc10.grading.outcome import Outcome, Status

STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)


class Stopped(Exception):
    """The grader was asked to stop (SIGTERM, SIGINT or SIGHUP)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """Inside, SIGTERM, SIGINT and SIGHUP raise :class:`Stopped` in the main thread, so the
    caller can kill its children and write what it owes (a results.json saying "stopped")."""

    def handler(signum: int, _frame: object) -> None:
        for s in STOP_SIGNALS:  # once: the clean-up itself is not interrupted again
            signal.signal(s, signal.SIG_IGN)
        raise Stopped(signum)

    old = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


class Children:
    """The sandboxed children running now, so that a stop can kill every one (their groups)."""

    def __init__(self) -> None:
        self._procs: set[Any] = set()
        self._lock = threading.Lock()
        self.stopped: int | None = None  # the signal that stopped the run

    def add(self, proc: Any) -> None:
        with self._lock:
            if self.stopped is not None:
                kill_group(proc)
            self._procs.add(proc)

    def discard(self, proc: Any) -> None:
        with self._lock:
            self._procs.discard(proc)

    def stop(self, signum: int) -> None:
        with self._lock:
            self.stopped = signum
            for proc in self._procs:
                kill_group(proc)


def kill_group(child: Any) -> None:
    """SIGKILL to the child's whole group (it leads its own session: glslang with it)."""
    try:
        os.killpg(child.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        try:
            os.kill(child.pid, signal.SIGKILL)  # a forked child killed before its setsid
        except (ProcessLookupError, PermissionError):
            pass


def stopped_outcome(signum: int, elapsed: float = 0.0) -> Outcome:
    """A grade stopped by ``signum`` (its exit code 128 + it)."""
    name = signal.Signals(signum).name
    return Outcome(
        Status.STOPPED,
        words.stopped(name),
        elapsed=elapsed,
        signal=signum,
    )


class RunningTime:
    """A child's wall-clock limit, counted while its watcher runs. The watcher waits in steps
    of at most ``step`` seconds; a step that took much longer (the watcher was stopped: Ctrl-Z
    and `fg`, a debugger, a frozen container) counts as ``step`` plus a little, so a child that
    finished, or ran on, while its watcher was stopped is not then killed for lost time."""

    SLACK_S = 0.5  # what a step may overrun by on a busy machine and still count in full

    def __init__(self, limit_s: float, step: float = 1.0) -> None:
        self.left, self.step = limit_s, step
        self._last = time.monotonic()

    def next_wait(self) -> float:
        """How long the next step may wait."""
        return max(0.0, min(self.step, self.left))

    def spent(self) -> bool:
        """Count the time since the last call (or the start); True once the limit is used up."""
        now = time.monotonic()
        self.left -= min(now - self._last, self.step + self.SLACK_S)
        self._last = now
        return self.left <= 0
