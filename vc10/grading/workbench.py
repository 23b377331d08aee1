"""The workbench the grader's tests share: what each test needs to grade one hand-in, and nothing
of how the tests are combined into a grade.

A test (``vc10.grading.checks``) is handed a :class:`Workbench` and the student's regions; it
renders a subject at a time (:meth:`Workbench.frame`), takes the reference's frames
(:meth:`Workbench.reference_frame`, kept across submissions and on disk), compiles a source
(:meth:`Workbench.compiles`), picks what to render for a task (:meth:`Workbench.subject`), and
keeps what it builds once for every submission (:meth:`Workbench.kept`: its probe's cases, the
mesh's tangent inputs). The coded texture, the browser for a re-render and the V8 child started
before the grade are here too. This module imports no test and no grader: the tests import it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path
from typing import Any, TypeVar

import moderngl
import numpy as np

from vc10.browser.glmatrix import gl_matrix_path
from vc10.core.diskcache import AssetCache
from vc10.core.framecache import cached_arrays
from vc10.core.images import nonfinite_pixels, save_png, to_rgba8
from vc10.core.render import Renderer, RenderOptions, Window, framed
from vc10.core.scene import Scene
from vc10.core.shaders import ShaderSource, compile_program, load_shader
from vc10.errors import Diagnostic, ShaderCompileError, ShaderError, Vc10Error
from vc10.exercise.model import Task
from vc10.grading import feedback
from vc10.grading.feedback import setup as setup_words
from vc10.grading.handin.regions import RegionMap, find_regions
from vc10.grading.handin.splicing import splice_into_reference, splice_own_file
from vc10.grading.outcome import Cause
from vc10.grading.results import TaskResult
from vc10.grading.rubric import Rubric
from vc10.grading.sandbox.phase import PhaseMark

T = TypeVar("T")


class Workbench:
    """One context, scene and rubric, and the frames and programs the tests share; reference
    renders are kept across submissions."""

    def __init__(
        self,
        ctx: moderngl.Context,
        scene: Scene,
        rubric: Rubric,
        work: Path,
        disk: AssetCache | None = None,
        gl_matrix: Path | None = None,
        v8: Any = None,
        phase: PhaseMark | None = None,
    ) -> None:
        """``v8``: a :class:`vc10.grading.sandbox.pageloop.V8Child` started already (the
        prestarted child starts one before its imports), for the tangent test to take.
        ``phase``: where the sandboxed child says when the student's code runs (whose a memory
        stop is: :mod:`vc10.grading.sandbox.memory`)."""
        self.ctx = ctx
        self.phase = phase or PhaseMark(None)
        self.gl_matrix = gl_matrix or gl_matrix_path()  # the preflight's copy; else where npm put it
        self.rubric = rubric
        # The sky is the same for the student and the reference (no student writes the skybox
        # shader), and without antialiasing no bauble pixel blends with it: skipping the pass
        # leaves every compared difference as it was (the corpus' verdicts are the proof).
        self.page_size = scene.size  # the course page's canvas (1200 x 900): one render per task there
        self.scene = scene.with_(size=rubric.size, skybox=rubric.antialiasing != "none")
        self.exercise = scene.exercise
        self.work = work
        self.renderer = Renderer(ctx, disk=disk)
        self.reference = load_shader(rubric.reference)
        self.ref_regions = find_regions(self.reference, self.exercise)
        missing = [
            t.label
            for t in self.exercise.tasks
            if not (t.number in self.ref_regions.regions and self.ref_regions.regions[t.number].by_markers)
        ]
        if missing:
            raise ShaderError(setup_words.reference_unmarked(rubric.reference, missing))
        self.template = find_regions(load_shader(rubric.template), self.exercise)
        self.vertex = load_shader(self.scene.vertex_shader)
        # Rendered in float and stored as the canvas stores it (RGBA8: vc10.core.images.to_rgba8),
        # so one render of each subject gives its pixels and its NaN/Inf count, and every program
        # is compiled for one framebuffer format only.
        self.options = RenderOptions(aa=rubric.antialiasing, format="rgba32f")  # type: ignore[arg-type]
        self._fixed_frames: dict[tuple, np.ndarray] = {}
        self._footprints: dict[tuple, Window | None] = {}  # (size, t) -> the bauble pass's pixels
        self._nonfinite: dict[tuple, int] = {}  # (source digest, t, inputs) -> NaN/Inf pixels of its render
        self._frames: dict[tuple, np.ndarray] = {}  # this grade's frames of the student's sources
        self._kept: dict[str, Any] = {}
        self.subjects: dict[int, ShaderSource] = {}  # what each render task's verdict was drawn from
        self.coded = self._coded_texture()
        self._browser: Any = None  # vc10.browser.chromium.BrowserRenderer, started on demand
        self._v8 = v8

    # -- one grade ---------------------------------------------------------------------------
    def begin_grade(self) -> None:
        """Forget the last hand-in's frames and subjects (the reference's stay)."""
        self.subjects = {}
        self._frames = {}

    def task_result(self, task: Task, regions: RegionMap) -> TaskResult:
        """The empty record of ``task``'s test, as results.json names and weighs it."""
        return TaskResult(
            task=task.number,
            name=task.name,
            max_score=self.rubric.weights.get(task.name, 0.0),
            tag=self.exercise.test_tags[task.name],
            region=regions.describe(task.number),
        )

    def student_code(self, what: str) -> AbstractContextManager[None]:
        """Inside, the GL driver compiles or draws the student's code (``what``, as "drawing your
        shader"): memory it then makes the driver use beyond its share is the student's."""
        return self.phase.student(what)

    @contextmanager
    def compile_errors_in(self, tr: TaskResult, task: Task) -> Iterator[None]:
        """A shader that does not compile in ``task``'s region fails its test, with the diagnostics."""
        try:
            yield
        except ShaderCompileError as exc:
            tr.passed = False
            tr.summary = feedback.compile_in_region(task.label)
            tr.cause = Cause("compile error", text=tr.summary)
            tr.output += [f"  {d}" for d in (exc.diagnostics or [Diagnostic("", None, str(exc))])]

    def kept(self, name: str, build: Callable[[], T]) -> T:
        """What a test builds once for every submission this workbench grades (``build()``'s value)."""
        if name not in self._kept:
            self._kept[name] = build()
        return self._kept[name]

    # -- renders -------------------------------------------------------------------------------
    def _coded_texture(self) -> Path:
        """Substituted base colour: red = u, green = v, so any flip or swap changes the picture.

        Kept in the disk cache's folder and used again while it decodes to exactly this array
        (a PNG encode is most of a workbench's set-up); written again where it does not."""
        n = 256
        v, u = np.mgrid[0:n, 0:n] / (n - 1)
        img = np.round(np.stack([u, v, 0.5 + 0 * u, 1 + 0 * u], -1) * 255).astype(np.uint8)
        disk = self.renderer.cache.disk
        path = (disk.root if disk is not None else self.work) / f"coded_uv_{n}.png"
        try:
            if path.is_file() and np.array_equal(self.renderer.cache.decoded(path), img):
                return path
        except Vc10Error:
            pass  # damaged: written again below
        try:
            return save_png(path, img)
        except OSError:  # a read-only cache folder
            return save_png(self.work / path.name, img)

    def scene_for(self, source: ShaderSource, inputs: str) -> Scene:
        """The grading scene drawn with ``source``: on the real (``"real"``) or the coded texture
        (``"coded"``), or on the real one at the page's canvas size (``"page"``)."""
        scene = self.scene.with_(fragment_shader=self.source_file(source))
        if inputs == "page":
            return scene.with_(size=self.page_size)
        return scene.with_(base_color=self.coded) if inputs == "coded" else scene

    def frame(self, source: ShaderSource, t: float, inputs: str) -> np.ndarray:
        """The RGBA8 frame of ``source``; its NaN/Inf pixels are counted (:meth:`nonfinite`). One
        text draws one picture: a source drawn already in this grade (two tasks' subjects are
        one file where the student's regions are the solution's), or the reference's own, is
        not drawn again."""
        key = (source.digest, t, inputs)
        if source.digest == self.reference.digest:
            return self.fixed_frame(source, t, inputs)
        if key not in self._frames:
            scene = self.scene_for(source, inputs)
            box = self.footprint(scene.size, t)  # vc10's own draw: before the student's code runs
            with self.student_code(setup_words.drawing(t)):
                drawn = self._draw(scene, t, box)
            self._frames[key], self._nonfinite[key] = drawn["rgba8"], int(drawn["nonfinite"])
        return self._frames[key]

    def nonfinite(self, source: ShaderSource, t: float, inputs: str) -> int:
        """How many pixels of ``source``'s frame were NaN or Inf (0 where it was not drawn)."""
        return self._nonfinite.get((source.digest, t, inputs), 0)

    def _draw(self, scene: Scene, t: float, box: Window | None) -> dict[str, np.ndarray]:
        """One float render: the canvas' RGBA8 pixels and how many pixels are NaN or Inf. Drawn,
        read back and converted in ``box`` alone, the bauble pass's footprint (:meth:`footprint`):
        every other pixel is the clear colour in every subject's frame, so the frame is the same."""
        frame = self.renderer.render(scene, t, self.options, window=box)
        rgba8 = to_rgba8(frame)
        return {
            "rgba8": rgba8 if box is None else framed(rgba8, scene.size, box),
            "nonfinite": np.array(nonfinite_pixels(frame)),
        }

    def footprint(self, size: tuple[int, int], t: float) -> Window | None:
        """The box of the frame of ``size`` that the bauble pass can write at ``t``, whatever the
        fragment shader (:meth:`vc10.core.render.Renderer.footprint`); None (the whole frame)
        where the skybox is drawn or the grade antialiases, or the triangles cover nothing. Kept
        per workbench and on disk: it is the course's vertex shader, mesh and camera's."""
        if self.scene.skybox or self.options.aa != "none":
            return None
        key = (tuple(size), float(t))
        if key not in self._footprints:
            scene = self.scene.with_(size=tuple(size))

            def build() -> dict[str, np.ndarray]:
                try:
                    box = self.renderer.footprint(scene, t)
                except ShaderCompileError:  # an exercise's vertex shader that needs its own fragment shader
                    box = None
                return {"box": np.array(box or (0, 0, 0, 0), np.int64)}

            disk, opts = self.renderer.cache.disk, RenderOptions(format="rgba8")
            found = cached_arrays(self.renderer, disk, scene, t, opts, build, "footprint (x, y, w, h; 0 0 0 0: none)")
            box = tuple(int(v) for v in found["box"])
            self._footprints[key] = (box[0], box[1], box[2], box[3]) if box[2] and box[3] else None
        return self._footprints[key]

    def reference_frame(self, t: float, inputs: str = "real") -> np.ndarray:
        """The course solution's frame (:meth:`fixed_frame` of the reference)."""
        return self.fixed_frame(self.reference, t, inputs)

    def fixed_frame(self, source: ShaderSource, t: float, inputs: str) -> np.ndarray:
        """Frames of sources that do not change between submissions (the reference, the known
        mistakes), rendered once per workbench and kept on disk (``vc10.core.framecache``)."""
        key = (source.digest, t, inputs)
        if key not in self._fixed_frames:  # and across processes, in the disk cache
            disk, scene = self.renderer.cache.disk, self.scene_for(source, inputs)
            found = cached_arrays(
                self.renderer,
                disk,
                scene,
                t,
                self.options,
                lambda: self._draw(scene, t, self.footprint(scene.size, t)),
                "rgba8 (to_rgba8), nonfinite",
            )
            self._fixed_frames[key] = found["rgba8"]
            self._nonfinite[key] = int(found["nonfinite"])
        return self._fixed_frames[key]

    def source_file(self, source: ShaderSource) -> Path:
        """``source`` as a file the scene can name (written once per text)."""
        path = self.work / f"src-{source.digest[:16]}.frag"
        if not path.exists():
            path.write_text(source.glsl_body(), encoding="utf-8")
        return path

    # -- programs ------------------------------------------------------------------------------
    def compiles(self, source: ShaderSource) -> None:
        """Raises :class:`ShaderCompileError` where ``source`` does not compile and link with the scene's vertex shader."""
        with self.student_code(setup_words.COMPILING):
            compile_program(self.ctx, self.vertex, source).release()

    def subject(self, regions: RegionMap, task: int) -> tuple[ShaderSource, str]:
        """What to render for ``task``: the student's own file with the solution's other regions;
        else their region in the course's structure; else their whole shader (saying which)."""
        label = self.exercise.task(task).label
        student = regions.source
        candidates: list[tuple[ShaderSource | None, tuple[str, str]]] = [
            (splice_own_file(regions, self.ref_regions, task), setup_words.SUBJECT_OWN_FILE),
            (splice_into_reference(regions, self.ref_regions, task), setup_words.subject_in_template(label)),
            (student, setup_words.SUBJECT_WHOLE_SHADER),
        ]
        why: list[str] = []
        region = regions.regions.get(task)
        span = (
            (student.file_line(region.first_line), student.file_line(region.last_line(student))) if region else (0, -1)
        )
        last_error: ShaderCompileError | None = None
        for source, (name, how) in candidates:
            if source is None:
                continue
            try:
                self.compiles(source)
                return source, setup_words.subject_chosen(how, why)
            except ShaderCompileError as exc:
                mine = [d for d in exc.diagnostics if d.within(student.label, *span)]
                if mine:
                    raise ShaderCompileError(str(exc), mine) from None
                why.append(setup_words.subject_failed(name, exc.diagnostics[0] if exc.diagnostics else exc))
                last_error = exc
        if region is None:
            why.insert(0, setup_words.region_was(regions.describe(task)))
        assert last_error is not None
        raise ShaderCompileError(str(last_error), last_error.diagnostics or [Diagnostic("", None, "; ".join(why))])

    # -- the other engines: Chromium and V8 ----------------------------------------------------
    def browser(self) -> Any:
        """A :class:`vc10.browser.chromium.BrowserRenderer`, started the first time it is asked for."""
        if self._browser is None:
            from vc10.browser.chromium import BrowserRenderer
            from vc10.core.jsmodule import v8_room

            v8_room()  # Chromium, like V8, reserves more address space than the tight soft limit
            self._browser = BrowserRenderer()
        return self._browser

    def take_v8(self) -> Any:
        """The V8 child started for this grade, if any, with this workbench's gl-matrix and alive."""
        v8, self._v8 = self._v8, None
        if v8 is not None and (v8.gl_matrix != self.gl_matrix or v8.proc.poll() is not None):
            v8.close()
            return None
        return v8

    def close(self) -> None:
        """The browser, if a verification started one, and a V8 child no test took (the GL
        objects go with the context)."""
        if self._browser is not None:
            self._browser.close()
            self._browser = None
        if self._v8 is not None:
            self._v8.close()
            self._v8 = None
