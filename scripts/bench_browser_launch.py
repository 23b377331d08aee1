#!/usr/bin/env python3
"""How to start the browser that judges what the course page compiles: each way timed, verdicts compared.

    python scripts/bench_browser_launch.py [--assets ../shared/exercise] [--runs 3]
        [--flags 'NAME=--a --b' ...] [--only NAME ...] [--no-verdicts]

Each way is started ``2 * --runs`` times, interleaved (a noisy machine weighs on all alike):
the launch, the first WebGL context (the GPU process's start; ``PageCompiler.warm``), a compile,
then in one start of each pair the close a grade waits for, in the other every process of the
start killed at the verdict. Medians of wall times and of the CPU seconds of all the processes
the start made (browser, zygotes, GPU process, renderers, utility processes, crash handlers;
Playwright's Node.js driver for that way) to the verdict (the killed starts) and to the close:
on two cores the browser's CPU is what competes with the grade's child, and it holds on a loaded
machine where wall times do not. The ways:

- ``playwright``: Playwright's driver (Node.js) launching Chromium, as vc10 did before;
- ``devtools``: Chromium over its DevTools pipe (:mod:`vc10.browser.devtools`, ``LAUNCH_ARGS``);
- ``devtools, all processes``: the default less ``devtools.FEWER_PROCESSES_ARGS``;
- ``devtools, TMPDIR on /dev/shm``: the default with its scratch folder and profile on a tmpfs;
- ``devtools, GPU compositing`` (without ``--disable-gpu-compositing``), ``devtools, in-process GPU``;
- each ``--flags NAME=FLAGS``: the default with FLAGS added (``--only`` times only the ways named).

Then Playwright and each devtools way but the two GPU variants judge every shader of
``scripts/webgl_judges.py``; every field of their verdicts (statuses, info logs, the judge's
name) must be the same, else the script exits 1. (Chromium's headless shell is timed too where
``VC10_HEADLESS_SHELL`` names one.)

CPU is the kernel's count for this process's descendants: the script is their subreaper
(``PR_SET_CHILD_SUBREAPER``), so the helpers that outlive the browser (the crash handlers start
sessions of their own) are reaped here too and ``getrusage(RUSAGE_CHILDREN)`` after the last holds
every process of the start, grandchildren included. ``/proc at verdict`` checks it: utime and
stime (and their reaped children's) of every process below this one in ``/proc/<pid>/stat`` just
before the close, in 10 ms ticks.
"""

from __future__ import annotations

import argparse
import ctypes
import logging
import os
import resource
import signal
import statistics
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from webgl_judges import shaders  # noqa: E402

V = "attribute vec4 p;\nvoid main() { gl_Position = p; }\n"
F = "precision mediump float;\nvoid main() { gl_FragColor = vec4(1.0); }\n"
COLUMNS = "launch|first context|a compile|to a verdict|close|CPU to verdict|/proc at verdict|CPU to close".split("|")
GPU_VARIANTS = ("devtools, GPU compositing", "devtools, in-process GPU")


def ways(extra: list[str]) -> dict[str, Any]:
    from vc10.browser.devtools import FEWER_PROCESSES_ARGS, LAUNCH_ARGS
    from vc10.browser.webglcheck import PageCompiler

    def devtools(args: tuple[str, ...], exe: str | None = None, tmp: str | None = None) -> Any:
        def start() -> PageCompiler:
            default, tempfile.tempdir = tempfile.tempdir, tmp or tempfile.tempdir
            try:
                return PageCompiler(exe, launcher="devtools", args=args)
            finally:
                tempfile.tempdir = default

        return start

    out: dict[str, Any] = {
        "playwright": lambda: PageCompiler(launcher="playwright"),
        "devtools": devtools(tuple(LAUNCH_ARGS)),
        "devtools, all processes": devtools(tuple(a for a in LAUNCH_ARGS if a not in FEWER_PROCESSES_ARGS)),
        "devtools, TMPDIR on /dev/shm": devtools(tuple(LAUNCH_ARGS), tmp="/dev/shm"),
        GPU_VARIANTS[0]: devtools(tuple(a for a in LAUNCH_ARGS if a != "--disable-gpu-compositing")),
        GPU_VARIANTS[1]: devtools((*LAUNCH_ARGS, "--in-process-gpu")),
    }
    for spec in extra:
        name, _, flags = spec.partition("=")
        out[name] = devtools((*LAUNCH_ARGS, *flags.split()))
    shell = os.environ.get("VC10_HEADLESS_SHELL")
    if shell:
        out["chrome-headless-shell"] = devtools(tuple(LAUNCH_ARGS), shell)
    return out


