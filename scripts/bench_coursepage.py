#!/usr/bin/env python3
"""Benchmark the course page as the oracle runs it: a new context a run against a kept page.

    python scripts/bench_coursepage.py --assets ../shared/exercise [--runs 8]

``vc10.browser.coursepage.CoursePage`` with ``keep=False`` (a new browser context and page for
every run, as before) and with ``keep=True`` (a run's page kept for the next), one browser each,
the runs interleaved (new, kept, new, ...) so that a noisy machine weighs on both alike: the
median wall time of a run and the machine's CPU time over it (every process: Chromium's renderer
of a closed context has exited before its time could be read per process), and the kept page's
time as a ratio to the new context's. Each run is the course's template page with its own
``ex11.js`` served in its place (``textures=False``, as tests/test_page_semantics.py runs it).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from vc10.browser.coursepage import CoursePage


def machine_cpu_s() -> float:
    """CPU seconds every process of the machine has used (busy time of /proc/stat's first line)."""
    fields = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    return (sum(fields[:8]) - fields[3] - fields[4]) / os.sysconf("SC_CLK_TCK")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--assets", type=Path, required=True, help="the course's exercise folder (its page/ inside)")
    ap.add_argument("--runs", type=int, default=8)
    args = ap.parse_args()
    page_dir = args.assets / "page"
    files = {"ex11.js": (page_dir / "ex11.js").read_bytes()}
    times: dict[bool, list[tuple[float, float]]] = {False: [], True: []}
    # Playwright's sync API allows one instance a thread: each side's browser on a thread of its own
    pools = {keep: ThreadPoolExecutor(1) for keep in (False, True)}
    pages = {keep: pools[keep].submit(CoursePage, page_dir, args.assets, None, keep).result() for keep in pools}
    try:
        for keep in pools:  # a first run each, untimed: the browser's own start-up
            pools[keep].submit(pages[keep].run, files, 120.0, False).result()
        for _ in range(args.runs):
            for keep in (False, True):
                t0, c0 = time.perf_counter(), machine_cpu_s()
                run = pools[keep].submit(pages[keep].run, files, 120.0, False).result()
                times[keep].append((time.perf_counter() - t0, machine_cpu_s() - c0))
                assert run.tangents and run.kept == keep, (run.errors, run.kept)
    finally:
        for keep in pools:
            pools[keep].submit(pages[keep].close).result()
            pools[keep].shutdown()
    print(f"the course page, textures=False, medians of {args.runs} runs")
    print(f"{'':24} {'wall s':>8} {'cpu s':>8}")
    med = {k: [statistics.median(x[i] for x in v) for i in (0, 1)] for k, v in times.items()}
    for keep, label in ((False, "a new context a run"), (True, "the kept page")):
        print(f"{label:24} {med[keep][0]:8.2f} {med[keep][1]:8.2f}")
    print(f"{'kept / new':24} {med[True][0] / med[False][0]:8.2f} {med[True][1] / med[False][1]:8.2f}")


if __name__ == "__main__":
    main()
