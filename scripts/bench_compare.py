#!/usr/bin/env python3
"""Benchmark comparison against rendering, in one run.

    python scripts/bench_compare.py [--repeat 9]

Times (medians) one warm render of the default scene at 1200x900 (the baseline), and comparing
two such frames: all metrics but FLIP, then FLIP alone; each also as a ratio to the render.
"""

from __future__ import annotations

import argparse

import vc10
from _bench import median_ms
from vc10.compare import compare, flip_metrics




def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()
    ctx = vc10.create_context()
    r = vc10.Renderer(ctx)
    scene = vc10.default_scene()
    a = r.render(scene, 0.0)
    b = r.render(scene, 0.05)  # a slightly different frame: the window search has work to do
    render = median_ms(lambda: r.render(scene, 0.0), args.repeat)
    comp = median_ms(lambda: compare(a, b), args.repeat)
    ident = median_ms(lambda: compare(a, a), args.repeat)
    flip = median_ms(lambda: flip_metrics(a, b), max(3, args.repeat // 3))
    print(f"{'case (1200x900)':<36}{'ms':>9}{'x render':>10}")
    for label, ms in (("warm render, default scene", render), ("compare, all metrics but FLIP", comp),
                      ("compare, identical frames", ident), ("FLIP (flip-evaluator)", flip)):
        print(f"{label:<36}{ms:9.1f}{ms / render:10.2f}")
    r.release()
    ctx.release()


if __name__ == "__main__":
    main()
