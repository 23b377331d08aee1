"""The tangent task's module page in Node (``vc10.grading.sandbox.modulepage``): its sandbox, its
limits, and the files it is built from. What it decides is held against the course page in
Chromium in tests/test_page_semantics.py; here, what no page shows: that a student's file which
reaches Node's own objects (jsdom's realm is Node's) can read, start or send nothing."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from vc10.browser import glmatrix
from vc10.grading.checks import jsrun
from vc10.grading.handin import javascript
from vc10.grading.sandbox import modulepage

ROOT = Path(__file__).resolve().parents[1]
# a tiny mesh: two triangles of one quad
POSITIONS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
UVS = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
FACES = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)


@pytest.fixture(scope="module")
def gl_matrix() -> Path:
    path = glmatrix.gl_matrix_path()
    assert path is not None, glmatrix.GL_MATRIX_HINT
    assert modulepage.node_path() is not None, "no Node 25+ (Playwright's own: pip install playwright)"
    assert modulepage.node_modules(path) is not None, "jsdom is not beside gl-matrix: npm ci"
    return path


def _file(top: str) -> str:
    """A whole main file in the course's shape: ``top`` at its top level, then the loop."""
    from vc10.grading.sandbox.pagescript import TEMPLATE_LOOP

    loop = (
        TEMPLATE_LOOP
        % "    // ================ TASK 3a) ===================\n    // ================ END TASK 3a) ==================="
    )
    return (
        "import vsSource from './shaders/vertexShader.js';\n"
        f"{top}\n"
        "const gl = document.getElementById('glcanvas').getContext('webgl');\n"
        "var mesh = new OBJ.Mesh('');\n"
        "function vec3FromArray(v, i) { return vec3.fromValues(v[3*i], v[3*i+1], v[3*i+2]); }\n"
        "function vec2FromArray(t, i) { return vec2.fromValues(t[2*i], t[2*i+1]); }\n"
        f"{loop}\n"
    )


def _said(top: str, gl_matrix: Path, timeout_s: float = 5.0) -> str:
    region = javascript.js_region(_file(top), "ex11.js")
    with pytest.raises(javascript.JSTaskError) as info:
        jsrun.run_loop(region, POSITIONS, UVS, FACES, gl_matrix, timeout_s=timeout_s)
    return str(info.value)


NODE = "const vc10P = document.querySelector.constructor.constructor('return process')();\n"


@pytest.mark.parametrize(
    "attempt",
    [
        "vc10P.getBuiltinModule('fs').readFileSync('/etc/hostname')",
        "vc10P.getBuiltinModule('fs').writeFileSync('/tmp/vc10-escaped', 'x')",
        "vc10P.getBuiltinModule('child_process').execSync('id')",
        "new (vc10P.getBuiltinModule('worker_threads').Worker)('1', { eval: true })",
    ],
)
def test_a_file_that_reaches_node_can_read_write_or_start_nothing(attempt, gl_matrix, tmp_path):
    """The escape jsdom's README warns of works (the file reaches ``process``); Node's permission
    model refuses what it then tries, so the page throws, as it throws in a browser."""
    top = NODE + (
        f"try {{ {attempt}; throw new Error('vc10: allowed'); }}\n"
        "catch (e) { if (e.message === 'vc10: allowed') throw e; throw new Error('refused: ' + e.code); }"
    )
    said = _said(top, gl_matrix)
    assert "Error: refused: ERR_ACCESS_DENIED" in said, said
    assert not Path("/tmp/vc10-escaped").exists()


def test_a_file_that_reaches_node_cannot_connect(gl_matrix):
    top = NODE + (
        "const vc10S = vc10P.getBuiltinModule('net').connect(9, '127.0.0.1');\n"
        "await new Promise((ok, no) => { vc10S.on('error', (e) => no(new Error('refused: ' + e.code)));"
        " vc10S.on('connect', () => no(new Error('vc10: allowed'))); });"
    )
    said = _said(top, gl_matrix)
    assert "Error: refused: ERR_ACCESS_DENIED" in said, said


def test_an_endless_top_level_loop_is_stopped_at_the_time_limit(gl_matrix):
    said = _said("while (true) {}", gl_matrix, timeout_s=2)
    assert "did not finish within 2 s" in said, said


def test_unbounded_allocation_is_stopped_at_the_memory_limit(gl_matrix):
    said = _said("const vc10A = []; while (true) vc10A.push(new Array(1e6).fill(1.5));", gl_matrix, timeout_s=20)
    assert "more than 128 MB of JavaScript memory" in said, said


def test_a_shader_module_that_does_not_parse_stops_the_page(gl_matrix):
    """The module's own fate: an imported module that is not JavaScript stops ``ex11.js`` too."""
    region = javascript.js_region(_file(""), "ex11.js")
    modules = dict(modulepage.page_modules())
    modules["/shaders/vertexShader.js"] = "export default `unclosed;\n"
    with pytest.raises(
        javascript.JSTaskError, match=r"SyntaxError: .* \(in shaders/vertexShader\.js, which the file imports\)"
    ):
        jsrun.run_loop(region, POSITIONS, UVS, FACES, gl_matrix, modules=tuple(modules.items()))


def test_a_nul_byte_in_a_shader_module_leaves_the_module_loading(gl_matrix):
    """A NUL inside the module's template string is a character of its string, nothing more."""
    region = javascript.js_region(_file("if (vsSource.indexOf('\\0') < 0) throw new Error('no NUL');"), "ex11.js")
    modules = dict(modulepage.page_modules())
    modules["/shaders/vertexShader.js"] = "export default `void main() {}\0`;\n"
    with pytest.raises(
        javascript.JSTaskError, match="your file runs to its end without an error"
    ):  # (it draws nothing)
        jsrun.run_loop(region, POSITIONS, UVS, FACES, gl_matrix, modules=tuple(modules.items()))


def test_the_dom_is_the_course_index_html_less_its_obj_text(exercise):
    course = (exercise / "page" / "index.html").read_text(encoding="utf-8")
    without = re.sub(
        r'(<script type="text/plain" id="decorations\.obj">).*?(</script>)', r"\1\n  \2", course, flags=re.S
    )
    assert modulepage.INDEX_HTML.read_text(encoding="utf-8") == without


def test_the_autograder_installs_the_versions_of_package_json():
    deps = json.loads((ROOT / "package.json").read_text(encoding="utf-8"))["dependencies"]
    setup = (ROOT / "scripts" / "gradescope" / "setup.sh").read_text(encoding="utf-8")
    installed = dict(re.findall(r"(@?[\w./-]+?)@(\d[\w.]*)", setup.split("npm install", 1)[1].split("\n\"$PREFIX")[0]))
    assert installed == deps


def test_vcs_own_npm_install_is_the_versions_of_package_json_with_the_pages_globals():
    """A pip-installed vc10 (no source tree, no `npm ci`) fetches what it needs into its cache:
    gl-matrix alone left the tangent test on mini-racer, not the page's ES module in Node."""
    from vc10.browser import glmatrix

    deps = json.loads((ROOT / "package.json").read_text(encoding="utf-8"))["dependencies"]
    assert dict(p.rsplit("@", 1) for p in glmatrix.JS_PACKAGES) == deps
    assert set(glmatrix.PAGE_GLOBALS) == set(deps) - {"gl-matrix"}
    assert all(p in glmatrix.GL_MATRIX_HINT for p in glmatrix.JS_PACKAGES)
    assert glmatrix.has_page_globals(ROOT / "node_modules") and not glmatrix.has_page_globals(ROOT / "tests")
