#!/usr/bin/env python3
"""How many llvmpipe threads a grading child should have (the rubric's ``llvmpipe_threads``):
`vc10 grade` of a correct hand-in and of one failing a rendered task, whole processes, at each
thread count in turn (interleaved, so a noisy machine weighs on all alike); medians, as a ratio
to 2 threads, and the grade's peak private resident memory (results.json's extra_data.memory).

    python scripts/bench_threads.py --assets ../shared/exercise [--threads 0,1,2,4] [--runs 3]

The browser's compile is left out (``webgl = "rules"``): it does not depend on llvmpipe.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
HAND_INS = (REPO / "tests" / "submissions" / "ok_solution", REPO / "tests" / "submissions" / "bad_green_flipped")


def grade_once(hand_in: Path, threads: int, assets: Path | None, tmp: Path) -> tuple[float, float]:
    rubric = tmp / f"t{threads}.toml"
    rubric.write_text(f'llvmpipe_threads = {threads}\nwebgl = "rules"\n', encoding="utf-8")
    out = tmp / "r.json"
    cmd = [sys.executable, "-m", "vc10.cli", "grade", str(hand_in), "--rubric", str(rubric), "--out", str(out)]
    start = time.perf_counter()
    subprocess.run(cmd + (["--assets", str(assets)] if assets else []), capture_output=True, check=False)
    took = time.perf_counter() - start
    return took, json.loads(out.read_text())["extra_data"].get("memory", {}).get("peak_mb", 0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--assets", type=Path)
    ap.add_argument("--threads", default="0,1,2,4")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    counts = [int(t) for t in args.threads.split(",")]
    times: dict[tuple[int, str], list[float]] = {}
    peaks: dict[int, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for h in HAND_INS:  # warm vc10's and Mesa's caches first
            grade_once(h, 2, args.assets, Path(tmp))
        for _ in range(args.runs):
            for t in counts:
                for h in HAND_INS:
                    took, peak = grade_once(h, t, args.assets, Path(tmp))
                    times.setdefault((t, h.name), []).append(took)
                    peaks[t] = max(peaks.get(t, 0.0), peak)
    base = {h.name: statistics.median(times[(2, h.name)]) for h in HAND_INS} if 2 in counts else None
    print("| llvmpipe threads | " + " | ".join(f"{h.name} s (vs 2)" for h in HAND_INS) + " | peak MB |")
    print("| --- | " + " | ".join("---" for _ in HAND_INS) + " | --- |")
    for t in counts:
        cells = []
        for h in HAND_INS:
            m = statistics.median(times[(t, h.name)])
            cells.append(f"{m:.2f}" + (f" ({m / base[h.name]:.2f})" if base else ""))
        print(f"| {t} | " + " | ".join(cells) + f" | {peaks[t]:.0f} |")


if __name__ == "__main__":
    main()
