"""Grade one submission in a child process with a wall-clock and a memory limit.

The parent never compiles or renders student code itself: a shader that loops for ever, blocks
llvmpipe inside ``finish()``, exhausts memory or crashes the driver takes the child down, and the
parent still writes a valid results.json saying what happened. (llvmpipe also stops any shader
invocation after 65,535 loop iterations, silently; only the time limit catches a heavy draw.)

Child: ``python -m vc10.grading.child REQUEST.json`` writes ``RESULT.json`` beside it; ``vc10
grade`` starts ``... child --wait`` first and hands it the request when it has one
(:class:`Prestart`); a batch forks it from a warm server (:class:`Forker`). This module knows how
to start, limit, wait for and class a child; what the child does is ``CHILD``'s (named, as a
process names the module it runs, never imported here).
"""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vc10.grading.outcome import RESULT_FILE, Outcome, Status
from vc10.grading.sandbox.accounts import sandbox_user
from vc10.grading.sandbox.faults import PHASE_FILE, failed_outcome, timed_out
from vc10.grading.sandbox.memory import MemoryWatch, Usage
from vc10.grading.sandbox.phase import read_phase
from vc10.grading.sandbox.stopping import (
    Children,
    RunningTime,
    kill_group,
    stopped_outcome,
)


def limits(data_mb: int, user: tuple[int, int] | None = None, session: bool = True):
    """The child's own start: its session, its account, and RLIMIT_DATA at ``data_mb`` as a
    backstop only (:func:`backstop_mb`: far above what the parent watches, for a burst faster
    than its samples); the measure of a grade's memory is :mod:`vc10.grading.sandbox.memory`'s."""

    def apply() -> None:
        if session:  # a prestarted child leads its session from its start
            os.setsid()
        if user is not None:  # drop root before anything of the student's is read
            os.setgroups([])
            os.setgid(user[1])
            os.setuid(user[0])
        if data_mb > 0:
            # RLIMIT_DATA, not RLIMIT_AS: V8 (the JavaScript task) reserves a large address-space
            # cage up front and aborts under RLIMIT_AS. The hard limit leaves V8 the address space
            # it reserves (not uses) at start-up; V8's child raises its soft limit to it.
            limit = data_mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_DATA, (limit, limit + V8_RESERVE_MB * 1024 * 1024))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))

    return apply


V8_RESERVE_MB = 1024
"""Extra data-segment room for V8's start-up reservations (it aborts under 768 MB, touching a
fraction of it); what the student's JavaScript may use is V8's own heap limit (rubric)."""

BACKSTOP_FACTOR = 4
"""RLIMIT_DATA at this many times the watched limit: the data segment counts address space that
llvmpipe reserves per thread and never touches (measured on the course's assets over the corpus:
up to 450 MB at 2 threads and 900 MB at 16, for grades resident at up to 360 and 570 MB), so it stands only against a burst
the parent's samples would miss."""


def backstop_mb(memory_mb: int) -> int:
    return BACKSTOP_FACTOR * memory_mb if memory_mb > 0 else 0


@dataclass(frozen=True)
class ChildLimits:
    """What a grading child may use: ``timeout_s`` of wall-clock time, ``memory_mb`` of private
    resident memory over all its processes (0: unlimited), of which the student's own code is
    owed ``student_mb`` (a stop in its phase with less left to it is the grader's), and
    ``llvmpipe_threads`` rasterizer threads, whatever the machine's cores (Mesa starts one per
    core it sees, up to 32, and a container with a CPU quota sees the host's): the rubric's."""

    timeout_s: float
    memory_mb: int
    student_mb: int
    llvmpipe_threads: int


def _interpreter_env(env: dict[str, str]) -> dict[str, str]:
    """A new grading interpreter's environment: ``env`` over this one's, with one OpenBLAS
    thread unless the caller chose a number (numpy's import starts a pool of them that spins
    for about 0.1 s of CPU beside the import, taken from the parent and the V8 child; the grader
    multiplies nothing larger than 4x4 matrices). The fork server sets the same for its own."""
    return {"OPENBLAS_NUM_THREADS": "1", **os.environ, **env}


CHILD = "vc10.grading.child"
"""The module a sandboxed child runs (``python -m``)."""


