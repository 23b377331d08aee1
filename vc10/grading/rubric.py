"""The grading rubric: what counts, how much, how strictly. The exercise's TOML
(``vc10/exercise/lighting_rubric.toml`` for the course's) holds every default; the code has none.
Plain data and TOML, no GL and no numpy: the parent process of ``vc10 grade`` reads it before
the sandboxed child starts."""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TypeVar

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
# Values of rubrics written before the page judged: "fail" (a shader a browser would reject earns
# no shader task) is read as "page"; "warn" (such a shader credited all the same) is refused, saying why.
WEBGL_RENAMED = {"fail": "page"}
WEBGL_REFUSED = {
    "warn": '"warn" credited shaders the course page cannot compile, which it shows as an alert and '
    'no picture; they now earn no shader task: use "page" (the browser decides where installed) or "rules"'
}
_TABLES = ("weights", "phong", "tolerance", "javascript", "visibility")
_T = TypeVar("_T")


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
    limits, tolerances), but never over its weights or visibility. A bad value is refused naming
    the file and its key."""
    path = Path(path) if path else exercise.rubric
    merged, origin = _merged(path, exercise)
    names = exercise.test_names
    unknown = set(merged["weights"]) - set(names)
    if unknown:
        raise ShaderError(f"{path}: unknown tests in [weights]: {sorted(unknown)}; use {list(names)}")

    def shader(key: str) -> Path:
        name = str(merged[key])
        near = origin[key].parent / name  # a shader path is relative to the file that names it
        return near if near.is_file() else shader_path(name, exercise)

    def read(key: str, convert: Callable[[], _T]) -> _T:
        return _read_key(path, key, convert)

    ph, js = merged["phong"], merged["javascript"]
    reference = read("reference", lambda: shader("reference"))
    template = read("template", lambda: shader("template"))
    weights = read("weights", lambda: {k: float(v) for k, v in merged["weights"].items()})
    times = read("times", lambda: tuple(float(t) for t in merged["times"]))
    size = read("size", lambda: _size(merged["size"]))
    timeout_s, memory_mb, student_memory_mb, llvmpipe_threads = _limits(path, merged)
    exponents, phong = read(
        "phong",
        lambda: (
            tuple(float(e) for e in ph["exponents"]),
            (float(ph["tolerance"]), float(ph["relative"]), float(ph["min_share"])),
        ),
    )
    tolerance = read("tolerance", lambda: replace(Tolerance(), **merged["tolerance"]))
    js_limits = read("javascript", lambda: (float(js["timeout_s"]), int(js["memory_mb"])))
    verify = read("verify_in_browser", lambda: bool(merged["verify_in_browser"]))
    margin = read(
        "verify_margin", lambda: _checked(float(merged["verify_margin"]), lambda m: not m < 1, "must be at least 1")
    )
    webgl = read("webgl", lambda: _webgl(merged["webgl"]))
    visibility = read("visibility", lambda: _visibility(merged["visibility"], names))
    return Rubric(
        reference=reference,
        template=template,
        weights=weights,
        times=times,
        size=size,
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


def _merged(path: Path, exercise: Exercise) -> tuple[dict, dict[str, Path]]:
    """The rubric's files merged in order (the course's general settings for another exercise,
    the exercise's own, then ``path``), and which file set each key that is not a table."""
    layers: list[tuple[Path, dict]] = []
    if exercise.rubric != LIGHTING.rubric:
        general = _read(LIGHTING.rubric)
        general.pop("weights", None)
        general.pop("visibility", None)
        layers.append((LIGHTING.rubric, general))
    layers.append((exercise.rubric, _read(exercise.rubric)))
    if path != exercise.rubric:
        layers.append((path, _read(path)))
    merged: dict = {}
    origin: dict[str, Path] = {}
    for source, data in layers:
        for key, value in data.items():
            if key in _TABLES:
                merged[key] = {**merged.get(key, {}), **value}
            else:
                merged[key] = value
                origin[key] = source
    for table in _TABLES:
        merged.setdefault(table, {})
    return merged, origin


def _read_key(path: Path, key: str, convert: Callable[[], _T]) -> _T:
    """One key's value, converted and checked; any failure is the file's and the key's."""
    try:
        return convert()
    except (TypeError, ValueError) as exc:
        raise ShaderError(f"{path}: rubric key {key!r} has a value of the wrong type or shape ({exc})") from None
    except Exception as exc:  # a shader the rubric names that vc10 does not ship, say
        raise ShaderError(f"{path}: rubric key {key!r}: {exc}") from None


def _size(value: Any) -> tuple[int, int]:
    w, h = (int(v) for v in value)
    return w, h


def _limits(path: Path, merged: dict) -> tuple[float, int, int, int]:
    """The child's limits: its time, its memory and the student's share of it, llvmpipe's threads."""
    timeout_s = _read_key(path, "timeout_s", lambda: float(merged["timeout_s"]))
    memory_mb = _read_key(path, "memory_mb", lambda: int(merged["memory_mb"]))
    student_memory_mb = _read_key(
        path,
        "student_memory_mb",
        lambda: _checked(  # memory_mb 0: no limit
            int(merged["student_memory_mb"]),
            lambda n: not (n < 0 or 0 < memory_mb < n),
            f"must lie between 0 and memory_mb ({memory_mb})",
        ),
    )
    llvmpipe_threads = _read_key(
        path,
        "llvmpipe_threads",
        lambda: _checked(
            int(merged["llvmpipe_threads"]),
            lambda n: 0 <= n <= 32,
            "must lie between 0 (llvmpipe draws on the calling thread) and 32",
        ),
    )
    return timeout_s, memory_mb, student_memory_mb, llvmpipe_threads


def _checked(value: _T, ok: Callable[[_T], bool], why: str) -> _T:
    """``value`` where ``ok`` says so, else a ValueError saying ``why``."""
    if not ok(value):
        raise ValueError(why)
    return value


def _webgl(value: Any) -> str:
    webgl = WEBGL_RENAMED.get(str(value), str(value))
    if webgl not in WEBGL_JUDGES:
        raise ValueError(WEBGL_REFUSED.get(webgl, f"one of {sorted(WEBGL_JUDGES)}"))
    return webgl


def _visibility(value: Any, names: tuple[str, ...]) -> dict[str, str]:
    visibility = {str(k): str(v) for k, v in value.items()}
    bad = {
        k: v for k, v in visibility.items() if v not in gradescope.VISIBILITIES or (k != "overall" and k not in names)
    }
    if bad:
        raise ValueError(f"{bad}: keys are 'overall' or a test's name, values one of {gradescope.VISIBILITIES}")
    return visibility
