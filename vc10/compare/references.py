"""The reference store: named cases, their PNGs and metadata, ``vc10 refs update|check``.

A case is a scene, a time and render options. Its reference is ``NAME.png`` beside
``NAME.json``, which records what made it (scene, time, size, antialiasing, format, every shader
and asset file with its sha256, renderer and Mesa version, vc10 version, date, the PNG's own
sha256) and the tolerance it is judged with. ``check`` reports a reference whose shader or asset
hashes no longer match as *stale* instead of comparing it: a changed input needs a deliberate
``vc10 refs update``, not a silent pass or fail.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vc10 import __version__
from vc10.compare.general import Comparison
from vc10.compare.metrics import compare
from vc10.compare.tolerance import DEFAULT_TOLERANCE, Tolerance
from vc10.core.atomic import write_atomic
from vc10.core.context import ContextInfo
from vc10.core.images import load_rgba, save_png, to_rgba8
from vc10.core.render import Renderer, RenderOptions
from vc10.core.resources import asset_path
from vc10.core.scene import CUBE_FACES, Scene, default_scene
from vc10.errors import ReferenceMissingError, SceneError


@dataclass(frozen=True)
class Case:
    """One reference case: which scene (a factory, so paths resolve where vc10 is installed)."""

    name: str
    make_scene: Callable[[], Scene] = field(compare=False, repr=False)
    time: float
    options: RenderOptions = RenderOptions()
    tolerance: Tolerance = DEFAULT_TOLERANCE

    def scene(self) -> Scene:
        return self.make_scene()


def _default(shaders: str) -> Callable[[], Scene]:
    return lambda: default_scene(shaders)


CASES: dict[str, Case] = {
    c.name: c
    for c in [
        Case(f"default-{shaders}-t{t:g}", _default(shaders), t)
        for shaders in ("solution", "template")
        for t in (0.0, 6.3)
    ]
}
"""The references vc10 ships (assets/references): the default scene at the course's size."""


def store_dir() -> Path:
    return asset_path("references")


def scene_files(scene: Scene) -> dict[str, Path]:
    """Every input file of a scene that a frame depends on, keyed by role."""
    files: dict[str, Path | None] = {
        "mesh": scene.mesh,
        "vertex_shader": scene.vertex_shader,
        "fragment_shader": scene.fragment_shader,
    }
    files["base_color"] = scene.base_color
    files["normal_map"] = scene.normal_map
    if scene.skybox:
        files["skybox_vertex_shader"] = scene.skybox_vertex_shader
        files["skybox_fragment_shader"] = scene.skybox_fragment_shader
    if scene.cubemap is not None:
        for face in CUBE_FACES:
            matches = sorted(Path(scene.cubemap).glob(f"{face}.*"))
            files[f"cubemap_{face}"] = matches[0] if matches else None
    return {k: v for k, v in files.items() if v is not None}


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def input_hashes(scene: Scene) -> dict[str, dict[str, str]]:
    return {role: {"file": path.name, "sha256": sha256_file(path)} for role, path in scene_files(scene).items()}


def mesa_version(version: str) -> str | None:
    m = re.search(r"Mesa (\S+)", version)
    return m.group(1) if m else None


def metadata(case: Case, png: Path, info: ContextInfo, options: RenderOptions | None = None) -> dict:
    scene = case.scene()
    opts = options or case.options
    return {
        "case": case.name,
        "scene": scene.name,
        "shaders": Path(scene.fragment_shader).stem,
        "time": case.time,
        "size": list(scene.size),
        "antialiasing": opts.aa,
        "format": opts.format,
        "trilinear": opts.trilinear,
        "normals": scene.normals,
        "inputs": input_hashes(scene),
        "renderer": info.renderer,
        "gl_version": info.version,
        "mesa_version": mesa_version(info.version),
        "vc10_version": __version__,
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "sha256": sha256_file(png),
        "tolerance": case.tolerance.as_dict(),
    }


