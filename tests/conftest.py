"""Shared fixtures: one real EGL context for the whole session, GL errors checked per test."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import vc10
from vc10.core.gpu import ResourceCache

REPO = Path(__file__).resolve().parents[1]
pytest_plugins = ["pytester"]
EXERCISE = Path(os.environ.get("VC10_EXERCISE", REPO.parent / "shared" / "exercise"))

# The suite's own disk cache (one per pytest process, so per xdist worker): tests see the cold
# and warm paths they ask for, never a user's ~/.cache/vc10, and every command they start inherits it.
if "VC10_CACHE_DIR" not in os.environ:
    import atexit
    import shutil
    import tempfile

    _cache = tempfile.mkdtemp(prefix="vc10-test-cache-")
    os.environ["VC10_CACHE_DIR"] = _cache
    atexit.register(shutil.rmtree, _cache, True)


GL_FIXTURES = frozenset({"session_ctx", "ctx", "session_renderer", "renderer", "fresh_renderer"})
# Module fixtures that grade many hand-ins (or one, read by many tests), by module: the tests that
# read one run on one pytest-xdist worker (``--dist loadgroup``, pyproject.toml), which grades
# them once. Under plain ``--dist load`` every worker that ran any of those tests graded them all
# again (the hostile batch: 160 s of two loaded cores, twice). The corpus (:func:`corpus`) is
# graded in two halves, one per worker, whichever module reads it.
SHARED_GRADES = {
    "test_browser": "course_parity",  # the course scene drawn by Chromium and vc10 at three times
    "test_classbook": "graded",  # a Moodle export through grade_batch
    "test_feedback": "left_out",  # every listed mistake left out in turn
    "test_feedback_search": "ours",  # the search's own mistakes
    "test_hostile": "batch",  # every hostile hand-in in one grade-batch
    "test_setup": "fresh_venv",  # a wheel built from the source tree (two at once race in its build/)
    "test_student_report": "graded_report",  # one `vc10 grade --report`
}


def pytest_collection_modifyitems(config, items):
    """A test that takes a GL fixture is a GL test (``-m "not gl"`` leaves it out); tests that
    render in a vc10 command they start carry the marker themselves. A test that reads one of
    :data:`SHARED_GRADES` joins that fixture's xdist group."""
    for item in items:
        names = set(getattr(item, "fixturenames", ()))
        if GL_FIXTURES & names:
            item.add_marker(pytest.mark.gl)
        shared = SHARED_GRADES.get(item.path.stem, ())
        half = getattr(getattr(item, "callspec", None), "params", {}).get("half")
        for fixture in sorted(names.intersection((shared,) if isinstance(shared, str) else shared)):
            # a fixture graded in halves (a `half` parameter): one group per half
            item.add_marker(pytest.mark.xdist_group(f"{item.path.stem}.{fixture}" + (f".{half}" if half else "")))
        if "corpus" in names:
            item.add_marker(pytest.mark.xdist_group(f"corpus.{_corpus_half(item)}"))


CORPUS = REPO / "tests" / "submissions"
EXPECTED = json.loads((CORPUS / "expected.json").read_text())  # the corpus' hand-written verdicts
HALVES = ("a", "b")


def corpus_path(name: str) -> Path:
    return CORPUS / name if EXPECTED[name]["form"] == "folder" else CORPUS / f"{name}.js"


def half_of(name: str) -> str:
    """Which half of the corpus ``name`` is in: every other one by name, so that each half holds
    about as many failing hand-ins (the ones that cost a grade its explanations)."""
    return HALVES[sorted(EXPECTED).index(name) % 2]


def _corpus_half(item) -> str:
    """The half a test that reads :func:`corpus` reads: its ``name``'s, or its ``half``."""
    params = getattr(getattr(item, "callspec", None), "params", {})
    if params.get("name") in EXPECTED:
        return half_of(params["name"])
    if params.get("half") in HALVES:
        return params["half"]
    raise pytest.UsageError(f"{item.nodeid} reads the corpus: parametrize it by a corpus `name` or a `half`")


