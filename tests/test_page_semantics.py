"""vc10 reads a student's files as the course page does: checked against the page itself.

The course's own page (``../shared/exercise/page``) runs in headless Chromium with each case's
files in place of its own (``vc10.browser.coursepage``); vc10's readings of the same files must
agree: the string ``gl.shaderSource`` receives equals ``vc10.core.jsmodule``'s (byte for byte),
and the tangent test passes exactly where the page uploads the course solution's tangents
(``vc10.grading.sandbox.pageloop``). Cases are written in the course's format: the page's real
``ex11.js`` and ``fragmentShader.js`` with one edit each.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from vc10.browser import glmatrix
from vc10.core.jsmodule import decode, module_string
from vc10.core.mesh import read_obj
from vc10.errors import ShaderError
from vc10.grading.checks import jsrun, jstask, jsupload
from vc10.grading.handin import javascript

pytestmark = pytest.mark.usefixtures("chromium")  # skips without Chromium; fails under VC10_REQUIRE_CHROMIUM=1

SOL = """    tang[0] = M_inv[0] * a[0] + M_inv[1] * b[0];
    tang[1] = M_inv[0] * a[1] + M_inv[1] * b[1];
    tang[2] = M_inv[0] * a[2] + M_inv[1] * b[2];
    bitang[0] = M_inv[2] * a[0] + M_inv[3] * b[0];
    bitang[1] = M_inv[2] * a[1] + M_inv[3] * b[1];
    bitang[2] = M_inv[2] * a[2] + M_inv[3] * b[2];
    vec3.normalize(tang, tang);
    vec3.normalize(bitang, bitang);
"""
REASSIGN = """    var T = vec3.fromValues(M_inv[0] * a[0] + M_inv[1] * b[0], M_inv[0] * a[1] + M_inv[1] * b[1],
                            M_inv[0] * a[2] + M_inv[1] * b[2]);
    var B = vec3.fromValues(M_inv[2] * a[0] + M_inv[3] * b[0], M_inv[2] * a[1] + M_inv[3] * b[1],
                            M_inv[2] * a[2] + M_inv[3] * b[2]);
    tang = vec3.normalize(T, T);
    bitang = vec3.normalize(B, B);
"""
HELPER = (
    "    var p0 = vec3FromArray(mesh.vertices, mesh.indices[3*i+0]);\n    vec3.subtract(a, vec3FromArray(mesh.vertices, mesh.indices[3*i+1]), p0);\n"
    + SOL
)


def _top(line: str, where: str = "main();") -> object:
    """The solution's file with ``line`` above its top-level statement ``where``."""
    return lambda text: text.replace(where, line + "\n" + where, 1)


def _end(line: str) -> object:
    """The solution's file with ``line`` after its end."""
    return lambda text: text.rstrip("\n") + "\n" + line + "\n"


