#!/usr/bin/env python3
"""Screenshots of the overview's "Similar hand-ins" and of one pair's side-by-side page, for
docs/grading.md:

    python scripts/similarity_screenshot.py [--out-dir docs]

A Moodle export of six students, each task written its own way (scripts/similarity_corpus.py's
formulations) but that Frank handed in Carla's Phong renamed and reformatted and Bob's reflection
reordered with two lines of his own, and Gina Dan's normal mapping, tangents and reflection; and a
reference folder holding the course solution, which Ada's hand-in is. (The corpus has three
texture forms: Bob and Frank, Carla and Gina write the same one-line Task 2.) Graded with ``vc10 grade-batch --similar-to``; headless
Chromium draws the section and the first pair's page.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from similarity_corpus import REPO, TASKS, copies, write_handin  # noqa: E402

STUDENTS = ("Ada Lovelace", "Bob Brown", "Carla Weber", "Dan Deep")
PHONG, NORMALS, TANGENTS, REFLECTION = (
    "Task 1: Phong",
    "Task 3: Normal mapping",
    "Task 3: Tangents (JavaScript)",
    "Task 4: Reflection",
)


def build(root: Path) -> tuple[Path, Path]:
    export = root / "moodle"
    forms = {task: texts for task, (_, texts) in TASKS.items()}
    chosen = {}
    for k, name in enumerate(STUDENTS):  # each task its own formulation (Ada's is the solution)
        chosen[name] = {task: texts[k % len(texts)] for task, texts in forms.items()}
    frank = {task: texts[4 % len(texts)] for task, texts in forms.items()}
    frank[PHONG] = copies(chosen["Carla Weber"][PHONG], "glsl")[1]  # renamed and reformatted
    frank[REFLECTION] = copies(chosen["Bob Brown"][REFLECTION], "glsl")[3]  # reordered, two lines added
    gina = {task: texts[5 % len(texts)] for task, texts in forms.items()}
    gina[NORMALS] = copies(chosen["Dan Deep"][NORMALS], "glsl")[0]
    gina[TANGENTS] = copies(chosen["Dan Deep"][TANGENTS], "javascript")[1]
    gina[REFLECTION] = copies(chosen["Dan Deep"][REFLECTION], "glsl")[2]
    chosen.update({"Frank Ott": frank, "Gina Rossi": gina})
    for k, (name, regions) in enumerate(chosen.items()):
        write_handin(export / f"{name}_{100001 + k}_assignsubmission_file_" / "exercise11", regions)
    refs = root / "Solutions"
    write_handin(refs / "W11", {task: texts[0] for task, texts in forms.items()})
    return export, refs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out-dir", type=Path, default=REPO / "docs")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    from vc10.browser.chromium import CHROMIUM_ARGS, chromium_path

    with tempfile.TemporaryDirectory() as tmp:
        export, refs = build(Path(tmp))
        out = Path(tmp) / "out"
        cmd = [sys.executable, "-m", "vc10.cli", "grade-batch", str(export), "--out", str(out)]
        subprocess.run(cmd + ["--similar-to", str(refs)], check=True, capture_output=True)
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=chromium_path(), headless=True, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1200, "height": 900})
            page.goto((out / "overview.html").as_uri())
            page.locator("#similar").screenshot(path=str(args.out_dir / "similar.png"))
            first = page.eval_on_selector("section.similar a", "a => a.getAttribute('href')")
            page.goto((out / first).as_uri())
            page.screenshot(path=str(args.out_dir / "similar-pair.png"), full_page=True)
            browser.close()
    print(f"wrote {args.out_dir / 'similar.png'} and {args.out_dir / 'similar-pair.png'}")


if __name__ == "__main__":
    main()
