"""``--quality fast | default | exact`` for rendering: presets chosen from the measured trade-off front.

The numbers behind each choice are in docs/tradeoff.md (``python scripts/tradeoff.py``): on the
2-core llvmpipe machine, for the analytic scene against the float64 reference, ``fast`` = no
antialiasing (the browser with antialiasing off); ``default`` = 4x MSAA (what the course's page
shows by default); ``exact`` = 3x3 supersampling in RGBA8, which clamps every sample as the canvas
does (float frames clamp after averaging and land further from the reference), with the course's
texture filtering (trilinear blurs the base colour away from the reference). The grading presets
are in :mod:`vc10.grading.presets`.
"""

from __future__ import annotations

from vc10.core.options import QUALITIES
from vc10.core.render import RenderOptions
from vc10.errors import SceneError

RENDER: dict[str, RenderOptions] = {
    "fast": RenderOptions(aa="none"),
    "default": RenderOptions(aa="msaa4"),
    "exact": RenderOptions(aa="ssaa3"),
}


def render_options(quality: str) -> RenderOptions:
    if quality not in RENDER:
        raise SceneError(f"quality must be one of {', '.join(QUALITIES)}, not {quality!r}")
    return RENDER[quality]
