"""The known mistakes of the course's exercise, as data: each a GLSL body for its task's region
and the words that name it (``vc10.exercise.lighting`` lists them as the exercise's
``mistakes``; the grader grafts each into the solution and knows it where a student's region
does the same)."""

from __future__ import annotations

from vc10.exercise.model import Mistake


def _phong(*edits: tuple[str, str]) -> str:
    """Region 1a of the solution with ``edits`` applied: a known Phong mistake's body."""
    body = (
        "  vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos)\n"
        "  {\n"
        "    vec3 N = normalize(normal);\n"
        "    vec3 L = normalize(lightPos - position);\n"
        "    vec3 V = normalize(cameraPos - position);\n"
        "    vec3 R = reflect(-L, N);\n"
        "    float diffuse = clamp(dot(N, L), 0.0, 1.0);\n"
        "    float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);\n"
        "    return vec2(diffuse, specular);\n"
        "  }\n"
    )
    for old, new in edits:
        assert old in body, old
        body = body.replace(old, new)
    return body


def _normal_map(last: str, nm: str = "normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0)") -> str:
    """Region 3a with another last line (and texel read): a known normal-mapping mistake's body."""
    return (
        "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
        f"    vec3 B = normalize(world_bitang.xyz);\n    vec3 nm = {nm};\n{last}"
    )


def _reflection(
    r: str = "(uViewSkyboxMatrix * vec4(r, 0.0)).xyz", k: str = "1.0 - clamp(dot(V, normal), 0.0, 1.0)"
) -> str:
    """Region 4a with another rotated direction and weight: a known reflection mistake's body."""
    return (
        "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
        f"    float k = {k};\n"
        "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
        f"    r = {r};\n"
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n"
    )


