"""vc10: a headless renderer and test harness for the lighting-and-shading exercise.

The public names below are imported on first use (PEP 562), so that ``import vc10.<module>``
(the pytest plugin in every pytest run of an environment with vc10, say) loads only what that
module needs, not numpy and moderngl.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from vc10.errors import (
    AssetError,
    ContextError,
    GLFailure,
    InputError,
    ReferenceMissingError,
    SceneError,
    ShaderCompileError,
    ShaderError,
    ShaderInterfaceError,
    Vc10Error,
)

if TYPE_CHECKING:
    from vc10.core.context import ContextInfo, context_info, create_context
    from vc10.core.render import Renderer, RenderOptions
    from vc10.core.scene import Camera, Light, Scene, course_scene, default_scene, load_scene

__version__ = "0.1.0"

_LAZY = {
    "ContextInfo": "core.context",
    "context_info": "core.context",
    "create_context": "core.context",
    "RenderOptions": "core.render",
    "Renderer": "core.render",
    "Camera": "core.scene",
    "Light": "core.scene",
    "Scene": "core.scene",
    "course_scene": "core.scene",
    "default_scene": "core.scene",
    "load_scene": "core.scene",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'vc10' has no attribute {name!r}")


__all__ = [
    "AssetError",
    "Camera",
    "ContextError",
    "ContextInfo",
    "GLFailure",
    "InputError",
    "Light",
    "ReferenceMissingError",
    "RenderOptions",
    "Renderer",
    "Scene",
    "SceneError",
    "ShaderCompileError",
    "ShaderError",
    "ShaderInterfaceError",
    "Vc10Error",
    "__version__",
    "context_info",
    "course_scene",
    "create_context",
    "default_scene",
    "load_scene",
]
