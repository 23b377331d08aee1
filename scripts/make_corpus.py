#!/usr/bin/env python3
"""Write the grader's test corpus (tests/submissions/) in the course's own format, deterministically.

    python scripts/make_corpus.py

Each submission is what a student hands in (EXERCISE.md, "What students hand in"): an exercise
folder with the main JavaScript file ``ex11.js`` and ``shaders/fragmentShader.js``, the shader a
JavaScript module ``export default /*glsl*/`...`;`` holding the course's template with its own
marker lines (``// ======== TASK 2b) ========``, ``// ====== END TASK 1a) ======``, 2 spaces of
indentation outside ``main``, 4 inside), or, for a few, the fragment shader module alone. The
shader is vc10's course-format solution or template (``shaders/*.frag``) with one documented
edit; ``ex11.js`` is the main file as the page loads it, its TASK 3a) region in the tangent loop. ``expected.json``
lists the verdict every test must get; correct variants must pass everything they hand in, a
mistake must fail its own test only.
"""

from __future__ import annotations

import json
import re
import shutil
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "tests" / "submissions"
SOLUTION = (REPO / "shaders" / "solution.frag").read_text()
TEMPLATE = (REPO / "shaders" / "template.frag").read_text()
TESTS = ("task1", "task2", "task3", "task3-js", "task4")

# --- the JavaScript half (task 3a), laid out as EXERCISE.md describes the framework's loop ----------

JS_SOLUTION = """\
    tang[0] = M_inv[0] * a[0] + M_inv[1] * b[0];
    tang[1] = M_inv[0] * a[1] + M_inv[1] * b[1];
    tang[2] = M_inv[0] * a[2] + M_inv[1] * b[2];
    bitang[0] = M_inv[2] * a[0] + M_inv[3] * b[0];
    bitang[1] = M_inv[2] * a[1] + M_inv[3] * b[1];
    bitang[2] = M_inv[2] * a[2] + M_inv[3] * b[2];
    vec3.normalize(tang, tang);
    vec3.normalize(bitang, bitang);
"""
JS_TEMPLATE = """\
    // TODO ...
"""


