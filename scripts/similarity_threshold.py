#!/usr/bin/env python3
"""Measure the similarity pass's default threshold (docs/grading.md, "Similar hand-ins").

    python scripts/similarity_threshold.py [--common 0.25]

The class is scripts/similarity_corpus.py's: per task, independently written correct
formulations, two disguised copies of each (other names and comments; other names and layout),
and the distinct task regions of the project's own correct variants (tests/submissions/ok_*,
each the course solution with one documented edit: in the class, in no pair counted). Every pair is
compared as ``vc10 grade-batch`` compares them (the template's text left out, fingerprints
weighed by rarity over the whole class). A pair of one origin should be listed, a pair of two
independent formulations should not: for each candidate threshold, how many of each are.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from similarity_corpus import REPO, TASKS, corpus  # noqa: E402

from vc10.exercise.lighting import LIGHTING  # noqa: E402
from vc10.grading.similarity import classwide  # noqa: E402
from vc10.grading.similarity.handins import RegionText, regions_of  # noqa: E402


def docs_of(task: str, rows: list[tuple[str, str]], language: str, reader: classwide.Reader) -> list[classwide.Doc]:
    out = []
    boiler = reader.boiler.get(task, frozenset())
    for k, (origin, text) in enumerate(rows):
        region = RegionText(task, text, language, tuple(range(1, text.count("\n") + 2)), f"{k}")
        found = reader.tokenizer.fingerprint(text, language, boiler)
        out.append(classwide.Doc(origin, f"{origin}/{k}", False, region, found))
    return out


def variants(task: str, scratch: Path) -> list[tuple[str, str]]:
    """The distinct regions of the project's correct variants for ``task``: in the class (their
    wording weighs as much as any hand-in's), in no pair counted (most are the course solution with
    one line edited: neither a copy nor an independent formulation)."""
    seen, out = set(), []
    for folder in sorted((REPO / "tests" / "submissions").glob("ok_*")):
        for r in regions_of(folder, scratch / folder.name, LIGHTING):
            if r.task == task and r.text not in seen:
                seen.add(r.text)
                out.append((f"variant {folder.name}", r.text))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--common", type=float, default=classwide.COMMON)
    args = ap.parse_args()
    reader = classwide.Reader(LIGHTING)
    same_all, other_all = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for task, rows in corpus().items():
            language = TASKS[task][0]
            known = {text for _, text in rows}
            rows = rows + [v for v in variants(task, Path(tmp)) if v[1] not in known]
            docs = docs_of(task, rows, language, reader)
            found = classwide.shares(docs, args.common)
            listed = {
                (int(i), int(j)): float(x) if y >= classwide.MIN_SHARED else 0.0
                for i, j, x, y in zip(found.i, found.j, found.share, found.shared)
            }
            same, other = [], []
            for i in range(len(docs)):
                for j in range(i + 1, len(docs)):
                    listed_share = listed.get((i, j), 0.0)
                    if docs[i].key.startswith("variant") or docs[j].key.startswith("variant"):
                        continue
                    (same if docs[i].key == docs[j].key else other).append(listed_share)
            top_other = max(other, default=0.0)
            print(
                f"{task}: {len(docs)} regions; {len(same)} pairs of one origin, {len(other)} of two; "
                f"highest share of two origins {100 * top_other:.0f} %; "
                f"one origin: lowest {100 * min(same, default=0):.0f} %, "
                f"listed at 60 %: {sum(x >= 0.6 for x in same)}/{len(same)}"
            )
            same_all += same
            other_all += other
    print(f"\nall tasks: {len(same_all)} pairs of one origin, {len(other_all)} pairs of two")
    print("threshold  one origin listed  two origins listed (false flags)")
    for t in (0.3, 0.4, 0.5, 0.55, 0.6, 0.65, 0.7, 0.8, 0.9):
        hit = sum(x >= t for x in same_all)
        false = sum(x >= t for x in other_all)
        print(f"  {100 * t:3.0f} %    {hit:4d}/{len(same_all)} ({100 * hit / len(same_all):5.1f} %)   "
              f"{false:4d}/{len(other_all)} ({100 * false / len(other_all):5.2f} %)")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
