#!/usr/bin/env python3
"""Measure the similarity pass's default threshold (docs/grading.md, "Similar hand-ins").

    python scripts/similarity_threshold.py [--common 0.25]

The class is scripts/similarity_corpus.py's: per task, independently written correct
formulations, four disguised copies of each (other names and comments; other names and layout;
two with statements swapped and some of the copier's own added), and the distinct task regions of the project's own correct variants (the ok_ hand-ins of tests/submissions,
each the course solution with one documented edit: in the class, in no pair counted). Every pair is
compared as ``vc10 grade-batch`` compares them (the template's text left out, fingerprints
weighed by rarity over the whole class). A pair of one origin should be listed, a pair of two
independent formulations should not: for each candidate threshold, how many of each are.

Then the same pairs each as a class of two (``classwide.MIN_WEIGHED``: too few regions to weigh by
rarity, every shared fingerprint weighs 1): the threshold such a small class is listed from
(``classwide.SMALL_THRESHOLD``).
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


def listed_share(docs: list[classwide.Doc], i: int, j: int, common: float, small: bool = True) -> float:
    """Regions ``i`` and ``j``'s share in the class ``docs`` as the pass lists it (0 below
    ``MIN_SHARED``, or below ``SMALL_THRESHOLD`` in a class too small to weigh by rarity)."""
    found = classwide.shares(docs, common)
    least = classwide.listing_threshold(0.0, len(classwide.distinct(docs))) if small else 0.0
    for a, b, x, y in zip(found.i, found.j, found.share, found.shared):
        if {int(a), int(b)} == {i, j}:
            return float(x) if y >= classwide.MIN_SHARED and x >= least - 1e-6 else 0.0
    return 0.0


def measure(task: str, rows: list[tuple[str, str]], tmp: Path, reader: classwide.Reader, common: float) -> tuple:
    """Per copy: a class of every formulation, the project's variants and that one copy (one
    student copied another: the copied wording two regions hold); the copy's share with its origin
    (one origin) and with every other formulation (two origins); and every two formulations in a
    class without copies. Then the same pairs each as a class of two."""
    language = TASKS[task][0]
    known = {text for _, text in rows}
    extra = [v for v in variants(task, tmp) if v[1] not in known]
    forms = [r for k, r in enumerate(rows) if k == 0 or rows[k - 1][0] != r[0]]
    copies = [r for r in rows if r not in forms]
    same, other, same2, other2 = [], [], [], []
    base = docs_of(task, forms + extra, language, reader)
    n = len(classwide.distinct(base)) + 1
    print(
        f"{task}: a class of {n} regions", "(weighed)" if n >= classwide.MIN_WEIGHED else "(too few to weigh by rarity)"
    )
    for i in range(len(forms)):
        for j in range(i + 1, len(forms)):
            other.append(listed_share(base, i, j, common))
            other2.append(listed_share([base[i], base[j]], 0, 1, common, small=False))
    for copy in copies:
        docs = base + docs_of(task, [copy], language, reader)
        c = len(docs) - 1
        for i, (origin, _) in enumerate(forms):
            (same if origin == copy[0] else other).append(listed_share(docs, i, c, common))
            (same2 if origin == copy[0] else other2).append(listed_share([docs[i], docs[c]], 0, 1, common, small=False))
    return same, other, same2, other2


def textbook(reader: classwide.Reader, tmp: Path, common: float) -> None:
    """The plain textbook max-form Phong (the corpus's second form) written by k students of a
    class alike (names aside): the share of two of them, as k grows."""
    from similarity_corpus import PHONG, renamed

    task = "Task 1: Phong"
    known = {text for _, text in corpus()[task]}
    rest = [r for k, r in enumerate(corpus()[task]) if k % 5 == 0 and r[1] != PHONG[1]]
    rest += [v for v in variants(task, tmp) if v[1] not in known]
    for k in (2, 4, 6, 10):
        same = [("textbook", renamed(PHONG[1], style % 4)) for style in range(k)]
        docs = docs_of(task, same + rest, "glsl", reader)
        print(f"  {k:2d} of {len(docs)} write it: two of them {100 * listed_share(docs, 0, 1, common):.0f} % alike")


def table(same: list[float], other: list[float], thresholds: tuple[float, ...]) -> None:
    print("threshold  one origin listed  two origins listed (false flags)")
    for t in thresholds:
        hit = sum(x >= t - 1e-6 for x in same)
        false = sum(x >= t - 1e-6 for x in other)
        print(f"  {100 * t:3.0f} %    {hit:4d}/{len(same)} ({100 * hit / len(same):5.1f} %)   "
              f"{false:4d}/{len(other)} ({100 * false / len(other):5.2f} %)")  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--common", type=float, default=classwide.COMMON)
    args = ap.parse_args()
    reader = classwide.Reader(LIGHTING)
    total: list[list[float]] = [[], [], [], []]
    with tempfile.TemporaryDirectory() as tmp:
        for task, rows in corpus().items():
            got = measure(task, rows, Path(tmp), reader, args.common)
            same, other = got[0], got[1]
            print(
                f"{task}: {len(same)} pairs of one origin, {len(other)} of two; "
                f"highest share of two origins {100 * max(other, default=0):.0f} %; "
                f"one origin: lowest {100 * min(same, default=0):.0f} %, "
                f"listed at {100 * classwide.DEFAULT_THRESHOLD:.0f} %: "
                f"{sum(x >= classwide.DEFAULT_THRESHOLD - 1e-6 for x in same)}/{len(same)}"
            )
            for k in range(4):
                total[k] += got[k]
    print(f"\nall tasks, in a class (weighed where it has 10 regions or more, else listed from 85 %): {len(total[0])} pairs of one origin, {len(total[1])} of two; "
          f"highest share of two origins {100 * max(total[1]):.0f} %")  # fmt: skip
    table(total[0], total[1], (0.3, 0.4, 0.5, 0.55, 0.6, 0.65, 0.7, 0.8, 0.9))
    print("\nthe textbook form written alike by several students of a class of Phong regions:")
    with tempfile.TemporaryDirectory() as tmp:
        textbook(reader, Path(tmp), args.common)
    print(
        f"\nthe same pairs, each a class of two (unweighed): highest share of two origins {100 * max(total[3]):.0f} %"
    )
    table(total[2], total[3], (0.6, 0.7, 0.8, 0.85, 0.9, 0.95))
    return 0


if __name__ == "__main__":
    sys.exit(main())