def write_json(path: Path, data: dict) -> None:
    write_atomic(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def render_case(renderer: Renderer, case: Case, options: RenderOptions | None = None) -> np.ndarray:
    return renderer.render(case.scene(), case.time, options or case.options)


def recorded_options(meta: dict, case: Case) -> RenderOptions:
    """The options a reference was rendered with (its metadata), so check renders alike."""
    return RenderOptions(
        aa=meta.get("antialiasing", case.options.aa),
        format=meta.get("format", case.options.format),
        trilinear=bool(meta.get("trilinear", case.options.trilinear)),
    )


def update(
    renderer: Renderer,
    info: ContextInfo,
    names: Iterable[str] | None = None,
    folder: Path | None = None,
    cases: dict[str, Case] = CASES,
    options: RenderOptions | None = None,
    browser: Any = None,
) -> list[Path]:
    """Render and write the references named (all when ``names`` is empty); ``options``
    (a --quality preset) replaces each case's own render options and is recorded. With
    ``browser`` (a :class:`vc10.browser.chromium.BrowserRenderer`) the frames are the browser's (RGBA8,
    its antialiasing on where the case's options antialias), and the metadata records its build."""
    folder = Path(folder or store_dir())
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name in _select(names, cases):
        case = cases[name]
        opts = options or case.options
        if browser is not None:
            frame = browser.render(case.scene(), case.time, antialias=opts.aa != "none")
        else:
            frame = render_case(renderer, case, options)
        frame = to_rgba8(frame)
        png = save_png(folder / f"{name}.png", frame)
        meta = metadata(case, png, info, options)
        if browser is not None and browser.info is not None:
            meta.update(backend="chromium", renderer=browser.info.renderer, browser=browser.info.user_agent)
        write_json(folder / f"{name}.json", meta)
        written.append(png)
    return written


def _select(names: Iterable[str] | None, cases: dict[str, Case]) -> list[str]:
    chosen = list(names or cases)
    unknown = [n for n in chosen if n not in cases]
    if unknown:
        raise SceneError(f"unknown reference case(s) {', '.join(unknown)}; known: {', '.join(cases)}")
    return chosen


@dataclass(frozen=True)
class CheckResult:
    name: str
    status: str  # "pass", "fail", "stale", "missing"
    detail: str
    comparison: Comparison | None = None

    @property
    def ok(self) -> bool:
        return self.status == "pass"


def load_reference(folder: Path, name: str) -> tuple[np.ndarray, dict]:
    png, meta = folder / f"{name}.png", folder / f"{name}.json"
    if not png.is_file() or not meta.is_file():
        raise ReferenceMissingError(f"{png}: reference missing; create it with `vc10 refs update {name}`")
    return load_rgba(png), json.loads(meta.read_text(encoding="utf-8"))


def stale_inputs(case: Case, meta: dict) -> list[str]:
    """Inputs whose sha256 differs from the one recorded with the reference."""
    now = input_hashes(case.scene())
    recorded = meta.get("inputs", {})
    changed = [
        role
        for role in sorted(set(now) | set(recorded))
        if now.get(role, {}).get("sha256") != recorded.get(role, {}).get("sha256")
    ]
    return changed


def check(
    renderer: Renderer,
    names: Iterable[str] | None = None,
    folder: Path | None = None,
    cases: dict[str, Case] = CASES,
    on_compared: Callable[[str, np.ndarray, np.ndarray, Comparison], None] | None = None,
) -> list[CheckResult]:
    """Compare every (or each named) reference with a fresh render."""
    folder = Path(folder or store_dir())
    results = []
    for name in _select(names, cases):
        case = cases[name]
        try:
            expected, meta = load_reference(folder, name)
        except ReferenceMissingError as exc:
            results.append(CheckResult(name, "missing", str(exc)))
            continue
        if sha256_file(folder / f"{name}.png") != meta.get("sha256"):
            results.append(CheckResult(name, "stale", "the PNG's sha256 differs from its metadata"))
            continue
        changed = stale_inputs(case, meta)
        if changed:
            results.append(
                CheckResult(
                    name,
                    "stale",
                    f"inputs changed since the reference was made: {', '.join(changed)}; run `vc10 refs update {name}`",
                )
            )
            continue
        tol = Tolerance(**meta["tolerance"]) if "tolerance" in meta else case.tolerance
        obtained = render_case(renderer, case, recorded_options(meta, case))
        obtained = to_rgba8(obtained)
        comp = compare(expected, obtained, tol)
        if on_compared:
            on_compared(name, expected, obtained, comp)
        results.append(CheckResult(name, "pass" if comp.passed else "fail", comp.summary(), comp))
    return results


def table(results: list[CheckResult]) -> str:
    width = max([len(r.name) for r in results] + [4])
    lines = [f"{'case':<{width}}  {'status':<8} detail", f"{'-' * width}  {'-' * 8} ------"]
    lines += [f"{r.name:<{width}}  {r.status:<8} {r.detail}" for r in results]
    ok = sum(r.ok for r in results)
    lines.append(f"{ok} passed, {len(results) - ok} failed")
    return "\n".join(lines)


def stored_names(folder: Path | None = None) -> set[str]:
    folder = Path(folder or store_dir())
    return {p.stem for p in folder.glob("*.png")} | {p.stem for p in folder.glob("*.json")}


__all__ = [
    "CASES",
    "Case",
    "CheckResult",
    "check",
    "check_browser",
    "load_reference",
    "metadata",
    "stale_inputs",
    "stored_names",
    "table",
    "update",
]


BROWSER_FRAMES = [(s, aa, t) for s in ("solution", "template") for aa in (0, 1) for t in (0.0, 6.3)]


def check_browser(
    renderer: Renderer,
    assets_dir: Path,
    on_compared: Callable[[str, np.ndarray, np.ndarray, Comparison], None] | None = None,
) -> list[CheckResult]:
    """The course scene against the course page's own frames (``DIR/browser``), goal tolerance."""
    from vc10.compare.tolerance import BROWSER_TOLERANCE
    from vc10.core.scene import course_scene

    results = []
    for shaders, aa, t in BROWSER_FRAMES:
        name = f"browser-{shaders}-aa{aa}-t{t:g}"
        png = Path(assets_dir) / "browser" / f"{shaders}_aa{aa}_t{t:g}.png"
        if not png.is_file():
            results.append(CheckResult(name, "missing", f"{png}: no such browser frame"))
            continue
        expected = load_rgba(png)
        obtained = renderer.render(
            course_scene(assets_dir, shaders=shaders), t, RenderOptions(aa="msaa4" if aa else "none")
        )
        comp = compare(expected, obtained, BROWSER_TOLERANCE)
        if on_compared:
            on_compared(name, expected, obtained, comp)
        results.append(CheckResult(name, "pass" if comp.passed else "fail", comp.summary(), comp))
    return results
