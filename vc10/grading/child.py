"""The sandboxed child's work: read the request, grade on a GL context of its own, write
``result.json`` (evidence crops, whole frames for the report, the class overview's thumbnails).
Started by :mod:`vc10.grading.sandbox.process` (``python -m vc10.grading.child``, prestarted with
``--wait``, or forked: :func:`forked_main`), which holds it to its limits; nothing here is the
parent's.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from vc10.grading.feedback import overall
from vc10.grading.outcome import EvidenceRecord, Outcome, PageShaders, Status, TaskOutcome
from vc10.grading.sandbox.faults import PHASE_FILE, memory_error
from vc10.grading.sandbox.process import GRADER_MODULES, limits

if TYPE_CHECKING:
    from vc10.grading.results import TaskResult


def _thumbnails(grader: Any, source: Any, work: Path, width: int = 480) -> dict[str, str]:
    """The student's whole shader and the solution's at the last rubric time (the skybox turned,
    where a reflection's mistakes show), for the class overview ({} where the student's shader
    cannot be drawn); shown small there, this size on a click."""
    from vc10.errors import Vc10Error

    out = {}
    t = grader.bench.rubric.times[-1]
    for name, src in (("student.png", source), ("solution.png", grader.bench.reference)):
        try:
            data = _thumbnail_png(grader.bench, src, t, width)
        except Vc10Error:
            continue
        (work / name).write_bytes(data)
        out[name] = str(work / name)
    return out


def _thumbnail_png(bench: Any, source: Any, t: float, width: int) -> bytes:
    """``source``'s frame at ``t``, ``width`` pixels wide, as PNG bytes: the solution's from the
    disk cache, where the first hand-in of the machine put it (the same picture for every hand-in
    of a class: a PNG encoding, about 17 ms, saved on each). Its key is the frame's
    (``vc10.core.framecache``) and what makes the picture of it: this function's and
    ``opaque_rgba8``'s source, Pillow's and zlib's versions."""
    import hashlib
    import inspect
    import io
    import zlib

    import numpy as np
    import PIL
    from PIL import Image

    from vc10.compare.artifacts import opaque_rgba8
    from vc10.core.framecache import cached_arrays

    def build() -> dict[str, np.ndarray]:
        img = Image.fromarray(opaque_rgba8(bench.frame(source, t, "real")), "RGBA")
        img = img.resize((width, max(1, round(img.height * width / img.width))), Image.Resampling.BOX)
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        return {"png": np.frombuffer(buf.getvalue(), np.uint8)}

    if source.digest != bench.reference.digest:
        return build()["png"].tobytes()
    made_by = inspect.getsource(_thumbnail_png) + inspect.getsource(opaque_rgba8)
    stored = (
        f"thumbnail: the opaque frame {width} pixels wide (Pillow's BOX), PNG; Pillow {PIL.__version__}, "
        f"zlib {zlib.ZLIB_RUNTIME_VERSION}, {hashlib.sha256(made_by.encode()).hexdigest()[:16]}"
    )
    scene = bench.scene_for(source, "real")
    return cached_arrays(bench.renderer, bench.renderer.cache.disk, scene, t, bench.options, build, stored)[
        "png"
    ].tobytes()


def _full_folder(filename: Any, work: Path) -> Path:
    """The folder of a disk that is full, as the staff fix it: the scratch folders' (TMPDIR)
    rather than this grade's own scratch folder, which is gone by the time anyone reads it."""
    where = Path(filename).parent if filename else work
    return work.parent if where == work or work in where.parents else where


def _page_vertex(scene: Any) -> str:
    """The course's vertex shader as the page compiles it (the scene's, which is the course's)."""
    from vc10.core.shaders import load_shader

    return load_shader(scene.vertex_shader).text


