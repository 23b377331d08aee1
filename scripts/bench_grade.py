#!/usr/bin/env python3
"""Benchmark grading as users wait for it: this tree against a baseline commit, in one run.

    python scripts/bench_grade.py --assets ../shared/exercise [--baseline REF] [--runs 5] [--jobs 2]

Whole processes, as users start them, each case interleaved (baseline, this tree, baseline, ...)
so that a noisy machine weighs on both alike; medians, and this tree's time as a ratio to the
baseline's:

- `vc10 grade` of a whole exercise folder (shader and ex11.js): a correct hand-in written a little
  differently in every task region (:func:`hand_in`), warm caches;
- the same hand-in without its ex11.js (the tangent test then decides at once, starting no V8):
  the first case minus this one is what the JavaScript test adds to a grade, on either side;
- the same hand-in new to Mesa (the comments differ each run): a new student's hand-in, where
  every program of theirs is compiled, as on Gradescope;
- the same new hand-in judged by vc10's rules (a rubric of ``webgl = "rules"``): the page-judged
  case minus this one is the browser's share of a grade;
- the course solution itself, warm;
- the hand-in with an empty cache (vc10's and Mesa's);
- `grade-batch --jobs N` over the corpus (tests/submissions), warm, per submission;
- the peak resident memory of any process of a warm grade (the grade's processes together may hold 896 MB).

The baseline (``--baseline``, e.g. the previous commit) is checked out in a git worktree and run
by an interpreter that sees this venv's packages but not its editable vc10. Bytecode is compiled
first for both (a pip install does; ``PYTHONDONTWRITEBYTECODE`` would otherwise make every run
compile the modules it imports). Each side has its own cache folder.
"""

from __future__ import annotations

import argparse
import itertools
import os
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO / "tests" / "submissions"
SOLUTION = CORPUS / "ok_solution"


class Side:
    """One version of vc10: how to start its CLI, and its own cache folder."""

    def __init__(self, name: str, python: str, env: dict[str, str], cache: Path) -> None:
        self.name, self.python, self.cache = name, python, cache
        self.cwd = cache.parent  # not the source tree: `-m` would import its vc10 from there
        self.env = {**env, "VC10_CACHE_DIR": str(cache)}
        self.env.pop("PYTHONDONTWRITEBYTECODE", None)

    def run(self, *args: str) -> float:
        t0 = time.perf_counter()
        done = subprocess.run(
            [self.python, "-m", "vc10.cli", *args], capture_output=True, text=True, env=self.env, cwd=self.cwd
        )
        sec = time.perf_counter() - t0
        if done.returncode not in (0, 1):  # 1: a batch where some submission fails, as the corpus' do
            raise SystemExit(f"{self.name}: vc10 {' '.join(args)} exited {done.returncode}:\n{done.stderr[-2000:]}")
        return sec

    def peak_rss_mb(self, *args: str) -> float:
        """The largest resident set of any process the command starts (parent, child, V8)."""
        code = (
            "import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, capture_output=True); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
        )
        out = subprocess.run(
            [self.python, "-c", code, self.python, "-m", "vc10.cli", *args],
            check=True,
            capture_output=True,
            text=True,
            env=self.env,
            cwd=self.cwd,
        )
        return int(out.stdout.split()[-1]) / 1024


def baseline_side(ref: str, tmp: Path) -> Side:
    """``ref`` checked out in a worktree and installed (not editable, as users install it) in a
    venv that reaches this one's packages through a .pth line: numpy and the rest are the same
    files, and this venv's editable vc10 is not on its path."""
    tree = tmp / "baseline"
    subprocess.run(
        ["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), ref], check=True, capture_output=True
    )
    venv = tmp / "baseline-venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    Path(site, "vc10-bench-packages.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", str(tree)],
        check=True,
        capture_output=True,
    )
    env = dict(os.environ)
    npm = REPO / "node_modules" / "gl-matrix" / "dist" / "gl-matrix-min.js"
    if npm.is_file() and "VC10_GL_MATRIX" not in env:
        # the worktree has no node_modules (npm's, ignored): without this the baseline's tangent
        # test finds gl-matrix in vc10's cache, without jsdom, and runs on mini-racer instead of Node
        env["VC10_GL_MATRIX"] = str(npm)
    return Side(f"baseline {ref}", str(python), env, tmp / "cache-baseline")


