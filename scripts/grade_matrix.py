#!/usr/bin/env python3
"""The same grade on any machine (issue 34): the corpus graded with llvmpipe at 1, 2, 8 and 16
rasterizer threads (the rubric's ``llvmpipe_threads``, with the machine's ``LP_NUM_THREADS``
set to 16 as a 16-core host's would be) and with softpipe, every verdict and score compared
with the 2-thread llvmpipe grade, and each setting's peak memory (the grade's private resident
memory and the grading process's data segment, which is what RLIMIT_DATA counted before).

python scripts/grade_matrix.py --assets ../shared/exercise [--only NAME ...] [--settings llvmpipe:8,softpipe:2] [--work DIR]

Each setting's time limit is 600 s (softpipe draws about 5x slower: the time limit is not what is
compared). With --work, the grades are kept there and a second run goes on where one stopped.

Prints a Markdown table per setting and exits 1 where any verdict differs or a grade was stopped
(for memory or time, the student's or vc10's): every hand-in of the corpus grades in full.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO / "tests" / "submissions"
BASELINE = "llvmpipe:2"
SETTINGS = ("llvmpipe:1", BASELINE, "llvmpipe:8", "llvmpipe:16", "softpipe:2")


def _hand_ins(only: list[str], into: Path) -> None:
    """A folder of the corpus' hand-ins (or the ``only`` ones), for one grade-batch."""
    expected = json.loads((CORPUS / "expected.json").read_text(encoding="utf-8"))
    for name, e in expected.items():
        if only and name not in only:
            continue
        src = CORPUS / name if e["form"] == "folder" else CORPUS / f"{name}.js"
        (shutil.copytree if src.is_dir() else shutil.copyfile)(src, into / src.name)


def grade(setting: str, hand_ins: Path, out: Path, assets: Path | None, jobs: int) -> tuple[dict[str, dict], float]:
    """Every hand-in's (score, verdict per test, status, memory) under ``setting``, and the wall time."""
    driver, threads = setting.split(":")
    rubric = out.with_suffix(".toml")
    rubric.write_text(f"llvmpipe_threads = {int(threads)}\ntimeout_s = 600\n", encoding="utf-8")
    env = {**os.environ, "LP_NUM_THREADS": "16", "GALLIUM_DRIVER": driver}  # a 16-core host's environment
    cmd = [sys.executable, "-m", "vc10.cli", "grade-batch", str(hand_ins), "--out", str(out), "--rubric", str(rubric)]
    cmd += ["--jobs", str(jobs), "--no-overview"] + (["--assets", str(assets)] if assets else [])
    start = time.monotonic()
    subprocess.run(cmd, env=env, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    elapsed = time.monotonic() - start
    found = {}
    for res in sorted(out.glob("*/results.json")):
        data = json.loads(res.read_text(encoding="utf-8"))
        extra = data.get("extra_data", {})
        found[res.parent.name] = {
            "score": data.get("score"),
            "tests": {t["name"]: t.get("status") for t in data.get("tests", [])},
            "status": extra.get("status"),
            "renderer": extra.get("renderer", ""),
            "memory": extra.get("memory", {}),
        }
    return found, elapsed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--assets", type=Path, help="the course's exercise folder (default: vc10's own scene)")
    ap.add_argument("--only", nargs="*", default=[], help="corpus hand-ins to grade (default: all)")
    ap.add_argument("--settings", default=",".join(SETTINGS), help="DRIVER:THREADS,... (the baseline is llvmpipe:2)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", type=Path, help="keep the hand-ins and grades here (a second run resumes)")
    args = ap.parse_args()
    settings = args.settings.split(",")
    if BASELINE not in settings:
        settings.insert(0, BASELINE)
    with tempfile.TemporaryDirectory(prefix="vc10-matrix-") as tmp:
        work = args.work or Path(tmp)
        hand_ins = work / "hand-ins"
        if not hand_ins.is_dir():
            hand_ins.mkdir(parents=True)
            _hand_ins(args.only, hand_ins)
        runs = {s: grade(s, hand_ins, work / s.replace(":", "-"), args.assets, args.jobs) for s in settings}
    base, base_s = runs[BASELINE]
    print(
        "| setting | renderer | hand-ins | verdicts and scores as at llvmpipe:2 | memory stops | "
        "peak private resident MB (max / median) | peak data segment MB (max) | time vs llvmpipe:2 |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    bad = False
    for s, (found, elapsed) in runs.items():
        same = [
            n
            for n in base
            if n in found and (found[n]["score"], found[n]["tests"]) == (base[n]["score"], base[n]["tests"])
        ]
        stops = [n for n, f in found.items() if f["status"] != "graded"]  # a memory stop, vc10's or a student's
        peaks = sorted(f["memory"].get("peak_mb", 0.0) for f in found.values())
        data = max((f["memory"].get("data_segment_peak_mb", 0.0) for f in found.values()), default=0.0)
        renderer = next((f["renderer"] for f in found.values() if f["renderer"]), "?").split(" (")[0]
        median = peaks[len(peaks) // 2] if peaks else 0.0
        seen = sorted({f["memory"].get("llvmpipe_threads_seen", "?") for f in found.values()}, key=str)
        print(
            f"| {s} | {renderer} | {len(found)} | {len(same)}/{len(base)} | {len(stops)} | "
            f"{max(peaks, default=0.0):.0f} / {median:.0f} | {data:.0f} | {', '.join(map(str, seen))} | {elapsed / base_s:.2f} |"
        )
        for n in sorted(set(base) - set(same)):
            bad = True
            got = found.get(n, {})
            print(
                f"    {n}: {got.get('score')} {got.get('status')} (llvmpipe:2: {base[n]['score']} {base[n]['status']})"
            )
        for n in stops:
            print(f"    {n}: {found[n]['status']}")
        bad |= bool(stops)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