class CorpusGrades:
    """The corpus graded in-process, each hand-in once per worker, when a test first asks for it."""

    def __init__(self, grader, work: Path) -> None:
        self.grader, self.work = grader, work
        self._done: dict = {}

    def __getitem__(self, name: str):
        from vc10.grading.handin.submission import read_submission

        if name not in self._done:
            self._done[name] = self.grader.grade(read_submission(corpus_path(name), self.work))
        return self._done[name]

    def half(self, half: str) -> dict:
        """Every hand-in of ``half``, by name."""
        return {name: self[name] for name in sorted(EXPECTED) if half_of(name) == half}


def pytest_report_header(config):
    try:
        ctx = vc10.create_context()
    except vc10.ContextError as exc:
        return [f"vc10: no GL context: {exc}"]
    info = vc10.context_info(ctx)
    ctx.release()
    from shutil import which

    from vc10.browser.chromium import chromium_path

    browser = chromium_path()
    return [
        f"vc10: {info.renderer} | {info.version} | exercise assets: "
        f"{'present' if EXERCISE.is_dir() else 'absent'} ({EXERCISE})",
        f"vc10: the page's judge: {f'Chromium ({browser})' if browser else 'absent: its tests skip'} | "
        f"glslangValidator (in the rules' judge): {which('glslangValidator') or 'absent'}",
    ]


@pytest.fixture(scope="session")
def session_ctx():
    ctx = vc10.create_context()
    yield ctx
    ctx.release()


@pytest.fixture
def ctx(session_ctx):
    """The session context, with the GL error state checked before and after the test."""
    with session_ctx:
        assert session_ctx.error == "GL_NO_ERROR", "a GL error was pending before this test"
    yield session_ctx
    with session_ctx:
        assert session_ctx.error == "GL_NO_ERROR", "the test left a GL error behind"


@pytest.fixture(scope="session")
def session_renderer(session_ctx):
    """A renderer shared across tests, so programs and assets are built once."""
    renderer = vc10.Renderer(session_ctx)
    yield renderer
    renderer.release()


@pytest.fixture
def renderer(ctx, session_renderer):
    return session_renderer


@pytest.fixture
def fresh_renderer(ctx):
    """A renderer with its own empty cache (for counting what gets built)."""
    renderer = vc10.Renderer(ctx, ResourceCache(ctx))
    yield renderer
    renderer.cache.release()


@pytest.fixture(scope="session")
def exercise() -> Path:
    if not (EXERCISE / "decorations.obj").is_file():
        if os.environ.get("VC10_REQUIRE_EXERCISE") == "1":  # .ci/run: these tests may not skip
            pytest.fail(f"VC10_REQUIRE_EXERCISE=1 but the course's exercise folder is absent ({EXERCISE})")
        pytest.skip(f"the course's exercise folder is absent ({EXERCISE})")
    return EXERCISE


@pytest.fixture(scope="session")
def page_cache() -> Path:
    """This worker's disk cache with jsdom's bundle made in it, as a grade's preflight makes it
    (``vc10.grading.sandbox.jsdombundle``): the tangent test's Node child as grades start it."""
    from vc10.browser.glmatrix import gl_matrix_path
    from vc10.core.diskcache import default_root
    from vc10.grading.sandbox.jsdombundle import ensure_bundle
    from vc10.grading.sandbox.modulepage import node_modules, node_path

    root, gl_matrix = default_root(), gl_matrix_path()
    assert root is not None and gl_matrix is not None
    node, npm = node_path(), node_modules(gl_matrix)
    assert node is not None and npm is not None, "no Node 25+ with jsdom (Playwright's own Node; npm ci)"
    why = ensure_bundle(root, node, npm)
    assert not why, why
    return root


@pytest.fixture(scope="session")
def grading_cache(page_cache):
    """The disk cache an in-process grader keeps, as ``vc10 grade`` keeps it (this worker's): its
    reference frames, the solution's tangent uploads and jsdom's bundle (:func:`page_cache`) are
    made once for the session, and the page's Node starts as it starts in a grade."""
    from vc10.core.diskcache import AssetCache

    return AssetCache(page_cache)


@pytest.fixture(scope="session")
def chromium() -> str:
    """The browser that judges what the course page compiles; ``VC10_REQUIRE_CHROMIUM=1``
    (``.ci/run``) makes its absence a failure, not a skip."""
    from vc10.browser.chromium import chromium_path

    found = chromium_path()
    if found is None:
        if os.environ.get("VC10_REQUIRE_CHROMIUM") == "1":
            pytest.fail("VC10_REQUIRE_CHROMIUM=1 but Chromium is not installed (apt-get install chromium)")
        pytest.skip("Chromium is not installed (apt-get install chromium)")
    return found


