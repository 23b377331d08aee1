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
    assert s.startswith("Your reflection's weight is right, but it looks up uViewSkyboxMatrix * reflect(normal, I)")


def test_the_lookups_components_swapped_after_the_turn():
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal))[:, [0, 2, 1]])
    assert "(uViewSkyboxMatrix * reflect(I, normal)).xzy" in s and "y and z swapped" in s


def test_one_component_negated():
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal)) * [-1, 1, 1])
    assert "(uViewSkyboxMatrix * reflect(I, normal)) * vec3(-1, 1, 1)" in s


def test_turned_as_a_point():
    s = said(lambda m: turn(m, reflect(SCENE.I, SCENE.normal), 1.0))
    assert "uViewSkyboxMatrix * vec4(reflect(I, normal), 1.0)" in s and "w = 1" in s


def test_the_lights_incident_vector_reflected():
    s = said(lambda m: turn(m, reflect(SCENE.light_incident, SCENE.normal)))
    assert "reflect(normalize(world_pos - world_light), normal)" in s


def test_refract_with_its_ratio_fitted():
    def refract(i, n, eta):
        c = np.sum(n * i, axis=1, keepdims=True)
        k = 1 - eta * eta * (1 - c * c)
        return eta * i - (eta * c + np.sqrt(np.maximum(k, 0))) * n

    s = said(lambda m: turn(m, refract(SCENE.I, SCENE.normal, 0.8)))
    assert "uViewSkyboxMatrix * refract(I, normal, 0.8)" in s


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
