#!/usr/bin/env python3
"""Benchmark grading as users wait for it, in one run.

    python scripts/bench_grade.py [--assets ../shared/exercise] [--jobs 2] [--cold-runs 5]

- warm, in process: a Grader that already holds its context and the reference renders;
- `vc10 grade` (whole process: parent + sandboxed child) with an empty disk cache and with a warm
  one (a cache folder of this run's own, so nothing of a user's is touched);
- `vc10 grade-batch` over the corpus (tests/submissions) with --jobs 1 and --jobs N, warm children
  (forked from a server that has imported vc10) and --cold (a new interpreter per submission).
Each figure also as a ratio to the warm in-process median of the same run.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import vc10
from vc10.grading.grader import Grader, load_rubric
from vc10.grading.submission import read_submission

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO / "tests" / "submissions"


FIRST_DRAW = """
import time, vc10
ctx = vc10.create_context()
r = vc10.Renderer(ctx)
t0 = time.perf_counter()
r.render(vc10.default_scene(size=(480, 360)), 3.0)
print(time.perf_counter() - t0)
"""


def first_draw(mesa_dir: Path) -> float:
    """Seconds of a fresh process's first render (compiling the programs at their first draw)."""
    env = {**os.environ, "MESA_SHADER_CACHE_DIR": str(mesa_dir), "MESA_SHADER_CACHE_DISABLE": "false"}
    out = subprocess.run([sys.executable, "-c", FIRST_DRAW], check=True, capture_output=True, text=True, env=env)
    return float(out.stdout.split()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--assets", type=Path, help="an exercise folder (e.g. ../shared/exercise); default: vc10's own")
    ap.add_argument("--cold-runs", type=int, default=5)
    args = ap.parse_args()
    subs = sorted(p for p in CORPUS.iterdir() if p.is_dir() or p.suffix == ".js")
    scene = vc10.course_scene(args.assets) if args.assets else vc10.default_scene()
    assets = ["--assets", str(args.assets)] if args.assets else []
    with tempfile.TemporaryDirectory() as tmp_str:
        tmp = Path(tmp_str)
        cache = tmp / "cache"
        env = {**os.environ, "VC10_CACHE_DIR": str(cache)}
        ctx = vc10.create_context()
        grader = Grader(ctx, scene, load_rubric(), tmp)
        grader.grade(read_submission(CORPUS / "ok_solution", tmp))  # warm-up: reference renders
        warm = []
        for s in subs:
            t0 = time.perf_counter()
            grader.grade(read_submission(s, tmp))
            warm.append(time.perf_counter() - t0)
        ctx.release()

        def grade_once() -> float:
            t0 = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "vc10.cli",
                    "grade",
                    str(CORPUS / "ok_solution"),
                    "--out",
                    str(tmp / "r.json"),
                    *assets,
                ],
                check=True,
                capture_output=True,
                env=env,
            )
            return time.perf_counter() - t0

        empty = []
        for _ in range(args.cold_runs):
            shutil.rmtree(cache, ignore_errors=True)
            empty.append(grade_once())
        filled = [grade_once() for _ in range(args.cold_runs)]
        cold_draw = []
        for k in range(args.cold_runs):
            cold_draw.append(first_draw(tmp / f"mesa-empty-{k}"))
        warm_draw = [first_draw(tmp / "mesa-empty-0") for _ in range(args.cold_runs)]
        batch = {}
        for jobs in (1, args.jobs):
            for mode in ("warm", "cold"):
                t0 = time.perf_counter()
                subprocess.run(
                    [
                        sys.executable,
                        "-m",
                        "vc10.cli",
                        "grade-batch",
                        str(CORPUS),
                        "--out",
                        str(tmp / f"batch-{jobs}-{mode}"),
                        "--jobs",
                        str(jobs),
                        *assets,
                        *(["--cold"] if mode == "cold" else []),
                    ],
                    check=True,
                    capture_output=True,
                    env=env,
                )
                batch[jobs, mode] = time.perf_counter() - t0
    base = statistics.median(warm)
    n = len(subs)
    print(f"corpus: {n} submissions (tests/submissions), assets: {args.assets or 'vc10 default'}")
    print(f"{'case':<52}{'s':>8}{'x warm':>8}")
    rows = [
        ("warm, in process, median per submission", base),
        ("vc10 grade, empty disk cache (median)", statistics.median(empty)),
        ("vc10 grade, warm disk cache (median)", statistics.median(filled)),
    ]
    for (jobs, mode), total in batch.items():
        rows.append((f"grade-batch --jobs {jobs} {mode}, per submission", total / n))
    for label, sec in rows:
        print(f"{label:<52}{sec:8.2f}{sec / base:8.2f}")
    for (jobs, mode), total in batch.items():
        print(f"grade-batch --jobs {jobs} {mode}: {total:.1f} s in all")
    print(
        f"first draw of a fresh process (480x360): Mesa shader cache empty {1000 * statistics.median(cold_draw):.0f} ms, "
        f"warm {1000 * statistics.median(warm_draw):.0f} ms"
    )


if __name__ == "__main__":
    main()
