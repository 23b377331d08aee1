#!/usr/bin/env python3
"""A screenshot of a class overview, for docs/grading.md:

    python scripts/overview_screenshot.py [--assets ../shared/exercise] [--out docs/overview.png]

Builds a Moodle "Download all submissions" folder of ten students from the corpus (one of them
handed in nothing) and Moodle's grading worksheet with one more participant, grades it with
``vc10 grade-batch --moodle-worksheet``, and has headless Chromium draw the top of overview.html.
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
CLASS = {
    "Ada Lovelace": "ok_solution",
    "Bob Brown": "bad_texture_flipped",
    "Carla Weber": "bad_blinn_phong",
    "Dan Deep": "bad_exponent_40",
    "Emil Lund": "bad_tb_swapped",
    "Fatma Yilmaz": "bad_texture_times_colour",
    "Gül Deneme": "bad_weight_schlick",
    "Hugo Kraft": None,  # handed in nothing
    "Ines Roth": "bad_js_swapped",
    "Jonas Berg": "ok_mat3_tbn",
}
HEADER = (
    '"Identifier","Full name","Email address","Status","Grade","Maximum Grade","Grade can be changed",'
    '"Last modified (submission)","Last modified (grade)","Feedback comments"\r\n'
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", help="the course's exercise folder (default: vc10's own scene)")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "overview.png")
    ap.add_argument("--height", type=int, default=1500)
    args = ap.parse_args()
    chromium()  # before the grading, not after it
    with tempfile.TemporaryDirectory() as tmp:
        export = Path(tmp) / "moodle"
        rows = []
        for k, (name, corpus) in enumerate(CLASS.items(), start=100001):
            folder = export / f"{name}_{k}_assignsubmission_file_"
            folder.mkdir(parents=True)
            if corpus:
                shutil.copytree(CORPUS / corpus, folder / "exercise11")
            rows.append(f'"Participant {k}","{name}","x@example.edu","-","","100,00","Yes","-","-",""\r\n')
        rows.append('"Participant 100099","Kim Late","k@example.edu","No submission","","100,00","Yes","-","-",""\r\n')
        sheet = Path(tmp) / "worksheet.csv"
        sheet.write_bytes(b"\xef\xbb\xbf" + (HEADER + "".join(rows)).encode("utf-8"))
        out = Path(tmp) / "out"
        cmd = [sys.executable, "-m", "vc10.cli", "grade-batch", str(export), "--out", str(out)]
        cmd += ["--moodle-worksheet", str(sheet)] + (["--assets", args.assets] if args.assets else [])
        subprocess.run(cmd, check=True, capture_output=True)
        screenshot((out / "overview.html"), args.out, 1200, args.height, Path(tmp) / "profile")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
