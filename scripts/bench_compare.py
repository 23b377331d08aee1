#!/usr/bin/env python3
"""Benchmark comparison against rendering, in one run.

    python scripts/bench_compare.py [--repeat 9] [--baseline REF]

Times (medians) one warm render of the default scene at 1200x900 (the baseline), and comparing
two such frames: identical, a typical mismatch (a specular exponent of 40), the sky turned (the
scene 0.05 s later: 99 % of pixels differ), very different (the template against the solution),
each with all metrics but FLIP, through `compare` (the RGBA8 path), through the general
whole-frame path it must agree with, and with ``--baseline`` through that commit's `compare`
(its ``vc10/compare/metrics.py``, loaded beside this one: the figures must be the same); then
FLIP alone. Each also as a ratio to the render of the same run.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from _bench import median_ms

import vc10
from vc10.compare.general import compare_general, flip_metrics
from vc10.compare.metrics import compare
from vc10.core.resources import shader_path


def baseline_compare(ref: str):
    """``compare`` of ``ref``'s ``vc10/compare`` package, loaded beside this one as
    ``vc10_baseline_compare`` (its modules' imports of one another redirected there; the other
    stages' imports are this tree's), so that ``metrics.py`` reaches ``ref``'s own ``rgba8.py``."""
    import importlib
    import subprocess

    root = Path(__file__).resolve().parents[1]
    names = subprocess.run(
        ["git", "-C", str(root), "ls-tree", "--name-only", f"{ref}:vc10/compare"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    pkg = Path(tempfile.mkdtemp()) / "vc10_baseline_compare"
    pkg.mkdir()
    for name in (n for n in names if n.endswith(".py")):
        text = subprocess.run(
            ["git", "-C", str(root), "show", f"{ref}:vc10/compare/{name}"], check=True, capture_output=True, text=True
        ).stdout
        text = text.replace("from vc10.compare import", "from vc10_baseline_compare import")
        (pkg / name).write_text(text.replace("vc10.compare.", "vc10_baseline_compare."))
    sys.path.insert(0, str(pkg.parent))
    return importlib.import_module("vc10_baseline_compare.metrics").compare


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--baseline", help="a commit whose compare() to time beside this one's (e.g. HEAD~3)")
    args = ap.parse_args()
    old = baseline_compare(args.baseline) if args.baseline else None
    ctx = vc10.create_context()
    r = vc10.Renderer(ctx)
    scene = vc10.default_scene()
    a = r.render(scene, 0.0)
    a2 = a.copy()
    b = r.render(scene, 0.05)  # a slightly different frame: the window search has work to do
    c = r.render(vc10.default_scene("template"), 0.0)
    with tempfile.TemporaryDirectory() as tmp:  # a typical grading mismatch: one wrong highlight
        e40 = Path(tmp) / "e40.frag"
        e40.write_text(shader_path("solution.frag").read_text().replace("), 50.0);", "), 40.0);"))
        m = r.render(scene.with_(fragment_shader=e40), 0.0)
    render = median_ms(lambda: r.render(scene, 0.0), args.repeat)
    rows = [("warm render, default scene", render)]
    for label, other in (
        ("identical frames", a2),
        ("typical mismatch (exponent 40)", m),
        ("the sky turned (t + 0.05 s)", b),
        ("very different (template)", c),
    ):
        assert compare(a, other) == compare_general(a, other), label
        rows.append((f"compare, {label}", median_ms(lambda other=other: compare(a, other), args.repeat)))
        rows.append((f"  general path, {label}", median_ms(lambda other=other: compare_general(a, other), args.repeat)))
        if old is not None:
            assert old(a, other).as_dict() == compare(a, other).as_dict(), label
            rows.append((f"  {args.baseline}'s compare, {label}", median_ms(lambda o=other: old(a, o), args.repeat)))
    rows.append(("FLIP (flip-evaluator)", median_ms(lambda: flip_metrics(a, b), max(3, args.repeat // 3))))
    for label, other in (("exponent 40", m), ("t + 0.05 s", b), ("template", c)):
        print(f"{label}: {100 * (a != other).any(axis=-1).mean():.2f} % of pixels differ")
    print(f"{'case (1200x900)':<44}{'ms':>9}{'x render':>10}")
    for label, ms in rows:
        print(f"{label:<44}{ms:9.1f}{ms / render:10.2f}")
    r.release()
    ctx.release()


if __name__ == "__main__":
    main()
