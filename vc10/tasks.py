"""The exercise's four tasks in a shader's text: finding them, splicing them, known mistakes.

The exercise marks each task's code with ``// TASK n`` ... ``// END TASK n``. Grading one task
combines the student's region with the course solution's other regions, so a wrong Phong cannot
cost the texture task its credit. The spliced source carries ``#line`` directives with source
string numbers (0: the reference shader, 1: the student's file) and the student's lines offset by
``SPLICED_LINE_BASE`` (Mesa reports every line as source string 0), so a compile error in the
student's region is reported at the student's own line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .shaders import SPLICED_LINE_BASE, ShaderSource

TASKS: dict[int, str] = {1: "Task 1: Phong", 2: "Task 2: Texture", 3: "Task 3: Normal mapping",
                         4: "Task 4: Reflection"}
_REGION = re.compile(r"(?P<begin>//[ \t]*TASK[ \t]*(?P<n>\d)\b[^\n]*\n)(?P<body>.*?)(?P<end>^[ \t]*//[ \t]*END[ \t]+TASK[ \t]*(?P=n)\b)",
                     re.S | re.M | re.I)
STUDENT_STRING = 1


@dataclass(frozen=True)
class Region:
    task: int
    start: int  # character offsets of the body in the source text
    end: int
    first_line: int  # file line of the body's first line

    def body(self, source: ShaderSource) -> str:
        return source.text[self.start:self.end]


def regions(source: ShaderSource) -> dict[int, Region]:
    """The task regions of a source; a task whose markers are missing or repeated is absent."""
    found: dict[int, list[Region]] = {}
    for m in _REGION.finditer(source.text):
        n = int(m.group("n"))
        line = source.first_line + source.text.count("\n", 0, m.start("body"))
        found.setdefault(n, []).append(Region(n, m.start("body"), m.end("body") if m.group("body") else m.start("body"), line))
    return {n: rs[0] for n, rs in found.items() if len(rs) == 1 and n in TASKS}


class SpliceError(Exception):
    """The student's source lacks the markers needed to isolate a task."""


def splice(reference: ShaderSource, student: ShaderSource, task: int) -> ShaderSource:
    """The reference shader with task ``task``'s region replaced by the student's."""
    ref_regions, stu_regions = regions(reference), regions(student)
    if task not in ref_regions:
        raise SpliceError(f"the reference shader {reference.label} has no TASK {task} markers")
    if task not in stu_regions:
        raise SpliceError(f"no `// TASK {task}` ... `// END TASK {task}` markers found in {student.label}")
    r, s = ref_regions[task], stu_regions[task]
    before = reference.text[:r.start]
    after = reference.text[r.end:]
    after_line = reference.first_line + reference.text.count("\n", 0, r.end)
    text = (before + f"#line {SPLICED_LINE_BASE + s.first_line} {STUDENT_STRING}\n" + s.body(student)
            + ("" if s.body(student).endswith("\n") or not s.body(student) else "\n")
            + f"#line {after_line} 0\n" + after)
    return ShaderSource(text=text, label=f"{student.label} (TASK {task} in {reference.label})",
                        first_line=reference.first_line, strings=(reference.label, student.label))


def replace_region(reference: ShaderSource, task: int, body: str, label: str) -> ShaderSource:
    """The reference with a task's region replaced by ``body`` (for known mistakes)."""
    r = regions(reference)[task]
    return ShaderSource(text=reference.text[:r.start] + body + reference.text[r.end:],
                        label=label, first_line=reference.first_line)


@dataclass(frozen=True)
class Mistake:
    """A typical wrong answer: the region that produces it and what to tell the student."""

    task: int
    name: str
    body: str
    hint: str


MISTAKES: tuple[Mistake, ...] = (
    Mistake(2, "texture flipped in v",
            "    vec4 txtColor = texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y));\n",
            "the texture looks flipped vertically: WebGL does not flip images on upload, so look the "
            "texture up at texCoord as it is (no 1.0 - v)"),
    Mistake(2, "u and v swapped", "    vec4 txtColor = texture2D(uSamplerTexture, texCoord.yx);\n",
            "the texture looks transposed: are u and v swapped?"),
    Mistake(2, "vertex colour kept", "    vec4 txtColor = color;\n",
            "the baubles still show the vertex colour: txtColor should come from uSamplerTexture"),
    Mistake(3, "normal map ignored", "    vec3 normal = normalize(world_normal.xyz);\n",
            "the normal map has no effect: perturb the normal with the normal-map texel in the T, B, N frame"),
    Mistake(3, "texel not mapped to [-1, 1]",
            "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
            "    vec3 B = normalize(world_bitang.xyz);\n"
            "    vec3 nm = normalize(texture2D(uSamplerNormalMap, texCoord).xyz);\n"
            "    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);\n",
            "the normals lean to one side: map the normal-map texel c to 2c - 1 before using it"),
    Mistake(4, "incident vector reversed",
            "    vec3 V = normalize(cameraPos - position);\n    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
            "    vec3 r = reflect(normalize(cameraPos - position), normal);\n"
            "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
            "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
            "the reflection looks mirrored: reflect() wants the incident vector, from the camera to the "
            "surface (position - cameraPos)"),
    Mistake(4, "skybox rotation ignored",
            "    vec3 V = normalize(cameraPos - position);\n    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
            "    vec3 r = reflect(normalize(position - cameraPos), normal);\n"
            "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
            "the reflection does not turn with the skybox (right at t = 0, wrong later): rotate the "
            "reflected direction by uViewSkyboxMatrix"),
    Mistake(4, "no reflection", "    vec4 colReflected = vec4(0.0);\n",
            "there is no reflection at all: look the reflected view vector up in uSamplerEnvMap"),
    Mistake(4, "no Fresnel-like factor",
            "    vec3 r = reflect(normalize(position - cameraPos), normal);\n"
            "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
            "    vec4 colReflected = textureCube(uSamplerEnvMap, r);\n",
            "the reflection is as strong facing the camera as at grazing angles: weight it by "
            "k = 1 - clamp(V.N, 0, 1)"),
)
