"""Deliberately wrong versions of a scene: what a tolerance must *not* forgive.

Each variant writes its modified input (an image, a shader) into a scratch folder and returns the
changed scene. The tolerance study (``scripts/tolerance_study.py``) and the tests use them to show
that the default tolerance fails every one of them while passing other rasterizers.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable
from pathlib import Path

from PIL import Image

from vc10.core.scene import CUBE_FACES, Light, Scene
from vc10.core.shaders import ShaderSource
from vc10.grading.handin.regions import find_regions
from vc10.grading.handin.splicing import replace_region


def _copy_cubemap(scene: Scene, work: Path) -> Path:
    assert scene.cubemap is not None
    folder = work / "cubemap"
    folder.mkdir(parents=True, exist_ok=True)
    for face in CUBE_FACES:
        src = next(Path(scene.cubemap).glob(f"{face}.*"))
        shutil.copy(src, folder / src.name)
    return folder


def texture_flipped_v(scene: Scene, work: Path) -> Scene:
    assert scene.base_color is not None
    work.mkdir(parents=True, exist_ok=True)
    out = work / "base_flipped.png"
    with Image.open(scene.base_color) as im:
        im.transpose(Image.Transpose.FLIP_TOP_BOTTOM).save(out)
    return scene.with_(base_color=out)


def light_moved_1deg(scene: Scene, work: Path) -> Scene:
    x, y, z = scene.light.position
    a = math.radians(1.0)
    return scene.with_(light=Light(position=(x * math.cos(a) - y * math.sin(a), x * math.sin(a) + y * math.cos(a), z)))


def _edit_shader(scene: Scene, work: Path, name: str, edit: Callable[[str], str]) -> Scene:
    text = Path(scene.fragment_shader).read_text(encoding="utf-8")
    changed = edit(text)
    if changed == text:
        raise ValueError(f"variant {name}: the edit did not apply to {scene.fragment_shader}")
    work.mkdir(parents=True, exist_ok=True)
    out = work / f"{name}.frag"
    out.write_text(changed, encoding="utf-8")
    return scene.with_(fragment_shader=out)


def exponent_40(scene: Scene, work: Path) -> Scene:
    return _edit_shader(scene, work, "exponent40", lambda s: s.replace("), 50.0)", "), 40.0)"))


def normal_map_ignored(scene: Scene, work: Path) -> Scene:
    """The exercise's own known mistake of that name, in the scene's fragment shader."""
    exercise = scene.exercise
    mistake = next(m for m in exercise.mistakes if m.name == "normal map ignored")

    def edit(text: str) -> str:
        regions = find_regions(ShaderSource(text, "solution"), exercise)
        return replace_region(regions, mistake.task, mistake.body, "no normal map").text

    return _edit_shader(scene, work, "no_normal_map", edit)


def cube_face_rotated(scene: Scene, work: Path) -> Scene:
    folder = _copy_cubemap(scene, work)
    face = next(folder.glob("px.*"))
    with Image.open(face) as im:
        im.transpose(Image.Transpose.ROTATE_90).save(face)
    return scene.with_(cubemap=folder)


WRONG: dict[str, Callable[[Scene, Path], Scene]] = {
    "texture flipped in v": texture_flipped_v,
    "light moved 1 degree": light_moved_1deg,
    "specular exponent 40": exponent_40,
    "one cube face rotated": cube_face_rotated,
    "normal map ignored": normal_map_ignored,
}
"""The wrong renders the default tolerance must fail (where they change the picture at all)."""
