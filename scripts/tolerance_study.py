#!/usr/bin/env python3
"""Measure the default tolerance's margins: other rasterizers must pass, wrong renders must fail.

    python scripts/tolerance_study.py [--markdown docs/tolerances.md]

For every reference case it renders the case under llvmpipe (as the references were made), under
llvmpipe with one thread (LP_NUM_THREADS=1) and under softpipe (GALLIUM_DRIVER=softpipe), each in
its own process, and the deliberately wrong variants of vc10.study.variants under llvmpipe; it compares
each with the stored reference and prints the metrics, the verdict and the margin to the nearest
limit (>1 means inside the tolerance for a pass; for a wrong render, how far past a limit it is).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import vc10  # noqa: E402
from vc10.compare import references  # noqa: E402
from vc10.compare.general import Comparison  # noqa: E402
from vc10.compare.metrics import compare  # noqa: E402
from vc10.compare.tolerance import DEFAULT_TOLERANCE, Tolerance, closeness  # noqa: E402
from vc10.study.variants import WRONG  # noqa: E402

RASTERIZERS = {
    "llvmpipe": {},
    "llvmpipe 1 thread": {"LP_NUM_THREADS": "1"},
    "softpipe": {"GALLIUM_DRIVER": "softpipe"},
}


def worker(out: Path) -> None:
    ctx = vc10.create_context()
    r = vc10.Renderer(ctx)
    frames = {name: references.render_case(r, case) for name, case in references.CASES.items()}
    frames["_renderer"] = np.array(vc10.context_info(ctx).renderer)
    np.savez_compressed(out, **frames)
    r.release()
    ctx.release()


def render_under(env: dict[str, str], tmp: Path) -> dict[str, np.ndarray]:
    out = tmp / f"frames-{abs(hash(tuple(env.items())))}.npz"
    subprocess.run([sys.executable, __file__, "--worker", str(out)], check=True, env={**os.environ, **env})
    data = np.load(out)
    return {k: data[k] for k in data.files}


def margin(c: Comparison, tol: Tolerance) -> float:
    """min over limits of limit / value (>1 inside the tolerance); inf when all values are 0."""
    worst = closeness(c, tol)
    return 1.0 / worst if worst > 0 else float("inf")


def excess(c: Comparison, tol: Tolerance) -> float:
    """max over limits of value / limit (>1: past that limit)."""
    return closeness(c, tol)


def study(tol: Tolerance = DEFAULT_TOLERANCE) -> tuple[list[tuple], list[tuple]]:
    ctx = vc10.create_context()
    renderer = vc10.Renderer(ctx)
    refs = {name: references.load_reference(references.store_dir(), name)[0] for name in references.CASES}
    should_pass, should_fail = [], []
    with tempfile.TemporaryDirectory() as tmp_str:
        tmp = Path(tmp_str)
        for label, env in RASTERIZERS.items():
            frames = render_under(env, tmp)
            who = str(frames.pop("_renderer"))
            for name, frame in frames.items():
                c = compare(refs[name], frame, tol)
                should_pass.append((name, f"{label} ({who})", c, margin(c, tol)))
        for name, case in references.CASES.items():
            for label, make in WRONG.items():
                work = tmp / f"{name}-{label.replace(' ', '_')}"
                try:
                    scene = make(case.scene(), work)
                except ValueError:
                    continue  # the variant does not apply (e.g. the template has no exponent)
                frame = renderer.render(scene, case.time, case.options)
                if np.array_equal(frame, refs[name]):
                    continue  # this shader ignores that input: nothing to detect
                c = compare(refs[name], frame, tol)
                should_fail.append((name, label, c, excess(c, tol)))
    renderer.release()
    ctx.release()
    return should_pass, should_fail


def markdown(should_pass, should_fail, tol: Tolerance) -> str:
    lines = [
        f"Tolerance: threshold {tol.threshold:g}/255 in a {2 * tol.window + 1}x{2 * tol.window + 1} "
        f"window, at most {100 * tol.max_failing:g} % failing pixels, RMS <= {tol.max_rms:g}, "
        f"|mean shift| <= {tol.max_mean_shift:g}, |local shift| ({tol.local_window}x{tol.local_window}) "
        f"<= {tol.max_local_shift:g}.",
        "",
        "Must pass (other rasterizers and thread counts):",
        "",
        "| case | rendered by | failing % | RMS | mean shift | local shift | verdict | margin |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, who, c, m in should_pass:
        lines.append(
            f"| {name} | {who} | {100 * c.window_failing:.4f} | {c.rms:.3f} | "
            f"{max(c.mean_shift, key=abs):+.3f} | {c.local_shift:.2f} | {'pass' if c.passed else 'FAIL'} | {m:.2f} |"
        )
    lines += [
        "",
        "Must fail (deliberately wrong renders, llvmpipe):",
        "",
        "| case | wrong render | failing % | RMS | mean shift | local shift | verdict | excess |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, label, c, x in should_fail:
        lines.append(
            f"| {name} | {label} | {100 * c.window_failing:.4f} | {c.rms:.3f} | "
            f"{max(c.mean_shift, key=abs):+.3f} | {c.local_shift:.2f} | {'fail' if not c.passed else 'PASS (!)'} | {x:.2f} |"
        )
    ok = all(c.passed for *_, c, _ in should_pass) and not any(c.passed for *_, c, _ in should_fail)
    lines += ["", f"Overall: {'the tolerance separates them' if ok else 'the tolerance does NOT separate them'}."]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--markdown", type=Path, help="also write the tables to this file")
    args = ap.parse_args()
    if args.worker:
        worker(args.worker)
        return
    passing, failing = study()
    text = markdown(passing, failing, DEFAULT_TOLERANCE)
    print(text)
    if args.markdown:
        args.markdown.write_text(
            "# Tolerances\n\nGenerated by `python scripts/tolerance_study.py "
            f"--markdown {args.markdown}`.\n\n" + text + "\n",
            encoding="utf-8",
        )


if __name__ == "__main__":
    main()
