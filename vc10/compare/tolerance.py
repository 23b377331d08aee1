"""When two frames count as the same picture: the limits, as plain data (no numpy), so that the
rubric, the CLI and the pytest plugin can read them without loading the comparison itself."""

from __future__ import annotations

from collections.abc import Callable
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


def _worst(value: Any) -> float:
    """A metric as one number: the largest magnitude of a per-channel tuple."""
    if not isinstance(value, tuple):
        return float(value)
    magnitudes = [abs(float(v)) for v in value]
    return float("nan") if any(m != m for m in magnitudes) else max(magnitudes)  # NaN must fail


@dataclass(frozen=True)
class Limit:
    """One metric of a comparison and the tolerance field that bounds it: the one table
    (:data:`LIMITS`) that the verdict, its reasons, the report and the grader's closeness read."""

    metric: str  # the Comparison attribute
    limit: str  # the Tolerance attribute
    label: Callable[[Tolerance], str]  # its name in the report
    shown: Callable[[Any], str]  # its value in the report
    allowed: Callable[[float], str]  # the limit in the report
    reason: Callable[[Any, Tolerance], str]  # why a comparison failed it

    def bound(self, tol: Tolerance) -> float:
        return float(getattr(tol, self.limit))

    def passes(self, value: Any, tol: Tolerance) -> bool:
        return _worst(value) <= self.bound(tol)  # NaN fails

    def ratio(self, value: Any, tol: Tolerance) -> float:
        """How far toward failing: 1 is at the limit (0 when the limit is off, inf past a zero limit)."""
        bound, v = self.bound(tol), _worst(value)
        if bound == float("inf"):
            return 0.0
        return v / bound if bound else (0.0 if not v else float("inf"))


LIMITS: tuple[Limit, ...] = (
    Limit(
        "window_failing",
        "max_failing",
        lambda t: "failing the window test",
        lambda v: f"{100 * v:.4f} %",
        lambda b: f"{100 * b:g} %",
        lambda v, t: f"{100 * v:.4f} % of pixels fail the window test (allowed {100 * t.max_failing:g} %)",
    ),
    Limit(
        "rms",
        "max_rms",
        lambda t: "RMS (0-255)",
        lambda v: f"{v:.3f}",
        lambda b: f"{b:g}",
        lambda v, t: f"RMS {v:.3f} > {t.max_rms:g}",
    ),
    Limit(
        "mean_shift",
        "max_mean_shift",
        lambda t: "mean shift (RGB)",
        lambda v: ", ".join(f"{x:+.3f}" for x in v),
        lambda b: f"{b:g}",
        lambda v, t: f"mean shift {max(v, key=abs):+.3f} beyond {t.max_mean_shift:g}",
    ),
    Limit(
        "local_shift",
        "max_local_shift",
        lambda t: f"local shift ({t.local_window}x{t.local_window})",
        lambda v: f"{v:.2f}",
        lambda b: f"{b:g}",
        lambda v, t: (
            f"a {t.local_window}x{t.local_window} region is shifted by {v:.2f} (allowed {t.max_local_shift:g})"
        ),
    ),
)
"""Every limited metric, in the order a failed comparison gives its reasons: adding a metric adds a row here
(and the field that computes it in :mod:`vc10.compare.metrics`)."""


def closeness(comparison: Any, tol: Tolerance) -> float:
    """How far a comparison is toward failing: its largest limited metric over that metric's
    limit (1 = at it, inf with NaN or Inf pixels). Read off :data:`LIMITS`."""
    if getattr(comparison, "nonfinite", 0):
        return float("inf")
    return float(max(lim.ratio(getattr(comparison, lim.metric), tol) for lim in LIMITS))
