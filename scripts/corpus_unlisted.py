"""Mistakes students make that the exercise's catalogue does not list (issue 28), written as
students write them, for scripts/make_corpus.py: each fails its own test(s) only, and the first
sentence of its feedback must say what the code does (tests/test_feedback.py holds the words)."""

from __future__ import annotations

from collections.abc import Callable

Edit = tuple[str, str]

TXT = "vec4 txtColor = texture2D(uSamplerTexture, texCoord);"
NORMAL = "vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);"
REFLECT = "vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);"
WEIGHT = "float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);"
BLINN = (
    ("vec3 R = reflect(-L, N);", "vec3 H = normalize(L + V);  // Blinn-Phong half vector"),
    ("pow(clamp(dot(R, V), 0.0, 1.0), 50.0)", "pow(max(dot(N, H), 0.0), 50.0)"),
)
TIMES_COLOUR = ((TXT, "vec4 txtColor = texture2D(uSamplerTexture, texCoord) * color;"),)
TRANSPOSED = ((NORMAL, "mat3 TBN = mat3(T, B, N);\n    vec3 normal = normalize(nm * TBN);"),)
SCHLICK = ((WEIGHT, "float k = pow(1.0 - clamp(dot(V, normal), 0.0, 1.0), 5.0);  // Schlick"),)

# name -> (edits of the solution, the tests that fail, what it is)
UNLISTED: dict[str, tuple[tuple[Edit, ...], tuple[str, ...], str]] = {
    "bad_blinn_phong": (BLINN, ("task1",), "Blinn-Phong: N.H with the half vector, exponent 50"),
    "bad_diffuse_from_view": (
        (("float diffuse = clamp(dot(N, L), 0.0, 1.0);", "float diffuse = clamp(dot(N, V), 0.0, 1.0);"),),
        ("task1",),
        "the diffuse term computed with the view vector",
    ),
    "bad_specular_times_diffuse": (
        (("float specular = pow(", "float specular = diffuse * pow("),),
        ("task1",),
        "the specular multiplied by the diffuse term",
    ),
    "bad_light_from_varying": (
        (("vec3 L = normalize(lightPos - position);", "vec3 L = normalize(world_light.xyz - position);"),),
        ("task1",),
        "L from the world_light varying, not the lightPos argument",
    ),
    "bad_specular_no_pow": (
        (("pow(clamp(dot(R, V), 0.0, 1.0), 50.0)", "clamp(dot(R, V), 0.0, 1.0)"),),
        ("task1",),
        "the specular without its power",
    ),
    "bad_texture_times_colour": (TIMES_COLOUR, ("task2",), "the texture multiplied by the vertex colour"),
    "bad_texture_bgr": (
        ((TXT, "vec4 txtColor = texture2D(uSamplerTexture, texCoord).bgra;"),),
        ("task2",),
        "the texel's channels read as BGR",
    ),
    "bad_texture_tiled": (
        ((TXT, "vec4 txtColor = texture2D(uSamplerTexture, texCoord * 2.0);"),),
        ("task2",),
        "the texture looked up at twice texCoord",
    ),
    "bad_texel_as_normal": (
        ((NORMAL, "vec3 normal = nm;  // the normal map's normal"),),
        ("task3",),
        "the remapped texel used as the normal, never turned into the T, B, N frame",
    ),
    "bad_frame_transposed": (TRANSPOSED, ("task3",), "the texel multiplied by the frame from the left (transposed)"),
    "bad_normal_plus_texel": (
        ((NORMAL, "vec3 normal = normalize(N + nm);"),),
        ("task3",),
        "the texel added to N",
    ),
    "bad_tbn_missing_z": (
        ((NORMAL, "vec3 normal = normalize(T * nm.x + B * nm.y);"),),
        ("task3",),
        "the N * n'.z term left out",
    ),
    "bad_reflect_world_normal": (
        ((REFLECT, "vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normalize(world_normal.xyz));"),),
        ("task4",),
        "the reflection about the unperturbed world_normal",
    ),
    "bad_weight_schlick": (SCHLICK, ("task4",), "Schlick's (1 - V.N)^5 as the weight"),
    "bad_rotate_incident": (
        (
            (
                REFLECT + "\n    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;",
                "vec3 I = (uViewSkyboxMatrix * vec4(normalize(world_pos.xyz - uCameraPos.xyz), 0.0)).xyz;\n"
                "    vec3 r = reflect(I, normal);",
            ),
        ),
        ("task4",),
        "the skybox matrix applied to the incident vector before reflect()",
    ),
    "bad_refract": (
        ((REFLECT, "vec3 r = refract(normalize(world_pos.xyz - uCameraPos.xyz), normal, 0.66);"),),
        ("task4",),
        "refract() where reflect() belongs",
    ),
    "bad_blinn_and_texture_times_colour": (
        BLINN + TIMES_COLOUR,
        ("task1", "task2"),
        "two unlisted mistakes: Blinn-Phong (task 1) and the texture times the vertex colour (task 2)",
    ),
    "bad_transposed_and_schlick": (
        TRANSPOSED + SCHLICK,
        ("task3", "task4"),
        "two unlisted mistakes: the frame transposed (task 3) and Schlick's weight (task 4)",
    ),
    "bad_blinn_and_green_flipped": (
        BLINN + ((NORMAL, "vec3 normal = normalize(T * nm.x - B * nm.y + N * nm.z);"),),
        ("task1", "task3"),
        "an unlisted mistake (Blinn-Phong, task 1) with a listed one (green channel flipped, task 3)",
    ),
}


def entries(solution: str, edit: Callable[..., str]) -> dict[str, tuple[str, tuple[str, ...], str]]:
    """name -> (the shader's GLSL, the failing tests, what it is)."""
    return {name: (edit(solution, *edits), fails, what) for name, (edits, fails, what) in UNLISTED.items()}
