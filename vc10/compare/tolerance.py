"""When two frames count as the same picture: the limits, as plain data (no numpy), so that the
rubric, the CLI and the pytest plugin can read them without loading the comparison itself."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any


@dataclass(frozen=True)
class Tolerance:
    """When two frames count as the same picture.

    A pixel *fails* when even the best pixel of the other frame's 3x3 neighbourhood (in both
    directions, as dEQP's fuzzy compare does) differs by more than ``threshold`` (0-255) in some
    channel. The frames match when at most ``max_failing`` of the pixels fail, the plain RMS is at
    most ``max_rms``, the mean signed difference over the frame is at most ``max_mean_shift``, and
    the mean signed difference over any ``local_window`` x ``local_window`` square is at most
    ``max_local_shift`` in every channel. The last one catches what per-pixel thresholds forgive:
    a light turned by a degree or a highlight slightly too broad shifts whole regions by 2-4/255,
    while another rasterizer's differences are thin and of both signs, and average out.
    Defaults come from ``scripts/tolerance_study.py`` (docs/tolerances.md).
    """

    threshold: float = 24.0
    max_failing: float = 0.0005
    max_rms: float = 3.0
    max_mean_shift: float = 0.35
    window: int = 1  # neighbourhood radius: 1 = 3x3, 0 = exact pixel
    local_window: int = 33
    max_local_shift: float = 1.75

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    @classmethod
    def parse(cls, text: str) -> Tolerance:
        """``default``, ``browser``, or ``key=value,...`` over the default (CLI and ini files)."""
        presets = {"default": DEFAULT_TOLERANCE, "browser": BROWSER_TOLERANCE}
        if text.strip() in presets:
            return presets[text.strip()]
        values: dict[str, Any] = {}
        for part in text.split(","):
            key, _, value = part.partition("=")
            key = key.strip()
            if key not in cls.__dataclass_fields__ or not value.strip():
                raise ValueError(
                    f"tolerance: {part!r} is not key=value with key one of {sorted(cls.__dataclass_fields__)}"
                )
            try:
                values[key] = int(value) if key in ("window", "local_window") else float(value)
            except ValueError:
                raise ValueError(f"tolerance: {value!r} is not a number") from None
        return replace(DEFAULT_TOLERANCE, **values)


DEFAULT_TOLERANCE = Tolerance()
BROWSER_TOLERANCE = Tolerance(
    threshold=8.0, max_failing=0.005, max_rms=1.5, max_mean_shift=1.0, window=0, max_local_shift=float("inf")
)
"""The brief's goal for the course's browser frames: 99.5 % of pixels within 8/255, RMS <= 1.5."""
