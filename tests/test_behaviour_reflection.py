"""Task 4's lookup direction found by a search over the exercise's own quantities (issue 36):
the incident vectors (from the camera, from world_light), ``normal``, ``world_normal``,
reflect() and refract(), uViewSkyboxMatrix applied as a direction, as a point, twice, as its
transpose or not at all, and the components swapped or negated. These run the behaviour on
outputs computed here in float64 from a formula written out independently (no GL), so each
expected sentence is checked against a formula the search did not produce; the extremes (the
student's NaN, a zero direction, grazing V.N = 0) and the claims of use (only from a moved run)
are here too."""

from __future__ import annotations

import numpy as np
import pytest

from vc10.exercise import formulas
from vc10.grading.behaviour import reflection as behaviour
from vc10.grading.checks import reflection as probe

unit = formulas.unit
CASES = probe.cases()
MATS = probe.skybox_matrices()
SCENE = probe.scene(CASES)
TOL = probe.WEIGHT


def turn(m: np.ndarray, v: np.ndarray, w: float = 0.0) -> np.ndarray:
    """(uViewSkyboxMatrix * vec4(v, w)).xyz with m row-major, as GLSL's column vector product."""
    h = np.concatenate([v, np.full((len(v), 1), w)], 1)
    return (h @ m.astype(np.float64).T)[:, :3]


def reflect(i: np.ndarray, n: np.ndarray) -> np.ndarray:
    return i - 2 * np.sum(n * i, axis=1, keepdims=True) * n


def weight(scene=SCENE) -> np.ndarray:
    V = -scene.I
    return 1 - np.clip(np.sum(V * scene.normal, axis=1), 0, 1)


def runs(direction, k=None, scene=SCENE) -> dict[str, np.ndarray]:
    """colReflected per skybox as the probe's direction cube returns it: k times the unit
    direction ``direction(m)`` (alpha k)."""
    k = weight(scene) if k is None else k
    out = {}
    for label, m in MATS.items():
        d = unit(direction(m))
        out[label] = np.concatenate([d * k[:, None], k[:, None]], 1).astype(np.float32)
    return out


def said(direction, k=None, scene=SCENE, moved=None) -> str:
    b = behaviour.describe(runs(direction, k, scene), scene, TOL, moved)
    assert b is not None
    return b.does


# --- the grammar: each found formula, in the exercise's words ---------------------------------


def test_the_right_region_is_not_described():
    assert behaviour.describe(runs(lambda m: turn(m, reflect(SCENE.I, SCENE.normal))), SCENE, TOL) is None


def test_reflect_with_its_arguments_swapped():
    s = said(lambda m: turn(m, reflect(SCENE.normal, SCENE.I)))
    assert s.startswith(
        "Your reflection's weight is right, but it looks up (uViewSkyboxMatrix * vec4(reflect(normal, I), 0.0)).xyz"
    )


def test_the_lookups_components_swapped_after_the_turn():
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal))[:, [0, 2, 1]])
    assert "(uViewSkyboxMatrix * vec4(reflect(I, normal), 0.0)).xzy" in s and "y and z swapped" in s


def test_one_component_negated():
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal)) * [-1, 1, 1])
    assert "(uViewSkyboxMatrix * vec4(reflect(I, normal), 0.0)).xyz * vec3(-1, 1, 1)" in s


def test_turned_as_a_point():
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal), 1.0))
    assert "(uViewSkyboxMatrix * vec4(reflect(I, normal), 1.0)).xyz" in s and "w = 1" in s


def test_the_lights_incident_vector_reflected():
    s = said(lambda m: turn(m, reflect(SCENE.light_incident, SCENE.normal)))
    assert "reflect(normalize(world_pos.xyz - world_light.xyz), normal)" in s


def test_refract_with_its_ratio_fitted():
    def refract(i, n, eta):
        c = np.sum(n * i, axis=1, keepdims=True)
        k = 1 - eta * eta * (1 - c * c)
        return eta * i - (eta * c + np.sqrt(np.maximum(k, 0))) * n

    s = said(lambda m: turn(m, refract(SCENE.I, SCENE.normal, 0.8)))
    assert "(uViewSkyboxMatrix * vec4(refract(I, normal, 0.8), 0.0)).xyz" in s


