#!/usr/bin/env python3
"""Benchmark grading: one submission warm (in process) and cold (vc10 grade), and a batch.

    python scripts/bench_grade.py [--jobs 2]

Warm: the Grader already holds its context and the reference renders. Cold: a new `vc10 grade`
process per submission (parent + sandboxed child). Batch: `vc10 grade-batch` over the corpus
(tests/submissions) with --jobs 1 and --jobs N; the ratio is the speed-up the cores give.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import vc10
from vc10.grade import Grader, load_rubric
from vc10.submission import read_submission

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO / "tests" / "submissions"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--assets", type=Path, help="an exercise folder (e.g. ../shared/exercise); default: vc10's own")
    args = ap.parse_args()
    subs = sorted(p for p in CORPUS.iterdir() if p.is_dir() or p.suffix == ".js")
    scene = vc10.course_scene(args.assets) if args.assets else vc10.default_scene()
    assets = ["--assets", str(args.assets)] if args.assets else []
    with tempfile.TemporaryDirectory() as tmp_str:
        tmp = Path(tmp_str)
        ctx = vc10.create_context()
        grader = Grader(ctx, scene, load_rubric(), tmp)
        grader.grade(read_submission(CORPUS / "ok_solution", tmp))  # warm-up: reference renders
        warm = []
        for s in subs:
            t0 = time.perf_counter()
            grader.grade(read_submission(s, tmp))
            warm.append(time.perf_counter() - t0)
        ctx.release()
        cold = []
        for s in subs[:5]:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "vc10.cli", "grade", str(s), "--out", str(tmp / "r.json"), *assets],
                           check=True, capture_output=True)
            cold.append(time.perf_counter() - t0)
        batch = {}
        for jobs in (1, args.jobs):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "vc10.cli", "grade-batch", str(CORPUS), "--out",
                            str(tmp / f"batch{jobs}"), "--jobs", str(jobs), *assets], check=True, capture_output=True)
            batch[jobs] = time.perf_counter() - t0
    print(f"corpus: {len(subs)} submissions (tests/submissions), assets: {args.assets or 'vc10 default'}")
    print(f"warm, in process:   median {statistics.median(warm):.2f} s per submission (max {max(warm):.2f} s)")
    print(f"cold, vc10 grade:   median {statistics.median(cold):.2f} s per submission")
    print(f"batch --jobs 1:     {batch[1]:.1f} s ({batch[1] / len(subs):.2f} s per submission)")
    print(f"batch --jobs {args.jobs}:     {batch[args.jobs]:.1f} s ({batch[args.jobs] / len(subs):.2f} s per "
          f"submission), speed-up x{batch[1] / batch[args.jobs]:.2f} over --jobs 1")


if __name__ == "__main__":
    main()