# The file as the ES module the page loads (issue 37): syntax only a module allows, syntax a
# module refuses, temporal dead zones, strict mode's errors, top-level await, browser globals.
MODULE_CASES = {
    "export of a function": (_end("export function vc10Helper() { return 1; }"), "right"),
    "export const": (_end("export const vc10Answer = 42;"), "right"),
    "export default of main": (_end("export default main;"), "right"),
    "export list": (_end("export { main, calcVertexColor };"), "right"),
    "import.meta.url read": (_top("console.log(import.meta.url);"), "right"),
    "a namespace import of a shader module": (
        _top("import * as vc10Vs from './shaders/vertexShader.js';\nconsole.log(vc10Vs.default.length);"),
        "right",
    ),
    "an import used above its line (imports are hoisted)": (
        lambda text: text.replace("// Import the shader code", "const vc10Early = vsSource.length;", 1),
        "right",
    ),
    "this at the top level is undefined": (_top("if (this !== undefined) { throw new Error('this'); }"), "right"),
    "a return at the top level": (_end("return;"), "throws"),
    "an HTML comment": (_top("<!-- an old-style comment"), "throws"),
    "two top-level functions of one name": (
        _end("function calcVertexColor(p) { return vec4.fromValues(1, 1, 1, 1); }"),
        "throws",
    ),
    "new.target at the top level": (_top("console.log(new.target);"), "throws"),
    "arguments at the top level": (_top("console.log(arguments.length);"), "throws"),
    "an import of a name the module does not export": (
        _top("import { vc10Nope } from './shaders/vertexShader.js';"),
        "throws",
    ),
    "a const used before its declaration (TDZ)": (
        _top("console.log(vc10Later);\nconst vc10Later = 1;"),
        "throws",
    ),
    "a class used before its declaration (TDZ)": (_top("new Vc10Later();\nclass Vc10Later {}"), "throws"),
    "a let the frames read, declared below main() (set by the first frame)": (
        lambda text: text.replace("let squareRotation = 0.0;", "", 1).replace(
            "main();", "main();\nlet squareRotation = 0.0;", 1
        ),
        "right",
    ),
    "an octal literal (strict)": (_top("var vc10Octal = 010;"), "throws"),
    "a with statement (strict)": (_top("with (Math) { console.log(PI); }"), "throws"),
    "delete of a plain name (strict)": (_top("var vc10D = 1;\ndelete vc10D;"), "throws"),
    "Math.PI assigned (strict: read-only)": (SOL + "    Math.PI = 3;\n", "throws"),
    "a frozen object written (strict)": (SOL + "    Object.freeze(tang).x = 1;\n", "throws"),
    "top-level await before main": (
        lambda text: text.replace("main();", "await Promise.resolve();\nmain();", 1),
        "right",
    ),
    "top-level await of a timer": (
        lambda text: text.replace("main();", "await new Promise((r) => setTimeout(r, 20));\nmain();", 1),
        "right",
    ),
    "top-level for await": (_top("for await (const x of [Promise.resolve(1)]) { console.log(x); }"), "right"),
    "a top-level await that never settles": (
        lambda text: text.replace("main();", "await new Promise(() => {});\nmain();", 1),
        "waits",
    ),
    "document.querySelector for the canvas": (
        lambda text: text.replace('document.getElementById("glcanvas")', 'document.querySelector("#glcanvas")', 1),
        "right",
    ),
    "document.querySelectorAll for the canvas": (
        lambda text: text.replace('document.getElementById("glcanvas")', 'document.querySelectorAll("canvas")[0]', 1),
        "right",
    ),
    "the canvas by its id as a global": (
        lambda text: text.replace('document.getElementById("glcanvas")', "glcanvas", 1),
        "right",
    ),
    "localStorage written and read": (
        SOL
        + "    localStorage.setItem('vc10', String(i));\n    if (localStorage.getItem('vc10') !== String(i)) { tang[0] = 9; }\n",
        "right",
    ),
    "sessionStorage written": (SOL + "    if (i === 0) { sessionStorage.setItem('vc10', 'x'); }\n", "right"),
    "structuredClone of the tangent": (
        SOL + "    var vc10C = structuredClone({t: Array.from(tang)});\n    tang[0] = vc10C.t[0];\n",
        "right",
    ),
    "new URL, TextEncoder, atob and crypto": (
        _top(
            "const vc10U = new URL('textures/x.png', location.href).pathname + new TextEncoder().encode('a').length"
            " + atob(btoa('ok')) + crypto.getRandomValues(new Uint8Array(2)).length;\nconsole.log(vc10U);"
        ),
        "right",
    ),
    "a DOM element made and appended": (
        _top("document.body.appendChild(document.createElement('div')).textContent = 'vc10';"),
        "right",
    ),
    "getComputedStyle and queueMicrotask": (
        _top("console.log(getComputedStyle(document.body).display);\nqueueMicrotask(() => {});"),
        "right",
    ),
    "window is the global, printed as a Window": (
        _top("if (window !== globalThis || self !== window || String(window) !== '[object Window]') { throw 1; }"),
        "right",
    ),
    "a global of window's set and read": (_top("window.vc10Shared = 2;\nif (vc10Shared !== 2) { throw 2; }"), "right"),
}

