"""The JavaScript tangent task: region extraction, the V8 sandbox, and the float64 formula.

Expected tangents are hand-derived for small triangles (not computed by the code under test).
"""

from __future__ import annotations

import array
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vc10.browser import glmatrix
from vc10.grading.checks import jsrun, jstask
from vc10.grading.handin import javascript
from vc10.grading.platforms import gradescope

from .conftest import looping_javascript

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "submissions"
EX11 = (CORPUS / "ok_solution" / "ex11.js").read_text()

# v0 at the origin; a = (1, 0, 0), b = (0, 1, 0)
POSITIONS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]] * 4, np.float64)
FACES = np.arange(12).reshape(4, 3)
UVS = np.array(
    [
        [0, 0],
        [1, 0],
        [0, 1],  # M = I: T = a, B = b
        [0, 0],
        [2, 0],
        [0, 2],  # M = 2 I: the same directions
        [0, 0],
        [0, 1],
        [-1, 0],  # UVs turned by 90 degrees: T = -b, B = a
        [0, 0],
        [1, 1],
        [2, 2],
    ],
    np.float64,
)  # singular M: gl-matrix leaves identity, T = a, B = b
EXPECTED_T = np.array([[1, 0, 0], [1, 0, 0], [0, -1, 0], [1, 0, 0]], np.float64)
EXPECTED_B = np.array([[0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0]], np.float64)


@pytest.fixture(scope="module")
def gl_matrix() -> Path:
    path = glmatrix.gl_matrix_path()
    assert path is not None, f"gl-matrix 2.8.1 is missing: {glmatrix.GL_MATRIX_HINT}"
    return path


def test_formula_on_hand_derived_triangles():
    inp = jstask.tangent_inputs(POSITIONS, UVS, FACES)
    np.testing.assert_allclose(inp.tang, EXPECTED_T, atol=1e-7)
    np.testing.assert_allclose(inp.bitang, EXPECTED_B, atol=1e-7)
    np.testing.assert_array_equal(inp.m_inv[3], [1, 0, 0, 1])


def test_region_by_markers_and_by_the_framework_around_it():
    region = javascript.js_region(EX11, "ex11.js")
    assert region.how == "markers" and region.body.strip().startswith("// Compute")
    assert EX11.splitlines()[region.first_line - 2].strip() == "// ================ TASK 3a) ======================="
    damaged = EX11.replace("// ================ END TASK 3a) ===================", "// end of my code")
    region = javascript.js_region(damaged, "ex11.js")
    assert "framework's `var bitang`" in region.how and "tang[0] =" in region.body and "for (var j" not in region.body
    with pytest.raises(javascript.JSTaskError, match="no `// ==== TASK 3a"):
        javascript.js_region("var x = 1;\n", "ex11.js")


def test_the_course_formula_run_in_v8_matches_the_hand_derived_frame(gl_matrix):
    region = javascript.js_region(EX11, "ex11.js")
    tang, bitang = jsrun.run_loop(region, (POSITIONS, UVS, FACES), gl_matrix).pair
    np.testing.assert_allclose(tang, EXPECTED_T, atol=1e-6)
    np.testing.assert_allclose(bitang, EXPECTED_B, atol=1e-6)
    assert jstask.judge(tang, bitang, jstask.tangent_inputs(POSITIONS, UVS, FACES)).passed


@pytest.mark.parametrize(
    "body, problem",
    [
        ("    while (true) {}\n", "did not finish within 1 s"),
        ("    var x = []; while (true) { x.push(new Array(100000).fill(i)); }\n", "more than 64 MB"),
        (
            "    tang = undefinedThing.x;\n",
            "ex11.js:7: your TASK 3a) region throws, run as the page runs it (strict module code): ReferenceError",
        ),
        ("    }\n  }\n  return 'pass';\n  function f() {\n", None),  # breaking out of the harness
    ],
)
def test_the_sandbox_stops_what_a_browser_would_not_survive(gl_matrix, body, problem):
    region = javascript.JSRegion(body, 7, "markers", "ex11.js")
    # 1 s for the loop that never ends; the others end by themselves (the memory limit, the
    # throw), waited for up to a limit no loaded machine reaches: at 1 s each was "did not finish"
    timeout_s = 1 if "while (true) {}" in body else 120
    if problem is None:
        with pytest.raises(javascript.JSTaskError):
            jsrun.run_loop(region, (POSITIONS, UVS, FACES), gl_matrix, timeout_s=timeout_s, memory_mb=64)
        return
    with pytest.raises(javascript.JSTaskError, match=re.escape(problem)):
        jsrun.run_loop(region, (POSITIONS, UVS, FACES), gl_matrix, timeout_s=timeout_s, memory_mb=64)


def test_the_sandbox_has_no_file_system_network_or_modules(gl_matrix):
    body = (
        "    var kinds = [typeof require, typeof process, typeof fetch, typeof XMLHttpRequest, typeof Deno];\n"
        "    tang[0] = kinds.every(function (k) { return k === 'undefined'; }) ? 1 : 2;\n"
    )
    tang, _ = jsrun.run_loop(
        javascript.JSRegion(body, 1, "markers", "ex11.js"), (POSITIONS, UVS, FACES), gl_matrix
    ).pair
    assert (tang[:, 0] == 1).all()


