"""``verify_in_browser``: a render verdict near the tolerance is decided by Chromium.

Where the comparison that decides a task lies within the rubric's margin of the tolerance, the
reference and the student's frame are drawn again in headless Chromium (``vc10.browser``), inside
the sandboxed child, and the browser's comparison decides; the output says so."""

from __future__ import annotations

from vc10.compare.metrics import compare
from vc10.core.shaders import ShaderSource
from vc10.grading import feedback
from vc10.grading.results import TaskResult
from vc10.grading.workbench import Workbench


def verify_in_browser(
    bench: Workbench, source: ShaderSource, nearness: dict[tuple[float, str], float], tr: TaskResult, failures: list
) -> None:
    """Where the comparison that decides this task lies within the rubric's margin of the
    tolerance, draw it again in Chromium (reference and student) and let the browser decide."""
    tol, margin = bench.rubric.tolerance, bench.rubric.verify_margin
    (t, inp), near = max(nearness.items(), key=lambda kv: kv[1])
    if not (1 / margin <= near <= margin):
        return
    try:
        browser = bench.browser()
        scene, ref_scene = bench.scene_for(source, inp), bench.scene_for(bench.reference, inp)
        aa = bench.rubric.antialiasing != "none"
        c = compare(browser.render(ref_scene, t, aa), browser.render(scene, t, aa), tol)
    except Exception as exc:  # no browser here: say so, keep vc10's verdict
        tr.details.append(f"verify_in_browser: the browser could not re-render it ({exc}); vc10's verdict stands")
        return
    agrees = c.passed == (not any((ft, fi) == (t, inp) for ft, fi, *_ in failures))
    if c.passed and len(failures) <= 1:
        tr.passed = True
        failures.clear()
    elif not c.passed:
        tr.passed = False
    where = f"t = {t:g}{' (coded texture)' if inp == 'coded' else ''}"
    tr.output.append(
        feedback.browser_verified(where, near, browser.info.renderer if browser.info else "Chromium", agrees)
    )
    tr.details.append(f"browser re-render at {where}: {c.summary()}")