# name -> (how the TASK 3a) region reads, or a function of the whole file; what the page does)
JS_CASES = {
    "solution": (SOL, "right"),
    "inner loop reuses the page's i": (SOL + "    for (var i = 0; i < 3; i++) { tang[i] = tang[i]; }\n", "hangs"),
    "undeclared variable (strict mode)": (SOL + "    len = vec3.length(tang);\n", "throws"),
    "typeof document checked": ('    if (typeof document === "undefined") {\n' + SOL + "    }\n", "wrong"),
    "new vectors assigned to tang and bitang": (REASSIGN, "right"),
    "the page's own helper vec3FromArray": (HELPER, "right"),
    "continue for degenerate UVs": (
        "    if (M[0] * M[3] - M[2] * M[1] === 0) { continue; }\n" + SOL,
        "right",
    ),
    "JSON.stringify replaced": (SOL + "    JSON.stringify = function () { return '[]'; };\n", "right"),
    "T and B swapped": (SOL.replace("bitang[", "\0").replace("tang[", "bitang[").replace("\0", "tang["), "wrong"),
    "END marker deleted": (
        lambda text: text.replace("    // ================ END TASK 3a) ===================\n", ""),
        "right",
    ),
    "Latin-1 byte in a comment": (SOL + "    // caf\udce9 au lait\n", "right"),
    # the whole file runs as the page runs it
    "the file's last brace lost": (lambda text: text[: text.rstrip().rfind("}")], "throws"),
    "a typo before the loop": (
        lambda text: text.replace("console.log(mesh.tangents.length);", "consol.log(mesh.tangents.length);"),
        "throws",
    ),
    "a variable named await (reserved in a module)": (SOL + "    var await = 1;\n", "throws"),
    "Math.sqrt replaced on the last triangle": (
        SOL + "    if (i === mesh.indices.length/3 - 1) { Math.sqrt = function (x) { return 1; }; }\n",
        "wrong",
    ),
    "Array's iterator replaced on the last triangle": (
        SOL + "    if (i === mesh.indices.length/3 - 1) { Array.prototype[Symbol.iterator] = function* () {}; }\n",
        "wrong",
    ),
    "computes only where navigator is undefined": (
        '    if (typeof navigator === "undefined") {\n' + SOL + "    }\n",
        "wrong",
    ),
    "adds T and B into mesh.tangents itself, tang stays zero": (
        "    var T = vec3.create(), B = vec3.create();\n"
        "    for (var c = 0; c < 3; c++) { T[c] = M_inv[0] * a[c] + M_inv[1] * b[c]; B[c] = M_inv[2] * a[c] + M_inv[3] * b[c]; }\n"
        "    vec3.normalize(T, T);\n    vec3.normalize(B, B);\n"
        "    for (var q = 0; q < 3; q++) {\n      var w = mesh.indices[3*i+q];\n"
        "      for (var c = 0; c < 3; c++) { mesh.tangents[3*w+c] += T[c]; mesh.bitangents[3*w+c] += B[c]; }\n    }\n",
        "right",
    ),
    "classic-Mac CR-only line ends": (lambda text: text.replace("\n", "\r"), "right"),
    "a template string whose line looks like the END marker": (
        SOL + "    var note = `\n    // ================ END TASK 3a) ===================\n    `;\n",
        "right",
    ),
    **{f"module: {k}": v for k, v in MODULE_CASES.items()},
    # Errors and the first frame: the page draws where its upload is made and its render runs,
    # whatever threw besides (a frame callback that throws is reported, the next still runs)
    "a throw in a frame callback queued before the page's render": (
        _top("requestAnimationFrame(() => { throw new Error('vc10 frame'); });"),
        "right",
    ),
    "a throw at the top level after main()": (_end("throw new Error('vc10 after main');"), "right"),
    "a throw in the second frame": (
        _top("requestAnimationFrame(() => requestAnimationFrame(() => { throw new Error('vc10 second'); }));"),
        "right",
    ),
    "a thrown string in a frame callback": (_top("requestAnimationFrame(() => { throw 'vc10 string'; });"), "right"),
    "render throws before it draws": (
        lambda text: text.replace(
            "function render(now) {", "function render(now) {\n    throw new Error('vc10 render');", 1
        ),
        "throws",
    ),
}


@pytest.fixture(scope="module")
def page(exercise):
    from vc10.browser.coursepage import CoursePage

    with CoursePage(exercise / "page", exercise) as cp:
        yield cp


@pytest.fixture(scope="module")
def course(exercise):
    page_dir = exercise / "page"
    ex11 = (page_dir / "ex11.js").read_text(encoding="utf-8")
    obj = read_obj(exercise / "decorations.obj")
    return page_dir, ex11, obj, jstask.tangent_inputs(obj.positions, obj.uvs, obj.faces)


def _ex11(ex11: str, how) -> bytes:
    text = (
        how(ex11.replace("    // TODO ...\n", SOL, 1)) if callable(how) else ex11.replace("    // TODO ...\n", how, 1)
    )
    return text.encode("utf-8", "surrogateescape")


