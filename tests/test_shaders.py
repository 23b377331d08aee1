"""Shader loading (.js modules and GLSL files), diagnostics with true line numbers, interface."""

from __future__ import annotations

import numpy as np
import pytest

from vc10.core.resources import shader_path
from vc10.core.scene import default_scene
from vc10.core.shaders import (
    ShaderSource,
    check_interface,
    compile_program,
    diagnostics,
    extract_js_module,
    load_shader,
)
from vc10.errors import Diagnostic, ShaderCompileError, ShaderError, ShaderInterfaceError


def as_js_module(glsl: str, header: str = "// course shader module\n") -> str:
    return f"{header}export default /*glsl*/`{glsl}`;\n"


def test_js_module_extraction_and_first_line():
    text, line = extract_js_module("// a\n// b\nexport default /*glsl*/`\nvoid main(){}\n`;\n", "f.js")
    assert text == "\nvoid main(){}\n" and line == 3
    text, line = extract_js_module("export default `x\\`y`;", "f.js")
    assert text == "x`y" and line == 1


@pytest.mark.parametrize(
    "js, problem",
    [
        ("const x = 1;", "no `export default"),
        ("export default /*glsl*/`void main(){}", "never closed"),
        ("export default /*glsl*/`uniform float ${name};`;", "name is not defined"),
    ],
)
def test_js_module_errors(js, problem):
    with pytest.raises(ShaderError, match=problem):
        extract_js_module(js, "student.js")


def test_js_and_glsl_give_the_same_program(tmp_path, ctx, fresh_renderer):
    glsl = shader_path("solution.frag").read_text()
    js = tmp_path / "fragmentShader.js"
    js.write_text(as_js_module(glsl))
    a, b = load_shader(shader_path("solution.frag")), load_shader(js)
    assert a.text == b.text and a.digest == b.digest
    vert = load_shader(shader_path("bauble.vert"))
    pa, pb = compile_program(ctx, vert, a), compile_program(ctx, vert, b)
    assert sorted(pa) == sorted(pb)
    pa.release()
    pb.release()
    scene = default_scene(size=(160, 120))
    f_glsl = fresh_renderer.render(scene, 1.0)
    f_js = fresh_renderer.render(scene.with_(fragment_shader=js), 1.0)
    np.testing.assert_array_equal(f_glsl, f_js)


def test_compile_error_names_the_students_file_and_line(tmp_path, ctx):
    glsl = shader_path("solution.frag").read_text().splitlines()
    target = next(i for i, l in enumerate(glsl) if "float diffuse" in l)
    glsl[target] = "    float diffuse = clamp(dot(N, L), 0.0, 1.0) + undeclared_thing;"
    js = tmp_path / "fragmentShader.js"
    js.write_text(as_js_module("\n".join(glsl), header="// line 1\n// line 2\n"))
    # The literal starts on js line 3, so GLSL line k (1-based) is js line k + 2.
    expected_line = target + 1 + 2
    assert "undeclared_thing" in js.read_text().splitlines()[expected_line - 1]
    with pytest.raises(ShaderCompileError) as err:
        compile_program(ctx, load_shader(shader_path("bauble.vert")), load_shader(js))
    assert err.value.diagnostics, err.value.log
    first = err.value.diagnostics[0]
    assert (first.file, first.line) == (str(js), expected_line) and first.message.startswith("error"), first
    assert str(err.value).startswith(f"{js}: GLSL compile failed")


def test_compile_error_line_in_plain_glsl(tmp_path, ctx):
    frag = tmp_path / "bad.frag"
    frag.write_text("precision highp float;\nvoid main() {\n    gl_FragColor = vec4(nope);\n}\n")
    with pytest.raises(ShaderCompileError) as err:
        compile_program(ctx, load_shader(shader_path("skybox.vert")), load_shader(frag))
    first = err.value.diagnostics[0]
    assert (first.file, first.line) == (str(frag), 3) and first.message.startswith("error"), first


def test_link_error_is_a_compile_error_naming_both(tmp_path, ctx):
    frag = tmp_path / "mismatch.frag"
    frag.write_text(
        "precision highp float;\nvarying vec3 v_position;\nvoid main() { gl_FragColor = vec4(v_position, 1.0); }\n"
    )
    with pytest.raises(ShaderCompileError, match="link failed"):
        compile_program(ctx, load_shader(shader_path("skybox.vert")), load_shader(frag))


