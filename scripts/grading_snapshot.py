#!/usr/bin/env python3
"""Everything the grader says, written to a folder, so that two versions can be compared byte for byte.

    python scripts/grading_snapshot.py OUT [--assets ../shared/exercise]      # this tree's outputs
    python scripts/grading_snapshot.py OUT --baseline REF [--assets ...]      # both, then compared
    python scripts/grading_snapshot.py --compare A B                          # two snapshot folders

A refactoring of the grader must leave every verdict, message, results.json and report as it was.
This grades, with whole ``vc10`` processes as users start them:

- every hand-in of the project's corpus (tests/submissions) and of the hostile suite
  (tests/hostile), with ``vc10 grade --report``, against vc10's own scene;
- the real hand-ins: the course's page as students receive it (the template,
  ``../shared/exercise/page``) and the course solution, against the course's assets (``--assets``);
- the corpus as one ``grade-batch`` (summary.csv, summary.json, the overview, each results.json).

Each case keeps its exit code, stdout, stderr, results.json and report. What is not the grader's
answer is blanked before the bytes are compared: the time a grade took (``execution_time``, the
report's and overview's seconds), the temporary folder's path, where vc10's own shaders are
installed (a link error names the vertex shader's file: the baseline's venv, or this source
tree), the order in which a batch's parallel grades finish (its progress lines are sorted), and
results.json's `extra_data.memory` (a measured peak: it differs from run to run).
Two hand-ins draw what GL leaves undefined (:data:`UNDEFINED`): their numbers and pictures are
blanked, their words still compared. ``--baseline REF`` checks REF out
in a git worktree and installs it in a venv of its own (as ``scripts/bench_grade.py`` does), and
prints the files that differ; exit 1 if any does.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_grade import REPO, Side, baseline_side  # noqa: E402

CORPUS = REPO / "tests" / "submissions"
HOSTILE = REPO / "tests" / "hostile"


def cases(assets: Path | None) -> dict[str, tuple[Path, list[str]]]:
    """name -> (what is handed in, the grade's extra arguments)."""
    out: dict[str, tuple[Path, list[str]]] = {}
    for folder, tag in ((CORPUS, "corpus"), (HOSTILE, "hostile")):
        for p in sorted(folder.iterdir()):
            if p.is_dir() or p.suffix in {".js", ".zip", ".glsl", ".frag"}:
                out[f"{tag}-{p.name}"] = (p, [])
    if assets is not None:
        page = assets / "page"
        if page.is_dir():
            out["real-course-template"] = (page, ["--assets", str(assets)])
        out["real-course-solution"] = (CORPUS / "ok_solution", ["--assets", str(assets)])
    return out


_TIMES = [
    (re.compile(rb'"execution_time": [0-9.eE+-]+'), b'"execution_time": <time>'),
    (re.compile(rb"\b\d+(\.\d+)? ?(s|ms|seconds)\b"), b"<time>"),
]


UNDEFINED = {"hostile-no_fragcolor", "hostile-inf_fragcolor"}
"""Hand-ins whose pixels GL leaves undefined: a shader that never writes ``gl_FragColor``, and one
that divides by zero. llvmpipe draws them differently from run to run (measured on one commit,
three runs each: 849-1988 NaN/Inf pixels for the first, 4120-5401 and RMS 66.703-66.737 for the
second), so their figures are not the grader's answer; the sentences around them are."""

_PROGRESS = re.compile(rb"^\d+/\d+ ", re.M)
_OWN_SHADERS = re.compile(rb"[^\s\"'<>]*/(?:vc10/_shaders|shaders)/(?=[\w.-]+\.(?:vert|frag|glsl)\b)")
_PICTURE = re.compile(rb"data:image/png;base64,[A-Za-z0-9+/=]+")


def _outside_pictures(data: bytes, fix: Callable[[bytes], bytes]) -> bytes:
    """``fix`` applied to the text between a report's embedded pictures, never inside one: a time
    pattern matched inside base64 (``+9s+``) and a path pattern then ran over the picture's rest,
    backtracking quadratically (minutes a report)."""
    out, pos = [], 0
    for m in _PICTURE.finditer(data):
        out += [fix(data[pos : m.start()]), m.group()]
        pos = m.end()
    return b"".join([*out, fix(data[pos:])])


def _without_memory(data: bytes) -> bytes:
    """results.json without ``extra_data.memory`` (a grade's peak memory: measured, it differs from
    run to run, and commits before 34 wrote none), written back as vc10 writes it."""
    try:
        doc = json.loads(data)
    except ValueError:
        return data
    if not isinstance(doc, dict) or "memory" not in doc.get("extra_data", {}):
        return data
    del doc["extra_data"]["memory"]
    return (json.dumps(doc, indent=2) + "\n").encode()


def normalised(data: bytes, tmp: Path, name: Path) -> bytes:
    """The bytes without what differs between two runs of one version (see the module docstring)."""
    if name.name == "results.json":
        data = _without_memory(data)

    def text(part: bytes) -> bytes:
        part = part.replace(str(tmp).encode(), b"<tmp>")
        for pattern, repl in _TIMES:
            part = pattern.sub(repl, part)
        return _OWN_SHADERS.sub(b"<vc10's shaders>/", part)

    data = _outside_pictures(data, text)
    if name.parts[0] in UNDEFINED:
        data = re.sub(rb"\d+(\.\d+)?", b"<n>", _PICTURE.sub(b"<picture>", data))
    if name.parts[0] == "batch" and name.name == "stderr":
        data = b"".join(sorted(_PROGRESS.sub(b"", data).splitlines(keepends=True)))
    return data


def snapshot(side: Side, dest: Path, assets: Path | None, jobs: int) -> None:
    """Grade every case with ``side``'s vc10 and write what it said under ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix="vc10-snap-"))
    try:

        def one(item: tuple[str, tuple[Path, list[str]]]) -> None:
            name, (path, extra) = item
            work = tmp / name
            work.mkdir()
            done = subprocess.run(
                [side.python, "-m", "vc10.cli", "grade", str(path), "--out", str(work / "results.json")]
                + ["--report", str(work / "report.html"), *extra],
                capture_output=True,
                env=side.env,
                cwd=side.cwd,
            )
            (work / "exit").write_text(f"{done.returncode}\n")
            (work / "stdout").write_bytes(done.stdout)
            (work / "stderr").write_bytes(done.stderr)

        with ThreadPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(one, cases(assets).items()))
        batch = tmp / "batch"
        done = subprocess.run(
            [side.python, "-m", "vc10.cli", "grade-batch", str(CORPUS), "--out", str(batch), "--jobs", str(jobs)],
            capture_output=True,
            env=side.env,
            cwd=side.cwd,
        )
        (batch / "exit").write_text(f"{done.returncode}\n")
        (batch / "stdout").write_bytes(done.stdout)
        (batch / "stderr").write_bytes(done.stderr)
        for f in sorted(tmp.rglob("*")):
            if f.is_file():
                out = dest / f.relative_to(tmp)
                out.parent.mkdir(parents=True, exist_ok=True)
                out.write_bytes(normalised(f.read_bytes(), tmp, f.relative_to(tmp)))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def compare(a: Path, b: Path) -> list[str]:
    """The files that differ between two snapshots (or stand in one only), with a short diff each."""
    names = sorted(
        {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
        | {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    )
    problems = []
    for name in names:
        x, y = a / name, b / name
        if not x.is_file() or not y.is_file():
            problems.append(f"{name}: only in {a if x.is_file() else b}")
        elif x.read_bytes() != y.read_bytes():
            lines = difflib.unified_diff(
                x.read_text(errors="replace").splitlines(), y.read_text(errors="replace").splitlines(), lineterm="", n=0
            )
            problems.append(f"{name}: differs\n" + "\n".join(list(lines)[2:12]))
    return problems


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, nargs="?", help="where the snapshot(s) go")
    ap.add_argument("--assets", type=Path, help="the course's exercise folder, for the real hand-ins")
    ap.add_argument("--baseline", help="also snapshot this commit (OUT/baseline) and compare it with this tree")
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("A", "B"), help="only compare two snapshot folders")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    if args.compare:
        problems = compare(*args.compare)
    else:
        if args.out is None:
            ap.error("OUT is needed")
        assets = args.assets.resolve() if args.assets else None
        with tempfile.TemporaryDirectory(prefix="vc10-snapshot-") as tmp_str:
            tmp = Path(tmp_str)
            this = Side("this tree", sys.executable, dict(os.environ), tmp / "cache-this")
            target = args.out / "this" if args.baseline else args.out
            snapshot(this, target, assets, args.jobs)
            if not args.baseline:
                print(f"wrote {target}")
                return
            try:
                snapshot(baseline_side(args.baseline, tmp), args.out / "baseline", assets, args.jobs)
            finally:
                subprocess.run(
                    ["git", "-C", str(REPO), "worktree", "remove", "--force", str(tmp / "baseline")],
                    capture_output=True,
                )
            problems = compare(args.out / "baseline", target)
    n = len({p.parent for p in (args.compare[0] if args.compare else args.out).rglob("exit")})
    print("\n".join(problems) if problems else f"identical: every file of {n} cases")
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