def test_a_wrong_weight_and_a_wrong_direction_are_both_said():
    s = said(lambda m: turn(m, reflect(SCENE.normal, SCENE.I)), k=np.ones(len(SCENE.I)))
    assert "reflect(normal, I)" in s and "1 (no weight)" in s


# --- what the catalogue's shapes are called when the catalogue lacks them ----------------------


@pytest.mark.parametrize(
    ("direction", "words"),
    [
        (lambda m: turn(m, reflect(-SCENE.I, SCENE.normal)), "mirror direction reversed"),
        (lambda m: turn(m, turn(m, reflect(SCENE.I, SCENE.normal))), "turned by uViewSkyboxMatrix twice"),
        (lambda m: turn(m.T, reflect(SCENE.I, SCENE.normal)), "inverse (the transpose) of uViewSkyboxMatrix"),
        (lambda m: turn(m, SCENE.normal), "the normal itself"),
        (lambda m: turn(m, SCENE.I), "the view direction"),
        (lambda m: turn(m, reflect(SCENE.I, SCENE.world_normal)), "the mirror direction about world_normal"),
        (lambda m: reflect(turn(m, SCENE.I), SCENE.normal), "uViewSkyboxMatrix turning the incident vector"),
    ],
)
def test_catalogue_shapes_keep_their_words(direction, words):
    assert words in said(direction)


# --- claims of use: only from a run that moved the input --------------------------------------


def test_not_turned_is_said_only_where_every_skybox_gives_the_same_lookup():
    plain = said(lambda m: reflect(SCENE.I, SCENE.normal))
    assert "not turned by uViewSkyboxMatrix" in plain
    # nearly the same, but the skybox moves it by more than float tolerance (within the fit's angle)
    nudged = said(lambda m: reflect(SCENE.I, SCENE.normal) + 1e-3 * m[0, :3])
    assert "reflect(I, normal)" in nudged and "not turned" not in nudged


def test_never_uses_normal_only_where_moving_the_texel_changes_nothing():
    direction = lambda m: turn(m, reflect(SCENE.I, SCENE.world_normal))  # noqa: E731
    first = runs(direction)[next(iter(MATS))]
    same = said(direction, moved={"the normal-map texel": first.copy()})
    assert "moving the normal-map texel changes nothing" in same
    changed = first.copy()
    changed[3, 0] += 0.01
    other = said(direction, moved={"the normal-map texel": changed})
    assert "world_normal" in other and "changes nothing" not in other
    unmeasured = said(direction)
    assert "changes nothing" not in unmeasured and "never uses" not in unmeasured


def test_a_zero_colreflected_claims_no_input_unused():
    zero = {label: np.zeros((len(SCENE.I), 4), np.float32) for label in MATS}
    b = behaviour.describe(zero, SCENE, TOL)
    # stated here, not read from feedback: it claims nothing about which input goes unused
    assert b is not None and b.does == (
        "Your colReflected is 0 on every input the probe tried: no reflection reaches the picture."
    )


def test_a_weight_from_the_incident_vector_clamped_to_zero_is_described_not_a_crash():
    """k = 1 - clamp(I.normal, 0, 1) (I where V belongs): I.normal <= 0 on every face the camera
    sees, so k is 1 there, and V.N's power fitted where 1 - V.N is 1 was -inf (reviewer's find:
    round(-inf) raised OverflowError, vc10's own error: the whole grade 0, exit 3)."""
    k = 1 - np.clip(np.sum(SCENE.I * SCENE.normal, axis=1), 0, 1)
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal)), k=k)
    assert "weight" in s


# --- the extremes ---------------------------------------------------------------------------------


def test_nan_on_a_few_cases_still_finds_the_formula_and_nan_everywhere_says_none():
    r = runs(lambda m: turn(m, reflect(SCENE.normal, SCENE.I)))
    for out in r.values():
        out[:6] = np.nan
    b = behaviour.describe(r, SCENE, TOL)
    assert b is not None and "reflect(normal, I)" in b.does
    nan = {label: np.full((len(SCENE.I), 4), np.nan, np.float32) for label in MATS}
    assert behaviour.describe(nan, SCENE, TOL) is None


