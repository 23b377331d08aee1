#!/usr/bin/env python3
"""A screenshot of a failing student's report, for docs/grading.md:

    python scripts/report_screenshot.py [--assets ../shared/exercise] [--out docs/report.png]

Grades a hand-in that fails three tests (Blinn-Phong in Task 1, the green channel flipped in
Task 3, the tangents swapped in Task 3's JavaScript: tests/submissions/bad_blinn_and_green_flipped
with bad_js_swapped's ex11.js) with ``vc10 grade --report``, then has headless Chromium draw the
top of the page (1100 px wide).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _screenshot import chromium, screenshot  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO / "tests" / "submissions"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", help="the course's exercise folder (default: vc10's own scene)")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "report.png")
    ap.add_argument("--height", type=int, default=1900)
    args = ap.parse_args()
    chromium()  # before the grading, not after it
    with tempfile.TemporaryDirectory() as tmp:
        sub = Path(tmp) / "carla"
        shutil.copytree(CORPUS / "bad_blinn_and_green_flipped", sub)
        shutil.copyfile(CORPUS / "bad_js_swapped" / "ex11.js", sub / "ex11.js")
        report = Path(tmp) / "report.html"
        cmd = [sys.executable, "-m", "vc10.cli", "grade", str(sub), "--out", str(Path(tmp) / "r.json")]
        cmd += ["--report", str(report)] + (["--assets", args.assets] if args.assets else [])
        subprocess.run(cmd, check=True, capture_output=True)
        screenshot(report, args.out, 1100, args.height, Path(tmp) / "profile")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
