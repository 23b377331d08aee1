"""Shader ints and characters as the browser's WebGL reads them (``vc10.core.angleints``, the NUL
rule of ``vc10.core.shaders``). The values here are Chromium's, measured by
tests/test_page_ints.py, which holds each against the browser; these tests need no browser."""

from __future__ import annotations

import moderngl
import numpy as np
import pytest

from vc10.core.angleints import as_angle_reads, as_int32, highp_ints, literal_value, overflowing_literals
from vc10.core.shaders import ShaderSource, compile_program, hazards, load_shader
from vc10.errors import ShaderCompileError, ShaderError
from vc10.grading.webglrules import preprocessor_int_rules

INT_MIN = -(2**31)

# literal -> what Chromium's WebGL reads (tests/test_page_ints.py measures each)
READ = {
    "2147483647": 2147483647,
    "2147483648": INT_MIN,
    "4294967295": -1,
    "4294967296": -1,
    "99999999999": -1,
    "0x80000000": INT_MIN,
    "0xFFFFFFFFF": -1,
    "040000000000": -1,  # octal 2^32
    "020000000000": INT_MIN,  # octal 2^31
}


@pytest.mark.parametrize("literal", sorted(READ))
def test_a_literal_is_read_as_angles_lexer_reads_it(literal):
    assert as_int32(literal_value(literal)) == READ[literal]


def test_only_literals_past_uint_max_change_in_code_and_past_int_max_in_an_if():
    text = (
        "int a = 4294967296; int b = 2147483648; int c = 7;\n"
        "#if 2147483648 > 0 || 0x80000000 > 0\n"
        "#elif 4294967295 == -1\n"
        "#define BIG 99999999999\n"
        "#endif\n"
    )
    assert as_angle_reads(text) == (
        "int a = (-1); int b = 2147483648; int c = 7;\n"
        "#if (-2147483647-1) > 0 || (-2147483647-1) > 0\n"
        "#elif (-1) == -1\n"
        "#define BIG (-1)\n"
        "#endif\n"
    )


@pytest.mark.parametrize(
    "text",
    [
        "float f = 4294967296.0; float g = 1e10; float h = .4294967296;",
        "int x4294967296 = 1; int y = x4294967296;",
        "// 4294967296 in a comment\n/* 2147483648\n 4294967296 */ int z = 0;",
        "vec4 v = vec4(0.0); float w = v.x;",
    ],
)
def test_floats_names_and_comments_are_left_alone(text):
    assert as_angle_reads(text) == text
    assert overflowing_literals(text) == []


def test_an_int_past_32_bits_in_an_if_is_refused_as_the_page_refuses_it():
    text = "#if 4294967296 > 0\n#endif\nint a = 4294967296;\n#if 2147483648 > 0\n#endif\n"
    found = list(preprocessor_int_rules(text))
    assert [at for at, _ in found] == [text.index("4294967296")]  # the code's literal only warns
    assert "integer overflow" in found[0][1]


def test_highp_ints_come_after_the_extension_lines_on_a_line_of_their_own():
    assert highp_ints("void main() {}\n") == ("precision highp int;\n", "void main() {}\n")
    text = "// top\n#extension GL_OES_standard_derivatives : enable\n\n  precision highp float;\nvoid main() {}\n"
    pre, out = highp_ints(text, 5)
    assert pre == "" and out.splitlines()[2:4] == ["precision highp int;", "#line 7"]  # text line 3 is line 7
    assert out.replace("precision highp int;\n#line 7\n", "") == text
    # an #extension inside an #ifdef: after its #endif, never inside a block a false #ifdef skips
    guarded = "#ifdef GL_OES_standard_derivatives\n#extension GL_OES_standard_derivatives : enable\n#endif\n"
    assert highp_ints(guarded + "void main() {}\n")[1].splitlines()[3:5] == ["precision highp int;", "#line 4"]
    dead = "#extension GL_OES_standard_derivatives : enable\n#ifdef NOPE\nint x;\n#endif\nvoid main() {}\n"
    assert highp_ints(dead)[1].splitlines()[1] == "precision highp int;"  # before the #ifdef NOPE


VERTEX = "attribute vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }"


def probe(body: str, head: str = "") -> str:
    """A fragment shader whose pixel spells the int ``v`` that ``body`` leaves: the bytes of
    ``v`` (or of ``-(v + 1)`` for a negative, flagged in the last byte's top bit)."""
    return (
        head + "precision highp float;\nvoid main() {\n  int v = 0;\n" + body + "\n"
        "  bool neg = v < 0; int w = neg ? -(v + 1) : v;\n"
        "  int w1 = w / 256; int w2 = w1 / 256; int w3 = w2 / 256;\n"
        "  gl_FragColor = vec4(float(w - w1 * 256), float(w1 - w2 * 256), float(w2 - w3 * 256),"
        " float(w3 + (neg ? 128 : 0))) / 255.0;\n}\n"
    )


