#!/usr/bin/env python3
"""What the feedback's search costs per failing test (issue 36): this tree against a baseline
commit, in one run.

    python scripts/bench_search.py [--baseline REF] [--runs 1]

Grades the corpus's failing hand-ins (tests/submissions) in-process with a warm grader and times
every call of a task's ``describe`` (``vc10.grading.behaviour.phong``, ``texture``, ``normalmap``,
``reflection``: where the search runs), and the whole grade of each hand-in; the baseline is
checked out in a git worktree and installed as ``scripts/bench_grade.py`` installs it, and timed
the same way. Prints
per task the median and the largest describe time per failing test on both sides, and the whole
corpus's grading time as a ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bench_grade  # noqa: E402 (a sibling script: the baseline's install)

REPO = Path(__file__).resolve().parents[1]
TASKS = ("phong", "texture", "normalmap", "reflection")


def measure() -> dict:
    """In a child: the describe times (task -> seconds per call) and the corpus's grade time."""
    import importlib

    import vc10
    from vc10.grading.grader import Grader
    from vc10.grading.handin.submission import read_submission
    from vc10.grading.rubric import load_rubric

    expected = json.loads((REPO / "tests" / "submissions" / "expected.json").read_text())
    failing = [n for n, e in expected.items() if not all(e["tests"].values()) and e["form"] == "folder"]
    times: dict[str, list[float]] = {t: [] for t in TASKS}
    for task in TASKS:
        module = importlib.import_module(f"vc10.grading.behaviour.{task}")
        inner = module.describe

        def timed(*a, _inner=inner, _task=task, **k):
            t0 = time.perf_counter()
            try:
                return _inner(*a, **k)
            finally:
                times[_task].append(time.perf_counter() - t0)

        module.describe = timed  # the checks call it through the module: ``behaviour.describe(...)``
    work = Path(tempfile.mkdtemp())
    ctx = vc10.create_context()
    g = Grader(ctx, vc10.default_scene(), load_rubric(), work)
    g.grade(read_submission(REPO / "tests" / "submissions" / "ok_solution", work))  # warm
    for t in TASKS:
        times[t].clear()
    t0 = time.perf_counter()
    for name in failing:
        g.grade(read_submission(REPO / "tests" / "submissions" / name, work))
    total = time.perf_counter() - t0
    g.close()
    return {"times": times, "total": total, "hand_ins": len(failing)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", default="HEAD~1")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(measure()))
        return
    tmp = Path(tempfile.mkdtemp())
    baseline = bench_grade.baseline_side(args.baseline, tmp)  # installed, as users install it
    sides = {"baseline": (baseline.python, baseline.env), "this tree": (sys.executable, dict(os.environ))}
    try:
        runs: dict[str, list[dict]] = {side: [] for side in sides}
        for _ in range(args.runs):
            for side, (python, env) in sides.items():
                out = subprocess.run(
                    [python, __file__, "--child", side], capture_output=True, text=True, check=True, env=env, cwd=tmp
                )
                runs[side].append(json.loads(out.stdout.strip().splitlines()[-1]))
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tmp / "baseline")], check=False)
    for task in TASKS:
        row = []
        for side in runs:
            ts = [t for r in runs[side] for t in r["times"][task]]
            row.append(
                f"{side}: median {statistics.median(ts) * 1e3:.0f} ms, max {max(ts) * 1e3:.0f} ms ({len(ts)} calls)"
                if ts
                else f"{side}: -"
            )
        print(f"{task:<11} " + "; ".join(row))
    b = statistics.median(r["total"] for r in runs["baseline"])
    n = statistics.median(r["total"] for r in runs["this tree"])
    print(
        f"the corpus's {runs['this tree'][0]['hand_ins']} failing hand-ins: baseline {b:.1f} s, this tree {n:.1f} s ({n / b:.2f}x)"
    )


if __name__ == "__main__":
    main()