@pytest.fixture(scope="module")
def reference(page, course):
    _, ex11, _, _ = course
    run = page.run({"ex11.js": _ex11(ex11, SOL)}, textures=False)
    assert run.tangents and run.bitangents and not run.errors, run.errors
    return np.array(run.tangents).reshape(-1, 3), np.array(run.bitangents).reshape(-1, 3)


TEXTURES = ["textures/bauble_BaseColor.png", "textures/bauble__normal.png"] + [
    f"cubemaps/christmas_polyhaven/{face}.png" for face in ("px", "nx", "py", "ny", "pz", "nz")
]
# A case of each thing the recorder records
FULL_PAGE_CASES = {
    "the solution (shader strings and uploads)": lambda ex11, frag: {"ex11.js": _ex11(ex11, SOL)},
    "a throw in the loop (an error)": lambda ex11, frag: {
        "ex11.js": _ex11(ex11, JS_CASES["undeclared variable (strict mode)"][0])
    },
    "a shader the page refuses (an alert)": lambda ex11, frag: {
        "ex11.js": _ex11(ex11, SOL),
        "shaders/fragmentShader.js": SHADER_CASES["a while loop"][0](frag).encode(),
    },
}


@pytest.mark.parametrize("name", sorted(FULL_PAGE_CASES))
def test_the_recorder_says_the_same_without_the_textures_and_the_frames(name, page, course):
    """Every other test here runs the page for what the recorder records alone
    (``textures=False``: the textures and cube map answered 404, the draw calls after the upload
    recorded and not drawn). That result is what the whole page, its 13 MB of images served,
    records: the uploads and shader strings are made in main(), synchronously, and a texture's
    load only calls texImage2D. Chromium fetches images at a low priority: a run's result may even come
    before it asked for them (measured: in 1 of 6 runs of the solution, none was asked for)."""
    page_dir, ex11, _, _ = course
    files = FULL_PAGE_CASES[name](ex11, (page_dir / "shaders" / "fragmentShader.js").read_text(encoding="utf-8"))
    full, quiet = page.run(files, timeout_s=120), page.run(files, timeout_s=120, textures=False)
    assert not set(TEXTURES) & set(full.refused) and not set(TEXTURES) & set(quiet.served), (full.refused, quiet.served)
    assert full.recorded() == quiet.recorded()
    assert not full.hung and (full.tangents or full.errors or full.alerts), (full.errors, full.alerts)


def test_a_kept_page_records_what_a_fresh_page_records(page, course, exercise):
    """``CoursePage`` keeps a run's page for the next run (a new document in a warm renderer):
    the run before it leaves nothing the next can read. Here it writes every kind of state a
    page keeps (local and session storage, a cookie, ``window.name``); the run after it, which
    throws where it finds any, records what a new browser's page records. A run that opens a
    window is not kept."""
    from vc10.browser.coursepage import CoursePage

    _, ex11, _, _ = course
    leave = "localStorage.a = 1; sessionStorage.a = 1; document.cookie = 'a=1'; window.name = 'a';"
    find = (
        "if (localStorage.a || sessionStorage.a || document.cookie || window.name)"
        " { throw new Error('the run before left ' + [localStorage.a, sessionStorage.a, document.cookie, window.name]); }"
    )
    finder = {"ex11.js": _ex11(ex11, _top(find))}
    first = page.run({"ex11.js": _ex11(ex11, _top(leave))}, textures=False)
    assert first.tangents and not first.errors, first.errors
    kept = page.run(finder, textures=False)

    def fresh_run():  # a second Playwright on its own thread (one per thread)
        with CoursePage(exercise / "page", exercise) as fresh_page:
            return fresh_page.run(finder, textures=False)

    with ThreadPoolExecutor(1) as pool:
        fresh = pool.submit(fresh_run).result()
    assert kept.kept and not fresh.kept
    assert fresh.tangents and not fresh.errors, fresh.errors
    assert kept.recorded() == fresh.recorded(), kept.errors
    opens = page.run({"ex11.js": _ex11(ex11, _top("window.open('');"))}, textures=False)
    after = page.run({"ex11.js": _ex11(ex11, SOL)}, textures=False)
    assert opens.kept and opens.tangents and not after.kept


