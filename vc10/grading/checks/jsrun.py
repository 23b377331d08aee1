"""Task 3a's page, run: the student's main JavaScript file in a child of its own, and its failures.

The whole file runs as the ES module the page loads (``vc10.grading.sandbox.modulepage``: a Node
child with jsdom's globals, else mini-racer's V8 child, ``vc10.grading.sandbox.pageloop``), with
gl-matrix 2.8.1 from its npm package; a region without its file runs in the course's own loop
over the triangles. What the run records (the tangents per triangle, the upload) is judged in
``vc10.grading.checks.jstask`` and ``vc10.grading.checks.jsupload``; where the page stops is told
here (the words are ``vc10.grading.feedback.tangents``').
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vc10.exercise.lighting import JAVASCRIPT as LIGHTING_JS
from vc10.grading.feedback import tangents as tangent_words
from vc10.grading.handin.javascript import JS_LABEL, JSRegion, JSTaskError


@dataclass(frozen=True)
class RegionRun:
    pair: tuple[np.ndarray, np.ndarray]
    recorded: np.ndarray
    page: Any = None  # the whole file's ``pageloop.LoopRun`` (what it uploads); None: a region alone


def run_loop(
    region: JSRegion,
    mesh: tuple[np.ndarray, np.ndarray, np.ndarray],
    gl_matrix: Path,
    timeout_s: float = 10.0,
    memory_mb: int = 128,
    modules: tuple[tuple[str, str], ...] | None = None,
    cache_root: Path | None = None,
) -> RegionRun:
    """Run the page around ``region`` in a child of its own, as the page runs it, over ``mesh``
    (positions, uvs, faces): the student's whole file when ``region`` comes from one, else the
    course's loop around it (``modules``: what the file's imports load,
    ``modulepage.page_modules``; vc10's copies of the course's shaders where None;
    ``cache_root``: vc10's disk cache, where jsdom's bundle may lie). Its ``pair``: (tangents,
    bitangents), (F, 3) float64, NaN where the page added nothing for a triangle."""
    from vc10.grading.sandbox import modulepage, pageloop

    positions, uvs, faces = mesh
    # a region alone runs in the course's loop (mini-racer's child)
    child = modulepage.page_child(gl_matrix, cache_root) if region.text else pageloop.V8Child(gl_matrix)
    try:
        prog = program(region, len(faces), len(positions), child, modules)
        ran = pageloop.run(prog, positions, uvs, faces, gl_matrix, timeout_s, memory_mb, child=child)
    except pageloop.LoopFailure as exc:
        raise loop_error(region, exc, timeout_s, memory_mb) from None
    finally:
        child.close()
    return region_run(region, ran)


def program(
    region: JSRegion, triangles: int, vertices: int, child: Any, modules: tuple[tuple[str, str], ...] | None = None
) -> Any:
    """The ``vc10.grading.sandbox.pagescript.Program`` the page runs ``region`` in, for ``child``
    (a ``pageloop.V8Child``): the student's whole file when the region comes from one (a module
    importing ``modules`` where the child runs modules), else the course's loop around it."""
    from vc10.grading.sandbox import modulepage, pagescript

    if region.text and child.modules:
        return pagescript.module_program(
            region.text,
            region.start,
            region.end,
            (triangles, vertices),
            (child.mesh_name, child.page_name),
            modules
            if modules is not None
            else modulepage.page_modules(LIGHTING_JS),  # the tests' regions: the course's
        )
    if region.text:
        return pagescript.page_program(
            region.text, region.start, region.end, triangles, vertices, child.mesh_name, child.page_name
        )
    return pagescript.loop_program(pagescript.template_loop(region.body, region.first_line), triangles, child.mesh_name)


def loop_error(region: JSRegion, exc: Any, timeout_s: float, memory_mb: int) -> JSTaskError:
    """A ``vc10.grading.sandbox.pageloop.LoopFailure`` as the student's error: where the page
    stops, and that it then draws no bauble."""
    where = f"{region.label}:{region.first_line}"
    if exc.kind == "timeout":
        return JSTaskError(tangent_words.page_timeout(where, timeout_s))
    if exc.kind == "memory":
        return JSTaskError(tangent_words.page_memory(where, memory_mb))
    if exc.kind != "throws":
        return JSTaskError(tangent_words.page_not_run(where, exc.message))
    at = f"{region.label}:{exc.line}" if exc.line else region.label
    end = region.first_line + region.body.count("\n")
    inside = exc.line is not None and region.first_line <= exc.line <= end
    if exc.parse:
        return JSTaskError(tangent_words.page_not_a_module(at, region.label, exc.message))
    return JSTaskError(tangent_words.page_throws(at, JS_LABEL if inside else None, exc.message))


def region_run(region: JSRegion, ran: Any) -> RegionRun:
    """The tangents of a finished ``vc10.grading.sandbox.pageloop.LoopRun`` (a loop left early is an error)."""
    if not ran.finished and region.text and not ran.recorded.any() and not ran.drawn:
        raise JSTaskError(tangent_words.page_never_loops(f"{region.label}:{region.first_line}"))
    if not ran.finished:
        raise JSTaskError(tangent_words.page_loop_left(f"{region.label}:{region.first_line}"))
    if region.text and not ran.drawn:
        raise JSTaskError(tangent_words.page_never_draws(region.label))
    return RegionRun((ran.tang, ran.bitang), ran.recorded, ran if region.text else None)


def with_solution(region: JSRegion, js: Any) -> JSRegion | None:
    """The student's file with the course solution's region (``js.solution``) in place of theirs:
    the page whose upload is the reference (None for a region alone, or an exercise without one)."""
    if not region.text or not js.solution:
        return None
    text = region.text[: region.start] + js.solution + region.text[region.end :]
    return JSRegion(
        js.solution, region.first_line, region.how, region.label, text, region.start, region.start + len(js.solution)
    )