@pytest.mark.gl
def test_a_region_that_loops_for_ever_still_gets_results_json(tmp_path):
    sub, rubric = looping_javascript(tmp_path, "[javascript]\ntimeout_s = 2\n")
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "vc10.cli",
            "grade",
            str(sub),
            "--rubric",
            str(rubric),
            "--out",
            str(tmp_path / "results.json"),
            "--webgl",  # what the page compiles is not what is tested
            "rules",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    data = json.loads((tmp_path / "results.json").read_text())
    assert gradescope.validate(data) == []
    tests = {t["name"]: t for t in data["tests"]}
    js_test = tests["Task 3: Tangents (JavaScript)"]
    assert js_test["status"] == "failed" and "did not finish within 2 s" in js_test["output"]
    assert f"{sub.name}/ex11.js:114" in js_test["output"] and str(tmp_path) not in js_test["output"]
    assert all(t["status"] == "passed" for name, t in tests.items() if name != "Task 3: Tangents (JavaScript)")


def _stop_and_continue_once_full(proc: subprocess.Popen) -> None:
    """Wait until the child's answer fills its pipe (its write blocks), then stop and continue it,
    as Ctrl-Z and `fg`, a debugger or a sampling profiler do: the blocked write returns short."""
    import fcntl
    import signal
    import termios
    import time

    fd = proc.stdout.fileno()
    size = fcntl.fcntl(fd, fcntl.F_GETPIPE_SZ)
    deadline = time.monotonic() + 60
    while True:
        queued = array.array("i", [0])
        fcntl.ioctl(fd, termios.FIONREAD, queued)
        if queued[0] >= size:
            break
        assert proc.poll() is None and time.monotonic() < deadline, "the child never filled its pipe"
        time.sleep(0.01)
    time.sleep(0.1)
    os.kill(proc.pid, signal.SIGSTOP)
    time.sleep(0.1)
    os.kill(proc.pid, signal.SIGCONT)


def test_the_loops_answer_arrives_whole_when_the_v8_child_is_stopped_and_continued(gl_matrix, tmp_path):
    from vc10.grading.sandbox import pageloop

    mesh = tmp_path / "mesh.js"
    mesh.write_text("{}", encoding="utf-8")
    child = pageloop.V8Child(gl_matrix)
    try:
        collect = "(() => { const a = new Float64Array(200001); a.fill(0.5); return a; })()"
        req = {
            "mesh": str(mesh),
            "setup": "",
            "check": None,
            "code": "0",
            "frame": False,
            "collect": collect,
            "timeout_s": 10,
            "memory": 128 << 20,
        }
        child.proc.stdin.write(json.dumps(req).encode())
        child.proc.stdin.close()
        _stop_and_continue_once_full(child.proc)
        out = child.proc.stdout.read()
    finally:
        child.close()
    head = 6 + int.from_bytes(out[2:6], "little")  # "OK", the error's JSON (null) and its length
    assert len(out) == head + 8 * 200001 and out.startswith(b"OK")  # was 64 KiB, exit code 0


def test_a_module_string_arrives_whole_when_the_v8_child_is_stopped_and_continued():
    from vc10.core import jsmodule

    code = jsmodule._as_function('export default "x".repeat(300000);')
    proc = subprocess.Popen(
        [sys.executable, "-c", jsmodule._CHILD], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    try:
        proc.stdin.write(json.dumps([code, 10, 64 << 20]).encode())
        proc.stdin.close()
        _stop_and_continue_once_full(proc)
        out = json.loads(proc.stdout.read())
    finally:
        proc.kill()
        proc.wait()
    assert out["ok"] == "x" * 300000  # was cut at 64 KiB: "could not be evaluated", the student's error


def test_a_v8_child_killed_from_outside_is_the_machines_not_the_students_loop(gl_matrix, tmp_path):
    """SIGKILL to the tangent test's V8 child (the out-of-memory killer's signal) while the
    student's loop runs: a MachineError (status infrastructure), not "the region could not be
    run" (the student's 0)."""
    import signal
    import time

    from vc10.errors import MachineError
    from vc10.grading.sandbox import pageloop

    mesh = tmp_path / "mesh.js"
    mesh.write_text(pageloop.mesh_literal(POSITIONS, UVS, FACES), encoding="utf-8")
    from vc10.grading.sandbox import pagescript

    child = pageloop.V8Child(gl_matrix)
    program = pagescript.loop_program(pagescript.template_loop("    while (true) {}\n", 1), len(FACES), child.mesh_name)
    try:
        child.submit(program, mesh, timeout_s=600)
        time.sleep(1.0)  # V8 is in the loop now
        os.kill(child.proc.pid, signal.SIGKILL)
        with pytest.raises(MachineError, match="killed by SIGKILL from outside vc10"):
            child.result()
    finally:
        child.close()