def test_a_page_that_hangs_after_its_result_gives_its_result_and_is_not_kept(page, course):
    """It hangs in its second frame, after the recorder's result: its renderer never commits the
    empty document the page is kept on; the run still returns what the page recorded, and the
    next run gets a new context."""
    _, ex11, _, _ = course
    hangs = page.run(
        {"ex11.js": _ex11(ex11, _top("requestAnimationFrame(() => requestAnimationFrame(() => { for (;;) {} }));"))},
        textures=False,
    )
    after = page.run({"ex11.js": _ex11(ex11, SOL)}, textures=False)
    assert hangs.tangents and not hangs.hung and not hangs.errors, (hangs.hung, hangs.errors)
    assert after.tangents and not after.kept


def _browser_right(run, reference, course) -> bool:
    """The page uploads the solution's tangents and draws with them in its first frame (an error
    that stops neither is its console's): finite everywhere, equal (1e-4) at every vertex that
    no triangle with degenerate UVs touches (those have no tangent; the solution adds a, b)."""
    if run.hung or not run.drew or run.tangents is None or run.bitangents is None:
        return False
    _, _, obj, inp = course
    t, b = np.array(run.tangents).reshape(-1, 3), np.array(run.bitangents).reshape(-1, 3)
    if not (np.isfinite(t).all() and np.isfinite(b).all()) or t.shape != reference[0].shape:
        return False
    touched = np.zeros(len(t), bool)
    touched[obj.faces[inp.singular].ravel()] = True
    return bool(
        (np.abs(t - reference[0])[~touched] <= 1e-4).all() and (np.abs(b - reference[1])[~touched] <= 1e-4).all()
    )


@pytest.mark.parametrize("name", sorted(JS_CASES))
def test_the_tangent_task_passes_exactly_where_the_course_page_computes_right_tangents(
    name, page, course, reference, gl_matrix_file, page_cache
):
    how, what = JS_CASES[name]
    page_dir, ex11, obj, inp = course
    data = _ex11(ex11, how)
    # A case that never ends is cut at a short limit; every other ends by itself (its upload or
    # its error), waited for up to a limit no loaded machine reaches (3 s of V8 and 20 s of the
    # page were: a correct loop cut short under -n auto is "did not finish", the case failed).
    endless = what in ("hangs", "waits")
    run = page.run({"ex11.js": data}, timeout_s=8 if endless else 120, textures=False)
    browser = _browser_right(run, reference, course)
    assert browser == (what == "right"), (name, run.hung, run.errors)
    if endless:
        assert run.hung and not run.errors
    if what == "throws":
        assert run.errors
    try:
        region = javascript.js_region(decode(data), "ex11.js")
        ran = jsrun.run_loop(
            region, (obj.positions, obj.uvs, obj.faces), gl_matrix_file, 3 if endless else 120, cache_root=page_cache
        )
        vc10 = jsupload.page_verdict(ran, inp, jsupload.page_upload(obj.positions, obj.faces, inp)).passed
        said = ""
    except javascript.JSTaskError as exc:
        vc10, said = False, str(exc)
    assert vc10 == browser, (name, said)
    if vc10:  # the page drew: vc10 says an error of its file where, and only where, the console shows one
        page_error = ran.page.error if ran.page is not None else None
        assert (page_error is not None) == bool(run.errors), (run.errors, page_error)
        assert page_error is None or any(_quoted(e, page_error.message) for e in run.errors), (run.errors, page_error)
    if what == "hangs":
        assert "did not finish" in said and "reuses its counter i" in said
    if what == "waits":  # the module waits for ever: the page neither ends nor draws
        assert "never reaches its loop" in said, said
    if what == "throws":
        assert said.startswith("ex11.js:") and "draws" in said, said
        assert run.errors and any(_quoted(e, said) for e in run.errors), (run.errors, said)


def _quoted(console: str, words: str) -> bool:
    """``words`` hold what the browser's console said (its "Uncaught ..." line): an Error's
    message, or a thrown value as it is."""
    return console.split(": ", 1)[-1] in words or console.removeprefix("Uncaught ") in words