class _Spawned:
    """A child started as a new interpreter (``python -m vc10.grading.child``): a single ``grade``."""

    def __init__(self, req_path: Path, env: dict[str, str], data_mb: int, ids: tuple[int, int] | None) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", CHILD, str(req_path)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=_interpreter_env(env),
            # in its scratch folder: `-m` puts the working folder first on sys.path, and a vc10
            # source tree (or a student's `vc10/`) there would be imported instead of the installed one
            cwd=str(req_path.parent),
            preexec_fn=limits(data_mb, ids),
        )
        self.pid = self.proc.pid
        self.err = ""

    def wait(self, timeout: float | None) -> bool:
        """True when it ended within ``timeout`` (:class:`RunningTime`: a stop of this process
        does not count)."""
        budget = RunningTime(timeout) if timeout is not None else None
        while True:
            try:
                out, err = self.proc.communicate(timeout=budget.next_wait() if budget else None)
                break
            except subprocess.TimeoutExpired:
                if budget is not None and budget.spent():
                    return False
        self.err = err or out
        return True

    def alive(self) -> bool:
        return self.proc.poll() is None

    def reap(self) -> None:
        self.proc.communicate()

    @property
    def returncode(self) -> int:
        return int(self.proc.returncode)


GRADER_MODULES = (
    "vc10.grading.sandbox.process",
    "vc10.grading.child",
    "vc10.grading.grader",
    "vc10.grading.webgl",
    "vc10.compare.artifacts",
    "vc10.grading.checks.phong",
    "vc10.grading.checks.texture",
    "vc10.grading.checks.normalmap",
    "vc10.grading.checks.reflection",
    "vc10.grading.checks.tangents",
    "vc10.grading.presets",
    "vc10.exercise.load",
    "vc10.core.context",
    "glcontext.egl",
    "numpy.random",
    "numpy.ma",
    "ctypes.util",
    "importlib.readers",  # on 3.11 with importlib.resources.readers
    "encodings.ascii",
    "vc10._shaders",
)
"""What a warm child imports (the fork server before it forks; a prestarted child once its V8
child is on its way): the grader and what it imports on the way, and what every grade imported
later (the context's module and EGL's library lookup, the probes' random cases, numpy's masked
arrays, the shaders' package as a resource, the codec of the mesh's text)."""

FORK_SERVER_MODULES = (
    *GRADER_MODULES,
    "PIL.Image",
    "PIL.BmpImagePlugin",  # the five formats Pillow loads first when it saves to a stream
    "PIL.GifImagePlugin",
    "PIL.JpegImagePlugin",
    "PIL.PpmImagePlugin",
    "PIL.PngImagePlugin",
    "encodings.cp437",
    "vc10._assets",
    "argparse",  # multiprocessing runs the main module of the parent, vc10.cli, again in each child
    "pkgutil",
    "vc10.grading.sandbox.forkwarm",  # last: the page's Node found once for every child
)
"""What a batch's fork server imports: the grader's modules, what a batch's children import
besides (Pillow for the overview's thumbnails, a zip's names' codec, vc10's own scene, what
multiprocessing's re-run of the parent's main module imports), then what every forked child would
find for itself (the page's Node and its version, :mod:`vc10.grading.sandbox.forkwarm`). Together
29 ms of CPU a child more than before the sixth round (33 ms before it). A single ``vc10 grade``'s
prestarted child imports :data:`GRADER_MODULES` alone: Pillow only where it writes a picture.
``tests/test_batch_imports.py`` grades a hand-in after importing these and fails on any module
imported after them."""