def _evidence(tr: TaskResult, work: Path, whole_frames: bool) -> list[EvidenceRecord]:
    """A test's evidence pictures saved in ``work`` as RGBA8 ``.npy`` (the report, their only
    reader, encodes each picture at its own size: a PNG here was a second encoding, 10-50 ms a
    frame): named by the test (its tag), never by the task number (two tests of one task, task
    3's shader and its tangents, each keep their own)."""
    from vc10.compare.artifacts import opaque_rgba8, worst_crop
    from vc10.core.images import save_npy

    out = []
    for k, e in enumerate(tr.evidence):
        stem = f"{tr.tag or f'task{tr.task}'}-{k}"
        if e.kind == "sphere":  # task 1's pictures: shown whole, nothing to crop
            exp, got, box = e.expected, e.obtained, (0, 0, e.expected.shape[1], e.expected.shape[0])
        else:
            exp, got, box = worst_crop(e.expected, e.obtained)
        item = EvidenceRecord(
            label=e.label,
            kind=e.kind,
            expected=str(save_npy(work / f"{stem}-expected.npy", opaque_rgba8(exp))),
            obtained=str(save_npy(work / f"{stem}-obtained.npy", opaque_rgba8(got))),
            box=(int(box[0]), int(box[1]), int(box[2]), int(box[3])),
            curve=[tuple(p) for p in e.curve],
        )
        if whole_frames and e.kind != "sphere":  # the whole frames, for the report only
            item.full_expected = str(save_npy(work / f"{stem}-full-expected.npy", opaque_rgba8(e.expected)))
            item.full_obtained = str(save_npy(work / f"{stem}-full-obtained.npy", opaque_rgba8(e.obtained)))
        out.append(item)
    return out


def _task_outcome(tr: TaskResult, work: Path, whole_frames: bool) -> TaskOutcome:
    facts = {f.name: getattr(tr, f.name) for f in fields(tr) if f.name != "evidence"}
    return TaskOutcome(**facts, evidence=_evidence(tr, work, whole_frames))


def _grade(req: dict[str, Any], work: Path, phase: Any, ctx: Any, v8: Any) -> tuple[Outcome, Any]:
    """The grade itself, on ``ctx`` (or a context made here); returns the outcome and the V8
    child where no grader took it (the caller closes it)."""
    from vc10.core.context import context_info, create_context
    from vc10.core.diskcache import AssetCache
    from vc10.core.scene import course_scene, default_scene
    from vc10.exercise.load import load_exercise
    from vc10.grading.grader import Grader
    from vc10.grading.handin.submission import read_submission
    from vc10.grading.presets import grade_rubric
    from vc10.grading.rubric import load_rubric

    exercise = load_exercise(req.get("exercise"))
    rubric = grade_rubric(load_rubric(req.get("rubric"), exercise), req.get("quality"))
    submission = read_submission(req["submission"], work, exercise)
    source = submission.fragment
    scene = course_scene(req["assets"], exercise=exercise) if req.get("assets") else default_scene(exercise=exercise)
    phase.set("making the GL context")
    ctx = ctx if ctx is not None else create_context()
    phase.set("grading (vc10's harness and reference renders)")
    grader = None
    try:
        info = context_info(ctx)
        disk = AssetCache(Path(req["cache"])) if req.get("cache") else None
        gl_matrix = Path(req["gl_matrix"]) if req.get("gl_matrix") else None
        grader = Grader(ctx, scene, rubric, work, disk, gl_matrix=gl_matrix, v8=v8, phase=phase)
        v8 = None  # the grader's now: it closes it
        graded = grader.grade(submission)
        pictures = _thumbnails(grader, submission.fragment, work) if req.get("thumbnail") else {}
    finally:
        if grader is not None:
            grader.close()  # a browser that verify_in_browser started
        ctx.release()
    outcome = Outcome(
        Status.GRADED,
        renderer=info.renderer,
        gl_version=info.version,
        source=source.label,
        javascript=submission.javascript_label or "",
        tasks=[_task_outcome(tr, work, bool(req.get("report"))) for tr in graded.tasks],
        notes=graded.notes,
        regions=graded.regions,
        compile_errors=graded.compile_errors,
        webgl=graded.webgl,
        # the strings the course page hands gl.shaderSource, for the browser's compiler (vc10.grading.pagejudge)
        page_shaders=PageShaders(_page_vertex(scene), source),
        thumbnails=pictures,
    )
    return outcome, v8


def _failed(exc: BaseException, work: Path, phase: Any) -> Outcome:
    """What a grade that raised ``exc`` says: whose fault, in the words for it."""
    from vc10.errors import AssetError, GLFailure, InputError, MachineError, SceneError
    from vc10.grading.sandbox.preflight import DISK_FULL_ERRNOS, SetupProblem, disk_full, not_set_up

    if isinstance(exc, (AssetError, SceneError)):  # the exercise's files, never the student's: the grader's set-up
        problem = SetupProblem("the exercise's assets", str(exc))
        return Outcome(Status.SETUP, not_set_up([problem]))
    if isinstance(exc, InputError):
        return Outcome(Status.INPUT, str(exc))
    if isinstance(exc, (GLFailure, MachineError)):
        return Outcome(Status.INFRASTRUCTURE, str(exc))
    if isinstance(exc, MemoryError):  # the backstop (RLIMIT_DATA), far above the limit the parent watches
        return memory_error(phase.raised_in or phase.now)
    if isinstance(exc, OSError) and exc.errno in DISK_FULL_ERRNOS:  # the grader's disk, not vc10
        return Outcome(Status.INFRASTRUCTURE, disk_full(_full_folder(exc.filename, work)))
    import traceback

    traceback.print_exc()  # vc10's own bug: say what, keep the traceback for the instructor
    return Outcome(Status.ERROR, overall.vc10_failed(f"{type(exc).__name__}: {exc}"))


