"""Issue 36: feedback that finds the formula. The search over each task's own quantities names
plausible mistakes no list of the project holds (tests/search_mistakes.py), and no sentence claims
what was not measured: an input is said unused only where a run with it moved changed nothing, a
texture is named only where moving it changes the output, the template's words only for the
template's own region, and where nothing fits the sentence says so."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vc10.exercise import formulas
from vc10.exercise.lighting import LIGHTING
from vc10.grading.behaviour import phong as phong_behaviour
from vc10.grading.behaviour import search
from vc10.grading.probes.function import phong_cases

from .conftest import graft
from .search_mistakes import _PHONG_HEAD, MISTAKES


def result(grader, task: int, body: str):
    graded = grader.grade(graft(grader, task, body))
    return next(t for t in graded.tasks if t.task == task and t.tag != "task3-js")


@pytest.fixture(scope="module")
def ours(grader):
    return {name: result(grader, task, body) for name, (task, body, _) in MISTAKES.items()}


def test_our_mistakes_cover_every_task_and_no_list_holds_them():
    assert all(sum(task == k for task, _, _ in MISTAKES.values()) >= 4 for k in (1, 2, 3, 4))
    bodies = {m.body.strip() for m in LIGHTING.mistakes}
    assert not any(body.strip() in bodies for _, body, _ in MISTAKES.values())


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_our_mistakes_fail_and_are_named_by_their_formula(ours, name):
    t = ours[name]
    assert not t.passed, t.summary
    assert MISTAKES[name][2].lower() in t.summary.lower(), t.summary
    for m in LIGHTING.mistakes:  # never the catalogue's words for a mistake not made
        assert m.hint[:30].lower() not in t.summary.lower(), (m.name, t.summary)


def test_the_report_rows_hold_the_found_formula_beside_the_exercises(ours):
    t = ours["half-Lambert diffuse"]
    assert t.formulas == [("diffuse", "0.5 * N.L + 0.5", "clamp(N.L, 0, 1)")]
    curve = ours["specular halved"].evidence[0].curve
    assert curve and all(len(p) == 4 for p in curve)
    assert max(abs(p[3] - 0.5 * p[2]) for p in curve) < 1e-2  # the found specular is half the solution's


# --- claims only from what was measured -----------------------------------------------------------


def test_task1_an_argument_is_ignored_only_where_moving_it_changes_nothing():
    c = phong_cases()
    out = formulas.phong_at(c.position, c.normal, np.zeros_like(c.camera), c.light, 50.0).astype(np.float32)
    same = phong_behaviour.Moved(camera=out.copy(), light=out.copy() + 0.1)
    said = phong_behaviour.describe(out, c, 50.0, 2e-3, 5e-3, "f", same)
    assert said is not None and "never uses its `cameraPos` argument" in said.does
    once = out.copy()
    once[7, 1] += 0.01  # one case of the moved run differs: cameraPos is used there
    said = phong_behaviour.describe(out, c, 50.0, 2e-3, 5e-3, "f", phong_behaviour.Moved(camera=once, light=once))
    assert said is None or "never uses" not in said.does


def test_task1_the_template_is_said_as_the_templates_and_only_it(grader):
    template = grader.bench.template
    body = template.source.text[template.regions[1].start : template.regions[1].end]
    t = result(grader, 1, body)
    assert t.summary.startswith("Your computeDiffuseSpecIntens is still the course template's: it returns (1, 0)")
    other = _PHONG_HEAD + "    return vec2(0.5, 0.0);\n  }\n"
    t = result(grader, 1, other)
    assert "returns (0.5, 0) on every input" in t.summary and "template" not in t.summary


def test_task1_says_honestly_where_no_expression_fits(grader):
    noise = _PHONG_HEAD + (
        "    float diffuse = clamp(dot(N, normalize(lightPos - position)), 0.0, 1.0);\n"
        "    float specular = fract(sin(dot(position + cameraPos, vec3(12.9898, 78.233, 45.164))) * 43758.5453);\n"
        "    return vec2(diffuse, specular);\n  }\n"
    )
    t = result(grader, 1, noise)
    assert "no expression of N, L, V, R, H and the arguments up to size 6 gives your specular" in t.summary
    assert any(line.startswith("Counterexample:\ninputs: ") for line in t.output)


def test_task3_an_input_is_unused_only_where_moving_it_changes_nothing(ours, grader):
    """T and B scaled are used (on the tilted texels only): never said unused (issue 36's report)."""
    for name in ("tangent and bitangent halved", "half the perturbation"):
        said = ours[name].summary
        assert "world_tang" not in said and "whatever" not in said and "depends on" not in said, said
    ignored = next(m for m in LIGHTING.mistakes if m.name == "normal map ignored")
    with pytest.MonkeyPatch.context() as mp:  # the catalogue without it: the description speaks
        mp.setattr(grader.bench, "exercise", dataclasses.replace(LIGHTING, mistakes=(ignored,)[:0]))
        t = result(grader, 3, ignored.body)
    assert "whatever the normal-map texel is" in t.summary  # measured: the texel moved, nothing changed


def test_task2_names_a_texture_only_where_moving_it_changes_the_colour(ours):
    """The texture's own colour inverted was said to be uSamplerNormalMap's (issue 36's report)."""
    for name, (task, body, _) in MISTAKES.items():
        if task == 2 and "uSamplerNormalMap" not in body:
            assert "uSamplerNormalMap" not in ours[name].summary, ours[name].summary


# --- the search itself, on values whose formula is known ------------------------------------------


def test_exponents_and_factors_are_fitted_as_written():
    x = np.linspace(0.31, 0.99, 50)[None, :]
    assert search.fit_power(x, 0.5 * x**12)[0] == 12
    assert search.fit_power(x, x**2.5)[0] == 2.5
    assert search.fit_scale(x, 0.25 * x)[0] == 0.25
    a, b = search.fit_affine(x, 1 - 0.5 * x)
    assert (a[0], b[0]) == (-0.5, 1.0)


def test_the_smallest_expression_wins_over_a_larger_one_that_fits_as_well():
    x = np.linspace(0, 1, 40)
    terms = search.Terms(["big", "small"], np.array([4, 2]), np.array([x, x]), [frozenset(), frozenset()])
    found = search.smallest(terms, lambda v: np.abs(v - x) < 1e-9)
    assert found is not None and found.text == "small" and found.size == 2


def test_the_report_puts_the_found_formula_beside_the_exercises_and_plots_it(tmp_path):
    from vc10.core.images import save_png
    from vc10.grading.report import student

    png = str(save_png(tmp_path / "sphere.png", np.zeros((8, 8, 4), np.uint8)))
    curve = [
        [a, 0.5 * np.cos(np.radians(a)) ** 50, np.cos(np.radians(a)) ** 50, 0.5 * np.cos(np.radians(a)) ** 50]
        for a in range(40)
    ]
    from vc10.grading.outcome import EvidenceRecord, Outcome, Status, TaskOutcome

    task = TaskOutcome(
        task=1,
        name="Task 1: Phong",
        max_score=25,
        tag="task1",
        summary="Your diffuse term is right, but your specular is 0.5 * clamp(R.V, 0, 1)^50, where ...",
        formulas=[("specular", "0.5 * clamp(R.V, 0, 1)^50", "clamp(R.V, 0, 1)^50")],
        evidence=[EvidenceRecord("a sphere", "sphere", png, png, (0, 0, 8, 8), curve=[tuple(p) for p in curve])],
    )
    page = student.render(
        Outcome(Status.GRADED, tasks=[task]), {"tests": [{"name": "Task 1: Phong", "score": 0, "max_score": 25}]}, "s"
    )
    assert "<td>specular</td><td>0.5 * clamp(R.V, 0, 1)^50</td><td>clamp(R.V, 0, 1)^50</td>" in page
    assert page.count('stroke="#15803d"') == len(curve)  # one green ring per case plotted


# --- the grammars grown where a plausible mistake fell outside them (tests written before) ----------


def _phong_said(diffuse, specular) -> str:
    c = phong_cases()
    out = np.stack([diffuse, specular], 1).astype(np.float32)
    said = phong_behaviour.describe(out, c, 50.0, 2e-3, 5e-3, "computeDiffuseSpecIntens")
    assert said is not None
    return said.does


def _phong_vectors():
    c = phong_cases()
    N = formulas.unit(c.normal)
    L, V = formulas.unit(c.light - c.position), formulas.unit(c.camera - c.position)
    return N, L, V


def test_task1_reflect_with_its_arguments_swapped_is_its_own_vector():
    N, L, V = _phong_vectors()
    diffuse = np.clip(formulas.dot(N, L), 0, 1)
    swapped = N - 2 * formulas.dot(N, L)[:, None] * L  # reflect(N, -L), written out
    said = _phong_said(diffuse, np.clip(formulas.dot(swapped, V), 0, 1) ** 50)
    assert "your specular is clamp(Rn.V, 0, 1)^50 (Rn = reflect(N, -L)" in said, said


def test_task1_no_fitted_reflection_is_an_empty_set_of_terms_not_a_crash():
    """Where the fitted coefficient of Rk = k (N.L) N -+ L rounds to 0 for both signs,
    fitted_reflections has no atom and must say so, not crash (np.reshape of no rows raised, and
    forms()' sign mask of no terms was a float array: either took the whole grade as "vc10's
    fault", seen on a held-out hand-in). Built so: L is perpendicular to V in every case (L.V = 0)
    and (N.L)(N.V) is +a in three cases and -a in three with one specular, so both least-squares
    k are exactly 0."""
    from vc10.grading.probes.function import PhongCases

    s = np.sqrt
    light = np.array([0.0, 1, 1]) / s(2)
    views = [np.array([1.0, -1, 1]) / s(3)] * 3 + [np.array([1.0, 1, -1]) / s(3)] * 3
    c = PhongCases(
        position=np.zeros((6, 3)),
        normal=np.tile([0.0, 0, 1], (6, 1)),
        camera=np.array(views) * 10,
        light=np.tile(light * 10, (6, 1)),
        kind=np.array(["made"] * 6, dtype=object),
    )
    N, L, V = formulas.unit(c.normal), formulas.unit(c.light), formulas.unit(c.camera)
    a = formulas.dot(N, L) * formulas.dot(N, V)
    assert np.allclose(formulas.dot(L, V), 0) and np.allclose(a, [a[0]] * 3 + [-a[0]] * 3)  # as built
    atoms, bounded = phong_behaviour.fitted_reflections(np.full(6, 0.5), c, 50.0)
    assert atoms.texts == [] and len(bounded) == 0
    terms, inside = phong_behaviour.forms(atoms, bounded)
    assert terms.texts == [] and inside.dtype == bool and len(inside) == 0


def test_task1_a_sum_of_the_exercises_two_terms_is_found_and_said_as_one():
    N, L, V = _phong_vectors()
    R = 2 * formulas.dot(N, L)[:, None] * N - L
    both = np.clip(formulas.dot(N, L), 0, 1) + np.clip(formulas.dot(R, V), 0, 1) ** 50
    said = _phong_said(both, both)
    assert said.startswith(
        "Your diffuse is clamp(N.L, 0, 1) + clamp(R.V, 0, 1)^50 (the exercise's diffuse plus its specular)"
    )
    assert "your specular is your diffuse, where" in said


def _texture_said(rgb, read=None) -> str:
    from vc10.grading.behaviour import texture as texture_behaviour
    from vc10.grading.checks import texture as texture_probe

    c = texture_probe.cases()
    out = np.concatenate([rgb, np.ones((len(rgb), 1))], 1).astype(np.float32)
    ids = texture_probe.IDS
    said = texture_behaviour.describe(out, c.uv, c.colour[:, :3], ids, texture_probe.TOLERANCE, read)
    assert said is not None
    return said.does


@pytest.mark.parametrize(("power", "words"), [(1.8, "raised to the power 1.8"), (2.0, "squared (texel * texel)")])
def test_task2_a_texel_raised_to_a_power_is_fitted(power, words):
    from vc10.grading.checks import texture as texture_probe

    c = texture_probe.cases()
    texel = np.concatenate([c.uv, np.full((len(c.uv), 1), texture_probe.BASE_ID)], 1)
    said = _texture_said(texel**power, read={"uSamplerTexture"})
    assert said.startswith("Your txtColor is uSamplerTexture looked up at texCoord, " + words), said


def _normal_said(normal) -> str:
    from vc10.grading.behaviour import normalmap as normalmap_behaviour
    from vc10.grading.checks import normalmap as normalmap_probe

    c = normalmap_probe.cases()
    out = np.concatenate([normal, np.ones((len(normal), 1))], 1).astype(np.float32)
    said = normalmap_behaviour.describe(
        out, c.T, c.B, c.N, c.texel, normalmap_probe.BASE_TEXEL, normalmap_probe.TOLERANCE
    )
    assert said is not None
    return said.does


def _frame_times(m: np.ndarray) -> np.ndarray:
    """normalize(T * m.x + B * m.y + N * m.z) with T, B, N the probe's, normalised (written out)."""
    from vc10.grading.checks import normalmap as normalmap_probe

    c = normalmap_probe.cases()
    T, B, N = (formulas.unit(v) for v in (c.T, c.B, c.N))
    return formulas.unit(T * m[:, :1] + B * m[:, 1:2] + N * m[:, 2:])


@pytest.mark.parametrize(
    ("a", "b", "words"),
    [
        (8.0, -7.0, "m = normalize(8c - 7) from the normal-map texel c (2c - 1 applied three times)"),
        (
            0.5,
            0.5,
            "m = normalize(c + 1) from the normal-map texel c ((c + 1) / 2 up to a factor: the inverse of 2c - 1",
        ),
        (3.0, -3.0, "m = normalize(c - 1) from the normal-map texel c"),
    ],
)
def test_task3_the_texel_remapped_otherwise_is_said_as_its_map(a, b, words):
    from vc10.grading.checks import normalmap as normalmap_probe

    texel = normalmap_probe.cases().texel
    said = _normal_said(_frame_times(formulas.unit(a * texel + b)))
    assert words in said and "where the exercise's m is normalize(2c - 1)" in said, said


def test_task3_a_component_wise_product_is_its_own_formula():
    from vc10.grading.checks import normalmap as normalmap_probe

    c = normalmap_probe.cases()
    nprime = formulas.unit(2 * c.texel - 1)
    said = _normal_said(formulas.unit(formulas.unit(c.T) * nprime))
    assert said.startswith("Your normal is normalize(T * n') (component by component"), said


# --- a fitted coefficient names a malformed formula (third round; tests written before the code ran) ---


def test_task1_reflect_written_out_with_coefficient_one_is_said_with_its_coefficient():
    """vec3 R = dot(N, L) * N - L; (1 where reflect() has 2)."""
    N, L, V = _phong_vectors()
    r1 = formulas.dot(N, L)[:, None] * N - L
    said = _phong_said(np.clip(formulas.dot(N, L), 0, 1), np.clip(formulas.dot(r1, V), 0, 1) ** 50)
    assert (
        "your specular is clamp(Rk.V, 0, 1)^50 (Rk = 1.0 * dot(N, L) * N - L, where R = reflect(-L, N) = "
        "2.0 * dot(N, L) * N - L), where the exercise's is clamp(R.V, 0, 1)^50"
    ) in said, said


def test_task1_reflect_written_out_with_the_sign_of_l_slipped():
    """vec3 R = 2.0 * dot(N, L) * N + L;"""
    N, L, V = _phong_vectors()
    r = 2 * formulas.dot(N, L)[:, None] * N + L
    said = _phong_said(np.clip(formulas.dot(N, L), 0, 1), np.clip(formulas.dot(r, V), 0, 1) ** 50)
    assert "(Rk = 2.0 * dot(N, L) * N + L, where R = reflect(-L, N)" in said, said


def test_task1_a_coefficient_that_changes_from_case_to_case_is_not_said_as_one():
    """R = k (N.L) N - L with k from 1 to 3 across the cases: no one coefficient, no Rk claimed."""
    N, L, V = _phong_vectors()
    k = np.linspace(1.0, 3.0, len(N))[:, None]
    r = k * formulas.dot(N, L)[:, None] * N - L
    c = phong_cases()
    out = np.stack([np.clip(formulas.dot(N, L), 0, 1), np.clip(formulas.dot(r, V), 0, 1) ** 50], 1)
    said = phong_behaviour.describe(out.astype(np.float32), c, 50.0, 2e-3, 5e-3, "computeDiffuseSpecIntens")
    assert said is None or "Rk" not in said.does, said.does


def test_task1_a_half_vector_left_unnormalised():
    """float specular = pow(clamp(dot(N, L + V), 0.0, 1.0), 50.0);"""
    N, L, V = _phong_vectors()
    said = _phong_said(np.clip(formulas.dot(N, L), 0, 1), np.clip(formulas.dot(N, L + V), 0, 1) ** 50)
    assert "your specular is clamp(N.H', 0, 1)^50 (H' = L + V, not normalised), where" in said, said


def test_task3_the_texel_decoded_on_two_channels_only():
    """vec3 nm = vec3(2.0 * t.xy - 1.0, t.z): the z channel as it comes."""
    from vc10.grading.checks import normalmap as normalmap_probe

    c = normalmap_probe.cases().texel
    m = np.concatenate([2 * c[:, :2] - 1, c[:, 2:]], 1)
    said = _normal_said(_frame_times(formulas.unit(m)))
    assert said == (
        "Your normal is normalize(T * m.x + B * m.y + N * m.z) with m = normalize(vec3(2.0 * c.x - 1.0, 2.0 * c.y - 1.0, c.z)) "
        "from the normal-map texel c: 2c - 1 on x and y only, z the texel as it is (not mapped to 2c - 1), where "
        "the exercise's m is normalize(2c - 1) on every channel."
    ), said


def test_task3_the_texel_encoded_again_on_one_channel():
    """vec3 nm = vec3(2.0 * t.x - 1.0, t.y * 0.5 + 0.5, 2.0 * t.z - 1.0);"""
    from vc10.grading.checks import normalmap as normalmap_probe

    c = normalmap_probe.cases().texel
    m = np.stack([2 * c[:, 0] - 1, 0.5 * c[:, 1] + 0.5, 2 * c[:, 2] - 1], 1)
    said = _normal_said(_frame_times(formulas.unit(m)))
    assert "m = normalize(vec3(2.0 * c.x - 1.0, 0.5 * c.y + 0.5, 2.0 * c.z - 1.0))" in said, said
    assert "2c - 1 on x and z only, y encoded again (c * 0.5 + 0.5, the inverse of 2c - 1)" in said, said


def test_task3_a_decode_alike_on_every_channel_is_not_said_per_channel():
    """(c + 1) / 2 on all three channels is the uniform remap's, said as that (not channel by channel)."""
    from vc10.grading.checks import normalmap as normalmap_probe

    c = normalmap_probe.cases().texel
    said = _normal_said(_frame_times(formulas.unit(0.5 * c + 0.5)))
    assert "on every channel" not in said and "m = normalize(c + 1)" in said, said


def test_task4_a_lookup_towards_the_camera_is_not_the_catalogues_view_vector(grader):
    """The catalogue's "view vector used as the lookup direction" looks up I (camera to surface):
    its words say the mirror shows what is behind it, like glass. A region that looks up V, the
    other way (towards the camera), did not make that mistake: its sentence must not say it, and
    the catalogue's own spelling still gets the catalogue's words."""
    head = (
        "    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);\n"
        "    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);\n"
    )
    tail = "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n"
    towards = result(grader, 4, head + "    vec3 r = (uViewSkyboxMatrix * vec4(V, 0.0)).xyz;\n" + tail)
    assert not towards.passed
    assert "like glass" not in towards.summary and "look the view vector up" not in towards.summary, towards.summary
    away = result(grader, 4, head + "    vec3 r = (uViewSkyboxMatrix * vec4(-V, 0.0)).xyz;\n" + tail)
    assert away.summary.lower().startswith("you look the view vector up in the cube map"), away.summary