class Prestart:
    """A grading child started before its request exists: ``vc10 grade`` starts it first thing
    (before it parses its arguments), so its interpreter starts while the parent parses, reads
    the rubric and checks the set-up. It leads its own session from the start and reads nothing
    but one line from the parent, its request; like a forked child, it applies its limits and
    account itself before it starts anything else or reads anything of the student's
    (:func:`_prestarted_main`). ``work`` is its scratch folder, made here and empty. Its one
    owner is a ``with`` block, which at its end closes a child no run took and removes the
    scratch folder (a parse error, ``--help``, a grade that ends before its child runs, or after)."""

    def __init__(self) -> None:
        import tempfile

        self.work = Path(tempfile.mkdtemp(prefix="vc10-grade-"))
        self.proc: subprocess.Popen | None = subprocess.Popen(
            [sys.executable, "-m", CHILD, "--wait"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=_interpreter_env({}),
            cwd=str(self.work),  # as a spawned child's: nothing of vc10's or a student's on sys.path
            start_new_session=True,
        )

    def __enter__(self) -> Prestart:
        return self

    def __exit__(self, *_exc: object) -> None:
        import shutil

        self.close()
        shutil.rmtree(self.work, ignore_errors=True)

    def take(self) -> subprocess.Popen | None:
        """The waiting process, handed to the one run that uses it (None if taken or ended)."""
        proc, self.proc = self.proc, None
        return proc if proc is not None and proc.poll() is None else None

    def close(self) -> None:
        """End a child no run took (its stdin closed: it exits without reading anything)."""
        proc, self.proc = self.proc, None
        if proc is None:
            return
        try:
            proc.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()


class _Prestarted(_Spawned):
    """A :class:`Prestart`'s child, given its request: from here on it is a spawned child."""

    def __init__(
        self, proc: subprocess.Popen, req_path: Path, env: dict[str, str], data_mb: int, ids: tuple[int, int] | None
    ) -> None:
        assert proc.stdin is not None
        order = {"request": str(req_path), "env": env, "data_mb": data_mb, "ids": list(ids) if ids else None}
        proc.stdin.write(json.dumps(order) + "\n")
        proc.stdin.close()
        proc.stdin = None  # communicate() would flush the closed pipe
        self.proc = proc
        self.pid = proc.pid
        self.err = ""


class Forker:
    """Warm children for a batch: a fork server that has imported the grader (numpy, moderngl,
    vc10) once forks each sandboxed child, so a submission pays no interpreter start and no
    imports. The GL context is made after the fork, in the child; the child sets up its own
    session and limits before it reads anything of the student's. ``target(request_path, env,
    data_mb, ids)`` is the forked child's work (``vc10.grading.child.forked_main``)."""

    def __init__(self, target: Callable[[str, dict[str, str], int, tuple[int, int] | None], None]) -> None:
        self.target = target
        import multiprocessing
        import multiprocessing.forkserver

        self.mp = multiprocessing.get_context("forkserver")
        self.mp.set_forkserver_preload(list(FORK_SERVER_MODULES))
        self.lock = threading.Lock()
        # One BLAS thread in the server: a fork copies only the forking thread, and a thread
        # pool started at numpy's import would be left half there in every child.
        saved = os.environ.get("OPENBLAS_NUM_THREADS")
        os.environ["OPENBLAS_NUM_THREADS"] = "1"
        try:
            multiprocessing.forkserver.ensure_running()
        finally:
            if saved is None:
                del os.environ["OPENBLAS_NUM_THREADS"]
            else:
                os.environ["OPENBLAS_NUM_THREADS"] = saved


class _Forked:
    def __init__(
        self, forker: Forker, req_path: Path, env: dict[str, str], data_mb: int, ids: tuple[int, int] | None
    ) -> None:
        self.err_path = req_path.with_name("stderr.txt")
        with forker.lock:  # one start at a time through the fork server
            self.proc = forker.mp.Process(target=forker.target, args=(str(req_path), env, data_mb, ids), daemon=False)
            self.proc.start()
        self.pid = int(self.proc.pid or 0)
        self.err = ""

    def wait(self, timeout: float | None) -> bool:
        budget = RunningTime(timeout) if timeout is not None else None
        while True:
            self.proc.join(budget.next_wait() if budget else None)
            if self.proc.exitcode is not None:
                break
            if budget is not None and budget.spent():
                return False
        try:
            self.err = self.err_path.read_text(encoding="utf-8", errors="replace")[-4000:]
        except OSError:
            self.err = ""
        return True

    def alive(self) -> bool:
        return self.proc.exitcode is None

    def reap(self) -> None:
        self.proc.join()

    @property
    def returncode(self) -> int:
        return int(self.proc.exitcode if self.proc.exitcode is not None else -signal.SIGKILL)


def run_child(
    request: dict[str, Any],
    work: Path,
    limit: ChildLimits,
    children: Children | None = None,
    user: str | None = None,
    forker: Forker | None = None,
    prestart: Prestart | None = None,
) -> Outcome:
    """Run the child on ``request``; always returns its :class:`~vc10.grading.outcome.Outcome` (or raises
    :class:`Stopped`, with the child already killed). ``user`` runs it as that account (the
    grader must be root): the scratch folder becomes theirs, nothing else does. ``forker``
    forks it from a warm server instead of starting an interpreter; ``prestart`` hands the
    request to a child started (and importing) already. Its memory is watched from here
    (:class:`MemoryWatch`) and its peak is in the outcome's ``memory``."""
    work.mkdir(parents=True, exist_ok=True)
    ids = sandbox_user(user) if user else None
    env: dict[str, str] = {"LP_NUM_THREADS": str(limit.llvmpipe_threads)}
    if request.get("cache"):
        from vc10.core.diskcache import mesa_shader_cache_env

        env.update(mesa_shader_cache_env(Path(request["cache"])))
    if ids is not None:
        os.chown(work, *ids)
        env["HOME"] = str(work)  # the account's own home may not exist (nobody's does not)
    req_path = work / "request.json"
    req_path.write_text(json.dumps(request), encoding="utf-8")
    (work / RESULT_FILE).unlink(missing_ok=True)
    (work / PHASE_FILE).unlink(missing_ok=True)
    if ids is not None:
        os.chown(req_path, *ids)
    start = time.monotonic()
    child: _Spawned | _Forked
    waiting = prestart.take() if prestart is not None and forker is None else None
    data_mb = backstop_mb(limit.memory_mb)
    try:
        if forker is not None:
            child = _Forked(forker, req_path, env, data_mb, ids)
        elif waiting is not None:
            child = _Prestarted(waiting, req_path, env, data_mb, ids)
        else:
            child = _Spawned(req_path, env, data_mb, ids)
    except (PermissionError, subprocess.SubprocessError, OSError) as exc:
        return Outcome(
            Status.INFRASTRUCTURE,
            f"the sandboxed child could not start{f' as {user}' if user else ''} "
            f"({exc}); install vc10 where that account can read and run it",
        )
    if children is not None:
        children.add(child)
    watch = MemoryWatch(child.pid, limit.memory_mb, limit.student_mb, work / PHASE_FILE, lambda: kill_group(child))
    try:
        with watch:
            finished = child.wait(limit.timeout_s)
        if not finished:
            phase = read_phase(work / PHASE_FILE)  # before the kill: what was running at the limit
            kill_group(child)
            watch.kill_all()
            child.reap()
            late = timed_out(phase, limit.timeout_s)
            late.elapsed, late.memory = time.monotonic() - start, _peak(watch, limit)
            return late
    finally:
        if child.alive():  # Stopped (or anything else) raised while waiting: leave no orphan
            kill_group(child)
            child.reap()
        if children is not None:
            children.discard(child)
    return _ended(child, watch, limit, work, time.monotonic() - start, children)


def _ended(
    child: _Spawned | _Forked,
    watch: MemoryWatch,
    limit: ChildLimits,
    work: Path,
    elapsed: float,
    children: Children | None,
) -> Outcome:
    """The outcome of a child that ended within its time: stopped, over its memory, its
    result.json, or what its exit says (:func:`failed_outcome`); with the grade's memory."""
    if children is not None and children.stopped is not None:
        return stopped_outcome(children.stopped, elapsed)
    if watch.exceeded is not None:
        over = watch.exceeded
        status = Status.MEMORY if over.students() else Status.INFRASTRUCTURE
        return Outcome(status, over.message(), elapsed=elapsed, memory=_peak(watch, limit, over.usage))
    outcome = Outcome.read(work)
    if outcome is None:
        outcome = failed_outcome(child.err[-2000:], child.returncode, backstop_mb(limit.memory_mb), work, elapsed)
    outcome.elapsed, outcome.memory = elapsed, _peak(watch, limit)
    return outcome


def _peak(watch: MemoryWatch, limit: ChildLimits, usage: Usage | None = None) -> dict[str, Any]:
    """What the grade used at its peak (or at ``usage``, its stop), for results.json's
    ``extra_data`` (the staff's): private resident MB by process and each process's own peak,
    the grading process's data segment, the limit, and llvmpipe's threads as set and as seen
    running (0 for another driver)."""
    usage = usage or watch.peak
    out = {
        "peak_mb": round(usage.total_mb, 1),
        "by_process": {k: round(v, 1) for k, v in sorted(usage.by_process.items()) if v >= 0.05},
        "process_peaks_mb": {k: round(v, 1) for k, v in sorted(watch.process_peaks.items()) if v >= 0.05},
        "data_segment_peak_mb": round(watch.data_peak_mb, 1),
        "limit_mb": limit.memory_mb,
        "llvmpipe_threads": limit.llvmpipe_threads,
        "llvmpipe_threads_seen": watch.threads,
        # what one phase of the student's code made the grading process grow by, at most: a
        # correct hand-in's stays far below student_memory_mb (tests/test_same_grade.py)
        "student_phase_growth_mb": round(watch.student_growth_mb, 1),
    }
    if watch.failed:
        out["watch_failed"] = watch.failed
    return out
