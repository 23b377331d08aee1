"""A class compared with itself and with reference folders (``--similar-to``: the published
solutions, last year's class), task region by task region.

Every fingerprint is weighed by its rarity, as MOSS ignores a passage that more than a set
number of programs hold: the task regions are short, and two independently written correct
Phong functions share most of their wording (``normalize(lightPos - position)``,
``max(dot(N, L), 0.0)``). A fingerprint only two regions hold weighs 1; one that ``df`` of the
``n`` regions hold weighs ``log(n / df) / log(n / 2)``; one that more than half of them
hold (``COMMON``), or that every one of three or more distinct references holds, weighs nothing.
References that hold the same region (two years' folders of one published solution) count once
in all of this, so that a solution published twice does not hide a copy of it. The template's own
text is no fingerprint at all (``Tokenizer.boilerplate``).

A pair's share is the weight of the fingerprints both hold over the mean *count* of the two
regions' fingerprints (the Dice coefficient with the shared part weighed): 100 % for the same
region written in wording only the two hold, whatever its names, layout and comments, and less
the more of it is wording others write too. A pair is listed from ``threshold`` on (measured:
docs/grading.md, ``scripts/similarity_threshold.py``), and only where what it shares weighs at
least ``MIN_SHARED``, so that a one-statement region is listed only where few others wrote that
statement so. A task with fewer than ``MIN_WEIGHED`` distinct regions has too few to weigh by
rarity (in a class of two, every shared fingerprint is "rare"): there every shared fingerprint
weighs 1, and a pair is listed from ``SMALL_THRESHOLD`` on, and said to be unweighed.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vc10.exercise.model import Exercise
from vc10.grading.handin.exports import Entry, discover
from vc10.grading.similarity.fingerprints import Fingerprinted, Tokenizer
from vc10.grading.similarity.handins import RegionText, regions_of, template_regions
from vc10.grading.similarity.marks import shared_spans

DEFAULT_THRESHOLD = 0.40  # measured on the corpus of correct variants and copies (docs/grading.md)
COMMON = 0.5  # a fingerprint more than this share of the regions hold is the exercise's wording
MIN_SHARED = 2.0  # the least weight a listed pair shares: two fingerprints only they hold, or more that few do
MIN_WEIGHED = 10  # a task with fewer regions than this has too few to weigh by rarity
SMALL_THRESHOLD = 0.85  # the threshold there (measured on classes of two: docs/grading.md)
UNWEIGHED = "too few hand-ins to weigh by rarity"


@dataclass
class Doc:
    """One hand-in's (or reference's) region of one task, fingerprinted."""

    key: str  # the hand-in's results folder; a reference's "FOLDER/name"
    who: str  # as the overview names it
    reference: bool
    region: RegionText
    found: Fingerprinted


@dataclass
class Pair:
    """Two regions of a task that share more than the threshold: where, and how much."""

    task: str
    a: Doc
    b: Doc  # a reference, where one of the two is
    share: float  # 0..1
    weighed: bool = True  # False: the task had too few regions to weigh by rarity
    a_spans: list[tuple[int, int]] = field(default_factory=list)  # shared text, offsets in a's region
    b_spans: list[tuple[int, int]] = field(default_factory=list)

    def lines(self, side: Doc, spans: list[tuple[int, int]]) -> list[tuple[int, int]]:
        """The file lines ``spans`` cover in ``side``'s file, as merged ranges."""
        out: list[tuple[int, int]] = []
        for lo, hi in spans:
            a, b = side.region.line_of(lo), side.region.line_of(max(lo, hi - 1))
            if out and a <= out[-1][1] + 1:
                out[-1] = (out[-1][0], max(out[-1][1], b))
            else:
                out.append((a, b))
        return out


@dataclass
class ClassSimilarity:
    threshold: float
    pairs: list[Pair]  # by task (the exercise's order), then share, highest first
    tasks: list[str]
    compared: dict[str, int]  # task -> hand-ins with a region of their own compared
    references: list[str]  # the reference folders' hand-ins, as named
    unweighed: list[str] = field(default_factory=list)  # tasks with too few regions to weigh by rarity
    error: str = ""  # the pass failed (the class was graded all the same): why


