"""Plausible mistakes of our own for issue 36's search (tests/test_feedback_search.py): neither the
exercise's catalogue nor scripts/corpus_unlisted.py holds them. Each is a region body for one task,
as a student writes it, with the words its first sentence must hold."""

from __future__ import annotations

_PHONG_HEAD = (
    "  vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos)\n  {\n"
    "    vec3 N = normalize(normal);\n"
)


def _phong(lines: str) -> str:
    return _PHONG_HEAD + lines + "    return vec2(diffuse, specular);\n  }\n"


_LV = "    vec3 L = normalize(lightPos - position);\n    vec3 V = normalize(cameraPos - position);\n"
_R = "    vec3 R = reflect(-L, N);\n"
_D = "    float diffuse = clamp(dot(N, L), 0.0, 1.0);\n"
_S = "    float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);\n"

_NM = (
    "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
    "    vec3 B = normalize(world_bitang.xyz);\n"
    "    vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);\n"
)
_V4 = "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
_K4 = "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
_R4 = (
    "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
    "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
)

# name -> (task, region body, words the first sentence must hold)
MISTAKES: dict[str, tuple[int, str, str]] = {
    "specular of |R.V|": (
        1,
        _phong(_LV + _R + _D + "    float specular = pow(abs(dot(R, V)), 50.0);\n"),
        "your specular is |R.V|^50, where",
    ),
    "half-Lambert diffuse": (
        1,
        _phong(_LV + _R + "    float diffuse = 0.5 * dot(N, L) + 0.5;\n" + _S),
        "your diffuse is 0.5 * N.L + 0.5, where",
    ),
    "specular halved": (
        1,
        _phong(_LV + _R + _D + "    float specular = 0.5 * pow(max(dot(R, V), 0.0), 50.0);\n"),
        "your specular is 0.5 * clamp(R.V, 0, 1)^50, where",
    ),
    "specular to the fourth": (
        1,
        _phong(_LV + _R + _D + "    float s = max(dot(R, V), 0.0);\n    float specular = s * s * s * s;\n"),
        "your specular is clamp(R.V, 0, 1)^4, where",
    ),
    "view vector from cameraPos alone": (
        1,
        _phong("    vec3 L = normalize(lightPos - position);\n    vec3 V = normalize(cameraPos);\n" + _R + _D + _S),
        "your specular is clamp(R.Vp, 0, 1)^50 (Vp = normalize(cameraPos)",
    ),
    "diffuse times N.V": (
        1,
        _phong(_LV + _R + "    float diffuse = max(dot(N, L), 0.0) * max(dot(N, V), 0.0);\n" + _S),
        "your diffuse is clamp(N.L, 0, 1) * clamp(N.V, 0, 1), where",
    ),
    "diffuse squared": (
        1,
        _phong(_LV + _R + "    float d = clamp(dot(N, L), 0.0, 1.0);\n    float diffuse = d * d;\n" + _S),
        "your diffuse is clamp(N.L, 0, 1)^2, where",
    ),
    "texture inverted": (
        2,
        "    vec4 txtColor = vec4(1.0 - texture2D(uSamplerTexture, texCoord).rgb, 1.0);\n",
        "uSamplerTexture looked up at texCoord, inverted",
    ),
    "texture halved": (
        2,
        "    vec4 txtColor = 0.5 * texture2D(uSamplerTexture, texCoord);\n",
        "uSamplerTexture looked up at texCoord, times 0.5",
    ),
    "texture mixed with the colour": (
        2,
        "    vec4 txtColor = mix(texture2D(uSamplerTexture, texCoord), color, 0.5);\n",
        "as mix(texel, color, 0.5)",
    ),
    "texture brightened": (
        2,
        "    vec4 txtColor = texture2D(uSamplerTexture, texCoord) + 0.2;\n",
        "looked up at texCoord, plus 0.2",
    ),
    "texture's red as grey": (2, "    vec4 txtColor = texture2D(uSamplerTexture, texCoord).rrra;\n", ".rrr"),
    "tangent and bitangent halved": (
        3,
        _NM + "    vec3 normal = normalize(0.5 * T * nm.x + 0.5 * B * nm.y + N * nm.z);\n",
        "normalize(T * n'.x + B * n'.y + 2 * N * n'.z), with",
    ),
    "tangent halved": (
        3,
        _NM + "    vec3 normal = normalize(0.5 * T * nm.x + B * nm.y + N * nm.z);\n",
        "normalize(0.5 * T * n'.x + B * n'.y + N * n'.z), with",
    ),
    "half the perturbation": (
        3,
        _NM + "    vec3 normal = normalize(N + 0.5 * (T * nm.x + B * nm.y));\n",
        "normalize(T * n'.x + B * n'.y + 2 * N), with",
    ),
    "mixed with the flat normal": (
        3,
        _NM + "    vec3 normal = normalize(mix(N, T * nm.x + B * nm.y + N * nm.z, 0.5));\n",
        "normalize(T * n'.x + B * n'.y + N * n'.z + N), with",
    ),
    "reflection halved": (
        4,
        _V4 + _K4 + _R4 + "    vec4 colReflected = 0.5 * textureCube(uSamplerEnvMap, r) * k;\n",
        "weights it by 0.5 * (1 - clamp(V.normal, 0, 1)), where",
    ),
    "weight squared": (
        4,
        _V4
        + "    float k = (1.0 - clamp(dot(V, normal), 0.0, 1.0)) * (1.0 - clamp(dot(V, normal), 0.0, 1.0));\n"
        + _R4
        + "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "weights it by (1 - clamp(V.normal, 0, 1))^2, where",
    ),
    "reflect about the sum of normals": (
        4,
        _V4 + _K4 + "    vec3 r = reflect(-V, normalize(normal + world_normal.xyz));\n"
        "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "the mirror direction about normalize(normal + world_normal)",
    ),
    "weight of |V.N|": (
        4,
        _V4
        + "    float k = 1.0 - abs(dot(V, normal));\n"
        + _R4
        + "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "weights it by 1 - |V.normal|, where",
    ),
    "lookup's x mirrored": (
        4,
        _V4 + _K4 + _R4 + "    vec4 colReflected = textureCube(uSamplerEnvMap, vec3(-r.x, r.y, r.z)) * k;\n",
        "looks up (uViewSkyboxMatrix * vec4(reflect(I, normal), 0.0)).xyz * vec3(-1, 1, 1)",
    ),
    "refracted as through glass": (
        4,
        _V4 + _K4 + "    vec3 r = refract(normalize(world_pos.xyz - uCameraPos.xyz), normal, 0.9);\n"
        "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "looks up (uViewSkyboxMatrix * vec4(refract(I, normal, 0.9), 0.0)).xyz",
    ),
    "components reordered before the turn": (
        4,
        _V4 + _K4 + "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal).zyx;\n"
        "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "looks up (uViewSkyboxMatrix * vec4(reflect(I, normal).zyx, 0.0)).xyz",
    ),
    # --- third round: malformed formulas a fitted coefficient names (written before the code ran) ---
    "reflect written out with 1 for 2": (
        1,
        _phong(_LV + "    vec3 R = dot(N, L) * N - L;\n" + _D + _S),
        "your specular is clamp(Rk.V, 0, 1)^50 (Rk = 1.0 * dot(N, L) * N - L, where R = reflect(-L, N)",
    ),
    "half vector not normalised": (
        1,
        _phong(_LV + _D + "    vec3 H = L + V;\n    float specular = pow(clamp(dot(N, H), 0.0, 1.0), 50.0);\n"),
        "your specular is clamp(N.H', 0, 1)^50 (H' = L + V, not normalised)",
    ),
    "texel's green not decoded": (
        3,
        "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
        "    vec3 B = normalize(world_bitang.xyz);\n    vec3 t = texture2D(uSamplerNormalMap, texCoord).xyz;\n"
        "    vec3 nm = normalize(vec3(2.0 * t.x - 1.0, t.y, 2.0 * t.z - 1.0));\n"
        "    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);\n",
        "m = normalize(vec3(2.0 * c.x - 1.0, c.y, 2.0 * c.z - 1.0)) from the normal-map texel c: 2c - 1 on x and z only",
    ),
    "mirror law with 1 for 2": (
        4,
        _V4 + _K4 + "    vec3 I = normalize(world_pos.xyz - uCameraPos.xyz);\n"
        "    vec3 r = I - dot(normal, I) * normal;\n"
        "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "looks up (uViewSkyboxMatrix * vec4(I - 1.0 * dot(normal, I) * normal, 0.0)).xyz (the mirror law",
    ),
    "view vector unnormalised in the weight": (
        4,
        "    vec3 V = uCameraPos.xyz - world_pos.xyz;\n"
        + _K4
        + _R4
        + "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "weights it by 1 - clamp(V'.normal, 0, 1) (V' = uCameraPos.xyz - world_pos.xyz, not normalised), where",
    ),
    "mirror law with V in the dot": (
        4,
        _V4 + _K4 + "    vec3 I = normalize(world_pos.xyz - uCameraPos.xyz);\n"
        "    vec3 r = I - 2.0 * dot(normal, V) * normal;\n"
        "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "looks up (uViewSkyboxMatrix * vec4(I - 2.0 * dot(normal, V) * normal, 0.0)).xyz",
    ),
}
