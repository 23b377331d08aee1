"""Frames that do not change between runs (the reference solution's, at the rubric's times),
kept in the disk cache so that a grading child renders only what is the student's.

A frame is a pure function of what it is drawn from, and the key holds all of it: the bytes of
every file the scene's passes read (shaders, mesh, textures, cube faces, tangent frames), every
other field of the scene (size, passes, normals, camera, light), the time, the render options,
the driver (GL_RENDERER and GL_VERSION, as the cube map's mip chain is keyed), the exercise (its
data, and the source files of the functions that compute its uniforms) and the source of vc10's
own renderer (``vc10/core`` and ``vc10/exercise``), so an edit to any of them is a miss, never a
stale frame. Where the exercise's functions have no source file to hash, nothing is cached.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import re
from collections.abc import Callable
from dataclasses import asdict, fields, is_dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

    from vc10.core.diskcache import AssetCache
    from vc10.core.render import Renderer, RenderOptions
    from vc10.core.scene import Scene
    from vc10.exercise.model import Exercise

_CODE = Path(__file__).resolve().parents[1]


@cache
def _vc10_code() -> str:
    """sha256 over the renderer's own source: an edited vc10 never reads an old frame."""
    h = hashlib.sha256()
    for folder in ("core", "exercise"):
        for path in sorted((_CODE / folder).glob("*.py")):
            h.update(path.name.encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


def _canonical(obj: Any) -> Any:
    """``obj`` as JSON-able data that does not depend on the process: sets sorted (their order
    follows string hashing, which differs per process), functions by name."""
    if is_dataclass(obj) and not isinstance(obj, type):
        return [type(obj).__name__, {f.name: _canonical(getattr(obj, f.name)) for f in fields(obj)}]
    if isinstance(obj, dict):
        return sorted([_canonical(k), _canonical(v)] for k, v in obj.items())
    if isinstance(obj, (set, frozenset)):
        return sorted(json.dumps(_canonical(v), sort_keys=True) for v in obj)
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if callable(obj):
        return f"{getattr(obj, '__module__', '?')}:{getattr(obj, '__qualname__', '?')}"
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return re.sub(r" at 0x[0-9a-fA-F]+>", ">", repr(obj))


@cache  # an Exercise is hashed by identity: once per exercise and process
def exercise_fingerprint(exercise: Exercise) -> str | None:
    """The exercise as data, with the source of its uniforms' functions; None if one has none."""
    text = json.dumps(_canonical(exercise), sort_keys=True)
    files = set()
    for iface in exercise.interfaces.values():
        for uniform in iface.uniforms.values():
            if uniform.value is None:
                continue
            try:
                files.add(inspect.getsourcefile(uniform.value))
            except TypeError:
                return None
    if None in files:
        return None
    h = hashlib.sha256(text.encode())
    for name in sorted(f for f in files if f):
        h.update(Path(name).read_bytes())
    return h.hexdigest()


def scene_inputs(scene: Scene) -> list[Path]:
    """Every file a render of ``scene`` reads, in a fixed order."""
    from vc10.core.scene import CUBE_FACES

    files = [scene.vertex_shader, scene.fragment_shader, scene.mesh, scene.base_color, scene.normal_map]
    if scene.skybox:
        files += [scene.skybox_vertex_shader, scene.skybox_fragment_shader]
    files.append(scene.tangent_frames)
    out = [Path(f) for f in files if f is not None]
    if scene.cubemap is not None:
        out += [p for name in CUBE_FACES for p in sorted(Path(scene.cubemap).glob(f"{name}.*")) if p.is_file()]
    return out


def cached_arrays(
    renderer: Renderer,
    disk: AssetCache | None,
    scene: Scene,
    t: float,
    options: RenderOptions,
    build: Callable[[], dict[str, np.ndarray]],
    stored: str,
) -> dict[str, np.ndarray]:
    """``build()`` (what a render of ``scene`` at ``t`` with ``options`` gives: the frame, as its
    caller stores it, ``stored`` naming the arrays and their form: part of the key, so a caller
    that stores something else never reads an entry of another form), read from ``disk`` where
    an earlier run built it."""
    fingerprint = exercise_fingerprint(scene.exercise) if disk is not None else None
    if disk is None or fingerprint is None:
        return build()
    fields = {
        "size": scene.size,
        "baubles": scene.baubles,
        "skybox": scene.skybox,
        "normals": scene.normals,
        "camera": asdict(scene.camera),
        "light": asdict(scene.light),
    }
    info = renderer.ctx.info
    params = json.dumps(
        {
            "scene": fields,
            "t": repr(float(t)),
            "options": asdict(options),
            "driver": f"{info.get('GL_RENDERER', '?')} | {info.get('GL_VERSION', '?')}",
            "exercise": fingerprint,
            "vc10": _vc10_code(),
            "stored": stored,
        },
        sort_keys=True,
        default=str,
    )
    return disk.arrays("frame", scene_inputs(scene), params, build)
