"""Held-out mistakes for issue 36 (feedback that searches expressions of the task's quantities).

Plausible student mistakes that neither the exercise's catalogue (vc10/exercise/lighting_mistakes.py,
MISTAKES) nor the corpus (scripts/make_corpus.py, scripts/corpus_unlisted.py) holds, in the shape
of corpus_unlisted.UNLISTED: name -> (edits of the course solution's fragment shader, the tests
that fail, what it is), plus KEYWORDS: name -> what a correct first sentence of the failing
test's feedback must contain to count as naming the mistake. A keyword tuple is read as AND over
its items; an item that is itself a tuple is an OR of alternatives; matching is case-insensitive,
and a key written ``re:PATTERN`` is a regular expression (used where a plain word would also
match a longer one: "tangent" in "bitangent", "^5" in "^50").

Kept out of the builder's sight on purpose: measure with measure.py, do not tune on these.
"""

from __future__ import annotations

import re

Edit = tuple[str, str]
Keyword = str | tuple[str, ...]

# the solution's lines the edits replace (shaders/solution.frag)
L_LINE = "vec3 L = normalize(lightPos - position);"
V_LINE = "vec3 V = normalize(cameraPos - position);"
R_LINE = "vec3 R = reflect(-L, N);"
DIFF = "float diffuse = clamp(dot(N, L), 0.0, 1.0);"
SPEC = "float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);"
RET = "return vec2(diffuse, specular);"
TXT = "vec4 txtColor = texture2D(uSamplerTexture, texCoord);"
T_LINE = "vec3 T = normalize(world_tang.xyz);"
NM = "vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);"
NORMAL = "vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);"
WEIGHT = "float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);"
REFLECT = "vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);"
ROTATE = "r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;"
LOOKUP = "vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;"

