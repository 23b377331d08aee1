"""What a frame needs, as plain frozen data: no GL, no file reading beyond the scene file.

A :class:`Scene` names the mesh, the images, the shaders and the passes; :class:`Camera` and
:class:`Light` hold the course's constants, and :func:`frame_matrices` turns them into the
uniforms of one frame at time ``t`` exactly as the course's JavaScript does (EXERCISE.md,
"Scene and frame"), quirks included.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10 (Ubuntu 22.04, Gradescope's base image)
    import tomli as tomllib

from vc10.core import transforms as tf
from vc10.core.resources import asset_path, shader_path
from vc10.errors import InputError, SceneError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise

NormalMode = Literal["solution", "template", "robust"]
NORMAL_MODES: tuple[str, ...] = ("solution", "template", "robust")
CUBE_FACES: tuple[str, ...] = ("px", "nx", "py", "ny", "pz", "nz")


@dataclass(frozen=True)
class Camera:
    """The course's cameras: baubles ``T * Rx(tilt) * Rz(yaw) * Rz(t * spin)``, sky ``T * Ry(-t * spin)``.

    ``tilt`` and ``yaw`` default to the literals -3.14/2 and 3.14/3 of the course (not pi).
    """

    fovy_deg: float = 45.0
    near: float = 0.1
    far: float = 100.0
    translation: tuple[float, float, float] = (0.0, -25.0, -60.0)
    tilt: float = -3.14 / 2
    yaw: float = 3.14 / 3
    spin: float = 0.5


@dataclass(frozen=True)
class Light:
    """Point light in model space (``lightPos``, w = 1); it turns with the model."""

    position: tuple[float, float, float] = (40.0 * math.sin(1.0), 40.0 * math.cos(1.0), 20.0)


@dataclass(frozen=True)
class Scene:
    """Everything one render needs. Paths are absolute once loaded; ``None`` means "not used".

    ``normals`` picks how vertex normals are summed: ``solution`` (plain face normals, the
    course solution's JavaScript), ``template`` (the template's acos weighting) or ``robust``.
    """

    mesh: Path
    vertex_shader: Path
    fragment_shader: Path
    base_color: Path | None = None
    normal_map: Path | None = None
    cubemap: Path | None = None
    skybox_vertex_shader: Path | None = None
    skybox_fragment_shader: Path | None = None
    baubles: bool = True
    skybox: bool = True
    size: tuple[int, int] = (1200, 900)
    normals: NormalMode = "solution"
    tangent_frames: Path | None = None  # .npz of per-triangle "tang", "bitang" replacing task 3a's formula
    camera: Camera = field(default_factory=Camera)
    light: Light = field(default_factory=Light)
    name: str = "scene"
    exercise: Exercise = LIGHTING  # whose contract the shaders follow: names, uniforms, samplers

    def __post_init__(self) -> None:
        w, h = self.size
        if not (1 <= w <= 16384 and 1 <= h <= 16384):
            raise SceneError(f"{self.name}: canvas size {w}x{h} is outside 1..16384")
        if self.normals not in NORMAL_MODES:
            raise SceneError(f"{self.name}: normals must be one of {', '.join(NORMAL_MODES)}, not {self.normals!r}")
        if self.skybox and self.cubemap is None:
            raise SceneError(f"{self.name}: the skybox pass needs a cube map")
        if self.skybox and (self.skybox_vertex_shader is None or self.skybox_fragment_shader is None):
            raise SceneError(f"{self.name}: the skybox pass needs its two shaders")

    def with_(self, **changes: object) -> Scene:
        """A copy with some fields changed (``dataclasses.replace``, re-validated)."""
        return replace(self, **changes)  # type: ignore[arg-type]


# --- where scenes come from -------------------------------------------------------------------


def _with_shaders(scene_kwargs: dict, shaders: str) -> dict:
    exercise: Exercise = scene_kwargs.setdefault("exercise", LIGHTING)
    if shaders not in exercise.shader_sets:
        raise SceneError(f"unknown shader set {shaders!r}; choose {', '.join(exercise.shader_sets)}")
    chosen = exercise.shader_sets[shaders]
    scene_kwargs.setdefault("vertex_shader", shader_path(chosen.vertex, exercise))
    scene_kwargs.setdefault("fragment_shader", shader_path(chosen.fragment, exercise))
    scene_kwargs.setdefault("skybox_vertex_shader", shader_path(exercise.skybox[0], exercise))
    scene_kwargs.setdefault("skybox_fragment_shader", shader_path(exercise.skybox[1], exercise))
    scene_kwargs.setdefault("normals", chosen.normals)
    return scene_kwargs


def default_scene(shaders: str = "solution", **overrides: object) -> Scene:
    """The embedded default: vc10's own generated assets (``scripts/make_assets.py``)."""
    kwargs: dict = dict(
        name="default",
        mesh=asset_path("baubles.obj"),
        base_color=asset_path("textures/base_color.png"),
        normal_map=asset_path("textures/normal.png"),
        cubemap=asset_path("cubemap"),
    )
    kwargs.update(overrides)
    return Scene(**_with_shaders(kwargs, shaders))