def child_main(request_path: Path, ctx: Any = None, v8: Any = None) -> int:
    """Grade the request's submission (on ``ctx``, a GL context made already, or a new one;
    ``v8``: the tangent test's V8 child, started already) and write its ``result.json``."""
    from vc10.grading.sandbox.phase import PhaseMark

    req = json.loads(request_path.read_text(encoding="utf-8"))
    work = request_path.parent
    phase = PhaseMark(work / PHASE_FILE)
    try:
        outcome, v8 = _grade(req, work, phase, ctx, v8)
    except Exception as exc:
        outcome = _failed(exc, work, phase)
    if v8 is not None:  # the grade ended before a grader took it
        v8.close()
    phase.close()
    outcome.write(work)
    return 0


def _prestarted_main() -> int:
    """A prestarted child: its order (one JSON line; end of input: nothing to do), its limits,
    account and environment (Mesa's cache folder among it), the tangent test's V8 child (it
    loads on a core the grade leaves idle while this one imports), then the grader's imports,
    the GL context and the same work as a spawned child. The parent sends the order within
    about 0.1 s of starting it, about when this interpreter is up."""
    line = sys.stdin.readline()
    if not line.strip():
        return 0
    order = json.loads(line)
    ids = tuple(order["ids"]) if order.get("ids") else None
    limits(int(order["data_mb"]), ids, session=False)()
    os.environ.update(order["env"])
    v8 = _early_v8(Path(order["request"]))
    import importlib

    for name in GRADER_MODULES:
        try:
            importlib.import_module(name)
        except ImportError:  # as the fork server: the grade imports what it needs, and says what is missing
            pass
    from vc10.core.context import create_context
    from vc10.errors import GLFailure

    try:
        ctx = create_context()
    except GLFailure:
        ctx = None  # made again with the request, which then says what is wrong
    work_and_exit(Path(order["request"]), ctx, v8)


def _early_v8(request_path: Path) -> Any:
    """The tangent test's V8 child, started as soon as the request names gl-matrix (V8 and
    gl-matrix load on a core this grade leaves idle until then), or None."""
    try:
        req = json.loads(request_path.read_text(encoding="utf-8"))
        if not req.get("gl_matrix"):
            return None
        from vc10.grading.sandbox.modulepage import page_child

        return page_child(Path(req["gl_matrix"]), Path(req["cache"]) if req.get("cache") else None)
    except (OSError, ValueError, subprocess.SubprocessError):
        return None  # the tangent test starts its own, and says what is wrong


def forked_main(req_path: str, env: dict[str, str], data_mb: int, ids: tuple[int, int] | None) -> None:
    """A forked child: its own session and limits first, then the same work as a spawned one."""
    limits(data_mb, ids)()
    os.environ.update(env)
    fd = os.open(str(Path(req_path).with_name("stderr.txt")), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.dup2(fd, 2)
    os.dup2(fd, 1)
    work_and_exit(Path(req_path))


def work_and_exit(request_path: Path, ctx: Any = None, v8: Any = None) -> NoReturn:
    """:func:`child_main`, then the process ends at once, with its code (1 and the traceback on
    stderr where the work raised). ``result.json`` is written and closed by then, the V8 child
    and glslang waited for and the GL context released; what is skipped is the interpreter's and
    the drivers' teardown (about 0.1 s of a grade's child: module clean-up, thread pools' joins,
    LLVM's destructors), which the parent, waiting for the exit, would otherwise wait for too.
    Mesa's shader cache entries are written by then (tested: a program compiled just before
    such an exit is found in the cache by the next process)."""
    try:
        code = child_main(request_path, ctx, v8)
    except BaseException:
        import traceback

        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--wait"]:
        sys.exit(_prestarted_main())
    work_and_exit(Path(sys.argv[1]))
