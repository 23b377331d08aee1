"""Feedback for mistakes the catalogue does not hold (issue 28): each known mistake graded with
itself left out of the catalogue must still be described by what the region computes, and no
sentence may name a mistake the student did not make."""

from __future__ import annotations

import dataclasses

import pytest

import vc10
from vc10.core.shaders import ShaderSource
from vc10.exercise.lighting import LIGHTING
from vc10.grading.grader import Grader, load_rubric

# A few words per mistake that its description must hold once the catalogue no longer knows it.
DESCRIBED = {
    "specular mirrored (R or V reversed)": "reflect(L, N).V",
    "light vector not normalised": "not normalised",
    "light vector reversed": "L reversed",
    "camera position ignored": "`cameraPos`",
    "diffuse not clamped": "not clamped",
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


@pytest.fixture(scope="module")
def grader(session_ctx, tmp_path_factory):
    g = Grader(session_ctx, vc10.default_scene(), load_rubric(), tmp_path_factory.mktemp("feedback"))
    yield g
    g.close()


def graft(grader, task: int, body: str) -> ShaderSource:
    ref = grader.bench.ref_regions
    r = ref.regions[task]
    return ShaderSource(ref.source.text[: r.start] + body + ref.source.text[r.end :], "mistake.frag")


def test_every_catalogue_mistake_has_its_words():
    assert set(DESCRIBED) == {m.name for m in LIGHTING.mistakes}


def leave_one_out(grader, mistake, monkeypatch):
    """The task's result for ``mistake`` graded by an exercise whose catalogue lacks it."""
    fewer = dataclasses.replace(LIGHTING, mistakes=tuple(m for m in LIGHTING.mistakes if m is not mistake))
    monkeypatch.setattr(grader.bench, "exercise", fewer)
    result = grader.grade(graft(grader, mistake.task, mistake.body))
    return next(t for t in result.tasks if t.task == mistake.task and t.tag != "task3-js")


@pytest.fixture(scope="module")
def left_out(grader):
    out = {}
    with pytest.MonkeyPatch.context() as mp:
        for m in LIGHTING.mistakes:
            out[m.name] = leave_one_out(grader, m, mp)
    return out


def _said(t) -> str:
    """The first sentence, or for a test the renders credit, the probe's note to the staff."""
    return t.summary if not t.passed else " ".join(t.output)


def test_leave_one_out_describes_at_least_80_percent(left_out):
    described = [n for n, t in left_out.items() if DESCRIBED[n] in _said(t)]
    missed = {n: _said(left_out[n]) for n in left_out if n not in described}
    assert len(described) >= 0.8 * len(left_out), missed


def test_leave_one_out_never_names_another_mistake(left_out):
    for name, t in left_out.items():
        for other in LIGHTING.mistakes:
            if other.name != name:
                assert other.hint[:30].lower() not in _said(t).lower(), (name, other.name, _said(t))


def test_leave_one_out_keeps_the_verdict(left_out):
    for name, t in left_out.items():
        assert t.passed == (name in UNSEEN_BY_RENDERS), (name, t.summary)