def main_js(
    region: str,
    begin: str = "    // ================ TASK 3a) =======================\n",
    end: str = "    // ================ END TASK 3a) ===================\n",
) -> str:
    """ex11.js as the page loads it (EXERCISE.md): a module that imports the four shader modules,
    reads the mesh with OBJ.Mesh, computes per-vertex normals, tangents and bitangents in one loop
    over the triangles (region TASK 3a) receives v0..v2, a, b, n, t0..t2, ta, tb, M, M_inv and two
    zero vectors tang, bitang), normalises the sums and makes T and B orthogonal to n, uploads the
    attributes and draws in requestAnimationFrame. Written for vc10 from that description; the
    course's own file is not copied."""
    return f"""\
// ex11.js (vc10 test corpus): the exercise's main file as the page loads it (EXERCISE.md, "The
// JavaScript tangent task (3a), as the framework runs it"; "Mesh and per-vertex data").

import vsSource from './shaders/vertexShader.js';
import fsSource from './shaders/fragmentShader.js';
import vsSkyboxSource from './shaders/skyboxVertexShader.js';
import fsSkyboxSource from './shaders/skyboxFragmentShader.js';

let rotation = 0.0;

main();

function vertexColor(p) {{
  if (p[1] < -8) return vec4.fromValues(1.0, 0.25, 0.25, 1.0);
  if (p[1] < 9) return vec4.fromValues(0.25, 1.0, 0.25, 1.0);
  return vec4.fromValues(0.25, 0.25, 1.0, 1.0);
}}

function vec3FromArray(arr, i) {{ return vec3.fromValues(arr[3*i], arr[3*i+1], arr[3*i+2]); }}
function vec2FromArray(arr, i) {{ return vec2.fromValues(arr[2*i], arr[2*i+1]); }}

function main() {{
  const canvas = document.getElementById("glcanvas");
  const gl = canvas.getContext("webgl");
  if (gl === null) {{
    alert("Unable to initialize WebGL.");
    return;
  }}
  const mesh = new OBJ.Mesh(document.getElementById("decorations.obj").innerHTML);
  OBJ.initMeshBuffers(gl, mesh);
  computeNormalsAndTangents(mesh);

  const skybox = initShaderProgram(gl, vsSkyboxSource, fsSkyboxSource);
  const program = initShaderProgram(gl, vsSource, fsSource);
  const projection = mat4.create();
  mat4.perspective(projection, (45 * Math.PI) / 180, gl.canvas.clientWidth / gl.canvas.clientHeight, 0.1, 100.0);

  function attribute(name, data, size) {{
    const buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
    const location = gl.getAttribLocation(program, name);
    gl.vertexAttribPointer(location, size, gl.FLOAT, false, 0, 0);
    gl.enableVertexAttribArray(location);
  }}

  function render(now) {{
    gl.useProgram(program);
    gl.clearColor(0.0, 0.0, 0.0, 1.0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    attribute("aVertexPosition", mesh.vertices, 3);
    attribute("aVertexNormal", mesh.vertexNormals, 3);
    attribute("aVertexTangent", mesh.tangents, 3);
    attribute("aVertexBitangent", mesh.bitangents, 3);
    attribute("aVertexColor", mesh.vertexColors, 4);
    attribute("aTextureCoord", mesh.textures, 2);
    const indices = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indices);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, new Uint16Array(mesh.indices), gl.STATIC_DRAW);
    const view = mat4.create();
    mat4.translate(view, view, [0.0, -25.0, -60.0]);
    mat4.rotate(view, view, -3.14 / 2, [1, 0, 0]);
    mat4.rotate(view, view, 3.14 / 3 + rotation / 2, [0, 0, 1]);
    gl.uniformMatrix4fv(gl.getUniformLocation(program, "uProjectionMatrix"), false, projection);
    gl.uniformMatrix4fv(gl.getUniformLocation(program, "uViewMatrix"), false, view);
    gl.drawElements(gl.TRIANGLES, mesh.indices.length, gl.UNSIGNED_SHORT, 0);
    gl.useProgram(skybox);
    gl.drawArrays(gl.TRIANGLES, 0, 6);
    rotation = now * 0.001;
    requestAnimationFrame(render);
  }}
  requestAnimationFrame(render);
}}

function computeNormalsAndTangents(mesh) {{
  for (var i = 0; i < mesh.vertices.length; i++) {{
    mesh.vertexNormals[i] = 0;
    mesh.tangents[i] = 0;
    mesh.bitangents[i] = 0;
  }}

  for (var i = 0; i < mesh.indices.length / 3; i++) {{
    var v0 = vec3FromArray(mesh.vertices, mesh.indices[3*i+0]);
    var v1 = vec3FromArray(mesh.vertices, mesh.indices[3*i+1]);
    var v2 = vec3FromArray(mesh.vertices, mesh.indices[3*i+2]);
    var a = vec3.create();
    vec3.subtract(a, v1, v0);
    var b = vec3.create();
    vec3.subtract(b, v2, v0);
    var n = vec3.create();
    vec3.cross(n, a, b);
    vec3.normalize(n, n);

    var t0 = vec2FromArray(mesh.textures, mesh.indices[3*i+0]);
    var t1 = vec2FromArray(mesh.textures, mesh.indices[3*i+1]);
    var t2 = vec2FromArray(mesh.textures, mesh.indices[3*i+2]);
    var ta = vec2.create();
    vec2.subtract(ta, t1, t0);
    var tb = vec2.create();
    vec2.subtract(tb, t2, t0);
    var M = mat2.create();
    M[0] = ta[0];
    M[1] = ta[1];
    M[2] = tb[0];
    M[3] = tb[1];
    var M_inv = mat2.create();
    mat2.invert(M_inv, M);

    var tang = vec3.create();
    var bitang = vec3.create();

{begin}    // Compute the tangent and bitangent of this triangle from a, b and M_inv, and normalise them.
{region}{end}
    for (var j = 0; j < 3; j++) {{
      var vIndex = mesh.indices[3*i+j];
      for (var k = 0; k < 3; k++) {{
        mesh.vertexNormals[3*vIndex+k] += n[k] * Math.acos(vec3.dot(a, b));
        mesh.tangents[3*vIndex+k] += tang[k];
        mesh.bitangents[3*vIndex+k] += bitang[k];
      }}
    }}
  }}

  for (var i = 0; i < mesh.vertexNormals.length / 3; i++) {{
    var n = vec3FromArray(mesh.vertexNormals, i);
    vec3.normalize(n, n);
    var t = vec3FromArray(mesh.tangents, i);
    vec3.normalize(t, t);
    var bt = vec3FromArray(mesh.bitangents, i);
    vec3.normalize(bt, bt);
    vec3.scaleAndAdd(t, t, n, -vec3.dot(n, t));
    vec3.scaleAndAdd(bt, bt, n, -vec3.dot(n, bt));
    vec3.normalize(t, t);
    vec3.normalize(bt, bt);
    for (var k = 0; k < 3; k++) {{
      mesh.vertexNormals[3*i+k] = n[k];
      mesh.tangents[3*i+k] = t[k];
      mesh.bitangents[3*i+k] = bt[k];
    }}
  }}

  mesh.vertexColors = [];
  for (var i = 0; i < mesh.vertices.length / 3; i++) {{
    var c = vertexColor(vec3FromArray(mesh.vertices, i));
    for (var k = 0; k < 4; k++) mesh.vertexColors.push(c[k]);
  }}
}}

function initShaderProgram(gl, vsSource, fsSource) {{
  const program = gl.createProgram();
  gl.attachShader(program, loadShader(gl, gl.VERTEX_SHADER, vsSource));
  gl.attachShader(program, loadShader(gl, gl.FRAGMENT_SHADER, fsSource));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {{
    alert(`Unable to initialize the shader program: ${{gl.getProgramInfoLog(program)}}`);
    return null;
  }}
  return program;
}}

function loadShader(gl, type, source) {{
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {{
    alert(`An error occurred compiling the shaders: ${{gl.getShaderInfoLog(shader)}}`);
    gl.deleteShader(shader);
    return null;
  }}
  return shader;
}}
"""


