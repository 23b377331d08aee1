"""The browser as an oracle: vc10's WebGL 1 page in headless Chromium (SwiftShader).

Skips, with the install hint, where Chromium or Playwright is missing; .ci/run installs both.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import vc10
from vc10.compare.metrics import pixel_stats
from vc10.core.images import load_rgba

browser_mod = pytest.importorskip("vc10.browser.chromium")
pytestmark = pytest.mark.gl  # every test here renders, in Chromium or with vc10


@pytest.fixture(scope="module")
def browser(chromium):
    b = browser_mod.BrowserRenderer(chromium)  # where Chromium is, its failure to start is a failure
    yield b
    b.close()


@pytest.fixture(scope="module")
def course_parity(browser, session_ctx, session_renderer, exercise) -> dict:
    """The course scene (the solution's shaders) without antialiasing at 0, 3 and 6.3 s, drawn by
    Chromium and by vc10, with their parity rows: by time, (row, Chromium's frame, vc10's). Two of
    those frames are also what the course page's own frames are held to below: drawn once (the
    tests that read them are one xdist group, tests/conftest.py). The GL error state is checked
    as the ``ctx`` fixture checks it, so that an error these draws left is not the next test's."""
    from vc10.study import parity

    with session_ctx:
        assert session_ctx.error == "GL_NO_ERROR", "a GL error was pending before the course's parity frames"
    frames: list = []
    parity.parity(vc10.course_scene(exercise), [0.0, 3.0, 6.3], ["none"], browser, session_renderer, frames)
    with session_ctx:
        assert session_ctx.error == "GL_NO_ERROR", "the course's parity frames left a GL error behind"
    return {row.t: (row, web, gl) for row, web, gl in frames}


@pytest.mark.parametrize(
    "frame, t, aa", [("solution_aa0_t0", 0.0, False), ("solution_aa0_t6.3", 6.3, False), ("template_aa1_t0", 0.0, True)]
)
def test_the_page_reproduces_the_course_pages_frames(browser, renderer, exercise, course_parity, frame, t, aa):
    # The provided frames were made by the course's own page in Chromium 156 on SwiftShader; vc10's
    # page draws the same within 1/255 (measured: 100 % within 8/255, RMS 0.002, max 1), closer than
    # llvmpipe gets (99.6-99.7 %, RMS 1.1-1.4).
    scene = vc10.course_scene(exercise, shaders=frame.split("_")[0])
    expected = load_rgba(exercise / "browser" / f"{frame}.png")
    if frame.startswith("solution_aa0"):  # the course scene without antialiasing: the parity's frames
        _, web_frame, gl_frame = course_parity[t]
    else:
        web_frame = browser.render(scene, t, antialias=aa)
        gl_frame = renderer.render(scene, t, vc10.RenderOptions(aa="msaa4" if aa else "none"))
    web, gl = pixel_stats(expected, web_frame), pixel_stats(expected, gl_frame)
    assert web.within8 >= gl.within8 and web.rms <= gl.rms, (web, gl)
    assert web.within8 >= 0.999 and web.rms <= 0.5, web
    assert "SwiftShader" in browser.info.renderer


def _at_the_parity_floor(rows) -> None:
    # Today's figures as the floor: a scene without antialiasing at every time at least
    # 99.5 % of pixels within 8/255 and RMS at most 1.5 (docs/accuracy.md has the rest).
    assert [row.t for row in rows] == [0.0, 3.0, 6.3]
    for row in rows:
        assert row.within8 >= 0.995 and row.rms <= 1.5, row
        assert row.sky <= 0.001, row  # the sky is the same cube lookup: differences sit on the baubles


def test_parity_floor_course(course_parity):
    _at_the_parity_floor([row for row, _, _ in course_parity.values()])


def test_parity_floor_default(browser, renderer):
    from vc10.study import parity

    _at_the_parity_floor(parity.parity(vc10.default_scene(), [0.0, 3.0, 6.3], ["none"], browser, renderer))