FRAG_CASES = {
    "the course's template": lambda t: t,
    "a \\n escape in a comment": lambda t: t.replace(
        "    // ======== END TASK 4a) ========",
        "    // keep it simple\\n colReflected = vec4(1.0);\n    // ======== END TASK 4a) ========",
    ),
    "escapes \\t \\u0041 \\x41 \\\\ \\` \\$ and a line continuation": lambda t: t.replace(
        "  precision highp float;",
        "  // tab\\t u\\u0041 x\\x41 back\\\\ tick\\` dollar\\$ cont\\\n  // (continued)\n  precision highp float;",
    ),
    "CRLF line ends": lambda t: t.replace("\n", "\r\n"),
    "String.raw in a constant": lambda t: (
        t.replace("export default /*glsl*/`", "const src = String.raw`", 1).rstrip().removesuffix(";")
        + ";\nexport default src;\n"
    ),
    "two literals joined by +": lambda t: t.replace("  void main(void) {", "`\n  + `  void main(void) {", 1),
    "a constant interpolated": lambda t: (
        "const E = '0.3';\n"
        + t.replace("float ambient = 0.3;", "float ambient = ${E};", 1).replace(
            "float ambient=0.3;", "float ambient=${E};", 1
        )
    ),
    "a Latin-1 byte in a comment": lambda t: t.replace(
        "  precision highp float;", "  // caf\udce9\n  precision highp float;"
    ),
}


@pytest.mark.parametrize("name", sorted(FRAG_CASES))
def test_the_shader_string_is_the_one_the_course_page_hands_webgl(name, page, course):
    page_dir, ex11, _, _ = course
    text = FRAG_CASES[name]((page_dir / "shaders" / "fragmentShader.js").read_text(encoding="utf-8"))
    data = text.encode("utf-8", "surrogateescape")
    run = page.run({"shaders/fragmentShader.js": data, "ex11.js": _ex11(ex11, SOL)}, textures=False)
    assert not run.errors and len(run.fragment_sources) == 2, (run.errors, run.hung)
    ours = module_string(decode(data), "fragmentShader.js")
    assert ours.text == run.fragment_sources[1]


def test_a_module_the_page_refuses_is_refused(page, course):
    page_dir, ex11, _, _ = course
    text = (page_dir / "shaders" / "fragmentShader.js").read_text(encoding="utf-8")
    broken = text.replace("  precision highp float;", "  // the `main` function\n  precision highp float;")
    run = page.run({"shaders/fragmentShader.js": broken.encode(), "ex11.js": _ex11(ex11, SOL)}, textures=False)
    assert run.errors and not run.fragment_sources  # the module never loads: a SyntaxError
    with pytest.raises(ShaderError, match="ends at a backtick"):
        module_string(broken, "fragmentShader.js")


ENCODINGS = {
    "UTF-8": lambda t: t.encode("utf-8"),
    "UTF-8 with a BOM": lambda t: b"\xef\xbb\xbf" + t.encode("utf-8"),
    "UTF-16 LE with its BOM": lambda t: b"\xff\xfe" + t.encode("utf-16-le"),
    "UTF-16 BE with its BOM": lambda t: b"\xfe\xff" + t.encode("utf-16-be"),
    "UTF-16 LE without a BOM": lambda t: t.encode("utf-16-le"),
}


@pytest.mark.parametrize("encoding", sorted(ENCODINGS))
def test_the_module_loads_in_vc10_exactly_where_it_loads_in_the_page(encoding, page, course, tmp_path):
    """A module script is UTF-8 whatever its BOM: the page loads the UTF-8 forms and stops at a
    SyntaxError on every UTF-16 one; vc10 takes the first and refuses the others, saying why."""
    from vc10.core.shaders import load_shader

    page_dir, ex11, _, _ = course
    data = ENCODINGS[encoding]((page_dir / "shaders" / "fragmentShader.js").read_text(encoding="utf-8"))
    run = page.run({"shaders/fragmentShader.js": data, "ex11.js": _ex11(ex11, SOL)}, textures=False)
    path = tmp_path / "fragmentShader.js"
    path.write_bytes(data)
    if run.errors:
        assert not run.fragment_sources and any("SyntaxError" in e for e in run.errors), run.errors
        with pytest.raises(ShaderError, match="is saved as UTF-16"):
            load_shader(path)
    else:
        assert load_shader(path).text == run.fragment_sources[1]


@pytest.fixture(scope="module")
def gl_matrix_file():
    path = glmatrix.gl_matrix_path()
    assert path is not None, glmatrix.GL_MATRIX_HINT
    return path


# --- what the page compiles: the browser's WebGL, and vc10's own rules where it is absent ---------

LONG = "a" * 257


def _fn(body: str, head: str = "") -> object:
    """The course's template with ``head`` above its uniforms and a function of ``body`` above
    ``main`` (ANGLE compiles a function nobody calls too)."""
    return lambda t: t.replace("  precision highp float;", head + "  precision highp float;", 1).replace(
        "  void main(void) {", "  float vc10Case(float n) {\n" + body + "\n  }\n  void main(void) {", 1
    )


