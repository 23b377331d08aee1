"""``--quality fast | default | exact`` for grading: the rubric's size, times and antialiasing.

``fast`` renders 320x240 at t = 0 and 3 (back-lit, skybox turned); ``default`` 480x360 at 0, 3
and 6.3; ``exact`` 960x720 with ssaa2 at five times. ``fast`` gives the same verdicts as
``default`` on the corpus (tests/test_presets.py, docs/presets.md).
"""

from __future__ import annotations

from dataclasses import replace

from vc10.core.options import QUALITIES
from vc10.errors import SceneError
from vc10.grading.rubric import Rubric

GRADE: dict[str, dict] = {
    "fast": {"size": (320, 240), "times": (0.0, 3.0), "antialiasing": "none"},
    "default": {"size": (480, 360), "times": (0.0, 3.0, 6.3), "antialiasing": "none"},
    "exact": {"size": (960, 720), "times": (0.0, 1.5, 3.0, 4.5, 6.3), "antialiasing": "ssaa2"},
}


def grade_rubric(rubric: Rubric, quality: str | None) -> Rubric:
    """The rubric with the preset's size, times and antialiasing (None: the rubric as written)."""
    if quality is None:
        return rubric
    if quality not in GRADE:
        raise SceneError(f"quality must be one of {', '.join(QUALITIES)}, not {quality!r}")
    return replace(rubric, **GRADE[quality])
