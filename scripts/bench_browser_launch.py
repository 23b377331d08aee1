#!/usr/bin/env python3
"""How to start the browser that judges what the course page compiles: each way timed, verdicts compared.

    python scripts/bench_browser_launch.py [--assets ../shared/exercise] [--runs 3]

Each way is started ``--runs`` times, interleaved (a noisy machine weighs on all alike): the
launch, then the first WebGL context (the GPU process's start; ``PageCompiler.warm``), then one
compile. Medians, in seconds:

- ``playwright``: Playwright's driver (Node.js) launching Chromium, as vc10 did before;
- ``devtools``: Chromium spawned with its DevTools pipe (:mod:`vc10.browser.devtools`, vc10's
  default), with ``--disable-gpu-compositing``;
- ``devtools, GPU compositing``: the same without that flag;
- ``devtools, in-process GPU``: the default with ``--in-process-gpu`` added.

Then the default and Playwright judge every shader of ``scripts/webgl_judges.py`` and every
field of their verdicts (statuses, info logs, the judge's name) must be the same; the script
exits 1 where one differs. (Chromium's headless shell, ``chrome-headless-shell``, is timed too
where ``VC10_HEADLESS_SHELL`` names one.)
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from webgl_judges import shaders  # noqa: E402

V = "attribute vec4 p;\nvoid main() { gl_Position = p; }\n"
F = "precision mediump float;\nvoid main() { gl_FragColor = vec4(1.0); }\n"


def ways() -> dict[str, Any]:
    from vc10.browser.devtools import LAUNCH_ARGS
    from vc10.browser.webglcheck import PageCompiler

    def devtools(args: tuple[str, ...], exe: str | None = None) -> Any:
        return lambda: PageCompiler(exe, launcher="devtools", args=args)

    out: dict[str, Any] = {
        "playwright": lambda: PageCompiler(launcher="playwright"),
        "devtools": devtools(tuple(LAUNCH_ARGS)),
        "devtools, GPU compositing": devtools(tuple(a for a in LAUNCH_ARGS if a != "--disable-gpu-compositing")),
        "devtools, in-process GPU": devtools((*LAUNCH_ARGS, "--in-process-gpu")),
    }
    shell = os.environ.get("VC10_HEADLESS_SHELL")
    if shell:
        out["chrome-headless-shell"] = devtools(tuple(LAUNCH_ARGS), shell)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", type=Path, help="the course's exercise folder: its page's cases")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    from vc10.browser.webglcheck import PageCompiler

    starts = ways()
    times: dict[str, list[tuple[float, float, float]]] = {name: [] for name in starts}
    for _ in range(args.runs):
        for name, start in starts.items():
            t0 = time.perf_counter()
            compiler = start()
            t1 = time.perf_counter()
            compiler.warm()
            t2 = time.perf_counter()
            assert compiler.compile(V, F).runs
            t3 = time.perf_counter()
            compiler.close()
            times[name].append((t1 - t0, t2 - t1, t3 - t2))
    print(f"medians of {args.runs} starts, s")
    print(f"{'way':<28}{'launch':>8}{'first context':>15}{'a compile':>11}{'to a verdict':>14}")
    for name, rows in times.items():
        med = [statistics.median(r[k] for r in rows) for k in range(3)]
        print(f"{name:<28}{med[0]:8.2f}{med[1]:15.2f}{med[2]:11.3f}{sum(med):14.2f}")
    differ = []
    with tempfile.TemporaryDirectory() as tmp, PageCompiler(launcher="playwright") as pw, PageCompiler() as dt:
        from vc10.core.shaders import load_shader

        vertex = (
            load_shader(args.assets / "page" / "shaders" / "vertexShader.js").text
            if args.assets
            else load_shader(Path(__file__).resolve().parents[1] / "shaders" / "bauble.vert").text
        )
        cases = list(shaders(args.assets, Path(tmp)))
        for name, text in cases:
            if asdict(pw.compile(vertex, text)) != asdict(dt.compile(vertex, text)):
                differ.append(name)
    print(f"verdicts of devtools and playwright: {len(cases) - len(differ)} of {len(cases)} shaders the same")
    for name in differ:
        print(f"- differs: {name}")
    raise SystemExit(1 if differ else 0)


if __name__ == "__main__":
    main()