def reaped_cpu() -> float:
    """CPU seconds of this process's descendants that have been waited for."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def below() -> dict[int, int]:
    """The processes below this one now, each with its CPU ticks (its own and its reaped children's)."""
    parents, ticks = {}, {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue  # gone meanwhile
            parents[int(entry)] = int(fields[1])
            ticks[int(entry)] = sum(int(f) for f in fields[11:15])  # utime, stime, cutime, cstime
    out: dict[int, int] = {}
    level = [os.getpid()]
    while level:
        level = [pid for pid, parent in parents.items() if parent in level and pid not in out]
        out.update((pid, ticks[pid]) for pid in level)
    return out


def reap_all(within_s: float = 5.0) -> None:
    """Every process of the last start waited for (helpers that outlived the browser came to us)."""
    end = time.monotonic() + within_s
    while time.monotonic() < end:
        try:
            if os.waitpid(-1, os.WNOHANG) == (0, 0):
                time.sleep(0.02)
        except ChildProcessError:
            return


def one_start(start: Any, kill: bool) -> dict[str, float]:
    """One start's wall times and CPU seconds; ``kill``: every process of it killed at the first
    verdict (its CPU to then), else closed as a grade closes it (its CPU to the close)."""
    reap_all()
    cpu0, t0 = reaped_cpu(), time.perf_counter()
    compiler = start()
    t1 = time.perf_counter()
    compiler.warm()
    t2 = time.perf_counter()
    assert compiler.compile(V, F).runs
    t3 = time.perf_counter()
    out = {"launch": t1 - t0, "first context": t2 - t1, "a compile": t3 - t2, "to a verdict": t3 - t0}
    running = below()
    if kill:
        for pid in running:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    else:
        out["/proc at verdict"] = reaped_cpu() - cpu0 + sum(running.values()) / os.sysconf("SC_CLK_TCK")
    try:
        compiler.close()
    except Exception:  # Playwright's driver, killed
        pass
    if not kill:
        out["close"] = time.perf_counter() - t3  # what a grade waits for
    reap_all()
    out["CPU to verdict" if kill else "CPU to close"] = reaped_cpu() - cpu0
    return out


def compare(names: list[str], starts: dict[str, Any], assets: Path | None) -> list[str]:
    """The shaders on which a way's verdict differs from Playwright's in any field, as 'way: shader'."""
    from vc10.core.shaders import load_shader

    repo = Path(__file__).resolve().parents[1]
    vertex = load_shader(
        assets / "page" / "shaders" / "vertexShader.js" if assets else repo / "shaders" / "bauble.vert"
    )
    with tempfile.TemporaryDirectory() as tmp:
        cases = list(shaders(assets, Path(tmp)))
    verdicts: dict[str, list[dict[str, Any]]] = {}
    for name in ["playwright", *names]:
        with starts[name]() as compiler:
            verdicts[name] = [asdict(compiler.compile(vertex.text, text)) for _, text in cases]
    differ = []
    for name in names:
        same = [a == b for a, b in zip(verdicts["playwright"], verdicts[name])]
        print(f"verdicts of {name} and playwright: {sum(same)} of {len(cases)} shaders the same")
        differ += [f"{name}: {case}" for (case, _), ok in zip(cases, same) if not ok]
    return differ


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", type=Path, help="the course's exercise folder: its page's cases")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--flags", action="append", default=[], metavar="NAME=FLAGS", help="a way: the default and FLAGS")
    ap.add_argument("--only", action="append", default=[], metavar="NAME", help="time only these ways")
    ap.add_argument("--no-verdicts", action="store_true", help="time only; compare no verdicts")
    args = ap.parse_args()
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(36, 1, 0, 0, 0) != 0:  # PR_SET_CHILD_SUBREAPER: orphaned helpers are reaped here
        raise SystemExit(f"prctl(PR_SET_CHILD_SUBREAPER) failed: {os.strerror(ctypes.get_errno())}")
    logging.getLogger("asyncio").setLevel(logging.CRITICAL)  # Playwright's driver, killed at a verdict
    starts = ways(args.flags)
    timed = {n: s for n, s in starts.items() if not args.only or n in args.only}
    times: dict[str, dict[str, list[float]]] = {name: {c: [] for c in COLUMNS} for name in timed}
    for _ in range(args.runs):
        for kill in (True, False):
            for name, start in timed.items():
                for column, value in one_start(start, kill).items():
                    times[name][column].append(value)
    print(f"medians of {args.runs} starts killed at the verdict and {args.runs} closed, s; load {os.getloadavg()}")
    print(f"{'way':<32}" + "".join(f"{c:>{len(c) + 2}}" for c in COLUMNS))
    for name, columns in times.items():
        print(f"{name:<32}" + "".join(f"{statistics.median(columns[c]):>{len(c) + 2}.3f}" for c in COLUMNS))
    for name, columns in times.items():
        print(f"CPU to verdict, {name}: " + " ".join(f"{v:.2f}" for v in columns["CPU to verdict"]))
    if args.no_verdicts:
        return
    differ = compare([n for n in starts if n != "playwright" and n not in GPU_VARIANTS], starts, args.assets)
    for line in differ:
        print(f"- differs: {line}")
    raise SystemExit(1 if differ else 0)


if __name__ == "__main__":
    main()