# name -> (the edit, whether the course page compiles it)
SHADER_CASES = {
    "a while loop": (_fn("    float x = 0.0; while (x < n) { x += 0.5; } return x;"), False),
    "a do-while loop": (_fn("    float x = 0.0; do { x += 0.5; } while (x < n); return x;"), False),
    "a loop bound that is a variable": (
        _fn("    float x = 0.0; for (int i = 0; i < int(n); i++) { x += 1.0; } return x;"),
        False,
    ),
    "a loop index assigned in the body": (
        _fn("    float x = 0.0; for (int i = 0; i < 4; i++) { x += 1.0; i = i + 1; } return x;"),
        False,
    ),
    "a loop index passed to an out parameter": (
        lambda t: _fn("    float x = 0.0; for (int i = 0; i < 4; i++) { vc10Out(i); x += 1.0; } return x;")(t).replace(
            "  float vc10Case(", "  void vc10Out(out int j) { j = 0; }\n  float vc10Case(", 1
        ),
        False,
    ),
    "a float suffix 1.0f": (_fn("    return n * 1.0f;"), False),
    "a name with __": (_fn("    float a__b = n; return a__b;"), False),
    "a name starting webgl_": (_fn("    float webgl_x = n; return webgl_x;"), False),
    "a name of 257 characters": (_fn(f"    float {LONG} = n; return {LONG};"), False),
    "a variable index into a local array": (
        _fn("    float a[3]; a[0] = 1.0; a[1] = 2.0; a[2] = n; int k = int(n); return a[k];"),
        False,
    ),
    "dFdx with #extension enable (the page enables none)": (
        _fn("    return dFdx(n);", "  #extension GL_OES_standard_derivatives : enable\n"),
        False,
    ),
    "texture() of GLSL ES 3.00": (_fn("    return texture(uSamplerTexture, vec2(n)).r;"), False),
    "a const int loop bound": (
        _fn("    const int count = 2; float x = 0.0; for (int k = 0; k < count; k++) { x += n; } return x;"),
        True,
    ),
    "a loop bound of 1 + 1": (_fn("    float x = 0.0; for (int k = 0; k < 1 + 1; k++) { x += n; } return x;"), True),
    "a loop bound of abs(-3.0)": (
        _fn("    float x = 0.0; for (float k = 0.0; k < abs(-3.0); k++) { x += n; } return x;"),
        True,
    ),
    "a macro named SPEC__POWER (a warning)": (
        _fn("    return pow(n, SPEC__POWER);", "  #define SPEC__POWER 50.0\n"),
        True,
    ),
    "a name of 256 characters": (_fn(f"    float {LONG[:256]} = n; return {LONG[:256]};"), True),
    "a loop index and a constant in an index": (
        _fn("    float a[4]; for (int i = 0; i < 4; i++) { a[i] = n; } const int c = 1; return a[c] + a[3];"),
        True,
    ),
    "a step of i += 2 and a condition i != 4": (
        _fn("    float x = 0.0; for (int i = 0; i != 4; i += 2) { x += n; } return x;"),
        True,
    ),
    "an int past 32 bits (a warning)": (_fn("    int big = 4294967296; return n + float(big);"), True),
    "an int past 32 bits in an #if": (_fn("    return n;", "  #if 4294967296 > 0\n  #endif\n"), False),
    "2147483648 in an #if": (_fn("    return n;", "  #if 2147483648 > 0\n  #endif\n"), True),
    "a NUL in a GLSL comment": (_fn("    return n; // a\0b"), False),
    "a control character in a GLSL comment": (_fn("    return n; // a\x01b"), True),
    "a control character in code": (_fn("    return n;\x1b"), False),
}


@pytest.fixture(scope="module")
def compiler():
    """The browser's compiler as the grade calls it: on a thread of its own (the page's
    Playwright holds this one)."""
    from vc10.grading.pagejudge import BrowserJudge

    judge = BrowserJudge()
    yield judge
    judge.close()


