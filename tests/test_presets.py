"""--quality presets: what each sets, and that `fast` grading gives `default`'s verdicts."""

from __future__ import annotations

import json

import pytest

import vc10
from vc10.compare import references
from vc10.core import presets
from vc10.grading import presets as grading_presets
from vc10.grading.grader import Grader
from vc10.grading.handin.submission import read_submission
from vc10.grading.rubric import load_rubric

from .conftest import EXPECTED, HALVES, corpus_path, half_of


def test_render_presets():
    assert presets.render_options("fast").aa == "none"
    assert presets.render_options("default").aa == "msaa4"
    assert presets.render_options("exact").aa == "ssaa3" and presets.render_options("exact").format == "rgba8"
    with pytest.raises(vc10.SceneError):
        presets.render_options("best")


def test_grade_presets_change_size_and_times():
    r = load_rubric()
    fast = grading_presets.grade_rubric(r, "fast")
    assert fast.size == (320, 240) and fast.times == (0.0, 3.0) and fast.weights == r.weights
    assert grading_presets.grade_rubric(r, None) is r


@pytest.mark.parametrize("quality", ["fast"])
@pytest.mark.parametrize("half", HALVES)  # the corpus in two halves: one per xdist worker
def test_fast_grading_gives_the_default_verdicts(session_ctx, tmp_path, quality, half, corpus, grading_cache):
    """Each hand-in graded again with the preset, on the worker that graded its half with the
    default rubric (:func:`tests.conftest.corpus`, the group ``corpus.<half>``): the preset's
    verdicts are the default grade's and the corpus' hand-written ones, and the page's verdict on
    each shader pair and the tangents' reference are this worker's disk cache's by then."""
    rubric = grading_presets.grade_rubric(load_rubric(), quality)
    g = Grader(session_ctx, vc10.default_scene(), rubric, tmp_path, grading_cache)
    disagreements = []
    for name, e in EXPECTED.items():
        if half_of(name) != half:
            continue
        r = g.grade(read_submission(corpus_path(name), tmp_path))
        got = {t.tag: r.counts(t) for t in r.tasks}  # a shader the page refuses earns no shader task
        default = {t.tag: corpus[name].counts(t) for t in corpus[name].tasks}
        if got != e["tests"] or got != default:  # tests/test_grade.py asserts default == e["tests"]
            disagreements.append((name, got, default))
    g.close()
    assert not disagreements


def test_refs_update_with_a_quality_records_and_checks_alike(renderer, tmp_path):
    info = vc10.context_info(renderer.ctx)
    references.update(
        renderer, info, ["default-template-t0"], folder=tmp_path, options=presets.render_options("default")
    )
    meta = json.loads((tmp_path / "default-template-t0.json").read_text())
    assert meta["antialiasing"] == "msaa4"
    result = references.check(renderer, ["default-template-t0"], folder=tmp_path)[0]
    assert result.ok and result.comparison.rms == 0.0  # rendered the same way (msaa4), not with the case's none
