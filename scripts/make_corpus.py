#!/usr/bin/env python3
"""Write the grader's test corpus (tests/submissions/) from the course solution, deterministically.

    python scripts/make_corpus.py

Each submission is the solution (or the template) with one documented edit, saved as the
course's ``fragmentShader.js`` module form; ``expected.json`` lists the verdict each task must get.
Correct alternatives must pass every task; each mistake must fail its own task only.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "tests" / "submissions"
SOLUTION = (REPO / "shaders" / "solution.frag").read_text()
TEMPLATE = (REPO / "shaders" / "template.frag").read_text()
ALL = {"1": True, "2": True, "3": True, "4": True}


def edit(text: str, *pairs: tuple[str, str]) -> str:
    for old, new in pairs:
        if old not in text:
            raise SystemExit(f"edit does not apply: {old!r}")
        text = text.replace(old, new)
    return text


def only_fails(task: int) -> dict[str, bool]:
    return {k: k != str(task) for k in ALL}


CORPUS: dict[str, tuple[str, dict[str, bool], str]] = {
    # --- correct alternatives -------------------------------------------------------------------
    "ok_solution": (SOLUTION, ALL, "the course solution"),
    "ok_gated_specular": (edit(SOLUTION, ("    return vec2(diffuse, specular);",
                                          "    if (dot(N, L) <= 0.0) specular = 0.0;\n    return vec2(diffuse, specular);")),
                          ALL, "specular gated by N.L > 0 (textbook)"),
    "ok_max_not_clamp": (edit(SOLUTION, ("float diffuse = clamp(dot(N, L), 0.0, 1.0);", "float diffuse = max(dot(N, L), 0.0);"),
                              ("pow(clamp(dot(R, V), 0.0, 1.0), 50.0)", "pow(max(dot(R, V), 0.0), 50.0)")),
                         ALL, "max() instead of clamp()"),
    "ok_written_out_reflect": (edit(SOLUTION, ("vec3 R = reflect(-L, N);", "vec3 R = 2.0 * dot(N, L) * N - L;"),
                                    ("vec3 r = reflect(normalize(position - cameraPos), normal);",
                                     "vec3 inc = normalize(position - cameraPos);\n    vec3 r = inc - 2.0 * dot(normal, inc) * normal;")),
                               ALL, "reflection formulas written out instead of reflect()"),
    "ok_mat3_tbn": (edit(SOLUTION, ("vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);",
                                    "mat3 TBN = mat3(T, B, N);\n    vec3 normal = normalize(TBN * nm);")),
                    ALL, "a mat3 TBN instead of the weighted sum"),
    "ok_no_renormalise": (edit(SOLUTION, ("    vec3 N = normalize(normal);\n    vec3 L", "    vec3 N = normal;\n    vec3 L")),
                          ALL, "no normalize() of the already unit-length normal"),
    "ok_helper_function": (edit(SOLUTION, ("// TASK 1: Phong\n", "// TASK 1: Phong\nfloat vc10Spec(vec3 R, vec3 V) { return pow(clamp(dot(R, V), 0.0, 1.0), 50.0); }\n"),
                                ("float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);", "float specular = vc10Spec(R, V);")),
                           ALL, "a helper function inside the task region"),
    "ok_no_markers": (re.sub(r"[ \t]*// (END )?TASK \d[^\n]*\n", "", SOLUTION), ALL,
                      "the solution with its TASK markers deleted (graded as a whole shader)"),
    # --- mistakes, one task each ----------------------------------------------------------------
    "bad_exponent_40": (edit(SOLUTION, ("), 50.0);", "), 40.0);")), only_fails(1), "specular exponent 40"),
    "bad_diffuse_unclamped": (edit(SOLUTION, ("float diffuse = clamp(dot(N, L), 0.0, 1.0);", "float diffuse = dot(N, L);")),
                              only_fails(1), "diffuse not clamped (negative when back-lit)"),
    "bad_light_reversed": (edit(SOLUTION, ("vec3 L = normalize(lightPos - position);", "vec3 L = normalize(position - lightPos);")),
                           only_fails(1), "L points from the light to the surface"),
    "bad_texture_flipped": (edit(SOLUTION, ("texture2D(uSamplerTexture, texCoord)",
                                            "texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y))")),
                            only_fails(2), "texture looked up at 1 - v"),
    "bad_normal_map_ignored": (edit(SOLUTION, ("vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);",
                                               "vec3 normal = N;")), only_fails(3), "normal map computed but not used"),
    "bad_normal_not_remapped": (edit(SOLUTION, ("normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0)",
                                                "normalize(texture2D(uSamplerNormalMap, texCoord).xyz)")),
                                only_fails(3), "normal-map texel not mapped to [-1, 1]"),
    "bad_reflection_mirrored": (edit(SOLUTION, ("reflect(normalize(position - cameraPos), normal)",
                                                "reflect(normalize(cameraPos - position), normal)")),
                                only_fails(4), "incident vector reversed"),
    "bad_skybox_ignored": (edit(SOLUTION, ("    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n", "")),
                           only_fails(4), "reflection not rotated by uViewSkyboxMatrix (right only at t = 0)"),
    "bad_template": (TEMPLATE, {k: False for k in ALL}, "the untouched template"),
    "bad_nan_reflection": (edit(SOLUTION, ("vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;",
                                           "vec4 colReflected = textureCube(uSamplerEnvMap, r) * k * sqrt(k - 2.0);")),
                           only_fails(4), "writes NaN (sqrt of a negative number) into the reflection"),
    # --- shaders that do not compile ------------------------------------------------------------
    "err_typo_in_task2": (edit(SOLUTION, ("vec4 txtColor = texture2D(uSamplerTexture, texCoord);",
                                          "vec4 txtColor = texture2D(uSamplerTextur, texCoord);")),
                          only_fails(2), "a typo inside TASK 2: the other tasks are still graded"),
    "err_outside_tasks": (edit(SOLUTION, ("    gl_FragColor = vColor + 0.8 * colReflected;",
                                          "    gl_FragColor = vColor + 0.8 * colReflected\n")),
                          {k: False for k in ALL}, "a missing semicolon outside the tasks: nothing can be graded"),
}


def as_module(glsl: str) -> str:
    return f"// fragmentShader.js (vc10 test corpus)\nexport default /*glsl*/`\n{glsl}`;\n"


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    expected = {}
    for name, (glsl, verdicts, what) in CORPUS.items():
        (OUT / f"{name}.js").write_text(as_module(glsl), encoding="utf-8")
        expected[name] = {"tasks": verdicts, "what": what}
    (OUT / "expected.json").write_text(json.dumps(expected, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {len(CORPUS)} submissions to {OUT}")


if __name__ == "__main__":
    main()
