"""vc10: a headless renderer and test harness for the lighting-and-shading exercise."""

from __future__ import annotations

from .context import ContextInfo, context_info, create_context
from .errors import (AssetError, ContextError, GLFailure, InputError, ReferenceMissingError,
                     SceneError, ShaderCompileError, ShaderError, ShaderInterfaceError, Vc10Error)
from .render import RenderOptions, Renderer
from .scene import Camera, Light, Scene, course_scene, default_scene, load_scene

__version__ = "0.1.0"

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