def test_a_zero_direction_on_some_cases_is_undefined_there_not_a_mismatch():
    """normalize(0) or refract() past the critical angle: textureCube's direction is undefined,
    so what the cube returns there neither confirms nor refutes a formula."""
    r = runs(lambda m: turn(m, reflect(SCENE.normal, SCENE.I)))
    for out in r.values():
        out[:10, :3] = 0.0
    b = behaviour.describe(r, SCENE, TOL)
    assert b is not None and "reflect(normal, I)" in b.does


def test_grazing_view_where_v_dot_n_is_zero():
    """V.N = 0 on a fifth of the cases: reflect(I, normal) is I there and the weight is 1; the right
    region stays undescribed, a swapped reflect() is still found, and nothing is NaN."""
    c = CASES
    V = unit(c.camera - c.position)
    n = c.normal.copy()
    graze = np.arange(len(n)) % 5 == 0
    side = unit(np.cross(V[graze], [0.3, 0.5, 0.8]))
    n[graze] = side  # exactly perpendicular to V
    scene = behaviour.Scene(SCENE.I, n, n.copy(), SCENE.light_incident, MATS)
    assert np.abs(np.sum(V[graze] * n[graze], axis=1)).max() < 1e-12
    with np.errstate(all="raise"):
        right = behaviour.describe(runs(lambda m: turn(m, reflect(scene.I, n)), scene=scene), scene, TOL)
    assert right is None
    s = said(lambda m: turn(m, reflect(n, scene.I)), scene=scene)
    assert "reflect(normal, I)" in s


def test_nothing_of_the_grammar_fits_is_said_honestly():
    rng = np.random.default_rng(1)
    noise = rng.normal(size=(len(SCENE.I), 3))
    s = said(lambda m: noise)
    assert s.startswith("Your lookup direction is none the search builds from I, V, normal")


# --- the mirror law with a coefficient of the student's own (third round) -------------------------
# Each direction is written out here from the student's GLSL; the expected words are stated here.


def mirror(y: np.ndarray, x: np.ndarray, n: np.ndarray, k: float) -> np.ndarray:
    """y - k dot(n, x) n, as the student's GLSL line computes it."""
    return y - k * np.sum(n * x, axis=1, keepdims=True) * n


def claims_a_mirror_law(s: str) -> bool:
    """The sentence says a fitted mirror law (a dot() of the region's normals in the formula)."""
    return "* dot(normal, " in s or "* dot(world_normal.xyz, " in s


RIGHT_WORDS = "where the exercise's looks up (uViewSkyboxMatrix * vec4(reflect(I, normal), 0.0)).xyz."


def test_the_mirror_law_with_coefficient_one():
    """vec3 r = I - dot(normal, I) * normal; r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;"""
    s = said(lambda m: turn(m, mirror(SCENE.I, SCENE.I, SCENE.normal, 1.0)))
    assert s == (
        "Your reflection's weight is right, but it looks up (uViewSkyboxMatrix * vec4(I - 1.0 * dot(normal, I) * "
        "normal, 0.0)).xyz (the mirror law reflect(I, normal) = I - 2.0 * dot(normal, I) * normal with 1.0 where "
        "it has 2.0: I with its part along the normal removed, not reversed (a direction along the surface)), "
        + RIGHT_WORDS
    ), s


def test_the_mirror_law_with_the_view_vector_in_the_dot():
    """vec3 r = I - 2.0 * dot(normal, V) * normal (V = -I): I + 2 (N.I) N."""
    V = -SCENE.I
    s = said(lambda m: turn(m, mirror(SCENE.I, V, SCENE.normal, 2.0)))
    assert "looks up (uViewSkyboxMatrix * vec4(I - 2.0 * dot(normal, V) * normal, 0.0)).xyz" in s, s
    # I + 2.0 * dot(normal, I) * normal is the same vector: the words give both spellings
    assert "with V in dot() where it has I (the same as I + 2.0 * dot(normal, I) * normal)" in s, s