@pytest.fixture(scope="session")
def grade_seconds(tmp_path_factory) -> float:
    """How long ``vc10 grade`` of the course solution takes on this machine now (this worker's
    first: caches cold, the browser judging): the tests of a time limit set theirs from it, so a
    loaded machine does not turn vc10's own work into a timeout of the student's (a fixed 6 or 9 s
    did under ``-n auto`` beside other jobs). It warms this worker's caches for the rest."""
    import subprocess
    import sys

    out = tmp_path_factory.mktemp("timed") / "r.json"
    start = time.monotonic()
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "vc10.cli",
            "grade",
            str(REPO / "tests" / "submissions" / "ok_solution"),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return time.monotonic() - start


@pytest.fixture(scope="session")
def corpus(session_ctx, tmp_path_factory, grading_cache):
    """The corpus (tests/submissions) graded on vc10's own scene and the shipped rubric, shared by
    every module that reads it (tests/test_grade.py, tests/test_feedback.py): a test reads one
    hand-in (a ``name`` parameter) or one half (``half``), and runs on the worker that grades
    that half (:func:`pytest_collection_modifyitems`)."""
    from vc10.grading.grader import Grader
    from vc10.grading.rubric import load_rubric

    work = tmp_path_factory.mktemp("corpus-grader")
    g = Grader(session_ctx, vc10.default_scene(), load_rubric(), work, grading_cache)
    yield CorpusGrades(g, tmp_path_factory.mktemp("corpus"))
    g.close()


def eventually(condition: Callable[[], bool], within_s: float = 60.0, step_s: float = 0.05) -> bool:
    """Whether ``condition`` holds within ``within_s``: a test waits on the event it expects (a
    process gone, a file written), never for a fixed time that a loaded machine can outlast."""
    deadline = time.monotonic() + within_s
    while not condition():
        if time.monotonic() >= deadline:
            return condition()
        time.sleep(step_s)
    return True


def write_obj(path: Path, positions, uvs, faces, normals=None) -> Path:
    """Write a small OBJ; faces are 0-based (v, vt) index triples per corner."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in positions]
    lines += [f"vt {u!r} {v!r}" for u, v in uvs]
    if normals:
        lines += [f"vn {x} {y} {z}" for x, y, z in normals]
    for face in faces:
        lines.append("f " + " ".join("/".join(str(i + 1) for i in corner) for corner in face))
    path.write_text("\n".join(lines) + "\n")
    return path


def flat_png(path: Path, rgba, size=(4, 4)) -> Path:
    from PIL import Image

    Image.fromarray(np.full((size[1], size[0], 4), rgba, np.uint8), "RGBA").save(path)
    return path


def looping_javascript(tmp_path: Path, rubric_text: str) -> tuple[Path, Path]:
    """The corpus' ok_solution folder with a TASK 3a) region that never ends, and a rubric: a
    grading that outlasts a limit on any CPU (the grade waits for its loop, in V8)."""
    import shutil

    sub = tmp_path / "student"
    shutil.copytree(Path(__file__).parent / "submissions" / "ok_solution", sub)
    js = sub / "ex11.js"
    js.write_text(js.read_text().replace("    vec3.normalize(tang, tang);\n", "    while (true) {}\n", 1))
    rubric = tmp_path / "rubric.toml"
    rubric.write_text(rubric_text)
    return sub, rubric


@pytest.fixture(scope="module")
def grader(session_ctx, tmp_path_factory, grading_cache):
    """A grader on vc10's own scene and the shipped rubric (a module may define its own)."""
    from vc10.grading.grader import Grader
    from vc10.grading.rubric import load_rubric

    g = Grader(session_ctx, vc10.default_scene(), load_rubric(), tmp_path_factory.mktemp("grader"), grading_cache)
    yield g
    g.close()


def graft(grader, task: int, body: str):
    """The course solution with ``task``'s region replaced by ``body``."""
    from vc10.core.shaders import ShaderSource

    ref = grader.bench.ref_regions
    r = ref.regions[task]
    return ShaderSource(ref.source.text[: r.start] + body + ref.source.text[r.end :], "mistake.frag")