def course_scene(
    assets_dir: str | Path, shaders: str = "solution", exercise: Exercise = LIGHTING, **overrides: object
) -> Scene:
    """The course's scene from a folder in the exercise's layout (e.g. ``../shared/exercise``)."""
    root = Path(assets_dir).resolve()
    layout = exercise.layout
    if layout is None:
        raise SceneError(f"{exercise.name}: the exercise names no asset folder layout")
    if not (root / layout.mesh).is_file():
        raise SceneError(
            f"{root}: not an exercise folder (no {layout.mesh}); expected "
            f"{layout.mesh}, {layout.base_color.split('/')[0]}/ and {layout.cubemap}/"
        )
    kwargs: dict = dict(
        name="course",
        mesh=root / layout.mesh,
        base_color=root / layout.base_color,
        normal_map=root / layout.normal_map,
        cubemap=root / layout.cubemap,
        exercise=exercise,
    )
    kwargs.update(overrides)
    return Scene(**_with_shaders(kwargs, shaders))


def load_scene(path: str | Path) -> Scene:
    """Read a scene from TOML; relative paths are relative to the TOML file.

    Keys: ``mesh``, ``base_color``, ``normal_map``, ``cubemap``, ``vertex_shader``,
    ``fragment_shader`` (or ``shaders = "solution" | "template"``), ``baubles``, ``skybox``,
    ``size = [w, h]``, ``normals``, ``exercise`` (``"lighting"``, ``"package.module:NAME"`` or
    ``"week12.py:NAME"``, a file relative to the TOML), and tables ``[camera]`` and ``[light]``.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SceneError(f"{path}: no such scene file") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SceneError(f"{path}: not valid TOML ({exc})") from None
    base = path.parent.resolve()
    known = {f for f in Scene.__dataclass_fields__} | {"shaders"}
    unknown = set(data) - known
    if unknown:
        raise SceneError(f"{path}: unknown keys {sorted(unknown)}")
    kwargs: dict = {"name": data.pop("name", path.stem)}
    if "exercise" in data:
        from vc10.exercise.load import load_exercise

        where, sep, attr = str(data.pop("exercise")).rpartition(":")
        spec = f"{(base / where).resolve()}:{attr}" if sep and where.endswith(".py") else f"{where}{sep}{attr}"
        try:
            kwargs["exercise"] = load_exercise(spec)
        except InputError as exc:
            raise SceneError(f"{path}: {exc}") from None
    for key in (
        "mesh",
        "base_color",
        "normal_map",
        "cubemap",
        "vertex_shader",
        "fragment_shader",
        "skybox_vertex_shader",
        "skybox_fragment_shader",
    ):
        if key in data:
            value = data.pop(key)
            kwargs[key] = None if value in ("", None) else (base / value).resolve()
    if "size" in data:
        kwargs["size"] = tuple(int(v) for v in data.pop("size"))
    if "camera" in data:
        kwargs["camera"] = Camera(**_tuples(data.pop("camera")))
    if "light" in data:
        kwargs["light"] = Light(**_tuples(data.pop("light")))
    shaders = data.pop("shaders", "solution")
    kwargs.update(data)
    try:
        return Scene(**_with_shaders(kwargs, shaders))
    except TypeError as exc:
        raise SceneError(f"{path}: {exc}") from None


def _tuples(table: dict) -> dict:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}


# --- the frame's matrices -----------------------------------------------------------------------


@dataclass(frozen=True)
class FrameMatrices:
    """The uniforms of one frame, float32, column-vector convention (upload with ``to_gl``)."""

    projection: np.ndarray
    model: np.ndarray
    model_normal: np.ndarray
    view: np.ndarray
    model_view: np.ndarray
    light_pos: np.ndarray
    skybox_view: np.ndarray
    skybox_projection_view_inv: np.ndarray
    t: float = 0.0  # the frame's time in seconds (for an exercise's time-dependent uniforms)


def frame_matrices(camera: Camera, light: Light, size: tuple[int, int], t: float) -> FrameMatrices:
    """The course's matrices at time ``t`` seconds (EXERCISE.md, "Scene and frame")."""
    w, h = size
    proj = tf.perspective(camera.fovy_deg * math.pi / 180.0, w / h, camera.near, camera.far)
    model = tf.identity()
    inv = tf.invert(model)
    model_normal = tf.transpose(inv if inv is not None else model)

    view = tf.translate(tf.identity(), camera.translation)
    view = tf.rotate_x(view, camera.tilt)
    view = tf.rotate_z(view, camera.yaw)
    view = tf.rotate_z(view, t * camera.spin)
    # gl-matrix's multiply(out, model, view): identical to view while the model is identity.
    model_view = tf.multiply(model, view)

    sky = tf.translate(tf.identity(), camera.translation)
    sky = tf.rotate_y(sky, -t * camera.spin)
    pv = tf.gl_elements(tf.multiply(proj, sky)).copy()
    pv[[3, 7, 11]] = 0.0  # quirk: the bottom row's x, y, z, not the translation
    pv_inv = tf.invert(tf.from_gl_elements(pv))
    if pv_inv is None:  # gl-matrix would leave the output unchanged; the course never gets here
        raise SceneError("the skybox's projection-view matrix is singular")

    lx, ly, lz = light.position
    return FrameMatrices(
        projection=proj,
        model=model,
        model_normal=model_normal,
        view=view,
        model_view=model_view,
        light_pos=np.array([lx, ly, lz, 1.0], dtype=np.float32),
        skybox_view=sky,
        skybox_projection_view_inv=pv_inv,
        t=float(t),
    )
