"""The similarity pass's measuring corpus: independently written correct formulations of every
task region (the course solution's among them, and the project's own correct variants of it) and
disguised copies of each (other names, other layout, other comments), as region texts with their
origin. A copy of a formulation is renamed, reformatted, commented otherwise, and in two of its
four copies also reordered with statements of its own added. ``scripts/similarity_threshold.py`` measures the default threshold on it;
``scripts/bench_similarity.py`` builds a class of hand-ins from it.

Written for vc10: each formulation is a way a student could write the task from the exercise's
words, not a student's code."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SIGNATURE = "  vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos)\n"

PHONG = [
    SIGNATURE + "  {\n    vec3 N = normalize(normal);\n    vec3 L = normalize(lightPos - position);\n"
    "    vec3 V = normalize(cameraPos - position);\n    vec3 R = reflect(-L, N);\n"
    "    float diffuse = clamp(dot(N, L), 0.0, 1.0);\n    float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);\n"
    "    return vec2(diffuse, specular);\n  }\n",
    SIGNATURE + "  {\n    vec3 n = normalize(normal);\n    vec3 toLight = normalize(lightPos - position);\n"
    "    vec3 toEye = normalize(cameraPos - position);\n    float lambert = max(dot(n, toLight), 0.0);\n"
    "    vec3 mirrored = reflect(-toLight, n);\n    float phong = pow(max(dot(mirrored, toEye), 0.0), 50.0);\n"
    "    return vec2(lambert, phong);\n  }\n",
    SIGNATURE + "  {\n    vec3 l = normalize(lightPos - position);\n    vec3 r = 2.0 * dot(normal, l) * normal - l;\n"
    "    return vec2(max(0.0, dot(normal, l)), pow(max(0.0, dot(r, normalize(cameraPos - position))), 50.0));\n  }\n",
    SIGNATURE + "  {\n    vec3 N = normalize(normal);\n    vec3 L = normalize(lightPos - position);\n"
    "    float d = dot(N, L);\n    if (d <= 0.0) {\n      return vec2(0.0, 0.0);\n    }\n"
    "    vec3 V = normalize(cameraPos - position);\n    vec3 R = normalize(reflect(-L, N));\n"
    "    float s = pow(clamp(dot(V, R), 0.0, 1.0), 50.0);\n    return vec2(d, s);\n  }\n",
    SIGNATURE + "  {\n    const float shininess = 50.0;\n    vec2 result = vec2(0.0);\n"
    "    vec3 lightDir = normalize(lightPos - position);\n    vec3 viewDir = normalize(cameraPos - position);\n"
    "    vec3 nrm = normalize(normal);\n    result.x = clamp(dot(nrm, lightDir), 0.0, 1.0);\n"
    "    vec3 reflectDir = reflect(-lightDir, nrm);\n    result.y = pow(max(dot(viewDir, reflectDir), 0.0), shininess);\n"
    "    return result;\n  }\n",
    "  float phongSpecular(vec3 n, vec3 l, vec3 v) {\n    vec3 r = reflect(-l, n);\n"
    "    return pow(max(dot(r, v), 0.0), 50.0);\n  }\n" + SIGNATURE + "  {\n    vec3 unitN = normalize(normal);\n"
    "    vec3 unitL = normalize(lightPos - position);\n    vec3 unitV = normalize(cameraPos - position);\n"
    "    return vec2(max(dot(unitN, unitL), 0.0), phongSpecular(unitN, unitL, unitV));\n  }\n",
    SIGNATURE + "  {\n    vec3 L = lightPos - position;\n    L = normalize(L);\n    vec3 V = cameraPos - position;\n"
    "    V = normalize(V);\n    vec3 N = normalize(normal);\n    float cosTheta = dot(N, L);\n"
    "    float diff = clamp(cosTheta, 0.0, 1.0);\n    vec3 R = 2.0 * cosTheta * N - L;\n"
    "    float cosAlpha = clamp(dot(R, V), 0.0, 1.0);\n    float spec = pow(cosAlpha, 50.0);\n"
    "    return vec2(diff, spec);\n  }\n",
]
TEXTURE = [
    "    vec4 txtColor = texture2D(uSamplerTexture, texCoord);\n",
    "    vec4 txtColor = texture2D(uSamplerTexture, texCoord.st);\n",
    "    vec2 uv = texCoord;\n    vec4 txtColor = texture2D(uSamplerTexture, uv);\n",
]
NORMAL_MAP = [
    "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
    "    vec3 B = normalize(world_bitang.xyz);\n"
    "    vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);\n"
    "    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);\n",
    "    mat3 tbn = mat3(normalize(world_tang.xyz), normalize(world_bitang.xyz), normalize(world_normal.xyz));\n"
    "    vec3 tangentNormal = texture2D(uSamplerNormalMap, texCoord).rgb * 2.0 - 1.0;\n"
    "    vec3 normal = normalize(tbn * tangentNormal);\n",
    "    vec4 texel = texture2D(uSamplerNormalMap, texCoord);\n    float nx = texel.r * 2.0 - 1.0;\n"
    "    float ny = texel.g * 2.0 - 1.0;\n    float nz = texel.b * 2.0 - 1.0;\n"
    "    vec3 normal = nx * normalize(world_tang.xyz) + ny * normalize(world_bitang.xyz) + nz * normalize(world_normal.xyz);\n"
    "    normal = normalize(normal);\n",
    "    vec3 t = world_tang.xyz;\n    vec3 b = world_bitang.xyz;\n    vec3 n = world_normal.xyz;\n"
    "    vec3 m = (texture2D(uSamplerNormalMap, texCoord).xyz - vec3(0.5)) * 2.0;\n"
    "    vec3 normal = normalize(mat3(normalize(t), normalize(b), normalize(n)) * normalize(m));\n",
    "    vec3 mapped = 2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - vec3(1.0);\n"
    "    vec3 normal = normalize(mapped.x * world_tang.xyz + mapped.y * world_bitang.xyz + mapped.z * world_normal.xyz);\n",
]
REFLECTION = [
    "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
    "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
    "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
    "    vec3 eyeDir = normalize(world_pos.xyz - uCameraPos.xyz);\n"
    "    vec3 refl = eyeDir - 2.0 * dot(normal, eyeDir) * normal;\n    vec4 dir = uViewSkyboxMatrix * vec4(refl, 0.0);\n"
    "    float weight = 1.0 - max(dot(-eyeDir, normal), 0.0);\n"
    "    vec4 colReflected = weight * textureCube(uSamplerEnvMap, dir.xyz);\n",
    "    vec3 I = normalize(world_pos.xyz);\n    vec3 R = reflect(I, normal);\n"
    "    vec3 lookup = vec3(uViewSkyboxMatrix * vec4(R, 0.0));\n"
    "    float fresnel = clamp(1.0 - dot(-I, normal), 0.0, 1.0);\n"
    "    vec4 colReflected = fresnel * textureCube(uSamplerEnvMap, lookup);\n",
    "    vec3 toCam = uCameraPos.xyz - world_pos.xyz;\n    toCam = normalize(toCam);\n"
    "    float cosView = dot(toCam, normal);\n    float w = 1.0 - clamp(cosView, 0.0, 1.0);\n"
    "    vec3 refDir = 2.0 * cosView * normal - toCam;\n    refDir = (uViewSkyboxMatrix * vec4(refDir, 0.0)).xyz;\n"
    "    vec4 colReflected = textureCube(uSamplerEnvMap, refDir);\n    colReflected = colReflected * w;\n",
]
TANGENTS = [
    "    tang[0] = M_inv[0] * a[0] + M_inv[1] * b[0];\n    tang[1] = M_inv[0] * a[1] + M_inv[1] * b[1];\n"
    "    tang[2] = M_inv[0] * a[2] + M_inv[1] * b[2];\n    bitang[0] = M_inv[2] * a[0] + M_inv[3] * b[0];\n"
    "    bitang[1] = M_inv[2] * a[1] + M_inv[3] * b[1];\n    bitang[2] = M_inv[2] * a[2] + M_inv[3] * b[2];\n"
    "    vec3.normalize(tang, tang);\n    vec3.normalize(bitang, bitang);\n",
    "    vec3.scale(tang, a, M_inv[0]);\n    vec3.scaleAndAdd(tang, tang, b, M_inv[1]);\n"
    "    vec3.normalize(tang, tang);\n    vec3.scale(bitang, a, M_inv[2]);\n"
    "    vec3.scaleAndAdd(bitang, bitang, b, M_inv[3]);\n    vec3.normalize(bitang, bitang);\n",
    "    for (var c = 0; c < 3; c++) {\n      tang[c] = M_inv[0] * a[c] + M_inv[1] * b[c];\n"
    "      bitang[c] = M_inv[2] * a[c] + M_inv[3] * b[c];\n    }\n"
    "    vec3.normalize(tang, tang);\n    vec3.normalize(bitang, bitang);\n",
    "    const t = vec3.fromValues(M_inv[0]*a[0] + M_inv[1]*b[0], M_inv[0]*a[1] + M_inv[1]*b[1], M_inv[0]*a[2] + M_inv[1]*b[2]);\n"
    "    const bt = vec3.fromValues(M_inv[2]*a[0] + M_inv[3]*b[0], M_inv[2]*a[1] + M_inv[3]*b[1], M_inv[2]*a[2] + M_inv[3]*b[2]);\n"
    "    vec3.normalize(tang, t);\n    vec3.normalize(bitang, bt);\n",
    "    let tmpA = vec3.create(), tmpB = vec3.create();\n    vec3.scale(tmpA, a, M_inv[0]);\n"
    "    vec3.scale(tmpB, b, M_inv[1]);\n    vec3.add(tang, tmpA, tmpB);\n    vec3.scale(tmpA, a, M_inv[2]);\n"
    "    vec3.scale(tmpB, b, M_inv[3]);\n    vec3.add(bitang, tmpA, tmpB);\n"
    "    vec3.normalize(tang, tang); vec3.normalize(bitang, bitang);\n",
]
TASKS = {
    "Task 1: Phong": ("glsl", PHONG),
    "Task 2: Texture": ("glsl", TEXTURE),
    "Task 3: Normal mapping": ("glsl", NORMAL_MAP),
    "Task 3: Tangents (JavaScript)": ("javascript", TANGENTS),
    "Task 4: Reflection": ("glsl", REFLECTION),
}
# names a region must keep: the template's, the exercise's and the framework's
KEEP = {
    "computeDiffuseSpecIntens",
    "normal",
    "txtColor",
    "colReflected",
    "tang",
    "bitang",
    "a",
    "b",
    "M_inv",
    "position",
    "cameraPos",
    "lightPos",
}
DECLARED = re.compile(r"\b(?:float|int|vec[234]|mat[34]|var|let|const)\s+(\w+)|,\s*(\w+)\s*=\s*vec3\.create")


def renamed(text: str, style: int) -> str:
    """``text`` with every name it declares itself renamed (``style`` picks the new names)."""
    names = [a or b for a, b in DECLARED.findall(text)]
    names += re.findall(r"\b(?:float|vec[234])\s+(\w+)\s*\(", text)  # helper functions
    mapping = {}
    for k, name in enumerate(dict.fromkeys(n for n in names if n not in KEEP and n not in {"float", "vec3"})):
        mapping[name] = ("my" + name[0].upper() + name[1:]) if style == 0 else f"v{k}_{style}"
    if not mapping:
        return text
    return re.sub(r"\b(" + "|".join(map(re.escape, mapping)) + r")\b", lambda m: mapping[m.group(1)], text)


def reformatted(text: str) -> str:
    """Other layout: tabs, no spaces after commas, spaces inside parentheses, lines joined."""
    lines = [("\t" + line.strip()) for line in text.splitlines() if line.strip()]
    out = []
    for line in lines:
        line = re.sub(r",\s*", ",", line)
        line = re.sub(r"\(\s*", "( ", line)
        out.append(line)
    joined = []
    for k, line in enumerate(out):
        if k % 3 == 1 and joined and joined[-1].endswith(";"):
            joined[-1] += " " + line.strip()
        else:
            joined.append(line)
    return "\n".join(joined) + "\n"


def commented(text: str, language: str) -> str:
    """Other comments: a heading, and a remark at the end of every other line."""
    lines = text.splitlines()
    out = ["    // my solution for this task" if language == "glsl" else "    // computed per triangle"]
    for k, line in enumerate(lines):
        out.append(line + (f"  // step {k}" if k % 2 == 0 and line.rstrip().endswith(";") else ""))
    return "\n".join(out) + "\n"


def edited(text: str, language: str, extra: int = 1) -> str:
    """A copy edited as well: two statements swapped and ``extra`` statements of its own added."""
    lines = text.splitlines()
    body = [k for k, line in enumerate(lines) if line.rstrip().endswith(";") and "return" not in line]
    if len(body) >= 3:
        a = body[len(body) // 2 - 1]
        if a + 1 in body:
            lines[a], lines[a + 1] = lines[a + 1], lines[a]
    decl = "float" if language == "glsl" else "var"
    where = body[-1] if body else len(lines)
    for n in range(extra):
        lines.insert(where, f"    {decl} scale{n} = {n + 1}.0 * {n + 2}.0;")
    return "\n".join(lines) + "\n"


def copies(text: str, language: str) -> list[str]:
    """Four disguised copies: renamed and commented; renamed otherwise and reformatted; and two
    renamed, reordered and with one and two statements of their own."""
    return [
        commented(renamed(text, 0), language),
        reformatted(renamed(text, 1)),
        edited(renamed(text, 2), language, 1),
        edited(commented(renamed(text, 3), language), language, 2),
    ]


def corpus() -> dict[str, list[tuple[str, str]]]:
    """Per task: (origin, region text): each formulation (its own origin) and its copies."""
    out: dict[str, list[tuple[str, str]]] = {}
    for task, (language, forms) in TASKS.items():
        rows = []
        for k, form in enumerate(forms):
            origin = f"{task}#{k}"
            rows.append((origin, form))
            rows += [(origin, c) for c in copies(form, language)]
        out[task] = rows
    return out


def write_handin(folder: Path, regions: dict[str, str]) -> Path:
    """An exercise folder as the course's students hand it in (``ex11.js``,
    ``shaders/fragmentShader.js``: make_corpus.py's format), the solution with ``regions`` (task
    name -> region text) in place of its own."""
    from make_corpus import SOLUTION, as_module, main_js

    from vc10.core.shaders import ShaderSource
    from vc10.exercise.lighting import LIGHTING
    from vc10.grading.handin.regions import find_regions
    from vc10.grading.handin.splicing import replace_region

    source = ShaderSource(SOLUTION, "solution.frag")
    for task in LIGHTING.tasks:
        if task.name in regions:
            source = replace_region(find_regions(source, LIGHTING), task.number, regions[task.name], "solution.frag")
    js = LIGHTING.javascript
    (folder / "shaders").mkdir(parents=True, exist_ok=True)
    (folder / "shaders" / "fragmentShader.js").write_text(as_module(source.text), encoding="utf-8")
    js_text = regions.get(js.name, "") if js is not None else ""
    (folder / "ex11.js").write_text(main_js(js_text or TANGENTS[0]), encoding="utf-8")
    return folder
