"""``--quality fast | default | exact``: presets chosen from the measured trade-off front.

The numbers behind each choice are in docs/tradeoff.md (``python scripts/tradeoff.py``) and
docs/presets.md; in short, on the 2-core llvmpipe machine, for the analytic scene against the
float64 reference:

- rendering: ``fast`` = no antialiasing (the browser with antialiasing off); ``default`` = 4x
  MSAA (what the course's page shows by default); ``exact`` = 3x3 supersampling in RGBA8, which
  clamps every sample as the canvas does (float frames clamp after averaging and land further
  from the reference), with the course's texture filtering (trilinear blurs the base colour
  away from the reference).
- grading: ``fast`` renders 320x240 at t = 0 and 3 (back-lit, skybox turned); ``default``
  480x360 at 0, 3 and 6.3; ``exact`` 960x720 with ssaa2 at five times. ``fast`` gives the same
  verdicts as ``default`` on the corpus (tests/test_presets.py).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from .errors import SceneError
from .options import QUALITIES
from .render import RenderOptions

if TYPE_CHECKING:
    from .grade import Rubric


RENDER: dict[str, RenderOptions] = {
    "fast": RenderOptions(aa="none"),
    "default": RenderOptions(aa="msaa4"),
    "exact": RenderOptions(aa="ssaa3"),
}

GRADE: dict[str, dict] = {
    "fast": {"size": (320, 240), "times": (0.0, 3.0), "antialiasing": "none"},
    "default": {"size": (480, 360), "times": (0.0, 3.0, 6.3), "antialiasing": "none"},
    "exact": {"size": (960, 720), "times": (0.0, 1.5, 3.0, 4.5, 6.3), "antialiasing": "ssaa2"},
}


def render_options(quality: str) -> RenderOptions:
    if quality not in RENDER:
        raise SceneError(f"quality must be one of {', '.join(QUALITIES)}, not {quality!r}")
    return RENDER[quality]


def grade_rubric(rubric: "Rubric", quality: str | None) -> "Rubric":
    """The rubric with the preset's size, times and antialiasing (None: the rubric as written)."""
    if quality is None:
        return rubric
    if quality not in GRADE:
        raise SceneError(f"quality must be one of {', '.join(QUALITIES)}, not {quality!r}")
    return replace(rubric, **GRADE[quality])
