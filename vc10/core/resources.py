"""Files that ship inside vc10: shaders (``shaders/`` in the repository, ``vc10/_shaders``
installed) and the generated default assets (``assets/``, ``vc10/_assets``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from vc10.errors import SceneError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise


def shader_path(name: str, exercise: Exercise = LIGHTING) -> Path:
    """A shader of ``exercise``: from its own folders first, then those vc10 ships (``shaders/``
    in the repository, ``vc10/_shaders`` installed)."""
    for folder in exercise.shader_dirs:
        if (folder / name).is_file():
            return folder / name
    path = Path(str(resources.files("vc10._shaders") / name))
    if not path.is_file():
        raise SceneError(f"vc10 ships no shader named {name!r} (looked in {path.parent})")
    return path


def asset_path(name: str) -> Path:
    """An asset shipped with vc10 (``assets/`` in the repository)."""
    return Path(str(resources.files("vc10._assets") / name))


SHADER_SETS: tuple[str, ...] = tuple(LIGHTING.shader_sets)
"""The course exercise's shader sets (``--shaders``)."""


def gradescope_file(name: str) -> Path:
    """Gradescope's ``setup.sh`` or ``run_autograder`` (``scripts/gradescope`` in the repository)."""
    return Path(str(resources.files("vc10._gradescope") / name))
