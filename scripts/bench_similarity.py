#!/usr/bin/env python3
"""The similarity pass's cost on a class (docs/grading.md, "Similar hand-ins").

    python scripts/bench_similarity.py [--students 300] [--runs 3]

Writes a class of exercise folders (with a fixed seed: each task region one of
scripts/similarity_corpus.py's formulations with a statement left out and a few random ones of
the student's own, or for 5 % of them a disguised copy of an earlier student's), then times ``compare_class`` as
``grade-batch`` runs it: every hand-in read and its five regions fingerprinted, every pair of the
class compared per task. Baseline, in the same run: the same fingerprints compared pair by pair
(a set intersection per pair and task, as a tool that compares two files at a time does), which
the matrix product replaces. CPU time beside wall time: the machines here are shared. Memory: tracemalloc's peak for a third, two thirds and all of the
class, which grows with the class (the fingerprints), not with its pairs.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import statistics
import sys
import tempfile
import time
import tracemalloc
from itertools import combinations
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from similarity_corpus import TASKS, copies, write_handin  # noqa: E402

from vc10.exercise.lighting import LIGHTING  # noqa: E402
from vc10.grading.handin.exports import discover  # noqa: E402
from vc10.grading.similarity import classwide  # noqa: E402

FUNCTIONS = ("normalize", "dot", "max", "min", "clamp", "pow", "reflect", "mix", "length", "abs", "sqrt")
GLSL_TYPES = ("float", "vec3", "vec4")


def expression(rng: random.Random, depth: int) -> str:
    """A random expression: what makes a student's region their own (after names and numbers
    are set aside, only the structure of the code tells regions apart)."""
    if depth == 0:
        return rng.choice(("a", "b.xyz", "1.0", "c.x", "d", "e.w"))
    shape = rng.randrange(3)
    if shape == 0:
        return f"{rng.choice(FUNCTIONS)}({expression(rng, depth - 1)}, {expression(rng, depth - 1)})"
    if shape == 1:
        return f"({expression(rng, depth - 1)} {rng.choice('+-*/')} {expression(rng, depth - 1)})"
    return f"{rng.choice(FUNCTIONS)}({expression(rng, depth - 1)})"


def own_region(rng: random.Random, form: str, language: str, n: int) -> str:
    """A student's own region: a formulation with one statement left out and a few of their own."""
    lines = form.splitlines()
    body = [k for k, line in enumerate(lines) if line.rstrip().endswith(";") and "return" not in line]
    if len(body) > 2:
        del lines[rng.choice(body)]
    for k in range(rng.randint(2, 4)):
        decl = rng.choice(GLSL_TYPES) if language == "glsl" else "var"
        at = rng.randint(1, max(1, len(lines) - 1))
        lines.insert(at, f"    {decl} s{n}_{k} = {expression(rng, rng.randint(1, 3))};")
    return "\n".join(lines) + "\n"


def write_class(root: Path, students: int, seed: int = 11, copied: float = 0.05) -> Path:
    """A class whose regions are each a student's own (:func:`own_region`), but for about
    ``copied`` of them: a disguised copy of an earlier student's."""
    rng = random.Random(seed)
    forms = {task: texts for task, (_, texts) in TASKS.items()}
    languages = {task: language for task, (language, _) in TASKS.items()}
    written: dict[str, list[str]] = {task: [] for task in forms}
    for n in range(students):
        regions = {}
        for task, texts in forms.items():
            if written[task] and rng.random() < copied:
                text = rng.choice(copies(rng.choice(written[task]), languages[task]))
            else:
                text = own_region(rng, rng.choice(texts), languages[task], n)
            written[task].append(text)
            regions[task] = text
        write_handin(root / f"student{n:03d}", regions)
    return root


def pairwise_baseline(found: classwide.ClassSimilarity, docs: list[classwide.Doc]) -> float:
    """Seconds to intersect every pair's fingerprint sets, task by task (no weights, no index)."""
    t0 = time.perf_counter()
    by_task: dict[str, list[set[int]]] = {}
    for d in docs:
        by_task.setdefault(d.region.task, []).append(set(d.found.prints))
    for sets in by_task.values():
        for a, b in combinations(sets, 2):
            len(a & b)
    return time.perf_counter() - t0


def hostile() -> None:
    """Two copies of one long repetitive region (a student's hostile hand-in): marking what they
    share with the runs aligned (what the pass did at any length) against the pass as it is (no
    alignment over ``marks.MAX_ALIGNED`` tokens), CPU seconds in the same run."""
    from vc10.grading.similarity import marks

    tok = classwide.Reader(LIGHTING).tokenizer
    unit = "".join(f"    x = {f}({g}(a), b);\n" for f in FUNCTIONS for g in FUNCTIONS[:4])
    for size in (4 * 1024, 8 * 1024):
        a = tok.fingerprint((unit * (size // len(unit) + 1))[:size], "glsl")
        counting = set(a.prints)
        timed = []
        for cap in (10**9, marks.MAX_ALIGNED):
            marks.MAX_ALIGNED, keep = cap, marks.MAX_ALIGNED
            c0 = time.process_time()
            marks.shared_spans(a, a, counting)
            timed.append(time.process_time() - c0)
            marks.MAX_ALIGNED = keep
        print(f"hostile region, {size // 1024} kB ({len(a.words)} tokens): marking with the runs aligned "
              f"{timed[0]:.2f} s CPU, as the pass marks it {timed[1]:.2f} s")  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--students", type=int, default=300)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="vc10-bench-similarity-"))
    try:
        write_class(tmp / "class", args.students)
        entries = discover([tmp / "class"], tmp / "x", LIGHTING.fragment_shader_file)
        times, cpu_times, compare_times, base_times = [], [], [], []
        found = None
        for run in range(args.runs):
            t0, c0 = time.perf_counter(), time.process_time()
            found = classwide.compare_class(entries, [], tmp / f"s{run}", LIGHTING)
            times.append(time.perf_counter() - t0)
            cpu_times.append(time.process_time() - c0)
            docs = classwide.read_class(entries, [], tmp / f"d{run}", LIGHTING)
            t1 = time.perf_counter()
            classwide.pairs_of(docs, LIGHTING, classwide.DEFAULT_THRESHOLD)
            compare_times.append(time.perf_counter() - t1)
            base_times.append(pairwise_baseline(found, docs))
        assert found is not None
        n_pairs = args.students * (args.students - 1) // 2
        print(f"{args.students} hand-ins, {n_pairs} pairs per task, 5 tasks; {len(found.pairs)} pairs listed")
        print(
            f"whole pass (read, fingerprint, compare): median {statistics.median(times):.2f} s wall, "
            f"{statistics.median(cpu_times):.2f} s CPU over {args.runs} runs (load average {os.getloadavg()[0]:.1f})"
        )
        compare, base = statistics.median(compare_times), statistics.median(base_times)
        print(
            f"comparing alone: {compare:.3f} s; pair-by-pair set intersections of the same fingerprints "
            f"(baseline, this run): {base:.3f} s ({compare / base:.2f}x)"
        )
        for part in (args.students // 3, 2 * args.students // 3, args.students):
            tracemalloc.start()
            classwide.compare_class(entries[:part], [], tmp / f"m{part}", LIGHTING)
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            print(f"peak memory, {part} hand-ins: {peak / 2**20:.1f} MiB")
        hostile()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