def spelled(rgba) -> int:
    w = int(rgba[0]) + 256 * int(rgba[1]) + 65536 * int(rgba[2]) + 16777216 * (int(rgba[3]) & 127)
    return -(w + 1) if int(rgba[3]) & 128 else w


def mesa_int(ctx, body: str, head: str = "") -> int:
    """The int ``v`` that ``body`` leaves, as vc10's compile computes it (Mesa)."""
    prog = compile_program(ctx, ShaderSource(VERTEX, "q.vert"), ShaderSource(probe(body, head), "i.frag"))
    with ctx:
        fbo = ctx.simple_framebuffer((1, 1))
        vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], "f4").tobytes())
        vao = ctx.vertex_array(prog, [(vbo, "2f", "p")])
        fbo.use()
        fbo.clear(depth=1.0)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)  # a render leaves its depth test on
        vao.render()
        got = fbo.read(components=4)
        ctx.detect_framebuffer(0).use()
        for obj in (vao, vbo, fbo, prog):
            obj.release()
    return spelled(got)


@pytest.mark.gl
@pytest.mark.parametrize("literal", sorted(READ))
def test_vc10s_compile_reads_a_literal_as_the_browser(ctx, literal):
    """Mesa computed a fragment shader's default-precision ints in 16 bits (2147483648 read 0)
    and a literal past UINT_MAX as its low 32 bits (4294967296 read 0): now both as Chromium."""
    assert mesa_int(ctx, f"  v = {literal};") == READ[literal]


@pytest.mark.gl
def test_an_if_reads_literals_as_the_browsers_preprocessor_and_lines_are_kept(ctx):
    assert mesa_int(ctx, "#if 2147483648 > 0\n  v = 1;\n#else\n  v = 2;\n#endif") == 2
    assert mesa_int(ctx, "  v = 70000 * 3;", "#extension GL_OES_standard_derivatives : enable\n") == 210000
    # the first code after the #extension in a false #ifdef (reviewer's find: the precision line went with it)
    dead = "#extension GL_OES_standard_derivatives : enable\n#ifdef NOPE\nint unused;\n#endif\n"
    assert mesa_int(ctx, "  v = 70000 * 3;", dead) == 210000
    guarded = "#ifdef GL_OES_standard_derivatives\n#extension GL_OES_standard_derivatives : enable\n#endif\n"
    assert mesa_int(ctx, "  v = 70000 * 3;", guarded) == 210000
    fs = ShaderSource(
        "#extension GL_OES_standard_derivatives : enable\n\nvoid main() { int v = 4294967296; v = x; }", "e.frag"
    )
    vs = ShaderSource("attribute vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }", "q.vert")
    with pytest.raises(ShaderCompileError) as info:
        compile_program(ctx, vs, fs)
    first = info.value.diagnostics[0] if info.value.diagnostics else None
    assert first is not None and (first.file, first.line) == ("e.frag", 3), info.value.diagnostics


def _module(tmp_path, text: str):
    path = tmp_path / "fragmentShader.js"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_nul_in_the_template_loads_and_is_a_compile_error_at_its_line_and_column(tmp_path):
    src = load_shader(_module(tmp_path, "export default /*glsl*/`\n  precision highp float;\n  // a\0b\n`;\n"))
    assert "\0" in src.text
    assert [str(d) for d in hazards(src)] == [
        f"{tmp_path / 'fragmentShader.js'}:3: error: a NUL character (U+0000) at column 7: the browser's WebGL "
        "reads a shader only up to its first NUL, even in a comment, so the page cannot compile it; remove it"
    ]
    assert hazards(src)[0].line == 3


def test_a_nul_in_the_modules_javascript_comment_is_nothing_outside_its_strings_a_syntax_error(tmp_path):
    src = load_shader(_module(tmp_path, "// a\0b\nexport default `void main() {}`;\n"))
    assert src.text == "void main() {}" and hazards(src) == []
    with pytest.raises(ShaderError, match="SyntaxError"):
        load_shader(_module(tmp_path, "\0export default `void main() {}`;\n"))


def test_a_control_character_in_code_is_named_with_its_column_and_in_a_comment_is_nothing():
    src = ShaderSource("void main() {\n  float x = 1.0;\x1b\n}\n", "c.frag")
    (said,) = hazards(src)
    assert (said.file, said.line) == ("c.frag", 2), said
    assert said.message.startswith("error: a control character (U+001B) at column 17 is outside"), said
    assert hazards(ShaderSource("void main() {\n  // \x1b\x01\n}\n", "c.frag")) == []