def test_the_mirror_law_about_world_normal_with_its_own_coefficient_and_no_turn():
    n0 = SCENE.world_normal
    s = said(lambda m: mirror(SCENE.I, SCENE.I, n0, 1.5))
    assert "looks up I - 1.5 * dot(world_normal.xyz, I) * world_normal.xyz (the mirror law" in s, s
    assert "1.5 where it has 2.0 and world_normal.xyz where it has normal" in s, s
    assert "not turned by uViewSkyboxMatrix" in s, s  # measured: the three skyboxes give the same lookup


def test_the_mirror_law_with_a_coefficient_turned_as_a_point():
    """(uViewSkyboxMatrix * vec4(I - dot(normal, I) * normal, 1.0)).xyz: here the length counts."""
    s = said(lambda m: turn(m, mirror(SCENE.I, SCENE.I, SCENE.normal, 1.0), 1.0))
    assert "looks up (uViewSkyboxMatrix * vec4(I - 1.0 * dot(normal, I) * normal, 1.0)).xyz" in s, s
    assert "w = 1" in s, s


def test_a_mirror_law_that_explains_too_few_cases_is_not_said():
    """I - dot(normal, I) * normal on 90 % of the cases, another direction on the rest: under 95 %."""
    rng = np.random.default_rng(7)
    other = rng.normal(size=SCENE.I.shape)
    odd = np.arange(len(SCENE.I)) % 10 == 0
    s = said(lambda m: turn(m, np.where(odd[:, None], other, mirror(SCENE.I, SCENE.I, SCENE.normal, 1.0))))
    assert not claims_a_mirror_law(s) and s.startswith("Your lookup direction is none the search builds"), s


def test_a_coefficient_that_changes_from_case_to_case_is_not_said_as_one():
    """reflect(I, n') with n' = s * normal, s from 0.7 to 1.3 per case (a normal left unnormalised):
    I - 2 s^2 (n.I) n has no one coefficient."""
    s2 = np.linspace(0.7, 1.3, len(SCENE.I))[:, None] ** 2
    out = SCENE.I - 2 * s2 * np.sum(SCENE.normal * SCENE.I, axis=1, keepdims=True) * SCENE.normal
    s = said(lambda m: turn(m, out))
    assert not claims_a_mirror_law(s), s


def test_a_simpler_expression_is_said_as_itself_not_as_a_mirror_law():
    """k = 0 is I itself, b = 0 the normal alone, k = 2 with -I reflect(V, normal): the grammar's."""
    assert not claims_a_mirror_law(said(lambda m: turn(m, SCENE.I)))
    assert not claims_a_mirror_law(said(lambda m: turn(m, SCENE.normal)))
    reversed_ = said(lambda m: turn(m, mirror(-SCENE.I, -SCENE.I, SCENE.normal, 2.0)))
    assert "vec4(reflect(V, normal), 0.0)).xyz (the mirror direction reversed" in reversed_, reversed_


def test_the_incident_vector_turned_before_reflect_and_the_result_turned_again():
    """vec3 r = reflect((uViewSkyboxMatrix * vec4(I, 0.0)).xyz, normal); r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;"""
    s = said(lambda m: turn(m, reflect(turn(m, SCENE.I), SCENE.normal)))
    assert (
        "looks up (uViewSkyboxMatrix * vec4(reflect((uViewSkyboxMatrix * vec4(I, 0.0)).xyz, normal), 0.0)).xyz "
        "(with uViewSkyboxMatrix turning the incident vector before reflect() as well as the result)"
    ) in s, s


def test_the_normal_turned_before_reflect():
    """vec3 r = reflect(I, (uViewSkyboxMatrix * vec4(normal, 0.0)).xyz);"""
    s = said(lambda m: reflect(SCENE.I, turn(m, SCENE.normal)))
    assert (
        "looks up reflect(I, (uViewSkyboxMatrix * vec4(normal, 0.0)).xyz) (with uViewSkyboxMatrix turning the "
        "normal before reflect() instead of the result)"
    ) in s, s