MISTAKES: tuple[Mistake, ...] = (
    Mistake(
        1,
        "specular mirrored (R or V reversed)",
        _phong(("reflect(-L, N)", "reflect(L, N)")),
        "your highlight appears where the reflected light points away from the camera: R or V has the "
        "wrong sign (R = reflect(-L, N), with L from the surface to the light; V = normalize(cameraPos - position))",
    ),
    Mistake(
        1,
        "light vector not normalised",
        _phong(("vec3 L = normalize(lightPos - position);", "vec3 L = lightPos - position;")),
        "your light vector is not unit length, so diffuse and specular saturate at 1: "
        "L = normalize(lightPos - position)",
    ),
    Mistake(
        1,
        "light vector reversed",
        _phong(("vec3 L = normalize(lightPos - position);", "vec3 L = normalize(position - lightPos);")),
        "diffuse is high where it should be low: is L pointing from the light to the surface? "
        "It should be normalize(lightPos - position)",
    ),
    Mistake(
        1,
        "camera position ignored",
        _phong(("vec3 V = normalize(cameraPos - position);", "vec3 V = normalize(-position);")),
        "your view vector ignores cameraPos: V = normalize(cameraPos - position). The course page's camera sits "
        "at the eye-space origin, so the picture looks right there, but the function must use its argument",
    ),
    Mistake(
        1,
        "diffuse not clamped",
        _phong(("float diffuse = clamp(dot(N, L), 0.0, 1.0);", "float diffuse = dot(N, L);")),
        "diffuse goes negative for surfaces facing away from the light: clamp N.L to [0, 1]",
    ),
    Mistake(
        1,
        "pow of a negative base",
        _phong(("pow(clamp(dot(R, V), 0.0, 1.0), 50.0)", "pow(dot(R, V), 50.0)")),
        "pow() of a negative base: where R.V < 0 your specular is pow(R.V, 50), which GLSL leaves "
        "undefined (NaN or garbage on many GPUs); clamp R.V to [0, 1] before pow()",
    ),
    Mistake(
        2,
        "texture flipped in v",
        "    vec4 txtColor = texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y));\n",
        "your texture looks flipped vertically: WebGL does not flip images on upload, so look the "
        "texture up at texCoord as it is (no 1.0 - v)",
    ),
    Mistake(
        2,
        "u and v swapped",
        "    vec4 txtColor = texture2D(uSamplerTexture, texCoord.yx);\n",
        "your texture looks transposed: are u and v swapped?",
    ),
    Mistake(
        2,
        "vertex colour kept",
        "    vec4 txtColor = color;\n",
        "your baubles still show the vertex colour: txtColor should come from uSamplerTexture",
    ),
    Mistake(
        2,
        "texture flipped in u",
        "    vec4 txtColor = texture2D(uSamplerTexture, vec2(1.0 - texCoord.x, texCoord.y));\n",
        "your texture looks mirrored left to right: look it up at texCoord as it is (no 1.0 - u)",
    ),
    Mistake(
        2,
        "normal map sampled for the colour",
        "    vec4 txtColor = texture2D(uSamplerNormalMap, texCoord);\n",
        "your colour comes from the normal map: txtColor is a lookup of uSamplerTexture (unit 0), not uSamplerNormalMap",
    ),
    Mistake(
        3,
        "normal map ignored",
        "    vec3 normal = normalize(world_normal.xyz);\n",
        "the normal map has no effect: perturb the normal with the normal-map texel in the T, B, N frame",
    ),
    Mistake(
        3,
        "texel not mapped to [-1, 1]",
        "    vec3 N = normalize(world_normal.xyz);\n    vec3 T = normalize(world_tang.xyz);\n"
        "    vec3 B = normalize(world_bitang.xyz);\n"
        "    vec3 nm = normalize(texture2D(uSamplerNormalMap, texCoord).xyz);\n"
        "    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);\n",
        "your normals lean to one side: map the normal-map texel c to 2c - 1 before using it",
    ),
    Mistake(
        3,
        "T and B swapped",
        _normal_map("    vec3 normal = normalize(B * nm.x + T * nm.y + N * nm.z);\n"),
        "your T and B are swapped: the texel's x (red) goes with the tangent T, its y (green) with the bitangent B",
    ),
    Mistake(
        3,
        "green channel flipped",
        _normal_map("    vec3 normal = normalize(T * nm.x - B * nm.y + N * nm.z);\n"),
        "your normal map's green channel has the wrong sign: use n' = 2c - 1 as it is (this normal map "
        "needs no y flip)",
    ),
    Mistake(
        3,
        "red channel flipped",
        _normal_map("    vec3 normal = normalize(-T * nm.x + B * nm.y + N * nm.z);\n"),
        "your normal map's red channel has the wrong sign: use n' = 2c - 1 as it is",
    ),
    Mistake(
        3,
        "normal not normalised",
        _normal_map("    vec3 normal = T * nm.x + B * nm.y + N * nm.z;\n"),
        "your normal is not unit length where T, B and N are not orthogonal, and the reflection uses it as it "
        "is: normalize(T * n'.x + B * n'.y + N * n'.z)",
    ),
    Mistake(
        3,
        "frame not normalised",
        "    vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);\n"
        "    vec3 normal = normalize(world_tang.xyz * nm.x + world_bitang.xyz * nm.y + world_normal.xyz * nm.z);\n",
        "your T, B and N are used without normalising them: interpolated vertex vectors are shorter than 1, so "
        "normalize world_tang, world_bitang and world_normal first",
    ),
    Mistake(
        3,
        "frame built from the wrong vectors",
        _normal_map("    vec3 normal = normalize(mat3(T, N, B) * nm);\n"),
        "your frame puts the vectors in the wrong places: the texel's x, y, z go with T, B, N in that order "
        "(mat3(T, B, N) * n')",
    ),
    Mistake(
        3,
        "normal map sampled from uSamplerTexture",
        _normal_map(
            "    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);\n",
            "normalize(2.0 * texture2D(uSamplerTexture, texCoord).xyz - 1.0)",
        ),
        "your normal comes from the base-colour texture: read the normal map, uSamplerNormalMap (unit 1)",
    ),
    Mistake(
        4,
        "incident vector reversed",
        "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
        "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
        "    vec3 r = reflect(normalize(uCameraPos.xyz - world_pos.xyz), normal);\n"
        "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "your reflection looks mirrored: reflect() wants the incident vector, from the camera to the "
        "surface (position - cameraPos)",
    ),
    Mistake(
        4,
        "skybox rotation ignored",
        "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
        "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
        "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "your reflection does not turn with the skybox (right at t = 0, wrong later): rotate the "
        "reflected direction by uViewSkyboxMatrix",
    ),
    Mistake(
        4,
        "skybox rotation applied twice",
        _reflection("(uViewSkyboxMatrix * (uViewSkyboxMatrix * vec4(r, 0.0))).xyz"),
        "your reflection turns twice as fast as the skybox: apply uViewSkyboxMatrix once",
    ),
    Mistake(
        4,
        "skybox rotation inverted",
        _reflection("(vec4(r, 0.0) * uViewSkyboxMatrix).xyz"),
        "your reflection turns against the skybox: rotate with the matrix first, uViewSkyboxMatrix * vec4(r, 0.0) "
        "(vec4(r, 0.0) * M multiplies by its transpose, the inverse rotation)",
    ),
    Mistake(
        4,
        "normal used as the lookup direction",
        "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
        "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
        "    vec3 r = (uViewSkyboxMatrix * vec4(normal, 0.0)).xyz;\n"
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "you look the normal up in the cube map: the lookup direction is the reflected view vector, "
        "reflect(normalize(position - cameraPos), normal), rotated by uViewSkyboxMatrix",
    ),
    Mistake(
        4,
        "view vector used as the lookup direction",
        "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
        "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
        "    vec3 r = (uViewSkyboxMatrix * vec4(-V, 0.0)).xyz;\n"
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n",
        "you look the view vector up in the cube map (the mirror shows what is behind it, like glass): "
        "reflect it about the normal first, reflect(normalize(position - cameraPos), normal)",
    ),
    Mistake(
        4,
        "reflection weight inverted",
        _reflection(k="clamp(dot(V, normal), 0.0, 1.0)"),
        "your reflection is strongest facing the camera and fades at grazing angles, the wrong way round: "
        "k = 1 - clamp(V.N, 0, 1)",
    ),
    Mistake(
        4,
        "no reflection",
        "    vec4 colReflected = vec4(0.0);\n",
        "there is no reflection at all: look the reflected view vector up in uSamplerEnvMap",
    ),
    Mistake(
        4,
        "no Fresnel-like factor",
        "    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);\n"
        "    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;\n"
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r);\n",
        "your reflection is as strong facing the camera as at grazing angles: weight it by k = 1 - clamp(V.N, 0, 1)",
    ),
)