@pytest.mark.gl
def test_parity_cli_prints_a_table_and_json(tmp_path, chromium):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "vc10.cli",
            "parity",
            "--time",
            "0",
            "--aa",
            "none",
            "--size",
            "320x240",
            "--json",
            "--markdown",
            str(tmp_path / "p.md"),
            "--report",
            str(tmp_path / "p.html"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    rows = __import__("json").loads(r.stdout)
    assert rows[0]["scene"] == "default" and rows[0]["within8"] > 0.99
    assert (tmp_path / "p.md").read_text().startswith("| scene | t | AA | within 8/255")
    assert "data:image/png;base64," in (tmp_path / "p.html").read_text()


def test_render_with_the_chromium_backend_writes_the_browsers_frame(tmp_path, browser):
    """`vc10 render --backend chromium` end to end: Chromium started by the command, the frame's
    inputs and pixels over its loopback server, the PNG the same as this module's browser draws."""
    out = tmp_path / "f.png"
    command = ["render", "--backend", "chromium", "--size", "64x48", "--aa", "none", "--time", "3", "--out", str(out)]
    r = subprocess.run([sys.executable, "-m", "vc10.cli", *command], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "chromium" in r.stdout and "64x48" in r.stdout, r.stdout
    expected = browser.render(vc10.default_scene(size=(64, 48)), 3.0)
    assert np.array_equal(load_rgba(out), expected)
    assert len(np.unique(expected.reshape(-1, 4), axis=0)) > 10  # a drawn scene, not a cleared canvas


def test_without_chromium_the_backend_says_how_to_install_it(tmp_path):
    env = {**os.environ, "PATH": str(tmp_path)}  # no chromium on this PATH
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "render", "--backend", "chromium", "--out", str(tmp_path / "f.png")],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 3 and "apt-get install chromium" in r.stderr


def test_payload_passes_vc10s_own_arrays():
    scene = vc10.default_scene(size=(64, 48))
    spec, files = browser_mod.payload(scene, 1.0, False)
    from vc10.core.mesh import build_mesh, read_obj

    mesh = build_mesh(read_obj(scene.mesh), mode=scene.normals)
    np.testing.assert_array_equal(np.frombuffer(files["tangents.bin"], np.float32).reshape(-1, 3), mesh.tangents)
    assert spec["camera"]["tilt"] == -3.14 / 2 and spec["antialias"] is False and len(spec["cube"]["files"]) == 6


def test_refs_update_with_the_browser_records_its_build(tmp_path, browser, renderer):
    from vc10.compare import references

    info = vc10.context_info(renderer.ctx)
    references.update(renderer, info, ["default-template-t0"], folder=tmp_path, browser=browser)
    meta = __import__("json").loads((tmp_path / "default-template-t0.json").read_text())
    assert meta["backend"] == "chromium" and "SwiftShader" in meta["renderer"] and "Chrome" in meta["browser"]
    # Against vc10's own render it meets the brief's browser goal (99.5 % within 8/255, RMS 1.5);
    # vc10's default tolerance does not hold it (its local-shift limit, 1.75, was measured between
    # rasterizers vc10 drives; SwiftShader's sky filtering shifts a 33x33 region by about 3.3).
    ref = load_rgba(tmp_path / "default-template-t0.png")
    stats = pixel_stats(ref, references.render_case(renderer, references.CASES["default-template-t0"]))
    assert stats.within8 >= 0.995 and stats.rms <= 1.5, stats


@pytest.mark.gl
def test_verify_in_browser_re_renders_close_verdicts(tmp_path, chromium):
    # A margin so wide that every render task is "close": each is drawn again in Chromium, inside
    # the sandboxed child, and the output says so; the verdicts stay those of the corpus.
    import json
    from pathlib import Path

    rubric = tmp_path / "r.toml"
    rubric.write_text('verify_in_browser = true\nverify_margin = 1e9\nwebgl = "rules"\n')  # the re-render is tested
    corpus = Path(__file__).parent / "submissions"
    for name, expected in (("ok_solution", 100), ("bad_texture_flipped", 75)):
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "vc10.cli",
                "grade",
                str(corpus / name),
                "--rubric",
                str(rubric),
                "--out",
                str(tmp_path / f"{name}.json"),
            ],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert r.returncode == 0, r.stderr
        data = json.loads((tmp_path / f"{name}.json").read_text())
        assert data["score"] == expected, data["output"]
        texture = next(t for t in data["tests"] if t["name"] == "Task 2: Texture")["output"]
        if name == "ok_solution":  # identical renders: nothing is close, nothing is re-rendered
            assert "re-rendered" not in texture
            continue
        assert "re-rendered in the browser" in texture and "SwiftShader" in texture
        assert "agrees with vc10's renderer" in texture


def test_what_vc10_calls_gaming_differs_in_the_browser_at_the_page_size(browser, tmp_path):
    """The regions of tests/test_grade.py's GAMING, drawn by Chromium at the page's 1200x900: each
    frame differs from the solution's there (vc10 fails each; it gave full marks)."""
    from vc10.compare.metrics import compare
    from vc10.core.images import to_rgba8
    from vc10.core.jsmodule import decode
    from vc10.grading.rubric import load_rubric

    from .test_grade import CORPUS, GAMING

    solution = (CORPUS / "ok_solution" / "shaders" / "fragmentShader.js").read_text()
    glsl = decode(solution.encode()).split("`")[1]
    scene = vc10.default_scene()
    tol = load_rubric().tolerance
    ref_file = tmp_path / "solution.frag"
    ref_file.write_text(glsl)
    expected = to_rgba8(browser.render(scene.with_(fragment_shader=ref_file), 6.3))
    for k, (name, (old, new, _)) in enumerate(GAMING.items()):
        path = tmp_path / f"gaming{k}.frag"
        path.write_text(glsl.replace(old, new, 1))
        got = to_rgba8(browser.render(scene.with_(fragment_shader=path), 6.3))
        assert not compare(expected, got, tol).passed, name
