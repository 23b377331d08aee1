"""Shader modules by JavaScript's rules (vc10.core.jsmodule), the probes' harness leaving the
student's program alone, and the tangent task's harness out of the student's reach."""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from vc10.core.jsmodule import cook, module_string
from vc10.core.shaders import ShaderSource, load_shader
from vc10.errors import ShaderError

HERE = Path(__file__).resolve().parent
SOLUTION_JS = HERE / "submissions" / "ok_solution" / "shaders" / "fragmentShader.js"

# No "{" after "$": that would open an interpolation; "\\0" is never followed by a digit here.
PIECES = [
    "a",
    " ",
    "\n",
    "\\n",
    "\\t",
    "\\r",
    "\\b",
    "\\f",
    "\\v",
    "\\0 ",
    "\\x41",
    "\\u00e9",
    "\\u{1F600}",
    "\\`",
    "\\$",
    "\\\\",
    "\\'",
    '\\"',
    "\\q",
    "\\\n",
    "\r\n",
    "\r",
    "é",
    "$ ",
    "}",
    "//",
    "/*",
    "*/",
    "\\u2028",
]


def _v8(bodies: list[str]) -> list[str]:
    """What V8 makes of each untagged template literal, in one child process."""
    script = "JSON.stringify([" + ",".join("`" + b + "`" for b in bodies) + "])"
    code = (
        "import json, sys, os\nfrom py_mini_racer import MiniRacer\n"
        "v = MiniRacer().eval(sys.stdin.read())\nsys.stdout.write(v)\nsys.stdout.flush()\nos._exit(0)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], input=script, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_the_template_literal_is_cooked_as_v8_cooks_it():
    rng = random.Random(17)
    bodies = [p for p in PIECES] + ["".join(rng.choice(PIECES) for _ in range(rng.randint(1, 30))) for _ in range(400)]
    expected = _v8(bodies)
    for body, want in zip(bodies, expected):
        got, lines = cook(body, 1, "t.js")
        assert got == want, (body, got, want)
        assert len(lines) == got.count("\n") + 1


@pytest.mark.parametrize("body", ["\\x4", "\\u12", "\\u{110000}", "\\1", "\\08"])
def test_escapes_the_browser_refuses_are_refused(body):
    with pytest.raises(ShaderError, match="SyntaxError|invalid"):
        module_string(f"export default `{body}`;", "f.js")


def test_a_newline_escape_maps_both_glsl_lines_to_their_file_line():
    m = module_string("// c\nexport default /*glsl*/`\nx\\ny\nz\n`;\n", "f.js")
    assert m.text == "\nx\ny\nz\n"
    assert m.first_line == 2 and m.line_map == (2, 3, 3, 4, 5)


def test_other_modules_are_evaluated_by_v8():
    assert module_string("const s = String.raw`a\\nb`;\nexport default s;\n", "f.js").text == "a\\nb"
    assert module_string("export default 'a' + `b${1 + 1}`;\n", "f.js").text == "ab2"
    with pytest.raises(ShaderError, match="not a string"):
        module_string("export default 42;\n", "f.js")
    with pytest.raises(ShaderError, match="imports another module"):
        module_string("import x from './x.js';\nexport default x;\n", "f.js")
    with pytest.raises(ShaderError, match="took longer than"):
        module_string("while (true) {}\nexport default '';\n", "f.js")


# --- graded as the browser would ---------------------------------------------------------------


@pytest.fixture(scope="module")
def grader(session_ctx, tmp_path_factory):
    import vc10
    from vc10.grading.grader import Grader
    from vc10.grading.rubric import load_rubric

    return Grader(session_ctx, vc10.default_scene(), load_rubric(), tmp_path_factory.mktemp("g"))


def _grade(grader, tmp_path, js_text: str, name: str = "fragmentShader.js"):
    path = tmp_path / name
    path.write_bytes(js_text.encode("utf-8", "surrogateescape"))
    return {t.tag: t for t in grader.grade(load_shader(path)).tasks}


def test_a_newline_escape_in_a_comment_is_live_code_as_in_the_browser(grader, tmp_path):
    text = SOLUTION_JS.read_text().replace(
        "    // ======== END TASK 4a) ========",
        "    // keep it simple\\n colReflected = vec4(0.0);\n    // ======== END TASK 4a) ========",
    )
    tasks = _grade(grader, tmp_path, text)
    assert not tasks["task4"].passed and tasks["task1"].passed and tasks["task2"].passed


def test_string_raw_and_concatenated_modules_grade_as_the_page_runs_them(grader, tmp_path):
    sol = SOLUTION_JS.read_text()
    raw = (
        sol.replace("export default /*glsl*/`", "const src = String.raw`", 1).rstrip().removesuffix(";")
        + ";\nexport default src;\n"
    )
    joined = sol.replace("  void main(void) {", "`\n  + `  void main(void) {", 1)
    for text in (raw, joined):
        tasks = _grade(grader, tmp_path, text)
        assert all(tasks[t].passed for t in ("task1", "task2", "task3", "task4")), [t.summary for t in tasks.values()]


def test_a_compile_error_after_a_newline_escape_is_reported_at_its_file_line(grader, tmp_path):
    sol = SOLUTION_JS.read_text()
    lines = sol.split("\n")
    k = next(i for i, ln in enumerate(lines) if "vec4 txtColor" in ln)
    lines[k - 1] += " // note\\n"  # the line before: one file line, two GLSL lines
    lines[k] = lines[k].replace("texCoord)", "texCoord) oops")
    tasks = _grade(grader, tmp_path, "\n".join(lines))
    assert f"fragmentShader.js:{k + 1}: error" in "\n".join(tasks["task2"].output), tasks["task2"].output


def test_a_latin1_byte_in_a_comment_of_the_main_javascript_costs_nothing(grader, tmp_path):
    import shutil

    from vc10.grading.handin.submission import read_submission

    folder = tmp_path / "student"
    shutil.copytree(HERE / "submissions" / "ok_solution", folder)
    js = folder / "ex11.js"
    js.write_bytes(js.read_bytes().replace(b"// ex11.js", b"// caf\xe9 ex11.js", 1))
    result = grader.grade(read_submission(folder, tmp_path))
    assert all(t.passed for t in result.tasks), [t.summary for t in result.tasks]


UTF16_FORMS = {
    "UTF-16 LE with its BOM (Notepad's Unicode)": lambda t: b"\xff\xfe" + t.encode("utf-16-le"),
    "UTF-16 BE with its BOM": lambda t: b"\xfe\xff" + t.encode("utf-16-be"),
    "UTF-16 LE without a BOM": lambda t: t.encode("utf-16-le"),
}


@pytest.mark.parametrize("form", sorted(UTF16_FORMS))
def test_a_utf16_file_is_refused_saying_how_it_is_saved(grader, tmp_path, form):
    """The browser reads a module as UTF-8 whatever its BOM (a SyntaxError: checked in Chromium
    by tests/test_page_semantics.py); the message was "contains a NUL byte: remove it"."""
    import shutil

    from vc10.grading.handin.submission import read_submission

    folder = tmp_path / "student"
    shutil.copytree(HERE / "submissions" / "ok_solution", folder)
    frag = folder / "shaders" / "fragmentShader.js"
    good = frag.read_text(encoding="utf-8")
    frag.write_bytes(UTF16_FORMS[form](good))
    with pytest.raises(ShaderError, match=r"student/shaders/fragmentShader\.js: is saved as UTF-16.*Save it as UTF-8"):
        read_submission(folder, tmp_path)
    frag.write_text(good, encoding="utf-8")  # the shader fixed, the main JavaScript file in UTF-16
    js = folder / "ex11.js"
    js.write_bytes(UTF16_FORMS[form](js.read_text(encoding="utf-8")))
    tasks = {t.tag: t for t in grader.grade(read_submission(folder, tmp_path)).tasks}
    assert tasks["task3-js"].summary.startswith("student/ex11.js: is saved as UTF-16") and not tasks["task3-js"].passed
    assert all(t.passed for tag, t in tasks.items() if tag != "task3-js")


def test_utf8_with_or_without_a_bom_and_latin_1_are_not_taken_for_utf16():
    from vc10.core.jsmodule import utf16_reason

    text = SOLUTION_JS.read_text(encoding="utf-8")
    for data in (text.encode(), b"\xef\xbb\xbf" + text.encode(), text.encode("latin-1", "replace"), b"", b"\x00"):
        assert utf16_reason(data) is None, data[:8]


# --- the probes never change the student's program -----------------------------------------------


@pytest.mark.parametrize(
    "edit, passes",
    [
        (lambda t: "#version 100\n" + t, True),
        (lambda t: t.replace("uniform vec4 uCameraPos;", "uniform vec4 uCameraPos;\nuniform sampler2D vc10_a;"), True),
        (lambda t: t.replace("precision highp float;", "precision highp float;\n#define a 1.0"), True),
        (lambda t: "#version 100\n" + t.replace("normalize(cameraPos - position)", "normalize(-position)"), False),
    ],
)
def test_the_phong_probe_leaves_the_students_program_alone(grader, edit, passes):
    text = edit(load_shader(HERE.parent / "shaders" / "solution.frag").text)
    t = next(t for t in grader.grade(ShaderSource(text, "f.frag")).tasks if t.tag == "task1")
    assert t.passed == passes and t.method.startswith("function-level test"), (t.summary, t.output)
    if not passes:
        assert "ignores cameraPos" in t.summary


# --- the tangent task's harness is out of the student's reach -----------------------------------


def _js_region(body: str):
    from vc10.grading.handin import javascript

    return javascript.JSRegion(body, 1, "markers", "ex11.js")


@pytest.mark.parametrize(
    "extra",
    [
        "    JSON.stringify = function () { throw new Error('no'); };\n",
        "    Object.prototype.toJSON = function () { return 1; }; Array.prototype.toJSON = function () { return 1; };\n",
        "    Float64Array.prototype.constructor = null; Math.floor = null;\n",
        "    var deep = {}; for (var q = 0; q < 1000; q++) { deep = {d: deep}; }\n",
    ],
)
def test_the_region_cannot_reach_the_harness(extra):
    from vc10.browser import glmatrix
    from vc10.grading.checks import jsrun
    from vc10.grading.handin import javascript
    from vc10.grading.handin.regions import markers  # noqa: F401  (the corpus' region)

    from .test_jstask import FACES, POSITIONS, UVS

    body = (HERE / "submissions" / "ok_solution" / "ex11.js").read_text()
    region = javascript.js_region(body, "ex11.js")
    good = jsrun.run_loop(region, (POSITIONS, UVS, FACES), glmatrix.gl_matrix_path()).pair
    hijacked = javascript.JSRegion(region.body + extra, region.first_line, "markers", "ex11.js")
    got = jsrun.run_loop(hijacked, (POSITIONS, UVS, FACES), glmatrix.gl_matrix_path()).pair
    import numpy as np

    assert np.array_equal(good[0], got[0], equal_nan=True) and np.array_equal(good[1], got[1], equal_nan=True)


@pytest.mark.gl
def test_array_buffers_count_against_the_javascript_limit_and_the_shader_tests_keep_their_points(tmp_path):
    """ArrayBuffers live outside V8's heap limit: the tangent task's child is watched from outside."""
    import shutil

    folder = tmp_path / "student"
    shutil.copytree(HERE / "submissions" / "ok_solution", folder)
    js = folder / "ex11.js"
    js.write_text(
        js.read_text().replace(
            "    vec3.normalize(tang, tang);\n",
            "    vec3.normalize(tang, tang);\n    if (i === 0) { var keep = []; for (var q = 0; q < 64; q++) "
            "{ keep.push(new Float64Array(8 * 1024 * 1024).fill(1)); } }\n",
            1,
        )
    )
    out = tmp_path / "r.json"
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(folder), "--out", str(out), "--webgl", "rules"],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ},
    )
    assert r.returncode == 0, r.stderr
    res = json.loads(out.read_text())
    tests = {t["name"]: t for t in res["tests"]}
    js_test = tests["Task 3: Tangents (JavaScript)"]
    assert js_test["score"] == 0 and "MB of JavaScript memory" in js_test["output"], js_test["output"]
    assert sum(t["score"] for n, t in tests.items() if n != "Task 3: Tangents (JavaScript)") == 90


def test_a_module_evaluation_killed_from_outside_is_the_machines_not_the_students():
    """The V8 child evaluating a module (a String.raw one, say) SIGKILLed from outside, as the
    out-of-memory killer does: a MachineError, not "could not be evaluated" (the student's 0)."""
    import signal
    import threading
    import time

    from vc10.core.jsmodule import evaluate
    from vc10.errors import MachineError

    def kill_the_v8_child() -> None:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            for stat in Path("/proc").glob("[0-9]*/stat"):
                try:
                    ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
                    cmd = (stat.parent / "cmdline").read_bytes()
                except (OSError, ValueError, IndexError):
                    continue
                if ppid == os.getpid() and b"MiniRacer" in cmd:
                    time.sleep(0.3)  # in the module's loop by now
                    os.kill(int(stat.parent.name), signal.SIGKILL)
                    return
            time.sleep(0.01)

    killer = threading.Thread(target=kill_the_v8_child)
    killer.start()
    try:
        with pytest.raises(MachineError, match="killed by SIGKILL from outside vc10"):
            evaluate("let s = ''; while (true) {}\nexport default String.raw`void main() {}`;", "fragmentShader.js")
    finally:
        killer.join()