# --- the words are GLSL a student can paste ------------------------------------------------------


@pytest.mark.parametrize(
    "direction",
    [
        lambda m: turn(m, reflect(SCENE.normal, SCENE.I)),
        lambda m: turn(m, reflect(SCENE.I, SCENE.normal))[:, [0, 2, 1]] * [1, -1, 1],
        lambda m: turn(m, reflect(SCENE.I, SCENE.normal)[:, [2, 1, 0]]),
        lambda m: turn(m, reflect(SCENE.I, SCENE.normal), 1.0),
        lambda m: turn(m, turn(m, reflect(SCENE.I, SCENE.world_normal))),
        lambda m: turn(m.T, reflect(SCENE.light_incident, SCENE.normal)),
        lambda m: reflect(turn(m, SCENE.I), SCENE.normal),
        lambda m: -turn(m, reflect(SCENE.I, SCENE.normal)),
        lambda m: turn(m, mirror(SCENE.I, -SCENE.I, SCENE.normal, 2.0)),
        lambda m: turn(m, mirror(SCENE.I, SCENE.I, SCENE.normal, 1.0), 1.0),
        lambda m: turn(m, reflect(turn(m, SCENE.I), SCENE.normal)),
        lambda m: turn(m, reflect(SCENE.I, turn(m, SCENE.normal))),
    ],
)
def test_each_lookup_formula_compiles_as_glsl_es_100(direction):
    """The formula between "looks up " and its gloss, pasted into a fragment shader that declares
    what the region has (I, V, normal, the varyings, uViewSkyboxMatrix), compiles with glslangValidator."""
    import re

    from vc10.core.shaders import ShaderSource
    from vc10.grading.webgl import check_webgl1

    s = said(direction)
    looks = re.search(r"looks up (.+?), (where the exercise's|weighted by)", s)
    assert looks is not None, s
    formula = _without_gloss(looks.group(1))
    text = (
        "precision highp float;\nuniform mat4 uViewSkyboxMatrix;\nuniform vec4 uCameraPos;\n"
        "varying vec4 world_pos;\nvarying vec4 world_normal;\nvarying vec4 world_light;\n"
        "void main() {\n  vec3 normal = normalize(world_normal.xyz);\n"
        "  vec3 I = normalize(world_pos.xyz - uCameraPos.xyz);\n  vec3 V = -I;\n"
        f"  vec3 r = {formula};\n  gl_FragColor = vec4(r, 1.0);\n}}\n"
    )
    verdict = check_webgl1(ShaderSource(text, "lookup.frag"))
    assert "glslangValidator (GLSL ES 1.00)" in verdict.checks  # the compiler itself ran
    assert not verdict.findings, (formula, verdict.findings)


def _without_gloss(text: str) -> str:
    """``text`` less a last bracketed group that follows a space (the gloss after the formula)."""
    if not text.endswith(")"):
        return text
    depth = 0
    for i in range(len(text) - 1, -1, -1):
        depth += {")": 1, "(": -1}.get(text[i], 0)
        if depth == 0:
            return text[: i - 1] if i > 0 and text[i - 1] == " " else text
    return text


def test_a_weight_from_the_view_vector_left_unnormalised():
    """vec3 V = uCameraPos.xyz - world_pos.xyz; float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);
    (the lookup reflect(-V, normal) keeps its direction: only the weight shows the slip)."""
    assert SCENE.distance is not None
    far = np.linalg.norm(CASES.position - CASES.camera, axis=1) * np.sum(-SCENE.I * SCENE.normal, axis=1)
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal)), k=1 - np.clip(far, 0, 1))
    assert s == (
        "Your reflection looks up the right direction, but weights it by 1 - clamp(V'.normal, 0, 1) (V' = "
        "uCameraPos.xyz - world_pos.xyz, not normalised), where the exercise's weight is 1 - clamp(V.normal, 0, 1)."
    ), s
    import dataclasses

    unknown = dataclasses.replace(SCENE, distance=None)  # the distance not known: V' is never said
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal)), k=1 - np.clip(far, 0, 1), scene=unknown)
    assert "V'" not in s, s
