"""Feedback for mistakes the catalogue does not hold (issue 28): each known mistake graded with
itself left out of the catalogue must still be described by what the region computes, and no
sentence may name a mistake the student did not make."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from vc10.exercise.lighting import LIGHTING

from .conftest import HALVES, graft

# A few words per mistake that its description must hold once the catalogue no longer knows it.
DESCRIBED = {
    "specular mirrored (R or V reversed)": "your specular is clamp(-R.V, 0, 1)^50",
    "light vector not normalised": "not normalised",
    "light vector reversed": "your diffuse is clamp(-N.L, 0, 1)",
    "camera position ignored": "`cameraPos`",
    "diffuse not clamped": "your diffuse is N.L, where the exercise's is clamp(N.L, 0, 1)",
    "pow of a negative base": "where R.V < 0",
    "texture flipped in v": "at (u, 1 - v)",
    "u and v swapped": "at (v, u)",
    "vertex colour kept": "is the vertex colour",
    "texture flipped in u": "at (1 - u, v)",
    "normal map sampled for the colour": "is uSamplerNormalMap looked up at texCoord",
    "normal map ignored": "the normal map has no effect",
    "texel not mapped to [-1, 1]": "not mapped to 2c - 1",
    "T and B swapped": "normalize(B * n'.x + T * n'.y + N * n'.z)",
    "green channel flipped": "normalize(T * n'.x - B * n'.y + N * n'.z)",
    "red channel flipped": "normalize(-T * n'.x + B * n'.y + N * n'.z)",
    "normal not normalised": "not normalised",
    "frame not normalised": "not normalised",
    "frame built from the wrong vectors": "normalize(T * n'.x + N * n'.y + B * n'.z)",
    "normal map sampled from uSamplerTexture": "uSamplerTexture",
    "incident vector reversed": "mirror direction reversed",
    "skybox rotation ignored": "not turned by uViewSkyboxMatrix",
    "skybox rotation applied twice": "turned by uViewSkyboxMatrix twice",
    "skybox rotation inverted": "inverse (the transpose) of uViewSkyboxMatrix",
    "normal used as the lookup direction": "the normal itself",
    "view vector used as the lookup direction": "the view direction",
    "reflection weight inverted": "weights it by clamp(V.normal, 0, 1)",
    "no reflection": "0 on every input",
    "no Fresnel-like factor": "weights it by 1 (no weight)",
}
# Mistakes the course's renders cannot see (the mesh's frames are nearly orthonormal): the test
# is credited and the probe's sentence goes to the course staff's note.
UNSEEN_BY_RENDERS = {"normal not normalised", "frame not normalised"}


def test_every_catalogue_mistake_has_its_words():
    assert set(DESCRIBED) == {m.name for m in LIGHTING.mistakes}


def leave_one_out(grader, mistake, monkeypatch):
    """The task's result for ``mistake`` graded by an exercise whose catalogue lacks it."""
    fewer = dataclasses.replace(LIGHTING, mistakes=tuple(m for m in LIGHTING.mistakes if m is not mistake))
    monkeypatch.setattr(grader.bench, "exercise", fewer)
    result = grader.grade(graft(grader, mistake.task, mistake.body))
    return next(t for t in result.tasks if t.task == mistake.task and t.tag != "task3-js")


@pytest.fixture(scope="module")
def left_out(grader, half):
    """Every other mistake of the catalogue (``half``: the tests run once per half, each half on
    one xdist worker), left out in turn."""
    out = {}
    with pytest.MonkeyPatch.context() as mp:
        for m in LIGHTING.mistakes[HALVES.index(half) :: len(HALVES)]:
            out[m.name] = leave_one_out(grader, m, mp)
    return out


def _said(t) -> str:
    """The first sentence, or for a test the renders credit, the probe's note to the staff."""
    return t.summary if not t.passed else " ".join(t.output)


@pytest.mark.parametrize("half", HALVES, scope="module")
def test_leave_one_out_describes_every_mistake(left_out, half):
    described = [n for n, t in left_out.items() if DESCRIBED[n].lower() in _said(t).lower()]
    missed = {n: _said(left_out[n]) for n in left_out if n not in described}
    assert len(described) == len(left_out), missed


@pytest.mark.parametrize("half", HALVES, scope="module")
def test_leave_one_out_never_names_another_mistake(left_out, half):
    for name, t in left_out.items():
        for other in LIGHTING.mistakes:
            if other.name != name:
                assert other.hint[:30].lower() not in _said(t).lower(), (name, other.name, _said(t))


@pytest.mark.parametrize("half", HALVES, scope="module")
def test_leave_one_out_keeps_the_verdict(left_out, half):
    for name, t in left_out.items():
        assert t.passed == (name in UNSEEN_BY_RENDERS), (name, t.summary)


