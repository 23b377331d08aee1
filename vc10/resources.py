"""Files that ship inside vc10: shaders (``shaders/`` in the repository, ``vc10/_shaders``
installed) and the generated default assets (``assets/``, ``vc10/_assets``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .errors import SceneError


def shader_path(name: str) -> Path:
    """A shader shipped with vc10 (``shaders/`` in the repository, ``vc10/_shaders`` installed)."""
    path = Path(str(resources.files("vc10._shaders") / name))
    if not path.is_file():
        raise SceneError(f"vc10 ships no shader named {name!r} (looked in {path.parent})")
    return path


def asset_path(name: str) -> Path:
    """An asset shipped with vc10 (``assets/`` in the repository)."""
    return Path(str(resources.files("vc10._assets") / name))


SHADER_SETS: dict[str, tuple[str, str]] = {
    "solution": ("bauble.vert", "solution.frag"),
    "template": ("bauble.vert", "template.frag"),
}