def test_own_version_line_is_kept(ctx):
    src = ShaderSource(
        "\n#version 100\nprecision highp float;\nvoid main(){ gl_FragColor = vec4(1.0); }\n", "v.frag", first_line=4
    )
    assert src.glsl().startswith("\n\n\n\n#version 100")
    compile_program(ctx, load_shader(shader_path("skybox.vert")), src).release()


def test_nvidia_log_format_is_parsed():
    src = ShaderSource("x", "student.js", 1)
    log = "fragment_shader\n=====\n0(33) : error C1008: undefined variable \"foo\"\n"
    assert diagnostics(log, {"fragment_shader": src}) == [
        Diagnostic("student.js", 33, 'error C1008: undefined variable "foo"')
    ]


def test_missing_required_attribute():
    text = load_shader(shader_path("bauble.vert")).text.replace("attribute vec4 aVertexPosition;", "")
    with pytest.raises(ShaderInterfaceError, match=r"missing `attribute vec4 aVertexPosition;`"):
        check_interface(ShaderSource(text, "v.vert"), "bauble.vert")


def test_mistyped_uniform_and_unknown_uniform():
    text = load_shader(shader_path("solution.frag")).text
    with pytest.raises(ShaderInterfaceError, match="`uCameraPos` is declared `uniform vec3`"):
        check_interface(
            ShaderSource(text.replace("uniform vec4 uCameraPos", "uniform vec3 uCameraPos"), "f.frag"), "bauble.frag"
        )
    warnings = check_interface(ShaderSource("uniform float uShininess;\n" + text, "f.frag"), "bauble.frag")
    assert warnings == ["f.frag: uniform `uShininess` is not set by the exercise's framework (it reads 0)"]


def test_declarations_in_comments_do_not_count():
    text = load_shader(shader_path("bauble.vert")).text.replace(
        "attribute vec4 aVertexPosition;", "// attribute vec4 aVertexPosition;"
    )
    with pytest.raises(ShaderInterfaceError):
        check_interface(ShaderSource(text, "v.vert"), "bauble.vert")


def test_missing_shader_file(tmp_path):
    with pytest.raises(ShaderError, match="no such shader file"):
        load_shader(tmp_path / "fragmentShader.js")


@pytest.mark.parametrize(
    "text",
    [
        "float x; // it's the author's café \\\nvec3 y;\n",
        "/* über\n   naïve “quotes” */ void main() {}\n",
        "void main() { float a = 1.0; } /* unterminated ñ",
        "float b = 2.0 @ 3.0; // outside the set outside a comment stays: the compiler says so\r\n",
        "plain();\n",
        "// a\n// b `c` $d\n/**/x/*é*/y\n",
    ],
)
def test_comment_characters_blanked_is_the_character_rule(text):
    # The rule, character by character: a character outside GLSL ES's set becomes a space where
    # it stands in a comment (blank_comments blanks it there), and stays where it does not.
    from vc10.core.glsltext import blank_comments
    from vc10.core.shaders import GLSL_CHARACTERS, comment_characters_blanked

    code = blank_comments(text)
    expected = "".join(" " if c not in GLSL_CHARACTERS and code[k] == " " else c for k, c in enumerate(text))
    assert comment_characters_blanked(text) == expected
    assert len(comment_characters_blanked(text)) == len(text)  # offsets and lines kept


@pytest.mark.gl
def test_mediump_computes_in_32_bits_as_a_desktop_browser(ctx):
    """pow(1.0001, 5000) - 1 = 0.6488 in float32; in float16 1.0001 is 1 and the result 0."""
    import numpy as np

    from vc10.core.shaders import ShaderSource, compile_program

    vs = ShaderSource("attribute vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }", "q.vert")
    for head in ("", "// a comment first\n#version 100\n"):
        fs = ShaderSource(
            head + "precision mediump float;\nvoid main() { float x = 1.0001; "
            "gl_FragColor = vec4(pow(x, 5000.0) - 1.0, 0.0, 0.0, 1.0); }",
            "m.frag",
        )
        prog = compile_program(ctx, vs, fs)
        with ctx:
            tex = ctx.renderbuffer((2, 2), 4, dtype="f4")
            fbo = ctx.framebuffer(color_attachments=[tex])
            vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], "f4").tobytes())
            vao = ctx.vertex_array(prog, [(vbo, "2f", "p")])
            fbo.use()
            vao.render()
            got = np.frombuffer(fbo.read(components=4, dtype="f4"), "f4")[0]
            ctx.detect_framebuffer(0).use()  # not the one released next (moderngl binds it again)
            for obj in (vao, vbo, fbo, tex, prog):
                obj.release()
        assert abs(got - (np.float32(1.0001) ** 5000 - 1)) < 1e-3, (head, got)
