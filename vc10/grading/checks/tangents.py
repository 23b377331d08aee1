"""The JavaScript tangent test (task 3a): the student's whole main JavaScript file, run as the page
runs it (``vc10.grading.checks.jsrun``) on the grader's mesh, its upload judged against the
solution's (``vc10.grading.checks.jsupload``) and its TASK 3a) region's tangents per triangle
against the float64 formula (``vc10.grading.checks.jstask``); then the course solution's shader
drawn on the student's tangents, so the student sees what their mistake does in the browser.

Two entry points, since the student's page runs in its own child beside the shader tests' renders:
:func:`begin` at the start of a grade, :func:`grade` at its end."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vc10.browser import glmatrix
from vc10.compare.metrics import compare
from vc10.core.images import to_rgba8
from vc10.core.jsmodule import decode, utf16_reason
from vc10.errors import MachineError
from vc10.exercise.model import JSTask
from vc10.grading.checks import jsrun, jstask, jsupload
from vc10.grading.feedback import tangents as tangent_words
from vc10.grading.handin import javascript
from vc10.grading.handin.submission import Submission
from vc10.grading.outcome import DIFFERS, Cause
from vc10.grading.results import Evidence, TaskResult
from vc10.grading.sandbox.modulepage import NO_NODE, page_child, page_modules
from vc10.grading.sandbox.pageloop import LoopFailure, V8Child, mesh_literal
from vc10.grading.workbench import Workbench


@dataclass
class Pending:
    """The tangent test between its start, at the beginning of a grade (the student's loop then
    runs in V8 beside the shader tasks' renders), and its verdict."""

    tr: TaskResult
    decided: bool = False  # the verdict came before V8 (nothing handed in, too large, no region...)
    region: javascript.JSRegion | None = None
    child: V8Child | None = None
    reference: jsupload.PageUpload | None = None  # the solution's page's upload, from the disk cache
    ref_child: V8Child | None = None  # else: the solution's region run in the student's page
    ref_key: str = ""
    modules: tuple[tuple[str, str], ...] = ()  # what the student's file's imports load

    def close(self) -> None:
        for child in (self.child, self.ref_child):
            if child is not None:
                child.close()


def begin(bench: Workbench, sub: Submission, js: JSTask) -> Pending:
    """Read the student's main JavaScript file and hand their loop to a V8 child, or decide now."""
    weight = bench.rubric.weights.get(js.name, 0.0)
    pending = Pending(TaskResult(task=js.number, name=js.name, max_score=weight, tag=js.tag, javascript=True))
    tr = pending.tr
    pending.decided = True
    if sub.javascript is None:
        if bench.renderer.cache.disk is not None:  # the entry, for the next hand-in that has one
            mesh_text(bench)  # (the autograder's set-up warms the caches with a shader alone)
        tr.summary = tangent_words.js_not_submitted(list(js.main_files[:2]))
        return pending
    label = sub.javascript_label or str(sub.javascript)
    gl_matrix = bench.gl_matrix
    if gl_matrix is None:
        tr.graders_fault = True
        tr.summary = tangent_words.JS_NO_GL_MATRIX
        tr.details.append(tangent_words.js_no_gl_matrix_detail(glmatrix.GL_MATRIX_HINT))
        return pending
    try:
        size = sub.javascript.stat().st_size
        if size > javascript.MAX_JS_BYTES:  # read nothing of it: its size alone would exhaust the child
            tr.summary = tangent_words.js_too_large(label, size, javascript.MAX_JS_BYTES)
            return pending
        data = sub.javascript.read_bytes()
        why = utf16_reason(data)
        if why:
            tr.summary = tangent_words.js_cannot_load(label, why)
            return pending
        text = decode(data)  # as the browser decodes a module: bad bytes replaced
    except (OSError, UnicodeDecodeError) as exc:
        tr.summary = tangent_words.js_unreadable(label, exc)
        return pending
    try:
        region = javascript.js_region(text, label, js)
        tr.region = tangent_words.js_region_found(region.how, region.first_line)
    except javascript.JSTaskError as exc:
        tr.summary = tangent_words.js_error(str(exc))
        return pending
    obj = bench.renderer.cache.obj(bench.scene.mesh)
    pending.child = bench.take_v8() or page_child(gl_matrix, _cache_root(bench))
    try:
        mesh = mesh_script(bench)
        pending.modules = page_modules(js, sub.javascript, sub.fragment.text)
        program = jsrun.program(region, len(obj.faces), len(obj.positions), pending.child, pending.modules)
        pending.child.submit(program, mesh, bench.rubric.js_timeout_s, bench.rubric.js_memory_mb)
        _begin_reference(bench, pending, jsrun.with_solution(region, js), gl_matrix, mesh)
    except BaseException:  # the mesh's file not written (a full disk): the V8 child ends with the grade
        pending.close()
        raise
    pending.region, pending.decided = region, False
    return pending


def _begin_reference(
    bench: Workbench, pending: Pending, ref: javascript.JSRegion | None, gl_matrix: Path, mesh: Path
) -> None:
    """The reference upload: the student's page with the solution's region (the framework around
    the region is the student's copy: an edition's, a corpus's), from the disk cache where a
    hand-in with the same file around its region was graded before, else run beside theirs."""
    if ref is None:
        return
    obj = bench.renderer.cache.obj(bench.scene.mesh)
    modules = pending.child is not None and pending.child.modules  # the reference runs as the student's file
    key = ref.text + "".join(f"\0{path}\0{text}" for path, text in pending.modules) if modules else ref.text
    pending.ref_key = hashlib.sha256(key.encode("utf-8", "surrogatepass")).hexdigest()
    disk = bench.renderer.cache.disk
    found = disk.get("js-upload", [bench.scene.mesh], pending.ref_key) if disk is not None else None
    if found is not None:
        inp = _inputs(bench)
        pending.reference = jsupload.upload_of(found["tang"], found["bitang"], obj.faces, inp)
        return
    pending.ref_child = ref_child = page_child(gl_matrix, _cache_root(bench))
    program = jsrun.program(ref, len(obj.faces), len(obj.positions), ref_child, pending.modules)
    pending.ref_child.submit(program, mesh, bench.rubric.js_timeout_s, bench.rubric.js_memory_mb)


def _cache_root(bench: Workbench) -> Path | None:
    """vc10's disk cache, where jsdom's bundle for the page's Node lies (``sandbox.jsdombundle``)."""
    disk = bench.renderer.cache.disk
    return disk.root if disk is not None else None


def _inputs(bench: Workbench) -> jstask.TangentInputs:
    obj = bench.renderer.cache.obj(bench.scene.mesh)
    return bench.kept("tangent inputs", lambda: jstask.tangent_inputs(obj.positions, obj.uvs, obj.faces))


def _reference(bench: Workbench, pending: Pending) -> tuple[jsupload.PageUpload, str]:
    """The upload the student's is held to, and where it comes from (for the method's words)."""
    obj = bench.renderer.cache.obj(bench.scene.mesh)
    inp = _inputs(bench)
    if pending.reference is not None:
        return pending.reference, tangent_words.JS_REFERENCE_SOLUTION
    if pending.ref_child is not None:
        try:
            ran = pending.ref_child.result()
        except (LoopFailure, MachineError):
            ran = None
        if ran is not None and ran.drawn and ran.uploaded_tang is not None and ran.uploaded_bitang is not None:
            disk = bench.renderer.cache.disk
            if disk is not None:
                disk.put(
                    "js-upload",
                    [bench.scene.mesh],
                    pending.ref_key,
                    {"tang": ran.uploaded_tang, "bitang": ran.uploaded_bitang},
                )
            upload = jsupload.upload_of(ran.uploaded_tang, ran.uploaded_bitang, obj.faces, inp)
            return upload, tangent_words.JS_REFERENCE_SOLUTION
    expected = bench.kept("page upload", lambda: jsupload.page_upload(obj.positions, obj.faces, inp))
    return expected, tangent_words.JS_REFERENCE_TEMPLATE


def mesh_text(bench: Workbench) -> np.ndarray:
    """The mesh as the V8 child loads it (``pageloop.mesh_literal``, ASCII bytes), from the disk
    cache, where formatting its numbers (about 30 ms) is paid once per mesh."""
    obj = bench.renderer.cache.obj(bench.scene.mesh)

    def build() -> dict[str, np.ndarray]:
        text = mesh_literal(obj.positions, obj.uvs, obj.faces)
        return {"js": np.frombuffer(text.encode("ascii"), np.uint8)}

    disk = bench.renderer.cache.disk
    return disk.arrays("js-mesh", [bench.scene.mesh], "", build)["js"] if disk is not None else build()["js"]


def mesh_script(bench: Workbench) -> Path:
    """:func:`mesh_text` as a file for the V8 child, written once per grader."""
    path = bench.work / "mesh.js"
    if not path.exists():
        path.write_bytes(mesh_text(bench).tobytes())
    return path


def grade(bench: Workbench, pending: Pending) -> TaskResult:
    """The verdict on the student's tangents, once their loop has run (:func:`begin`)."""
    tr = pending.tr
    if pending.decided:
        return tr
    assert pending.child is not None and pending.region is not None
    region = pending.region
    try:
        try:
            with bench.student_code(tangent_words.JS_RUNNING):
                loop = pending.child.result()
            ran = jsrun.region_run(region, loop)
        except LoopFailure as exc:
            raise jsrun.loop_error(region, exc, bench.rubric.js_timeout_s, bench.rubric.js_memory_mb) from None
        obj = bench.renderer.cache.obj(bench.scene.mesh)
        inp = _inputs(bench)
        if ran.page is None:
            return _region_alone(bench, tr, ran, inp)
        expected, source = _reference(bench, pending)
    except javascript.JSTaskError as exc:
        tr.summary = tangent_words.js_error(str(exc))
        return tr
    finally:
        pending.close()
    verdict = jsupload.page_verdict(ran, inp, expected)
    v, up = verdict.triangles, verdict.upload
    assert up is not None
    tr.method = tangent_words.js_method_page(region.label, bool(pending.child.modules), len(obj.faces), source)
    if not pending.child.modules:
        tr.details.append(NO_NODE)
    tr.passed = up.passed
    tr.details.append(
        tangent_words.js_upload_details(
            up.share_ok, int(expected.decided.sum()), jsupload.UPLOAD_TOLERANCE, v.share_ok, v.nonfinite
        )
    )
    if ran.page.error is not None:
        tr.details.append(tangent_words.js_throws_later(ran.page.error.message))
    if up.passed:
        tr.summary = tangent_words.JS_RIGHT
        return tr
    if v.passed or not ran.recorded.any():
        tr.summary = tangent_words.js_upload_wrong(v.passed, ran.page.uploaded_tang is not None)
        if up.worst is not None and ran.page.uploaded_tang is not None and ran.page.uploaded_bitang is not None:
            tr.show(
                tangent_words.js_upload_counterexample(
                    up.worst,
                    ran.page.uploaded_tang[up.worst],
                    ran.page.uploaded_bitang[up.worst],
                    expected.tang[up.worst],
                    expected.bitang[up.worst],
                )
            )
        return tr
    return _wrong_per_triangle(bench, tr, v, ran.pair, inp)


def _region_alone(bench: Workbench, tr: TaskResult, ran: jsrun.RegionRun, inp: jstask.TangentInputs) -> TaskResult:
    """A region alone (no file around it): judged per triangle against the formula."""
    v = jstask.judge(*ran.pair, inp, ran.recorded)
    tr.method = tangent_words.js_method_region(len(inp.a))
    tr.passed = v.passed
    tr.details.append(tangent_words.js_region_details(v.share_ok, v.nonfinite))
    if v.passed:
        tr.summary = tangent_words.JS_RIGHT
        return tr
    return _wrong_per_triangle(bench, tr, v, ran.pair, inp)


def _wrong_per_triangle(
    bench: Workbench,
    tr: TaskResult,
    v: jstask.TangentVerdict,
    pair: tuple[np.ndarray, np.ndarray],
    inp: jstask.TangentInputs,
) -> TaskResult:
    """A failure the region's own vectors explain (``pair``: its tangents and bitangents per
    triangle): the likely cause, a counterexample, and the solution's shader drawn on them."""
    tang, bitang = pair
    tr.summary = tangent_words.js_wrong(v.cause.text if v.cause else None)
    tr.cause = Cause(v.cause.kind, v.cause.params, tr.summary) if v.cause else Cause(DIFFERS, text=tr.summary)
    if v.worst is not None:
        tr.show(jstask.counterexample(v.worst, tang, bitang, inp))
    tangent_effect(bench, tr, tang, bitang)
    return tr


def tangent_effect(bench: Workbench, tr: TaskResult, tang: np.ndarray, bitang: np.ndarray) -> None:
    """The course solution's shader on the student's tangents, beside the solution's own
    picture: what the student's browser shows of this mistake (front-lit, last rubric time)."""
    from vc10.errors import AssetError

    path = bench.work / "student_tangents.npz"
    np.savez(path, tang=np.nan_to_num(tang, nan=np.nan), bitang=bitang)
    t = bench.rubric.times[-1]
    scene = bench.scene.with_(fragment_shader=bench.rubric.reference, tangent_frames=path)
    try:
        got = to_rgba8(bench.renderer.render(scene, t, bench.options))
    except AssetError:
        tr.output.append(tangent_words.JS_NAN_TANGENTS)
        return
    finally:
        path.unlink(missing_ok=True)
    exp = bench.reference_frame(t)
    c = compare(exp, got, bench.rubric.tolerance)
    tr.output.append(tangent_words.js_effect(not c.passed, t))
    tr.details.append(tangent_words.js_effect_detail(c.summary()))
    tr.evidence.append(Evidence(tangent_words.js_effect_evidence(tr.name, t), exp, got))
