"""Shader ints and bytes as the course page reads them, held against Chromium (issue 37, item 3).

Each int case runs in Chromium's WebGL (the page's compiler, ANGLE on SwiftShader) and in vc10's
compile (Mesa): both must spell the same value. Each Task 4 hand-in is the course solution with one
edit: the course page compiles it (no alert), Chromium draws it (vc10's page of the course's
framework, ``vc10.browser.chromium``) as it draws the solution or not, and vc10's Task 4 passes
exactly where the picture is the solution's. A NUL in the shader module: the page loads the module
and its WebGL refuses the shader; vc10 fails the shader tasks at the NUL's line and grades the
tangents as usual.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vc10.core.jsmodule import decode, module_string
from vc10.core.shaders import hazards
from vc10.grading.handin.submission import read_submission

from .test_angleints import READ, VERTEX, mesa_int, probe, spelled

pytestmark = [pytest.mark.usefixtures("chromium"), pytest.mark.gl]

HERE = Path(__file__).resolve().parent
SOLUTION = HERE / "submissions" / "ok_solution"
REFLECT = "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n"

_WEBGL_INT = """(fs) => {
  const c = document.createElement('canvas'); c.width = 1; c.height = 1;
  const gl = c.getContext('webgl', {antialias: false});
  const mk = (t, s) => { const sh = gl.createShader(t); gl.shaderSource(sh, s); gl.compileShader(sh); return sh; };
  const p = gl.createProgram();
  const f = mk(gl.FRAGMENT_SHADER, fs);
  if (!gl.getShaderParameter(f, gl.COMPILE_STATUS)) return {log: gl.getShaderInfoLog(f)};
  gl.attachShader(p, mk(gl.VERTEX_SHADER, VERTEX_SOURCE)); gl.attachShader(p, f); gl.linkProgram(p); gl.useProgram(p);
  gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 3, -1, -1, 3]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0); gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  const px = new Uint8Array(4); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return {px: Array.from(px), log: gl.getShaderInfoLog(f)};
}""".replace("VERTEX_SOURCE", json.dumps(VERTEX))

# name -> (the probe's body, a head above it)
INT_CASES = {
    **{f"the literal {lit}": (f"  v = {lit};", "") for lit in READ},
    "2147483648 in an #if": ("#if 2147483648 > 0\n  v = 1;\n#else\n  v = 2;\n#endif", ""),
    "0x80000000 in an #elif": ("#if 0\n  v = 3;\n#elif 0x80000000 < 0\n  v = 1;\n#else\n  v = 2;\n#endif", ""),
    "a macro of 4294967296": ("  v = BIG;", "#define BIG 4294967296\n"),
    "70000 * 3 (past 16 bits)": ("  v = 70000 * 3;", ""),
    "2147483647 + 1 at run time": ("  int m = 2147483647;\n  v = m + 1;", ""),
    "ints after an #extension line": ("  v = 2147483648;", "#extension GL_OES_standard_derivatives : enable\n"),
}


def test_vc10s_compile_reads_every_int_case_as_chromiums_webgl(chromium, ctx):
    """One browser for the cases (Playwright's sync API allows one a thread: the page's
    fixtures below start theirs after this test has closed its own)."""
    from vc10.browser.chromium import launch

    pw, browser, _ = launch("the int cases", chromium)
    try:
        page = browser.new_page()
        page.set_content("<body></body>")
        said = {name: page.evaluate(_WEBGL_INT, probe(*INT_CASES[name])) for name in sorted(INT_CASES)}
    finally:
        browser.close()
        pw.stop()
    for name, (body, head) in sorted(INT_CASES.items()):
        assert "px" in said[name], (name, said[name])
        value = spelled(said[name]["px"])
        if name.startswith("the literal "):
            assert value == READ[name.removeprefix("the literal ")], (name, value)
        assert mesa_int(ctx, body, head) == value, (name, value)


# name -> the solution's shader with one edit in Task 4, and whether the page draws the solution's picture
TASK4_CASES = {
    "2147483648 in an int, compared with 0": (
        REFLECT.replace("k;", "k * float(big < 0);").replace("    vec4", "    int big = 2147483648;\n    vec4"),
        True,
    ),
    "2147483648 in an #if": (REFLECT + "#if 2147483648 > 0\n    colReflected = vec4(0.0);\n#endif\n", True),
    "2147483648 read as positive (the page reads it negative)": (
        REFLECT.replace("k;", "k * float(big > 0);").replace("    vec4", "    int big = 2147483648;\n    vec4"),
        False,
    ),
}


@pytest.fixture(scope="module")
def course_page(exercise):
    from vc10.browser.coursepage import CoursePage

    with CoursePage(exercise / "page", exercise) as cp:
        yield cp


@pytest.fixture(scope="module")
def drawn(exercise, tmp_path_factory):
    """Chromium's frame at t = 0 of the course scene with a fragment shader file, as ``vc10 render
    --backend chromium`` draws it (tests/test_browser.py runs that command): one
    ``BrowserRenderer`` for the module, on a thread of its own (Playwright's sync API allows one
    a thread: the course page's is on this one). The frames are compared with each other, so the
    scene's two textures and six cube-map faces are the course's at 128 px (the edits here turn
    the reflection on or off, drawn from the same cube map): at 1024 px a frame took 2.7 s of CPU
    against 1.5 s at 128 px (decoding and uploading eight images; measured with the loopback
    server, which no longer sends them base64-encoded through Playwright's pipe)."""
    from concurrent.futures import ThreadPoolExecutor

    from PIL import Image

    from vc10.browser.chromium import BrowserRenderer
    from vc10.core.presets import render_options
    from vc10.core.scene import course_scene

    small = tmp_path_factory.mktemp("small-images")
    scene_files = {}
    for key, rel in (("base_color", "textures/bauble_BaseColor.png"), ("normal_map", "textures/bauble__normal.png")):
        scene_files[key] = small / Path(rel).name
        Image.open(exercise / rel).resize((128, 128), Image.LANCZOS).save(scene_files[key])
    scene_files["cubemap"] = small / "cube"
    scene_files["cubemap"].mkdir()
    for face in sorted((exercise / "cubemaps" / "christmas_polyhaven").glob("*.png")):
        Image.open(face).resize((128, 128), Image.LANCZOS).save(scene_files["cubemap"] / face.name)
    frames: dict[Path, np.ndarray] = {}
    with ThreadPoolExecutor(1, thread_name_prefix="drawn") as pool:
        browser = pool.submit(BrowserRenderer).result()

        def draw(path: Path) -> np.ndarray:
            if path not in frames:  # the solution's, drawn once
                scene = course_scene(exercise, fragment_shader=path.resolve(), size=(240, 180), **scene_files)
                antialias = render_options("default").aa != "none"  # `vc10 render`'s default quality
                frames[path] = pool.submit(browser.render, scene, 0.0, antialias).result()
            return frames[path]

        try:
            yield draw
        finally:
            pool.submit(browser.close).result()


def _hand_in(tmp_path: Path, frag: str) -> Path:
    folder = tmp_path / "student"
    shutil.copytree(SOLUTION, folder)
    (folder / "shaders" / "fragmentShader.js").write_bytes(frag.encode("utf-8"))
    return folder


@pytest.mark.parametrize("name", sorted(TASK4_CASES))
def test_task_4_passes_exactly_where_chromium_draws_the_solutions_picture(name, course_page, drawn, grader, tmp_path):
    edit, same = TASK4_CASES[name]
    solution = (SOLUTION / "shaders" / "fragmentShader.js").read_text(encoding="utf-8")
    text = solution.replace(REFLECT, edit, 1)
    assert text != solution
    folder = _hand_in(tmp_path, text)
    ex11 = (SOLUTION / "ex11.js").read_bytes()
    run = course_page.run({"shaders/fragmentShader.js": text.encode(), "ex11.js": ex11}, textures=False)
    assert not run.alerts and not run.errors, (name, run.alerts, run.errors)  # the page compiles it
    frame = drawn(folder / "shaders" / "fragmentShader.js")
    assert np.array_equal(frame, drawn(SOLUTION / "shaders" / "fragmentShader.js")) == same, name
    tasks = {t.tag: t for t in grader.grade(read_submission(folder, tmp_path)).tasks}
    assert tasks["task4"].passed == same, (name, tasks["task4"].summary, tasks["task4"].output)


@pytest.mark.parametrize("where", ["after a statement", "in a GLSL comment", "in Task 4's region"])
def test_a_nul_in_the_template_fails_the_shader_tasks_at_its_line_and_keeps_the_tangents(where, course_page, tmp_path):
    solution = (SOLUTION / "shaders" / "fragmentShader.js").read_text(encoding="utf-8")
    anchor = {"after a statement": "precision highp float;", "in a GLSL comment": "// ======== TASK 4a) ========"}
    text = (
        solution.replace(REFLECT, REFLECT.replace(";", ";\0"), 1)
        if where == "in Task 4's region"
        else solution.replace(anchor[where], anchor[where] + "\0", 1)
    )
    line = text[: text.index("\0")].count("\n") + 1
    ex11 = (SOLUTION / "ex11.js").read_bytes()
    run = course_page.run({"shaders/fragmentShader.js": text.encode(), "ex11.js": ex11}, textures=False)
    # the module loads: the page hands WebGL vc10's string, NUL and all, and its compile fails
    assert run.fragment_sources[1] == module_string(decode(text.encode()), "f.js").text
    assert any(a.startswith("An error occurred compiling the shaders") for a in run.alerts), run.alerts
    folder = _hand_in(tmp_path, text)
    said = f"student/shaders/fragmentShader.js:{line}: error: a NUL character (U+0000) at column"
    assert said in str(hazards(read_submission(folder, tmp_path).fragment)[0])
    if where != "in Task 4's region":
        return  # the hostile corpus grades a NUL in a comment outside the regions (tests/test_hostile.py)
    # Mesa's compile alone would fail Task 4 only; the page's refusal fails every shader task
    out = tmp_path / "results.json"
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(folder), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr  # graded, not refused
    data = json.loads(out.read_text())
    status = {t["tags"][0]: t["status"] == "passed" for t in data["tests"]}
    assert status.pop("task3-js"), data["output"]
    assert not any(status.values()), status
    assert said in data["output"], data["output"]
    assert data["extra_data"]["webgl_judge"].startswith("Chromium"), data["extra_data"]