# name -> (edits of the solution, the tests that fail, what it is)
HELDOUT: dict[str, tuple[tuple[Edit, ...], tuple[str, ...], str]] = {
    # --- task 1: computeDiffuseSpecIntens -------------------------------------------------------
    "t1_specular_n_dot_v": (
        ((SPEC, "float specular = pow(clamp(dot(N, V), 0.0, 1.0), 50.0);"),),
        ("task1",),
        "the specular from N.V instead of R.V (R computed but unused)",
    ),
    "t1_reflect_arguments_swapped": (
        ((R_LINE, "vec3 R = reflect(N, -L);"),),
        ("task1",),
        "reflect()'s arguments swapped: reflect(N, -L), the normal reflected about the light vector",
    ),
    "t1_view_not_normalised": (
        ((V_LINE, "vec3 V = cameraPos - position;"),),
        ("task1",),
        "the view vector not normalised (the light vector is)",
    ),
    "t1_diffuse_abs": (
        ((DIFF, "float diffuse = abs(dot(N, L));"),),
        ("task1",),
        "the diffuse as |N.L| (abs where the clamp belongs): lit from behind as from the front",
    ),
    "t1_returned_swapped": (
        ((RET, "return vec2(specular, diffuse);"),),
        ("task1",),
        "diffuse and specular returned in the wrong order",
    ),
    "t1_summed_into_both": (
        ((RET, "return vec2(diffuse + specular);"),),
        ("task1",),
        "diffuse + specular returned in both components (vec2 of one scalar)",
    ),
    "t1_light_as_direction": (
        ((L_LINE, "vec3 L = normalize(lightPos);"),),
        ("task1",),
        "the light position used as a direction: L = normalize(lightPos), position not subtracted",
    ),
    "t1_exponent_5": (
        ((SPEC, "float specular = pow(clamp(dot(R, V), 0.0, 1.0), 5.0);"),),
        ("task1",),
        "the specular exponent typed as 5 (a zero dropped)",
    ),
    # --- task 2: the texture --------------------------------------------------------------------
    "t2_coords_halved": (
        ((TXT, "vec4 txtColor = texture2D(uSamplerTexture, texCoord * 0.5 + 0.5);"),),
        ("task2",),
        "texCoord mapped from [-1, 1] to [0, 1] (0.5 t + 0.5) as if it were a clip coordinate",
    ),
    "t2_coords_remapped": (
        ((TXT, "vec4 txtColor = texture2D(uSamplerTexture, 2.0 * texCoord - 1.0);"),),
        ("task2",),
        "the normal map's 2c - 1 applied to the texture coordinate",
    ),
    "t2_gamma_decoded": (
        ((TXT, "vec4 txtColor = pow(texture2D(uSamplerTexture, texCoord), vec4(2.2));"),),
        ("task2",),
        "the texel raised to 2.2 (an sRGB-to-linear decode the course does not do)",
    ),
    "t2_red_only": (
        ((TXT, "vec4 txtColor = texture2D(uSamplerTexture, texCoord).rrra;"),),
        ("task2",),
        "only the texel's red channel, in all three colour channels (grey)",
    ),
    "t2_mixed_with_colour": (
        ((TXT, "vec4 txtColor = mix(color, texture2D(uSamplerTexture, texCoord), 0.5);"),),
        ("task2",),
        "the texel averaged with the vertex colour (mix 0.5)",
    ),
    "t2_coords_from_position": (
        ((TXT, "vec4 txtColor = texture2D(uSamplerTexture, world_pos.xy);"),),
        ("task2",),
        "the texture looked up at the fragment's position world_pos.xy instead of texCoord",
    ),
    "t2_texel_squared": (
        ((TXT, TXT + "\n    txtColor = txtColor * txtColor;"),),
        ("task2",),
        "the texel multiplied by itself (squared) on a second line",
    ),
    # --- task 3: normal mapping (the shader's half) ---------------------------------------------
    "t3_remapped_twice": (
        (
            (
                NM,
                (
                    "vec3 nm = 2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0;\n"
                    "    nm = normalize(2.0 * nm - 1.0);"
                ),
            ),
        ),
        ("task3",),
        "the texel mapped to 2c - 1 twice (2(2c - 1) - 1 = 4c - 3)",
    ),
    "t3_encoded_not_decoded": (
        ((NM, "vec3 nm = normalize(texture2D(uSamplerNormalMap, texCoord).xyz * 0.5 + 0.5);"),),
        ("task3",),
        "the texel mapped by 0.5 c + 0.5 (the encoding) instead of 2c - 1 (the decoding)",
    ),
    "t3_remap_misparenthesised": (
        ((NM, "vec3 nm = normalize(2.0 * (texture2D(uSamplerNormalMap, texCoord).xyz - 1.0));"),),
        ("task3",),
        "the remap's parentheses misplaced: 2(c - 1) instead of 2c - 1",
    ),
    "t3_no_tangent_term": (
        ((NORMAL, "vec3 normal = normalize(B * nm.y + N * nm.z);"),),
        ("task3",),
        "the T * n'.x term left out: the normal never uses the tangent",
    ),
    "t3_bitangent_from_cross": (
        (("vec3 B = normalize(world_bitang.xyz);", "vec3 B = normalize(cross(N, T));"),),
        ("task3",),
        "B computed as cross(N, T), the textbook's, instead of read from the world_bitang varying",
    ),
    "t3_componentwise_product": (
        ((NORMAL, "vec3 normal = normalize(N * nm);"),),
        ("task3",),
        "the normal multiplied component-wise by the texel (N * n'), no frame",
    ),
    "t3_normal_map_flipped_v": (
        (
            (
                NM,
                (
                    "vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, vec2(texCoord.x, 1.0 - texCoord.y)).xyz"
                    " - 1.0);"
                ),
            ),
        ),
        ("task3",),
        "the normal map looked up at (u, 1 - v)",
    ),
    "t3_tangent_copy_paste": (
        ((T_LINE, "vec3 T = normalize(world_bitang.xyz);"),),
        ("task3",),
        "T copied from world_bitang (copy-paste): the bitangent stands in for the tangent",
    ),
    # --- task 4: reflection mapping -------------------------------------------------------------
    "t4_reflect_arguments_swapped": (
        ((REFLECT, "vec3 r = reflect(normal, normalize(world_pos.xyz - uCameraPos.xyz));"),),
        ("task4",),
        "reflect()'s arguments swapped: the normal reflected about the incident vector",
    ),
    "t4_weight_squared": (
        ((WEIGHT, WEIGHT + "\n    k = k * k;"),),
        ("task4",),
        "the weight squared on a second line: (1 - V.N)^2",
    ),
    "t4_rotated_as_point": (
        ((ROTATE, "r = (uViewSkyboxMatrix * vec4(r, 1.0)).xyz;"),),
        ("task4",),
        "the reflected direction rotated as a point (w = 1): the skybox matrix's translation added",
    ),
    "t4_reflects_light": (
        ((REFLECT, "vec3 r = reflect(normalize(world_pos.xyz - world_light.xyz), normal);"),),
        ("task4",),
        "the light's incident vector reflected instead of the view's (world_light for the camera)",
    ),
    "t4_weight_extra_08": (
        ((LOOKUP, "vec4 colReflected = 0.8 * textureCube(uSamplerEnvMap, r) * k;"),),
        ("task4",),
        "the reflection weighted by the template's 0.8 a second time",
    ),
    "t4_lookup_z_up": (
        ((LOOKUP, "vec4 colReflected = textureCube(uSamplerEnvMap, r.xzy) * k;"),),
        ("task4",),
        "the lookup direction's y and z swapped (r.xzy, 'the mesh is z-up')",
    ),
    "t4_weight_world_normal": (
        ((WEIGHT, "float k = 1.0 - clamp(dot(V, normalize(world_normal.xyz)), 0.0, 1.0);"),),
        ("task4",),
        "the weight from the unperturbed world_normal (the reflection uses the mapped normal)",
    ),
}

