#!/usr/bin/env python3
"""Grade the corpus with each --quality preset: time per submission and verdicts against default.

python scripts/preset_verdicts.py
"""

from __future__ import annotations

import json
import statistics
import tempfile
import time
from pathlib import Path

import vc10
from vc10.core.options import QUALITIES
from vc10.grading import presets as grading_presets
from vc10.grading.grader import Grader
from vc10.grading.handin.submission import read_submission
from vc10.grading.rubric import load_rubric

CORPUS = Path(__file__).resolve().parents[1] / "tests" / "submissions"


def main() -> None:
    expected = json.loads((CORPUS / "expected.json").read_text())
    ctx = vc10.create_context()
    print("| preset | size | times | AA | median s per submission (warm) | verdicts equal to the expected (default) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for q in QUALITIES:
        rubric = grading_presets.grade_rubric(load_rubric(), q)
        with tempfile.TemporaryDirectory() as tmp:
            g = Grader(ctx, vc10.default_scene(), rubric, Path(tmp))
            g.grade(read_submission(CORPUS / "ok_solution", Path(tmp)))  # warm the reference renders
            times, same = [], 0
            for name, e in expected.items():
                t0 = time.perf_counter()
                r = g.grade(
                    read_submission(
                        CORPUS / name if expected[name]["form"] == "folder" else CORPUS / f"{name}.js", Path(tmp)
                    )
                )
                times.append(time.perf_counter() - t0)
                same += {t.tag: t.passed for t in r.tasks} == e["tests"]
        print(
            f"| {q} | {rubric.size[0]}x{rubric.size[1]} | {', '.join(f'{t:g}' for t in rubric.times)} | "
            f"{rubric.antialiasing} | {statistics.median(times):.2f} | {same}/{len(expected)} |"
        )
    ctx.release()


if __name__ == "__main__":
    main()