def listing_threshold(threshold: float, regions: int) -> float:
    """The share a task's pair is listed from: ``threshold``, raised to ``SMALL_THRESHOLD`` where
    the task has too few regions to weigh by rarity."""
    return threshold if regions >= MIN_WEIGHED else max(threshold, SMALL_THRESHOLD)


def distinct(docs: list[Doc]) -> list[Doc]:
    """``docs`` less every reference whose fingerprints an earlier reference holds alike (one
    published solution in two folders is one reference)."""
    seen: set[frozenset[int]] = set()
    out = []
    for d in docs:
        prints = frozenset(d.found.prints)
        if d.reference:
            if prints in seen:
                continue
            seen.add(prints)
        out.append(d)
    return out


def weights(docs: list[Doc], common: float = COMMON) -> dict[int, float]:
    """Each fingerprint's weight among ``docs`` (the module docstring's rule), for those more than
    one region holds (a fingerprint only one region holds weighs 1 and is shared by none).
    References that hold the same region count once."""
    df: dict[int, int] = defaultdict(int)
    rf: dict[int, int] = defaultdict(int)
    docs = distinct(docs)
    for d in docs:
        for h in d.found.prints:
            df[h] += 1
            rf[h] += d.reference
    n, refs = len(docs), sum(d.reference for d in docs)
    cap = max(2, math.floor(common * n))
    out = {}
    for h, count in df.items():
        if count < 2:
            continue
        if n < MIN_WEIGHED:
            out[h] = 1.0  # too few regions to tell the exercise's wording from a copy's
        elif count > cap or (refs >= 3 and rf[h] == refs):
            out[h] = 0.0  # the exercise's own wording
        else:
            out[h] = 1.0 if count <= 2 else math.log(n / count) / math.log(n / 2)
    return out


@dataclass
class Shares:
    """Every pair of a task's regions that shares a weighed fingerprint (never two references):
    the pair's indices ``i < j``, its share and the weight it shares, as arrays."""

    weights: dict[int, float]
    i: Any
    j: Any
    share: Any
    shared: Any


def shares(docs: list[Doc], common: float = COMMON) -> Shares:
    """One product of the regions' weighed fingerprint matrix with itself: the fingerprints that
    no two regions hold are in no column, so it grows with the class's shared wording."""
    import numpy as np

    w = weights(docs, common)
    column = {h: k for k, h in enumerate(h for h, x in w.items() if x > 0)}
    held = np.zeros((len(docs), len(column)), dtype=np.float32)
    for row, d in enumerate(docs):
        held[row, [column[h] for h in d.found.prints if h in column]] = 1.0
    weight = np.fromiter((w[h] for h in column), dtype=np.float32, count=len(column))
    shared = (held * weight) @ held.T
    # a region's size: its fingerprints' count, the common ones included, so that wording much of
    # the class shares lowers a pair's share instead of cancelling out of it
    total = np.array([len(d.found.prints) for d in docs], dtype=np.float32)
    refs = np.array([d.reference for d in docs], dtype=bool)
    shared[np.ix_(refs, refs)] = 0.0  # two references are never compared
    i, j = np.nonzero(np.triu(shared, 1) > 0)
    return Shares(w, i, j, 2 * shared[i, j] / (total[i] + total[j]), shared[i, j])


def compare_task(task: str, docs: list[Doc], threshold: float) -> list[Pair]:
    """The pairs of ``docs`` whose share is ``threshold`` or more (and who share ``MIN_SHARED``);
    from ``SMALL_THRESHOLD`` on where the task has too few regions to weigh by rarity."""
    found = shares(docs)
    weighed = len(distinct(docs)) >= MIN_WEIGHED
    least = listing_threshold(threshold, len(distinct(docs)))
    listed = (found.shared >= MIN_SHARED) & (found.share >= least - 1e-6)
    pairs = []
    for k, l, share in zip(found.i[listed], found.j[listed], found.share[listed]):
        a, b = (docs[l], docs[k]) if docs[k].reference else (docs[k], docs[l])
        common = {h for h in a.found.prints.keys() & b.found.prints.keys() if found.weights.get(h, 0.0) > 0}
        pairs.append(Pair(task, a, b, float(share), weighed, *shared_spans(a.found, b.found, common)))
    return sorted(pairs, key=lambda p: (-p.share, p.a.who, p.b.who))


