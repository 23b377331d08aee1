"""The tangent task's module page in Node (``vc10.grading.sandbox.modulepage``): its sandbox, its
limits, and the files it is built from. What it decides is held against the course page in
Chromium in tests/test_page_semantics.py; here, what no page shows: that a student's file which
reaches Node's own objects (jsdom's realm is Node's) can read, start or send nothing."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vc10.browser import glmatrix
from vc10.exercise.lighting import JAVASCRIPT
from vc10.grading.checks import jsrun
from vc10.grading.handin import javascript
from vc10.grading.sandbox import jsdombundle, modulepage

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


def _said(top: str, gl_matrix: Path, timeout_s: float = 5.0, cache_root: Path | None = None) -> str:
    region = javascript.js_region(_file(top), "ex11.js")
    with pytest.raises(javascript.JSTaskError) as info:
        jsrun.run_loop(region, (POSITIONS, UVS, FACES), gl_matrix, timeout_s=timeout_s, cache_root=cache_root)
    return str(info.value)


@pytest.fixture(params=["bundle", "npm"])
def jsdom_from(request) -> Path | None:
    """Where the page's child loads jsdom from: the bundle in vc10's disk cache (as grades do
    where the preflight made it), or npm's files (without a disk cache, or esbuild)."""
    return request.getfixturevalue("page_cache") if request.param == "bundle" else None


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
def test_a_file_that_reaches_node_can_read_write_or_start_nothing(attempt, gl_matrix, jsdom_from):
    """The escape jsdom's README warns of works (the file reaches ``process``); Node's permission
    model refuses what it then tries, so the page throws, as it throws in a browser."""
    top = NODE + (
        f"try {{ {attempt}; throw new Error('vc10: allowed'); }}\n"
        "catch (e) { if (e.message === 'vc10: allowed') throw e; throw new Error('refused: ' + e.code); }"
    )
    said = _said(top, gl_matrix, cache_root=jsdom_from)
    assert "Error: refused: ERR_ACCESS_DENIED" in said, said
    assert not Path("/tmp/vc10-escaped").exists()


def test_a_file_that_reaches_node_cannot_connect(gl_matrix, jsdom_from):
    top = NODE + (
        "const vc10S = vc10P.getBuiltinModule('net').connect(9, '127.0.0.1');\n"
        "await new Promise((ok, no) => { vc10S.on('error', (e) => no(new Error('refused: ' + e.code)));"
        " vc10S.on('connect', () => no(new Error('vc10: allowed'))); });"
    )
    said = _said(top, gl_matrix, cache_root=jsdom_from)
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
    modules = dict(modulepage.page_modules(JAVASCRIPT))
    modules["/shaders/vertexShader.js"] = "export default `unclosed;\n"
    with pytest.raises(
        javascript.JSTaskError, match=r"SyntaxError: .* \(in shaders/vertexShader\.js, which the file imports\)"
    ):
        jsrun.run_loop(region, (POSITIONS, UVS, FACES), gl_matrix, modules=tuple(modules.items()))


def test_a_nul_byte_in_a_shader_module_leaves_the_module_loading(gl_matrix):
    """A NUL inside the module's template string is a character of its string, nothing more."""
    region = javascript.js_region(_file("if (vsSource.indexOf('\\0') < 0) throw new Error('no NUL');"), "ex11.js")
    modules = dict(modulepage.page_modules(JAVASCRIPT))
    modules["/shaders/vertexShader.js"] = "export default `void main() {}\0`;\n"
    with pytest.raises(
        javascript.JSTaskError, match="your file runs to its end without an error"
    ):  # (it draws nothing)
        jsrun.run_loop(region, (POSITIONS, UVS, FACES), gl_matrix, modules=tuple(modules.items()))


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
    assert set(glmatrix.PAGE_GLOBALS) == set(deps) - {"gl-matrix", "esbuild"}  # esbuild: a faster start only
    assert all(p in glmatrix.GL_MATRIX_HINT for p in glmatrix.JS_PACKAGES)
    assert glmatrix.has_page_globals(ROOT / "node_modules") and not glmatrix.has_page_globals(ROOT / "tests")


# What the page's realm offers, as one line: the globals' names, what a few DOM calls give, and
# what jsdom's own code says of itself (an error's name and words).
REALM_FACTS = (
    "const vc10D = document.createElement('div'); vc10D.innerHTML = '<p id=q>a<b>b</b></p>';\n"
    "let vc10E = ''; try { document.querySelector('!!'); } catch (e) { vc10E = e.name + ': ' + e.message; }\n"
    "throw new Error(JSON.stringify([Object.getOwnPropertyNames(globalThis).sort(), vc10D.innerHTML,"
    " getComputedStyle(vc10D).display, new URL('../x?y#z', location.href).href, vc10E,"
    " document.documentElement.outerHTML.length, typeof structuredClone, navigator.userAgent]));"
)


