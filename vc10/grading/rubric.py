"""The grading rubric: what counts, how much, how strictly. The exercise's TOML
(``vc10/exercise/lighting_rubric.toml`` for the course's) holds every default; the code has none.
Plain data and TOML, no GL and no numpy: the parent process of ``vc10 grade`` reads it before
the sandboxed child starts."""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10 (Ubuntu 22.04, Gradescope's base image)
    import tomli as tomllib

from vc10.compare.tolerance import Tolerance
from vc10.core.resources import shader_path
from vc10.errors import ShaderError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise
from vc10.grading.platforms import gradescope

DEFAULT_RUBRIC = LIGHTING.rubric
# Who decides what the course page compiles: "page" (Chromium's WebGL where installed, else
# vc10's own rules), "rules" (vc10's own rules only). Either way a shader the page cannot compile
# earns no shader task.
WEBGL_JUDGES = ("page", "rules")
WEBGL_NAMES = {"fail": "page"}  # the older name of the same verdict
WEBGL_WHY = {
    "warn": '"warn" credited shaders the course page cannot compile, which it shows as an alert and '
    'no picture; they now earn no shader task: use "page" (the browser decides where installed) or "rules"'
}
_TABLES = ("weights", "phong", "tolerance", "javascript", "visibility")


@dataclass(frozen=True)
class Rubric:
    """What counts, how much, and how strictly (the exercise's rubric TOML documents each key and
    holds every default)."""

    reference: Path
    template: Path
    weights: dict[str, float]
    times: tuple[float, ...]
    size: tuple[int, int]
    antialiasing: str
    webgl: str
    timeout_s: float
    memory_mb: int
    student_memory_mb: int
    llvmpipe_threads: int
    exponents: tuple[float, ...]
    accept_gated: bool
    phong_tolerance: float
    phong_relative: float
    phong_min_share: float
    tolerance: Tolerance
    js_timeout_s: float
    js_memory_mb: int
    verify_in_browser: bool
    verify_margin: float
    visibility: dict[str, str]


def _read(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ShaderError(f"{path}: no such rubric file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ShaderError(f"{path}: cannot be read ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ShaderError(f"{path}: not valid TOML ({exc})") from None


def load_rubric(path: str | Path | None = None, exercise: Exercise = LIGHTING) -> Rubric:
    """Read a rubric TOML merged, table by table, over the exercise's (its own when ``path`` is
    None). Another exercise's rubric is itself merged over the course's general settings (times,
    limits, tolerances), but never over its weights or visibility."""
    layers: list[tuple[Path, dict]] = []
    if exercise.rubric != LIGHTING.rubric:
        general = _read(LIGHTING.rubric)
        general.pop("weights", None)
        general.pop("visibility", None)
        layers.append((LIGHTING.rubric, general))
    layers.append((exercise.rubric, _read(exercise.rubric)))
    path = Path(path) if path else exercise.rubric
    if path != exercise.rubric:
        layers.append((path, _read(path)))
    merged: dict = {}
    origin: dict[str, Path] = {}  # which file set a key (shader paths are relative to it)
    for source, data in layers:
        for key, value in data.items():
            if key in _TABLES:
                merged[key] = {**merged.get(key, {}), **value}
            else:
                merged[key] = value
                origin[key] = source
    for table in _TABLES:
        merged.setdefault(table, {})
    names = exercise.test_names
    unknown = set(merged["weights"]) - set(names)
    if unknown:
        raise ShaderError(f"{path}: unknown tests in [weights]: {sorted(unknown)}; use {list(names)}")

    def shader(key: str) -> Path:
        name = str(merged[key])
        near = origin[key].parent / name
        return near if near.is_file() else shader_path(name, exercise)

    ph, js = merged["phong"], merged["javascript"]
    key = ""
    try:
        key = "reference"
        ref_path = shader("reference")
        key = "template"
        tpl_path = shader("template")
        key = "weights"
        weights = {k: float(v) for k, v in merged["weights"].items()}
        key = "times"
        times = tuple(float(t) for t in merged["times"])
        key = "size"
        w, h = (int(v) for v in merged["size"])
        key = "timeout_s"
        timeout_s = float(merged["timeout_s"])
        key = "memory_mb"
        memory_mb = int(merged["memory_mb"])
        key = "student_memory_mb"
        student_memory_mb = int(merged["student_memory_mb"])
        if student_memory_mb < 0 or 0 < memory_mb < student_memory_mb:  # memory_mb 0: no limit
            raise ValueError(f"must lie between 0 and memory_mb ({memory_mb})")
        key = "llvmpipe_threads"
        llvmpipe_threads = int(merged["llvmpipe_threads"])
        if not 0 <= llvmpipe_threads <= 32:
            raise ValueError("must lie between 0 (llvmpipe draws on the calling thread) and 32")
        key = "phong"
        exponents = tuple(float(e) for e in ph["exponents"])
        phong = (float(ph["tolerance"]), float(ph["relative"]), float(ph["min_share"]))
        key = "tolerance"
        tolerance = replace(Tolerance(), **merged["tolerance"])
        key = "javascript"
        js_limits = (float(js["timeout_s"]), int(js["memory_mb"]))
        key = "verify_in_browser"
        verify = bool(merged["verify_in_browser"])
        key = "verify_margin"
        margin = float(merged["verify_margin"])
        if margin < 1:
            raise ValueError("must be at least 1")
        key = "webgl"
        webgl = WEBGL_NAMES.get(str(merged["webgl"]), str(merged["webgl"]))
        if webgl not in WEBGL_JUDGES:
            raise ValueError(WEBGL_WHY.get(webgl, f"one of {sorted(WEBGL_JUDGES)}"))
        key = "visibility"
        visibility = {str(k): str(v) for k, v in merged["visibility"].items()}
        bad = {
            k: v
            for k, v in visibility.items()
            if v not in gradescope.VISIBILITIES or (k != "overall" and k not in names)
        }
        if bad:
            raise ValueError(f"{bad}: keys are 'overall' or a test's name, values one of {gradescope.VISIBILITIES}")
    except (TypeError, ValueError) as exc:
        raise ShaderError(f"{path}: rubric key {key!r} has a value of the wrong type or shape ({exc})") from None
    except Exception as exc:  # a shader the rubric names that vc10 does not ship, say
        raise ShaderError(f"{path}: rubric key {key!r}: {exc}") from None
    return Rubric(
        reference=ref_path,
        template=tpl_path,
        weights=weights,
        times=times,
        size=(w, h),
        antialiasing=str(merged["antialiasing"]),
        webgl=webgl,
        timeout_s=timeout_s,
        memory_mb=memory_mb,
        student_memory_mb=student_memory_mb,
        llvmpipe_threads=llvmpipe_threads,
        exponents=exponents,
        accept_gated=bool(ph["accept_gated"]),
        phong_tolerance=phong[0],
        phong_relative=phong[1],
        phong_min_share=phong[2],
        tolerance=tolerance,
        js_timeout_s=js_limits[0],
        js_memory_mb=js_limits[1],
        visibility=visibility,
        verify_in_browser=verify,
        verify_margin=margin,
    )
