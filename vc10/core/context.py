"""The one place an OpenGL context is created: standalone EGL, no window, no X server.

Mesa's llvmpipe is the reference rasterizer; an NVIDIA EGL driver works the same way. The context
is passed explicitly to everything that needs it; vc10 keeps no global context.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any

import moderngl

from vc10.errors import ContextError

REQUIRED_GL = 330

_INSTALL_HINT = (
    "vc10 needs an EGL driver with OpenGL 3.3 core. On Debian/Ubuntu install Mesa's: "
    "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 "
    "(llvmpipe renders on the CPU; no GPU or display is needed)"
)

_ES100_VS = "#version 100\nattribute vec4 p;\nvoid main() { gl_Position = p; }\n"
_ES100_FS = "#version 100\nprecision highp float;\nvoid main() { gl_FragColor = vec4(1.0); }\n"


def create_context(require: int = REQUIRED_GL) -> moderngl.Context:
    """Create a standalone EGL context, or raise :class:`ContextError` saying what to install.

    Objects are released explicitly by their owners (``gc_mode`` stays off, since moderngl's
    default would otherwise leak silently); release the context itself with ``ctx.release()``.
    """
    try:
        # passed as a mapping: moderngl's type stubs give ``backend`` the wrong type
        options: dict[str, Any] = {"backend": "egl", "require": require}
        if sys.platform.startswith("linux"):
            # the sonames glvnd and Mesa install; glcontext would otherwise run `ldconfig -p`
            # twice to find them (about 30 ms of a grading child's start). Its own environment
            # variables (GLCONTEXT_LINUX_LIBEGL, ...) still override them.
            options.update(libgl="libGL.so.1", libegl="libEGL.so.1")
        ctx = moderngl.create_standalone_context(**options)
    except Exception as exc:  # moderngl raises plain Exception for a missing libEGL
        raise ContextError(
            f"cannot create an EGL OpenGL {require // 100}.{require % 100 // 10} context ({exc}). {_INSTALL_HINT}"
        ) from exc
    if ctx.version_code < require:
        version = ctx.info.get("GL_VERSION", "?")
        ctx.release()
        raise ContextError(
            f"the EGL driver offers OpenGL {version}, vc10 needs "
            f"{require // 100}.{require % 100 // 10} core. {_INSTALL_HINT}"
        )
    return ctx


@dataclass(frozen=True)
class ContextInfo:
    """What a frame was rendered with: goes into logs and reference metadata."""

    renderer: str
    vendor: str
    version: str
    max_samples: int
    glsl_es100: bool

    def lines(self) -> list[str]:
        return [
            f"renderer      {self.renderer}",
            f"vendor        {self.vendor}",
            f"GL version    {self.version}",
            f"GL_MAX_SAMPLES {self.max_samples}",
            f"GLSL ES 1.00  {'accepted' if self.glsl_es100 else 'REJECTED'}",
        ]


def context_info(ctx: moderngl.Context) -> ContextInfo:
    """Describe ``ctx``, including whether it compiles the exercise's GLSL ES 1.00."""
    with ctx:
        try:
            prog = ctx.program(vertex_shader=_ES100_VS, fragment_shader=_ES100_FS)
            prog.release()
            es100 = True
        except moderngl.Error:
            es100 = False
        return ContextInfo(
            renderer=str(ctx.info.get("GL_RENDERER", "?")),
            vendor=str(ctx.info.get("GL_VENDOR", "?")),
            version=str(ctx.info.get("GL_VERSION", "?")),
            max_samples=int(ctx.max_samples),
            glsl_es100=es100,
        )
