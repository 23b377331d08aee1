#!/usr/bin/env python3
"""The two judges of what the course page compiles, side by side: agreement with the page, and time.

    python scripts/webgl_judges.py [--assets ../shared/exercise] [--markdown out.md]

Every fragment shader the project's tests and corpus hold: each hand-in of ``tests/submissions``
and ``tests/hostile`` as the page would read it, the cases of ``tests/test_page_semantics.py``
(the course page's template with one edit each; with ``--assets``), and the WebGL snippets of
``tests/test_grade.py``. Each is judged by

- ``page``: Chromium's own WebGL compiler with the course's vertex shader (:mod:`vc10.browser.webglcheck`,
  as a grade calls it), the verdict every other column is held against;
- ``rules``: vc10's WebGL 1 rules, glslangValidator where installed, and Mesa's compile of the
  whole program (:func:`vc10.grading.webgl.check_webgl1`, as a grade without the browser judges).

It prints, per judge, how many shaders it refuses, how many verdicts agree with the page's and
the mean time of one verdict (the page's: with its browser running; its launch and first
context, once, on a line of their own), and every disagreement by name. No disk cache is used.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # the tests' own case tables


def shaders(assets: Path | None, scratch: Path) -> Iterator[tuple[str, str]]:
    """(name, the GLSL string the page hands gl.shaderSource) for every shader the project holds."""
    from vc10.core.jsmodule import module_string
    from vc10.errors import InputError
    from vc10.grading.handin.submission import SubmissionError, read_submission

    for folder in ("submissions", "hostile"):
        for path in sorted((REPO / "tests" / folder).iterdir()):
            if path.name == "expected.json" or path.name.startswith("."):
                continue
            try:
                yield f"{folder}/{path.name}", read_submission(path, scratch / path.name).fragment.text
            except (SubmissionError, InputError):  # no shader the page would compile: no judge asked
                continue
    if assets is not None:
        from tests.test_page_semantics import SHADER_CASES

        template = (assets / "page" / "shaders" / "fragmentShader.js").read_text(encoding="utf-8")
        for name, (edit, _) in sorted(SHADER_CASES.items()):
            yield f"page case: {name}", module_string(edit(template), "fragmentShader.js").text  # type: ignore[operator]
    from tests import test_grade

    marks = getattr(test_grade.test_webgl1_findings, "pytestmark", [])
    for mark in marks:
        if mark.name == "parametrize":
            for k, (snippet, _) in enumerate(mark.args[1]):
                yield f"test_grade snippet {k + 1}", snippet


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--assets", type=Path, help="the course's exercise folder: its page's cases and vertex shader")
    ap.add_argument("--markdown", type=Path, help="also write the table as Markdown")
    args = ap.parse_args()

    from vc10.browser.webglcheck import PageCompiler
    from vc10.core.context import create_context
    from vc10.core.shaders import ShaderSource, compile_program, load_shader
    from vc10.grading.webgl import check_webgl1

    vertex_path = (
        args.assets / "page" / "shaders" / "vertexShader.js" if args.assets else REPO / "shaders" / "bauble.vert"
    )
    vertex = load_shader(vertex_path)
    ctx = create_context()
    rows: list[tuple[str, bool, bool]] = []  # name, the page refuses, the rules refuse
    t_page: list[float] = []
    t_rules: list[float] = []
    with tempfile.TemporaryDirectory(prefix="vc10-judges-") as tmp:
        t0 = time.perf_counter()
        page = PageCompiler()
        page.warm()
        launch = time.perf_counter() - t0
        try:
            for name, text in shaders(args.assets, Path(tmp)):
                t0 = time.perf_counter()
                refused_by_page = not page.compile(vertex.text, text).runs
                t_page.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                source = ShaderSource(text, name)
                refused = bool(check_webgl1(source).refusals)
                try:
                    compile_program(ctx, vertex, source).release()
                except Exception:
                    refused = True
                t_rules.append(time.perf_counter() - t0)
                rows.append((name, refused_by_page, refused))
        finally:
            page.close()
            ctx.release()
    n = len(rows)
    agree = sum(p == r for _, p, r in rows)
    lines = [
        f"{n} shaders; the page refuses {sum(p for _, p, _ in rows)}",
        "",
        "| judge | refuses | agrees with the page | mean time of a verdict |",
        "| --- | --- | --- | --- |",
        f"| page (Chromium's WebGL) | {sum(p for _, p, _ in rows)} | {n}/{n} (it is the page's compiler) | "
        f"{1000 * statistics.mean(t_page):.0f} ms, and {launch:.2f} s to launch it and make its first context |",
        f"| rules (vc10's rules, glslang, Mesa) | {sum(r for *_, r in rows)} | {agree}/{n} ({100 * agree / n:.1f} %) | "
        f"{1000 * statistics.mean(t_rules):.0f} ms |",
        "",
    ]
    lines += [f"- disagrees: {name} (page {'refuses' if p else 'compiles'})" for name, p, r in rows if p != r]
    print("\n".join(lines))
    if args.markdown:
        args.markdown.write_text("\n".join(lines) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