# The corpus' mistakes the catalogue does not list (scripts/corpus_unlisted.py): the words their
# first sentence must hold, per failing test.
CORPUS = Path(__file__).resolve().parent / "submissions"
UNLISTED = {
    "bad_blinn_phong": {"task1": "your specular is clamp(N.H, 0, 1)^50 (H = normalize(L + V))"},
    "bad_diffuse_from_view": {"task1": "your diffuse is clamp(N.V, 0, 1)"},
    "bad_specular_times_diffuse": {"task1": "your specular is your diffuse * clamp(R.V, 0, 1)^50"},
    "bad_light_from_varying": {"task1": "never uses its `lightPos` argument"},
    "bad_specular_no_pow": {"task1": "your specular is clamp(R.V, 0, 1), where"},
    "bad_texture_times_colour": {"task2": "at texCoord, times the vertex colour `color`"},
    "bad_texture_bgr": {"task2": "at texCoord, with its channels in the order .bgr"},
    "bad_texture_tiled": {"task2": "looked up at (2u, 2v)"},
    "bad_texel_as_normal": {"task3": "never turned into the surface's T, B, N frame"},
    "bad_frame_transposed": {"task3": "transpose(mat3(T, B, N)) * n'"},
    "bad_normal_plus_texel": {"task3": "normalize(N + n')"},
    "bad_tbn_missing_z": {"task3": "normalize(T * n'.x + B * n'.y), with"},
    "bad_reflect_world_normal": {"task4": "the mirror direction about world_normal"},
    "bad_weight_schlick": {"task4": "weights it by (1 - clamp(V.normal, 0, 1))^5"},
    "bad_rotate_incident": {"task4": "uViewSkyboxMatrix turning the incident vector"},
    "bad_refract": {"task4": "looks up (uViewSkyboxMatrix * vec4(refract(I, normal, 0.66), 0.0)).xyz"},
    "bad_blinn_and_texture_times_colour": {"task1": "clamp(N.H, 0, 1)^50", "task2": "times the vertex colour"},
    "bad_transposed_and_schlick": {"task3": "transpose(mat3(T, B, N))", "task4": "(1 - clamp(V.normal, 0, 1))^5"},
    "bad_blinn_and_green_flipped": {"task1": "clamp(N.H, 0, 1)^50", "task3": "green channel has the wrong sign"},
}


def test_at_least_15_unlisted_mistakes_in_the_corpus():
    expected = json.loads((CORPUS / "expected.json").read_text())
    assert set(UNLISTED) <= set(expected) and len(UNLISTED) >= 15
    for name, words in UNLISTED.items():
        failing = {t for t, ok in expected[name]["tests"].items() if not ok}
        assert failing == set(words), name


@pytest.mark.parametrize("name", sorted(UNLISTED))
def test_unlisted_mistakes_are_described(corpus, name):
    for t in corpus[name].tasks:
        if t.tag in UNLISTED[name]:
            assert not t.passed and UNLISTED[name][t.tag].lower() in t.summary.lower(), (t.tag, t.summary)


@pytest.mark.parametrize("name", sorted(UNLISTED))
def test_unlisted_mistakes_are_never_named_as_listed_ones(corpus, name):
    listed = {"bad_blinn_and_green_flipped": "task3"}  # that one is the catalogue's
    for t in corpus[name].tasks:
        if t.tag in UNLISTED[name] and listed.get(name) != t.tag:
            for m in LIGHTING.mistakes:
                assert m.hint[:30].lower() not in t.summary.lower(), (t.tag, m.name, t.summary)


def test_tangents_the_catalogue_does_not_know_are_described_by_their_entries():
    """The JavaScript task: a tangent built from other entries of M_inv is said by its formula."""
    import numpy as np

    from vc10.exercise import formulas
    from vc10.grading.checks import jstask

    rng = np.random.default_rng(5)
    positions, uvs = rng.normal(size=(60, 3)), rng.uniform(size=(60, 2))
    faces = rng.choice(60, size=(40, 3), replace=True)
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    inp = jstask.tangent_inputs(positions, uvs, faces)
    m = inp.m_inv
    tang = formulas.unit_or_zero(m[:, 1:2] * inp.a + m[:, 0:1] * inp.b)  # the two entries exchanged
    v = jstask.judge(tang, inp.bitang.copy(), inp)
    assert not v.passed
    assert v.cause is not None and v.cause.kind == "combination"
    assert v.cause.text == (
        "your tang is normalize(M_inv[1] * a + M_inv[0] * b); the course's is normalize(M_inv[0] * a + M_inv[1] * b)"
    )
    right = jstask.judge(inp.tang.copy(), inp.bitang.copy(), inp)
    assert right.passed and right.cause is None