def hand_in(tmp: Path, tag: str, javascript: bool = True) -> Path:
    """The course solution written a little differently in every task region (a comment line in
    each, tagged ``tag``), as a student's correct hand-in is: each task's subject is then a
    program of its own, as on Gradescope, not one file shared by every task. A new ``tag`` is a
    shader Mesa has never compiled. Without ``javascript`` the folder holds no ex11.js."""
    dest = tmp / f"hand-in-{tag}{'' if javascript else '-no-js'}" / "ok_solution"
    if dest.exists():
        return dest
    shutil.copytree(SOLUTION, dest)
    if not javascript:
        (dest / "ex11.js").unlink()
    frag = dest / "shaders" / "fragmentShader.js"
    lines = []
    for line in frag.read_text().splitlines(keepends=True):
        lines.append(line)
        if "====" in line and " TASK " in line and "END" not in line:
            lines.append(f"  // {tag}: written my way\n")
    frag.write_text("".join(lines))
    return dest


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", type=Path, help="an exercise folder (e.g. ../shared/exercise); default: vc10's own")
    ap.add_argument("--baseline", help="a commit to compare with (e.g. HEAD~3); default: this tree alone")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--batch-runs", type=int, default=2)
    args = ap.parse_args()
    assets = ["--assets", str(args.assets.resolve())] if args.assets else []
    with tempfile.TemporaryDirectory(prefix="vc10-bench-") as tmp_str:
        tmp = Path(tmp_str)
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(REPO / "vc10")], check=True)
        sides = [Side("this tree", sys.executable, dict(os.environ), tmp / "cache-this")]
        if args.baseline:
            sides.insert(0, baseline_side(args.baseline, tmp))
        try:
            out = str(tmp / "results.json")
            times: dict[tuple[str, str], list[float]] = {}

            def record(case: str, side: Side, sec: float) -> None:
                times.setdefault((case, side.name), []).append(sec)

            hand_ins = itertools.count()
            rules = tmp / "rules.toml"
            rules.write_text('webgl = "rules"\n')
            mine = str(hand_in(tmp, "warm"))
            no_js = str(hand_in(tmp, "warm", javascript=False))
            for side, folder in itertools.product(sides, (mine, no_js, str(SOLUTION))):  # each side's caches filled
                side.run("grade", folder, "--out", out, *assets)
            for _ in range(args.runs):
                for side in sides:
                    record("vc10 grade, a hand-in, warm caches", side, side.run("grade", mine, "--out", out, *assets))
                    record("  the same without its ex11.js", side, side.run("grade", no_js, "--out", out, *assets))
                    new = str(hand_in(tmp, f"new-{next(hand_ins)}-{time.time_ns()}"))
                    record("vc10 grade, a hand-in new to Mesa", side, side.run("grade", new, "--out", out, *assets))
                    new = str(hand_in(tmp, f"new-{next(hand_ins)}-{time.time_ns()}"))
                    record(
                        "  the same, judged by vc10's rules",
                        side,
                        side.run("grade", new, "--out", out, "--rubric", str(rules), *assets),
                    )
                    record(
                        "vc10 grade, the course solution, warm caches",
                        side,
                        side.run("grade", str(SOLUTION), "--out", out, *assets),
                    )
            for _ in range(args.runs):  # last: an empty cache empties Mesa's too (the warm cases' programs)
                for side in sides:
                    shutil.rmtree(side.cache, ignore_errors=True)
                    record("vc10 grade, a hand-in, empty cache", side, side.run("grade", mine, "--out", out, *assets))
            n = len([p for p in CORPUS.iterdir() if p.is_dir() or p.suffix == ".js"])
            batches = itertools.count()  # a new --out each time: a batch skips what its folder holds

            def batch(side: Side) -> float:
                dest = str(tmp / f"batch-{next(batches)}")
                return side.run("grade-batch", str(CORPUS), "--out", dest, "--jobs", str(args.jobs), *assets)

            for side in sides:  # warm the batch's caches (the corpus' programs included)
                batch(side)
            for _ in range(args.batch_runs):
                for side in sides:
                    sec = batch(side)
                    record(f"grade-batch --jobs {args.jobs}, per submission ({n})", side, sec / n)
            peaks = {side.name: side.peak_rss_mb("grade", mine, "--out", out, *assets) for side in sides}
        finally:
            if args.baseline:
                subprocess.run(
                    ["git", "-C", str(REPO), "worktree", "remove", "--force", str(tmp / "baseline")],
                    capture_output=True,
                )
    cases = list(dict.fromkeys(case for case, _ in times))
    head = f"{'case':<48}" + "".join(f"{s.name:>22}" for s in sides) + ("   ratio" if len(sides) > 1 else "")
    print(f"assets: {args.assets or 'vc10 default'}; medians of {args.runs} runs ({args.batch_runs} for the batch), s")
    print(head)
    for case in cases:
        med = [statistics.median(times[case, s.name]) for s in sides]
        ratio = f"{med[-1] / med[0]:8.2f}" if len(sides) > 1 else ""
        print(f"{case:<48}" + "".join(f"{m:22.3f}" for m in med) + ratio)
    print(f"{'peak resident memory of a grade, MB':<48}" + "".join(f"{peaks[s.name]:22.0f}" for s in sides))


if __name__ == "__main__":
    main()