def test_jsdoms_bundle_makes_the_page_npms_jsdom_makes(gl_matrix, page_cache):
    """The bundle is jsdom's code in one file: the page's realm, its DOM and jsdom's own errors are
    the same with it and with npm's files (``jsdombundle``)."""
    child = modulepage.page_child(gl_matrix, page_cache)
    child.close()
    assert child.bundle is not None  # the bundle path is taken
    bundled, npm = _said(REALM_FACTS, gl_matrix, 60, page_cache), _said(REALM_FACTS, gl_matrix, 60)
    assert "SyntaxError" in bundled and "innerHTML" not in bundled and len(bundled) > 2000, bundled
    assert bundled == npm


def test_v8_takes_the_code_cache_made_for_jsdoms_bundle(gl_matrix, page_cache, tmp_path):
    """The cache is made with the child's V8 flags: a child started as grades start it (its
    permissions, its flags) compiles jsdom from it rather than afresh (V8 would reject a cache of
    other flags or another V8 silently, and the start would be slow again)."""
    child = modulepage.page_child(gl_matrix, page_cache)
    assert child.bundle is not None
    probe = tmp_path / "probe.mjs"
    probe.write_text(
        f"import {{ loadJsdom }} from {json.dumps(jsdombundle.LOADER.as_uri())};\n"
        f"const {{ jsdom, script }} = loadJsdom({json.dumps(str(child.npm))}, "
        f"{json.dumps(str(child.bundle.script))}, {json.dumps(str(child.bundle.code_cache))});\n"
        "console.log(JSON.stringify([script.cachedDataRejected, typeof jsdom.JSDOM]));\n",
        encoding="utf-8",
    )
    command = child._command()
    allow = [a for a in command if a.startswith("--allow-fs-read=")] + [f"--allow-fs-read={probe}"]
    flags = [a for a in command[1 : command.index(str(modulepage.HARNESS))] if not a.startswith("--allow-fs-read=")]
    child.close()
    out = subprocess.run([command[0], *flags, *allow, str(probe)], capture_output=True, text=True, timeout=120)
    assert json.loads(out.stdout) == [False, "function"], out.stderr


def test_a_bundle_that_cannot_be_made_is_said_once_and_leaves_npms_jsdom(gl_matrix, tmp_path):
    """No esbuild beside jsdom: no bundle, the reason kept (no later grade tries again), and the
    child loads npm's files."""
    npm = modulepage.node_modules(gl_matrix)
    node = modulepage.node_path()
    assert npm is not None and node is not None
    fake = tmp_path / "node_modules"
    fake.mkdir()
    for name in os.listdir(npm):
        if name not in ("esbuild", ".bin"):
            (fake / name).symlink_to(npm / name)
    why = f"no esbuild in {fake} (npm ci installs it)"
    assert jsdombundle.make_bundle(tmp_path / "cache", node, fake) == (None, why)
    assert jsdombundle.ensure_bundle(tmp_path / "cache", node, fake) == why
    kept = list((tmp_path / "cache" / "node").glob("*.failed.txt"))
    assert [k.read_text(encoding="utf-8") for k in kept] == [why]
    (fake / "esbuild").symlink_to(npm / "esbuild")  # esbuild now here, but the same packages' key: not tried again
    assert jsdombundle.ensure_bundle(tmp_path / "cache", node, fake) == why
    assert jsdombundle.find_bundle(tmp_path / "cache", node, fake) is None
    kept[0].unlink()  # without the kept reason it is tried again, and made: the reason was what held it
    assert jsdombundle.ensure_bundle(tmp_path / "cache", node, fake) == ""
    assert jsdombundle.find_bundle(tmp_path / "cache", node, fake) is not None
    child = modulepage.page_child(gl_matrix, tmp_path / "cache")
    try:
        assert isinstance(child, modulepage.NodeChild) and child.bundle is None
    finally:
        child.close()


@pytest.mark.gl
def test_a_first_grade_makes_the_bundle_and_passes_the_tangent_test(gl_matrix, tmp_path):
    """A machine's first grade (an empty disk cache) has jsdom's bundle made by its preflight:
    once the command has ended the bundle is there, and the grade is the solution's."""
    env = {**os.environ, "VC10_CACHE_DIR": str(tmp_path / "cache")}
    solution = ROOT / "tests" / "submissions" / "ok_solution"
    args = [sys.executable, "-m", "vc10.cli", "grade", str(solution), "--webgl", "rules", "--out", "r.json"]
    done = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert all(t["status"] == "passed" for t in json.loads((tmp_path / "r.json").read_text())["tests"])
    node, npm = modulepage.node_path(), modulepage.node_modules(gl_matrix)
    assert node is not None and npm is not None
    assert jsdombundle.find_bundle(tmp_path / "cache", node, npm) is not None