# name -> what a correct first sentence must contain (AND of items; a tuple item is an OR)
KEYWORDS: dict[str, tuple[Keyword, ...]] = {
    "t1_specular_n_dot_v": (("N.V", "dot(N, V)", "N·V", "normal and the view", "V.N"),),
    "t1_reflect_arguments_swapped": (
        ("reflect(N, -L)", "reflect(N,-L)", "arguments", "swapped", "N - 2(N.L)", "N - 2 (N.L)", "N - 2*(N.L)"),
    ),
    "t1_view_not_normalised": (
        ("view", r"re:\bV\b"),
        ("not normalised", "not normalized", "not unit", "unnormalised", "unnormalized"),
    ),
    "t1_diffuse_abs": (("abs", "|N.L|", "absolute"),),
    "t1_returned_swapped": (
        (
            "swapped",
            "exchanged",
            "other way round",
            "wrong order",
            "way round",
            "(specular, diffuse)",
            "the other order",
            "vec2(specular, diffuse)",
            "diffuse is (R.V)",
            "diffuse is clamp(R.V",
        ),
    ),
    "t1_summed_into_both": (("diffuse + specular", "specular + diffuse", "sum", "added", "plus"),),
    "t1_light_as_direction": (
        ("normalize(lightPos)", "lightPos as a direction", "light position as a direction", "without position"),
    ),
    "t1_exponent_5": (r"re:(\^|exponent (of )?|power (of )?|, ?)5(\.0*)?(?![\d.]*\d)",),
    "t2_coords_halved": (("0.5", "/ 2", "/2", "half"),),
    "t2_coords_remapped": (("2u - 1", "2 u - 1", "2*u - 1", "2 * u - 1", "2texCoord", "2 * texCoord", "2c - 1"),),
    "t2_gamma_decoded": (("2.2", "gamma", "srgb"),),
    "t2_red_only": ((".rrr", "red channel", "its red", "only red", "red only", "red in all", "r channel"),),
    "t2_mixed_with_colour": (("color", "colour"), ("mix", "average", "half", "0.5", "/ 2")),
    "t2_coords_from_position": (("world_pos", "position"),),
    "t2_texel_squared": (("squared", "^2", "square", "times itself", "txtColor * txtColor", "c * c"),),
    "t3_remapped_twice": (("twice", "4c - 3", "4 * c - 3", "4c-3", "2(2c - 1) - 1", "again"),),
    "t3_encoded_not_decoded": (
        ("0.5c", "0.5 c", "0.5 * c", "c * 0.5", "c / 2", "c/2", "(c + 1) / 2", "inverse", "encod"),
    ),
    "t3_remap_misparenthesised": (("2(c - 1)", "2 * (c - 1)", "c - 1", "2c - 2", "2 * c - 2", "parenthes"),),
    "t3_no_tangent_term": (
        ("B * n'.y + N * n'.z", "world_tang", r"re:\btangent", "T * n'.x", "T term", "without T", "no T"),
    ),
    "t3_bitangent_from_cross": (("cross", "world_bitang", r"re:\bbitangent"),),
    "t3_componentwise_product": (("N * n'", "component", "N * nm", "times n'", "N times", "elementwise"),),
    "t3_normal_map_flipped_v": (("1 - v", "1-v", "1.0 - texCoord.y", "flipped vertically", "upside down"),),
    "t3_tangent_copy_paste": (("world_tang", "B * n'.x", "T = B", "T is B", r"re:\btangent", "bitangent twice"),),
    "t4_reflect_arguments_swapped": (
        ("reflect(normal,", "reflect(N,", "reflect(N',", "arguments", "swapped", "wrong order", "the other order"),
    ),
    "t4_weight_squared": (("squared", "^2", "k * k", "square"),),
    "t4_rotated_as_point": (("w = 1", "w=1", "vec4(r, 1", "as a point", "translation", "translated"),),
    "t4_reflects_light": (("light", "world_light"),),
    "t4_weight_extra_08": (("0.8", "0.64"),),
    "t4_lookup_z_up": (("xzy", "y and z", "z and y", "swapped"),),
    "t4_weight_world_normal": (("world_normal", "unperturbed", "geometric normal", "not the mapped"),),
}

assert set(KEYWORDS) == set(HELDOUT), set(KEYWORDS) ^ set(HELDOUT)


def _holds(sentence: str, key: str) -> bool:
    """A plain key: a case-insensitive substring; ``re:PATTERN``: a case-insensitive regex search."""
    if key.startswith("re:"):
        return re.search(key[3:], sentence, re.IGNORECASE) is not None
    return key.lower() in sentence.lower()


def named(sentence: str, keywords: tuple[Keyword, ...]) -> bool:
    """Whether ``sentence`` holds every keyword item (an item that is a tuple: any of them)."""
    return all(any(_holds(sentence, k) for k in ((item,) if isinstance(item, str) else item)) for item in keywords)