def as_module(glsl: str) -> str:
    """The course's shader module form: ``export default /*glsl*/`` and the GLSL in a literal."""
    return f"export default /*glsl*/`\n{glsl}  `;\n"


def edit(text: str, *pairs: tuple[str, str]) -> str:
    for old, new in pairs:
        if old not in text:
            raise SystemExit(f"edit does not apply: {old!r}")
        text = text.replace(old, new)
    return text


def verdicts(fails: tuple[str, ...] = (), js: bool = True) -> dict[str, bool]:
    return {t: t not in fails and (js or t != "task3-js") for t in TESTS}


def swapped(js: str) -> str:
    """The region with every ``tang[`` and ``bitang[`` exchanged: T from M_inv[2], M_inv[3]."""
    return js.replace("bitang[", "\0").replace("tang[", "bitang[").replace("\0", "tang[")


SHADER_TASKS = ("task1", "task2", "task3", "task4")
MARKER = re.compile(r"^[ \t]*// =+ (?:END )?TASK \d[a-z]\) =+\n", re.M)

# name -> (fragment shader GLSL, ex11.js region or None for a shader-only submission, verdicts, what)
CORPUS: dict[str, tuple[str, str | None, dict[str, bool], str]] = {
    # --- correct answers: every test they hand in passes ------------------------------------------
    "ok_solution": (SOLUTION, JS_SOLUTION, verdicts(), "the course solution, whole exercise folder"),
    "ok_shader_only": (
        SOLUTION,
        None,
        verdicts(js=False),
        "the fragment shader alone: the JavaScript test says 'not submitted'",
    ),
    "ok_gated_specular": (
        edit(
            SOLUTION,
            (
                "    return vec2(diffuse, specular);",
                "    if (dot(N, L) <= 0.0) specular = 0.0;\n    return vec2(diffuse, specular);",
            ),
        ),
        JS_SOLUTION,
        verdicts(),
        "specular gated by N.L > 0 (textbook)",
    ),
    "ok_max_not_clamp": (
        edit(
            SOLUTION,
            ("float diffuse = clamp(dot(N, L), 0.0, 1.0);", "float diffuse = max(dot(N, L), 0.0);"),
            ("pow(clamp(dot(R, V), 0.0, 1.0), 50.0)", "pow(max(dot(R, V), 0.0), 50.0)"),
        ),
        JS_SOLUTION,
        verdicts(),
        "max() instead of clamp()",
    ),
    "ok_written_out_reflect": (
        edit(
            SOLUTION,
            ("vec3 R = reflect(-L, N);", "vec3 R = 2.0 * dot(N, L) * N - L;"),
            (
                "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);",
                "    vec3 I = normalize(world_pos.xyz - uCameraPos.xyz);\n"
                "    vec3 r = I - 2.0 * dot(normal, I) * normal;",
            ),
        ),
        JS_SOLUTION,
        verdicts(),
        "reflection written out with a local `vec3 I`",
    ),
    "ok_name_collisions": (
        edit(
            SOLUTION,
            (
                "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
                "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
                "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
                "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
                "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
                "    vec3 N = normal;\n    vec3 T = normalize(uCameraPos.xyz - world_pos.xyz);\n"
                "    float nm = 1.0 - clamp(dot(T, N), 0.0, 1.0);\n"
                "    vec3 dir = reflect(-T, N);\n    vec3 R = (uViewSkyboxMatrix * vec4(dir, 0.0)).xyz;\n"
                "    vec4 colReflected = textureCube(uSamplerEnvMap, R) * nm;\n",
            ),
            (
                "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
                "    vec3 B = normalize(world_bitang.xyz);\n"
                "    vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);\n"
                "    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);\n",
                "    vec3 Nw = normalize(world_normal.xyz);\n    vec3 Tw = normalize(world_tang.xyz);\n"
                "    vec3 Bw = normalize(world_bitang.xyz);\n"
                "    vec3 texel = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);\n"
                "    vec3 normal = normalize(Tw * texel.x + Bw * texel.y + Nw * texel.z);\n",
            ),
        ),
        JS_SOLUTION,
        verdicts(),
        "task 4 declares N, T, nm, dir, R: names the solution's other regions use (its own task 3 uses "
        "others, so the file compiles as the page compiles it)",
    ),
    "ok_mat3_tbn": (
        edit(
            SOLUTION,
            (
                "vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);",
                "mat3 TBN = mat3(T, B, N);\n    vec3 normal = normalize(TBN * nm);",
            ),
        ),
        JS_SOLUTION,
        verdicts(),
        "a mat3 TBN instead of the weighted sum",
    ),
    "ok_no_renormalise": (
        edit(SOLUTION, ("    vec3 N = normalize(normal);\n    vec3 L", "    vec3 N = normal;\n    vec3 L")),
        JS_SOLUTION,
        verdicts(),
        "no normalize() of the already unit-length normal",
    ),
    "ok_helper_function": (
        edit(
            SOLUTION,
            (
                "  void main(void) {",
                "  float fresnelLike(vec3 v, vec3 n) { return 1.0 - clamp(dot(v, n), 0.0, 1.0); }\n\n  void main(void) {",
            ),
            ("    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);", "    float k = fresnelLike(V, normal);"),
        ),
        JS_SOLUTION,
        verdicts(),
        "a helper function above main, outside the regions, used by task 4",
    ),
    "ok_helper_in_region": (
        edit(
            SOLUTION,
            (
                "  vec2 computeDiffuseSpecIntens(",
                "  float spec(vec3 R, vec3 V) { return pow(clamp(dot(R, V), 0.0, 1.0), 50.0); }\n  vec2 computeDiffuseSpecIntens(",
            ),
            ("float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);", "float specular = spec(R, V);"),
        ),
        JS_SOLUTION,
        verdicts(),
        "a helper function inside TASK 1a)",
    ),
    "ok_reformatted": (
        edit(
            SOLUTION,
            (
                "    float ambient=0.3;\n    float diffuse=0.9;\n    float specular=0.5;\n",
                "    // my constants\n    float ambient = 0.3;   float diffuse = 0.9;\n    float specular   =   0.5;\n",
            ),
            ("    vColor[3] = 1.0;", "    vColor[3]=1.0; /* opaque */"),
            ("    // Phong model\n", "    // Phong model; we could #include \"phong.glsl\" here\n"),
        ),
        JS_SOLUTION,
        verdicts(),
        "code outside the regions reformatted, comments changed (one mentions #include)",
    ),
    "ok_old_attempt_commented": (
        edit(
            SOLUTION,
            (
                "    vec4 txtColor = texture2D(uSamplerTexture, texCoord);\n",
                "    // vec4 txtColor = texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y));\n"
                "    /* first try:\n    vec4 txtColor = color;\n    */\n"
                "    vec4 txtColor = texture2D(uSamplerTexture, texCoord);\n",
            ),
        ),
        JS_SOLUTION,
        verdicts(),
        "old attempts commented out inside TASK 2b)",
    ),
    "ok_markers_damaged": (
        edit(
            SOLUTION,
            ("  // ======== TASK 1a) ========", "  // ==== Task 1a ===="),
            ("    // ======== END TASK 2b) ========", "    // END TASK 2b)"),
            ("    // ======== TASK 3a) ========", "    // ======== TASK 3a) normal mapping, done ========"),
            ("    // ======== END TASK 4a) ========\n", ""),
        ),
        JS_SOLUTION,
        verdicts(),
        "markers edited (fewer '=', no ')', lower case, extra words) and one deleted",
    ),
    "ok_markers_deleted": (
        MARKER.sub("", SOLUTION),
        JS_SOLUTION,
        verdicts(),
        "every marker line deleted: regions found by what they define",
    ),
    "ok_vc10_markers": (
        re.sub(r"// =+ (END )?TASK (\d)[a-z]\) =+", lambda m: f"// {m.group(1) or ''}TASK {m.group(2)}", SOLUTION),
        JS_SOLUTION,
        verdicts(),
        "vc10's older `// TASK n` ... `// END TASK n` markers",
    ),
    "ok_js_scale_and_add": (
        SOLUTION,
        "    vec3.scale(tang, a, M_inv[0]);\n    vec3.scaleAndAdd(tang, tang, b, M_inv[1]);\n"
        "    vec3.normalize(tang, tang);\n    vec3.scale(bitang, a, M_inv[2]);\n"
        "    vec3.scaleAndAdd(bitang, bitang, b, M_inv[3]);\n    vec3.normalize(bitang, bitang);\n",
        verdicts(),
        "the tangents written with gl-matrix's vec3.scale / scaleAndAdd",
    ),
    # --- mistakes: each fails its own test only ---------------------------------------------------
    "bad_exponent_40": (
        edit(SOLUTION, ("), 50.0);", "), 40.0);")),
        JS_SOLUTION,
        verdicts(("task1",)),
        "specular exponent 40",
    ),
    "bad_diffuse_unclamped": (
        edit(SOLUTION, ("float diffuse = clamp(dot(N, L), 0.0, 1.0);", "float diffuse = dot(N, L);")),
        JS_SOLUTION,
        verdicts(("task1",)),
        "diffuse not clamped (negative when back-lit)",
    ),
    "bad_light_reversed": (
        edit(SOLUTION, ("vec3 L = normalize(lightPos - position);", "vec3 L = normalize(position - lightPos);")),
        JS_SOLUTION,
        verdicts(("task1",)),
        "L points from the light to the surface",
    ),
    "bad_texture_flipped": (
        edit(
            SOLUTION,
            ("texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y))"),
        ),
        JS_SOLUTION,
        verdicts(("task2",)),
        "texture looked up at 1 - v",
    ),
    "bad_normal_map_ignored": (
        edit(SOLUTION, ("vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);", "vec3 normal = N;")),
        JS_SOLUTION,
        verdicts(("task3",)),
        "normal map computed but not used",
    ),
    "bad_normal_not_remapped": (
        edit(
            SOLUTION,
            (
                "normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0)",
                "normalize(texture2D(uSamplerNormalMap, texCoord).xyz)",
            ),
        ),
        JS_SOLUTION,
        verdicts(("task3",)),
        "normal-map texel not mapped to [-1, 1]",
    ),
    "bad_reflection_mirrored": (
        edit(
            SOLUTION,
            (
                "reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal)",
                "reflect(normalize(uCameraPos.xyz - world_pos.xyz), normal)",
            ),
        ),
        JS_SOLUTION,
        verdicts(("task4",)),
        "incident vector reversed",
    ),
    "bad_skybox_ignored": (
        edit(SOLUTION, ("    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n", "")),
        JS_SOLUTION,
        verdicts(("task4",)),
        "reflection not rotated by uViewSkyboxMatrix (right only at t = 0)",
    ),
    "bad_nan_reflection": (
        edit(
            SOLUTION,
            (
                "vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;",
                "vec4 colReflected = textureCube(uSamplerEnvMap, r) * k * sqrt(k - 2.0);",
            ),
        ),
        JS_SOLUTION,
        verdicts(("task4",)),
        "writes NaN (sqrt of a negative number) into the reflection",
    ),
    "bad_two_tasks": (
        edit(
            SOLUTION,
            ("), 50.0);", "), 40.0);"),
            ("texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y))"),
        ),
        JS_SOLUTION,
        verdicts(("task1", "task2")),
        "two broken tasks: the other two (and the JavaScript) still pass",
    ),
    # --- mistakes the function-level probes name (issue "Feedback that teaches") -------------------
    "bad_r_sign": (
        edit(SOLUTION, ("reflect(-L, N)", "reflect(L, N)")),
        JS_SOLUTION,
        verdicts(("task1",)),
        "reflected light vector with the wrong sign",
    ),
    "bad_view_reversed": (
        edit(SOLUTION, ("vec3 V = normalize(cameraPos - position);", "vec3 V = normalize(position - cameraPos);")),
        JS_SOLUTION,
        verdicts(("task1",)),
        "view vector reversed in the Phong function",
    ),
    "bad_light_not_normalised": (
        edit(SOLUTION, ("vec3 L = normalize(lightPos - position);", "vec3 L = lightPos - position;")),
        JS_SOLUTION,
        verdicts(("task1",)),
        "light vector not normalised",
    ),
    "bad_pow_negative_base": (
        edit(SOLUTION, ("pow(clamp(dot(R, V), 0.0, 1.0), 50.0)", "pow(dot(R, V), 50.0)")),
        JS_SOLUTION,
        verdicts(("task1",)),
        "pow() of R.V unclamped: a negative base where R.V < 0",
    ),
    "bad_normal_map_as_colour": (
        edit(SOLUTION, ("texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerNormalMap, texCoord)")),
        JS_SOLUTION,
        verdicts(("task2",)),
        "the normal map's sampler used for the colour",
    ),
    "bad_texture_flipped_u": (
        edit(
            SOLUTION,
            ("texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerTexture, vec2(1.0 - texCoord.x, texCoord.y))"),
        ),
        JS_SOLUTION,
        verdicts(("task2",)),
        "texture looked up at 1 - u",
    ),
    "bad_uv_swapped": (
        edit(SOLUTION, ("texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerTexture, texCoord.yx)")),
        JS_SOLUTION,
        verdicts(("task2",)),
        "u and v swapped",
    ),
    "bad_tb_swapped": (
        edit(SOLUTION, ("normalize(T * nm.x + B * nm.y + N * nm.z)", "normalize(B * nm.x + T * nm.y + N * nm.z)")),
        JS_SOLUTION,
        verdicts(("task3",)),
        "T and B swapped in the normal map's frame",
    ),
    "bad_green_flipped": (
        edit(SOLUTION, ("vec3 normal = normalize(T * nm.x", "nm.y = -nm.y;\n    vec3 normal = normalize(T * nm.x")),
        JS_SOLUTION,
        verdicts(("task3",)),
        "the normal map's green channel negated",
    ),
    "bad_own_tbn": (
        edit(
            SOLUTION,
            (
                "vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);",
                "mat3 TBN = mat3(T, N, B);\n    vec3 normal = normalize(TBN * nm);",
            ),
        ),
        JS_SOLUTION,
        verdicts(("task3",)),
        "a TBN matrix of the student's own with its columns in the wrong order",
    ),
    "bad_normal_from_base_colour": (
        edit(SOLUTION, ("texture2D(uSamplerNormalMap, texCoord)", "texture2D(uSamplerTexture, texCoord)")),
        JS_SOLUTION,
        verdicts(("task3",)),
        "the normal read from the base-colour texture",
    ),
    "bad_normal_as_lookup": (
        edit(
            SOLUTION,
            ("    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;", "    r = (uViewSkyboxMatrix * vec4(normal, 0.0)).xyz;"),
        ),
        JS_SOLUTION,
        verdicts(("task4",)),
        "the normal looked up in the cube map instead of the reflected view vector",
    ),
    "bad_view_as_lookup": (
        edit(
            SOLUTION,
            ("    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;", "    r = (uViewSkyboxMatrix * vec4(-V, 0.0)).xyz;"),
        ),
        JS_SOLUTION,
        verdicts(("task4",)),
        "the view vector looked up in the cube map (not reflected)",
    ),
    "bad_skybox_twice": (
        edit(
            SOLUTION,
            ("(uViewSkyboxMatrix * vec4(r, 0.0)).xyz", "(uViewSkyboxMatrix * (uViewSkyboxMatrix * vec4(r, 0.0))).xyz"),
        ),
        JS_SOLUTION,
        verdicts(("task4",)),
        "the skybox rotation applied twice",
    ),
    "bad_skybox_inverted": (
        edit(SOLUTION, ("(uViewSkyboxMatrix * vec4(r, 0.0)).xyz", "(vec4(r, 0.0) * uViewSkyboxMatrix).xyz")),
        JS_SOLUTION,
        verdicts(("task4",)),
        "the skybox rotation inverted (vector times matrix)",
    ),
    "bad_weight_inverted": (
        edit(
            SOLUTION, ("float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);", "float k = clamp(dot(V, normal), 0.0, 1.0);")
        ),
        JS_SOLUTION,
        verdicts(("task4",)),
        "the reflection's weight inverted (strongest facing the camera)",
    ),
    "bad_no_fresnel": (
        edit(SOLUTION, ("textureCube(uSamplerEnvMap, r) * k;", "textureCube(uSamplerEnvMap, r);")),
        JS_SOLUTION,
        verdicts(("task4",)),
        "the reflection not weighted by k",
    ),
    "bad_tb_swapped_and_no_fresnel": (
        edit(
            SOLUTION,
            ("normalize(T * nm.x + B * nm.y + N * nm.z)", "normalize(B * nm.x + T * nm.y + N * nm.z)"),
            ("textureCube(uSamplerEnvMap, r) * k;", "textureCube(uSamplerEnvMap, r);"),
        ),
        JS_SOLUTION,
        verdicts(("task3", "task4")),
        "two mistakes: T and B swapped (task 3) and no reflection weight (task 4)",
    ),
    "bad_r_sign_and_normal_map_as_colour": (
        edit(
            SOLUTION,
            ("reflect(-L, N)", "reflect(L, N)"),
            ("texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerNormalMap, texCoord)"),
        ),
        JS_SOLUTION,
        verdicts(("task1", "task2")),
        "two mistakes: R's sign (task 1) and the wrong sampler for the colour (task 2)",
    ),
    "bad_three_tasks": (
        edit(
            SOLUTION,
            ("pow(clamp(dot(R, V), 0.0, 1.0), 50.0)", "pow(dot(R, V), 50.0)"),
            ("vec3 normal = normalize(T * nm.x", "nm.y = -nm.y;\n    vec3 normal = normalize(T * nm.x"),
            ("(uViewSkyboxMatrix * vec4(r, 0.0)).xyz", "(vec4(r, 0.0) * uViewSkyboxMatrix).xyz"),
        ),
        JS_SOLUTION,
        verdicts(("task1", "task3", "task4")),
        "three mistakes: pow of a negative base, green flipped, skybox inverted; the texture still passes",
    ),
    "probe_normal_not_normalised": (
        edit(
            SOLUTION,
            (
                "vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);",
                "vec3 normal = T * nm.x + B * nm.y + N * nm.z;",
            ),
        ),
        JS_SOLUTION,
        verdicts(),
        "the perturbed normal not normalised: on the mesh's nearly orthonormal frames the picture is the solution's",
    ),
    "probe_frame_not_normalised": (
        edit(
            SOLUTION,
            (
                "vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);",
                "vec3 normal = normalize(world_tang.xyz * nm.x + world_bitang.xyz * nm.y + world_normal.xyz * nm.z);",
            ),
        ),
        JS_SOLUTION,
        verdicts(),
        "T, B, N used without normalize()",
    ),
    "bad_template": (TEMPLATE, JS_TEMPLATE, verdicts(TESTS), "the untouched template, JavaScript region empty"),
    "bad_outside_nan": (
        edit(
            SOLUTION,
            (
                "    gl_FragColor = vColor + 0.8 * colReflected;",
                "    gl_FragColor = (vColor + 0.8 * colReflected) * sqrt(-1.0 - world_pos.x * world_pos.x);",
            ),
        ),
        JS_SOLUTION,
        verdicts(SHADER_TASKS),
        "regions right, code outside them writes NaN into gl_FragColor",
    ),
    "bad_outside_constant": (
        edit(SOLUTION, ("    float specular=0.5;", "    float specular=1.5;")),
        JS_SOLUTION,
        verdicts(SHADER_TASKS),
        "regions right, a template constant outside them changed",
    ),
    "bad_js_not_normalised": (
        SOLUTION,
        JS_SOLUTION.replace("    vec3.normalize(tang, tang);\n    vec3.normalize(bitang, bitang);\n", ""),
        verdicts(("task3-js",)),
        "tangents not normalised",
    ),
    "bad_js_swapped": (SOLUTION, swapped(JS_SOLUTION), verdicts(("task3-js",)), "T and B swapped"),
    "bad_js_one_component": (
        SOLUTION,
        JS_SOLUTION.replace(
            "tang[2] = M_inv[0] * a[2] + M_inv[1] * b[2];", "tang[2] = M_inv[0] * a[2] - M_inv[1] * b[2];"
        ),
        verdicts(("task3-js",)),
        "one component's operator mistyped",
    ),
    "bad_js_bitangent_from_tangent": (
        SOLUTION,
        JS_SOLUTION.split("    bitang[0]")[0] + "    vec3.normalize(tang, tang);\n"
        "    vec3.cross(bitang, n, tang);\n    vec3.normalize(bitang, bitang);\n",
        verdicts(("task3-js",)),
        "bitangent built from the tangent (n x T)",
    ),
    "bad_js_plus_for_times": (
        SOLUTION,
        JS_SOLUTION.replace("M_inv[0] * a[", "M_inv[0] + a[").replace("M_inv[1] * b[", "M_inv[1] + b["),
        verdicts(("task3-js",)),
        "`+` typed for `*` in the tangent's three components",
    ),
    "bad_js_normalised_into_wrong": (
        SOLUTION,
        JS_SOLUTION.replace("vec3.normalize(bitang, bitang);", "vec3.normalize(bitang, tang);"),
        verdicts(("task3-js",)),
        "the bitangent normalised from the tangent (vec3.normalize(bitang, tang))",
    ),
    "bad_js_empty": (
        SOLUTION,
        JS_TEMPLATE,
        verdicts(("task3-js",)),
        "the JavaScript region left as the template has it",
    ),
    # --- shaders that do not compile --------------------------------------------------------------
    "err_typo_in_task2": (
        edit(
            SOLUTION,
            (
                "vec4 txtColor = texture2D(uSamplerTexture, texCoord);",
                "vec4 txtColor = texture2D(uSamplerTextur, texCoord);",
            ),
        ),
        JS_SOLUTION,
        verdicts(SHADER_TASKS),
        "a typo inside TASK 2b): the course page cannot compile the shader, so no shader task earns anything "
        "(the JavaScript task is graded)",
    ),
    "err_outside_tasks": (
        edit(
            SOLUTION,
            ("    gl_FragColor = vColor + 0.8 * colReflected;", "    gl_FragColor = vColor + 0.8 * colReflected\n"),
        ),
        JS_SOLUTION,
        verdicts(SHADER_TASKS),
        "a missing semicolon outside the tasks: no shader task can be graded",
    ),
}


def _unlisted() -> None:
    """The mistakes the catalogue does not list (scripts/corpus_unlisted.py), added to CORPUS."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from corpus_unlisted import entries

    for name, (glsl, fails, what) in entries(SOLUTION, edit).items():
        CORPUS[name] = (glsl, JS_SOLUTION, verdicts(fails), f"{what} (not in the catalogue)")


def main() -> None:
    _unlisted()
    if OUT.exists():
        shutil.rmtree(OUT)
    OUT.mkdir(parents=True)
    expected = {}
    for name, (glsl, js_region, tests, what) in CORPUS.items():
        if js_region is None:
            (OUT / f"{name}.js").write_text(as_module(glsl), encoding="utf-8")
        else:
            (OUT / name / "shaders").mkdir(parents=True)
            (OUT / name / "shaders" / "fragmentShader.js").write_text(as_module(glsl), encoding="utf-8")
            (OUT / name / "ex11.js").write_text(main_js(js_region), encoding="utf-8")
        expected[name] = {"tests": tests, "what": what, "form": "shader module" if js_region is None else "folder"}
    (OUT / "expected.json").write_text(json.dumps(expected, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {len(CORPUS)} submissions to {OUT}")


if __name__ == "__main__":
    main()