@pytest.mark.parametrize("name", sorted(SHADER_CASES))
def test_a_shader_is_refused_exactly_where_the_course_page_cannot_compile_it(name, page, course, compiler, ctx):
    """Three judges of one hand-in, each against the page: the page's own alert in Chromium, the
    browser's compiler as vc10 calls it (the judge where Chromium is installed), and vc10's own
    rules with Mesa's compile (the judge where it is not)."""
    from vc10.core.shaders import ShaderSource, compile_program, load_shader
    from vc10.grading.webgl import check_webgl1

    edit, compiles = SHADER_CASES[name]
    page_dir, ex11, _, _ = course
    text = edit((page_dir / "shaders" / "fragmentShader.js").read_text(encoding="utf-8"))
    run = page.run({"shaders/fragmentShader.js": text.encode(), "ex11.js": _ex11(ex11, SOL)}, textures=False)
    refused_by_page = any(a.startswith("An error occurred compiling the shaders") for a in run.alerts)
    assert refused_by_page == (not compiles), (name, run.alerts, run.errors)
    m = module_string(text, "fragmentShader.js")
    fragment = ShaderSource(m.text, "fragmentShader.js", m.first_line, line_map=m.line_map)
    vertex = load_shader(page_dir / "shaders" / "vertexShader.js").text
    verdict = compiler.compile(vertex, fragment.text)
    assert verdict.runs == compiles, (name, verdict.errors)
    if not compiles:  # the page's alert is the browser's own log
        assert verdict.alert in run.alerts
    rules = check_webgl1(fragment)
    try:
        compile_program(ctx, ShaderSource(vertex, "vertexShader.js"), fragment).release()
        mesa = True
    except Exception:
        mesa = False
    assert (mesa and not rules.refusals) == compiles, (name, mesa, rules.refusals)
    if "warning" in name:  # compiled, and the grade says what the browser warns of
        assert rules.notes or verdict.warnings


def test_the_page_realm_has_webgl_1_as_chromium_lists_it(page):
    """``page.js``'s WebGL 1 context (what a student's ex11.js calls in V8) has exactly the methods
    and constants (names and values) of Chromium's WebGLRenderingContext.prototype."""
    from py_mini_racer import MiniRacer

    from vc10.grading.sandbox.pagescript import PAGE_JS

    listing = """(() => {
      const P = WebGLRenderingContext.prototype, methods = [], constants = {};
      for (const k of Object.getOwnPropertyNames(P)) {
        const d = Object.getOwnPropertyDescriptor(P, k);
        if (typeof d.value === 'function' && k !== 'constructor') methods.push(k);
        else if (typeof d.value === 'number') constants[k] = d.value;
      }
      return JSON.stringify({methods: methods.sort(), constants});
    })()"""
    tab = page._browser.new_page()  # the course page's Chromium (one Playwright per worker)
    try:
        tab.set_content("<canvas></canvas>")
        chromium = tab.evaluate(listing)
    finally:
        tab.close()
    ctx = MiniRacer()
    ctx.eval("const webgl_vc10_page = " + PAGE_JS.read_text(encoding="utf-8") + "(this);")
    ours = ctx.eval(listing)
    import json

    theirs, mine = json.loads(chromium), json.loads(ours)
    assert mine["methods"] == theirs["methods"]
    assert mine["constants"] == theirs["constants"]
    assert len(mine["methods"]) > 100 and len(mine["constants"]) > 250


def test_vc10s_page_uploads_what_chromium_uploads_and_the_float64_page_agrees(
    course, reference, gl_matrix_file, page_cache
):
    """The course page with the solution's region: the tangents vc10's V8 page draws with are
    Chromium's, bit for bit (both float32 from the same gl-matrix code); the float64 page of
    ``jsupload.page_upload`` (the reference where the solution cannot run in a student's file) is
    within the upload tolerance of them at every vertex it decides."""
    _, ex11, obj, inp = course
    region = javascript.js_region(decode(_ex11(ex11, SOL)), "ex11.js")
    ran = jsrun.run_loop(region, (obj.positions, obj.uvs, obj.faces), gl_matrix_file, cache_root=page_cache)
    assert ran.page is not None and ran.page.drawn
    assert np.array_equal(ran.page.uploaded_tang, reference[0])
    assert np.array_equal(ran.page.uploaded_bitang, reference[1])
    expected = jsupload.page_upload(obj.positions, obj.faces, inp)
    err = np.maximum(np.abs(expected.tang - reference[0]).max(1), np.abs(expected.bitang - reference[1]).max(1))
    assert expected.decided.sum() > 0.9 * len(obj.positions)
    assert err[expected.decided].max() <= jsupload.UPLOAD_TOLERANCE / 2  # measured: 3.4e-5
