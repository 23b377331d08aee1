#!/usr/bin/env python3
"""Grade the held-out mistakes (heldout.py) with a repo's vc10 and say how many the feedback names.

    python scripts/heldout_feedback/measure.py --venv .venv --repo . [--only NAME[,NAME...]] [--keep DIR]

Issue 36's held-out set: 30 plausible mistakes written by someone who did not build the search and
never seen by the one who did, measured once before (at-44a62b6.txt) and once after
(after-issue-36.txt). Tuning the feedback on them spoils them as a measure: write new ones for that.

Each hand-in is built as scripts/make_corpus.py builds the corpus' (imported from --repo): the
course solution (--repo's shaders/solution.frag) with the mistake's edits, as the course's
shaders/fragmentShader.js module, beside ex11.js with the solution's tangent region. It is graded
sequentially with ``VENV/bin/vc10 grade HANDIN --assets ASSETS --rubric rules.toml --out ...``
(rules.toml sets ``webgl = "rules"`` so no Chromium starts; without that key the default is used),
with --repo first on PYTHONPATH, so the vc10 graded is --repo's even where the venv's editable
install points elsewhere (the baseline graded a snapshot of 44a62b6).
Per mistake: the verdict per test, whether exactly the expected tests failed, the first sentence
of each failing test's feedback and NAMED / NOT NAMED by heldout.KEYWORDS; then the shares.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from types import ModuleType

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import heldout  # noqa: E402  (the set beside this script, not a package)

TAGS = ("task1", "task2", "task3", "task3-js", "task4")
RULES = HERE / "rules.toml"
SENTENCE_END = re.compile(r"(?<=[.!?])\s+(?=[A-Z`(\"'])")


def corpus_module(repo: Path) -> ModuleType:
    """The repo's scripts/make_corpus.py (SOLUTION, JS_SOLUTION, edit, as_module, main_js)."""
    path = repo / "scripts" / "make_corpus.py"
    spec = importlib.util.spec_from_file_location("heldout_make_corpus", path)
    if spec is None or spec.loader is None:
        raise SystemExit(f"cannot import {path}")
    sys.path.insert(0, str(path.parent))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def build(mc: ModuleType, name: str, edits: tuple[tuple[str, str], ...], root: Path) -> Path:
    """The hand-in folder, as make_corpus writes a corpus folder."""
    glsl = mc.edit(mc.SOLUTION, *edits)
    folder = root / name
    (folder / "shaders").mkdir(parents=True)
    (folder / "shaders" / "fragmentShader.js").write_text(mc.as_module(glsl), encoding="utf-8")
    (folder / "ex11.js").write_text(mc.main_js(mc.JS_SOLUTION), encoding="utf-8")
    return folder


def grade(vc10: Path, repo: Path, handin: Path, assets: Path, out: Path) -> dict:
    """results.json of one grade, with --repo's vc10 package first on PYTHONPATH (so a snapshot
    of a repo can be graded with another checkout's venv); with the default rubric where the
    rules rubric is refused."""
    env = {**os.environ, "PYTHONPATH": str(repo)}
    base = [str(vc10), "grade", str(handin), "--assets", str(assets), "--out", str(out)]
    for extra in (["--rubric", str(RULES)], []):
        if out.exists():
            out.unlink()
        p = subprocess.run(base + extra, check=False, capture_output=True, text=True, timeout=600, env=env)
        results = json.loads(out.read_text()) if out.exists() else {}
        if results.get("tests"):
            return results
    raise SystemExit(f"vc10 grade wrote no results for {handin}:\n{p.stdout}\n{p.stderr}")


def first_sentence(output: str) -> str:
    line = output.strip().splitlines()[0] if output.strip() else ""
    return SENTENCE_END.split(line, maxsplit=1)[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--venv", type=Path, required=True, help="a venv with vc10 installed (its bin/vc10 grades)")
    ap.add_argument("--repo", type=Path, required=True, help="the vc10 checkout whose solution and scripts to use")
    ap.add_argument("--assets", type=Path, default=Path(__file__).resolve().parents[2].parent / "shared" / "exercise")
    ap.add_argument("--only", help="comma-separated mistake names")
    ap.add_argument("--keep", type=Path, help="write the hand-ins and results here instead of a temporary folder")
    args = ap.parse_args()

    vc10 = args.venv.resolve() / "bin" / "vc10"
    if not vc10.exists():
        raise SystemExit(f"{vc10} does not exist")
    mc = corpus_module(args.repo.resolve())
    names = list(heldout.HELDOUT)
    if args.only:
        names = [n.strip() for n in args.only.split(",")]
        unknown = [n for n in names if n not in heldout.HELDOUT]
        if unknown:
            raise SystemExit(f"unknown mistakes: {unknown}")

    tmp = None
    if args.keep:
        root = args.keep
        root.mkdir(parents=True, exist_ok=True)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="heldout36-")
        root = Path(tmp.name)

    per_task: dict[str, list[bool]] = {}
    invalid: list[str] = []
    for name in names:
        edits, fails, what = heldout.HELDOUT[name]
        folder = root / "handins"
        shutil.rmtree(folder / name, ignore_errors=True)
        handin = build(mc, name, edits, folder)
        results = grade(vc10, args.repo.resolve(), handin, args.assets, root / f"{name}.results.json")
        tests = {t: r for r in results.get("tests", []) for t in r.get("tags", []) if t in TAGS}
        failed = {t for t, r in tests.items() if r.get("status") != "passed"}
        valid = failed == set(fails)
        verdicts = " ".join(f"{t}={'FAIL' if t in failed else 'pass'}" for t in TAGS if t in tests)
        print(f"== {name}: {what}")
        print(f"   verdicts: {verdicts}")
        print(
            f"   expected failing {sorted(fails)}: {'OK (only those)' if valid else 'NO: failed ' + str(sorted(failed))}"
        )
        if not valid:
            invalid.append(name)
        all_named = True
        for t in sorted(failed):
            sentence = first_sentence(tests[t].get("output", ""))
            ok = t in fails and heldout.named(sentence, heldout.KEYWORDS[name])
            all_named &= ok or t not in fails
            print(f"   {t}: {'NAMED' if ok else 'NOT NAMED'}: {sentence}")
        for t in fails:
            per_task.setdefault(t, []).append(valid and all_named)
        sys.stdout.flush()

    print()
    total = [v for vs in per_task.values() for v in vs]
    for t in sorted(per_task):
        vs = per_task[t]
        print(f"{t}: named {sum(vs)}/{len(vs)} ({100 * sum(vs) / len(vs):.0f} %)")
    if total:
        print(f"overall: named {sum(total)}/{len(total)} ({100 * sum(total) / len(total):.0f} %)")
    if invalid:
        print(f"INVALID (did not fail exactly their expected tests): {', '.join(invalid)}")
    if tmp is not None:
        tmp.cleanup()


if __name__ == "__main__":
    main()