@dataclass
class Reader:
    """What reading a class's regions needs once: the lexers, the template's k-grams by task."""

    exercise: Exercise
    tokenizer: Tokenizer = field(default_factory=Tokenizer)
    boiler: dict[str, frozenset[int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for task, r in template_regions(self.exercise).items():
            self.boiler[task] = self.tokenizer.boilerplate(r.text, r.language)


def _docs(entries: list[Entry], scratch: Path, reader: Reader, prefix: str = "") -> list[Doc]:
    docs = []
    for k, e in enumerate(entries):
        if e.path is None:
            continue
        for region in regions_of(e.path, scratch / f"{k}", reader.exercise):
            found = reader.tokenizer.fingerprint(
                region.text, region.language, reader.boiler.get(region.task, frozenset())
            )
            if found.prints:
                # a reference by its folder's name, and the hand-in's within it where it holds several
                key = (prefix if e.key == prefix else f"{prefix}/{e.key}") if prefix else e.key
                who = (prefix if e.shown == prefix else f"{prefix}/{e.shown}") if prefix else e.shown
                docs.append(Doc(key, who, bool(prefix), region, found))
    return docs


def read_class(entries: list[Entry], references: list[Path], scratch: Path, exercise: Exercise) -> list[Doc]:
    """Every task region of the class and of the ``references`` folders (each read as an export or
    a folder of hand-ins is), fingerprinted, the template's text left out."""
    reader = Reader(exercise)
    docs = _docs(entries, scratch / "class", reader)
    for n, (folder, name) in enumerate(zip(references, reference_names(references))):
        found = discover([folder], scratch / f"ref{n}", exercise.fragment_shader_file)
        docs += _docs(found, scratch / f"ref{n}-regions", reader, prefix=name)
    return docs


def reference_names(folders: list[Path]) -> list[str]:
    """Each reference folder's name as the pairs name it: its own name, or as many of its parent
    folders' as tell it from another of the same name (``2023/Solutions``, ``2024/Solutions``)."""
    parts = [folder.resolve().parts or (str(folder),) for folder in folders]
    names = []
    for k, p in enumerate(parts):
        depth = 1
        while depth < len(p) and any(q[-depth:] == p[-depth:] for m, q in enumerate(parts) if m != k):
            depth += 1
        names.append("/".join(p[-depth:]).lstrip("/") or str(folders[k]))
    return names


def pairs_of(docs: list[Doc], exercise: Exercise, threshold: float) -> list[Pair]:
    """The pairs at or above ``threshold``, task by task in the exercise's order."""
    by_task: dict[str, list[Doc]] = defaultdict(list)
    for d in docs:
        by_task[d.region.task].append(d)
    return [p for t in exercise.test_names for p in compare_task(t, by_task[t], threshold)]


def compare_class(
    entries: list[Entry],
    references: list[Path],
    scratch: Path,
    exercise: Exercise,
    threshold: float | None = None,
) -> ClassSimilarity:
    """Every task region of the class against the others and against every hand-in of the
    ``references`` folders."""
    threshold = DEFAULT_THRESHOLD if threshold is None else threshold
    docs = read_class(entries, references, scratch, exercise)
    tasks = list(exercise.test_names)
    compared = {t: sum(not d.reference and d.region.task == t for d in docs) for t in tasks}
    refs = sorted({d.who for d in docs if d.reference})
    regions = {t: len(distinct([d for d in docs if d.region.task == t])) for t in tasks}
    unweighed = [t for t in tasks if 0 < compared[t] and regions[t] < MIN_WEIGHED]
    return ClassSimilarity(threshold, pairs_of(docs, exercise, threshold), tasks, compared, refs, unweighed)
