"""The course's lighting-and-shading exercise (EXERCISE.md), as data: the one home of its contract.

Every name a student's shader shares with the framework, every file name of the course's folder
and of a hand-in, the tasks, their markers and fallbacks and the JavaScript task are here, the
known mistakes beside them (``vc10.exercise.lighting_mistakes``); the renderer (``vc10.core``)
and the grader (``vc10.grading``) read them from an :class:`~vc10.exercise.model.Exercise` and
spell none of their own. The float64 formulas of the solution are in ``vc10.exercise.formulas``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vc10.exercise.lighting_mistakes import MISTAKES
from vc10.exercise.model import (
    Attribute,
    Exercise,
    Fallback,
    Interface,
    JSTask,
    Layout,
    Sampler,
    ShaderSet,
    Task,
    Uniform,
)

# --- the shader interface (EXERCISE.md, "Shader interface") --------------------------------------


def _m(name: str):
    """A uniform read off the frame's matrices (by field name)."""
    return lambda frame: getattr(frame, name)


def _page_camera_pos(frame) -> np.ndarray:
    """ex11.js's ``vec4.fromValues(viewMatrix[3], viewMatrix[7], viewMatrix[11], 1.0)``: entries of
    the column-major array's last row, (0, 0, 0, 1) for the course's view matrix."""
    flat = np.asarray(frame.view, np.float32).T.ravel()  # as gl-matrix stores it
    return np.array([flat[3], flat[7], flat[11], 1.0], np.float32)


INTERFACES: dict[str, Interface] = {
    "bauble.vert": Interface(
        attributes={
            "aVertexPosition": Attribute("vec4", "positions", "3f"),
            "aVertexColor": Attribute("vec4", "colors", "4f"),
            "aVertexNormal": Attribute("vec3", "normals", "3f"),
            "aVertexTangent": Attribute("vec3", "tangents", "3f"),
            "aVertexBitangent": Attribute("vec3", "bitangents", "3f"),
            "aTextureCoord": Attribute("vec2", "uvs", "2f"),
        },
        uniforms={
            "lightPos": Uniform("vec4", _m("light_pos")),
            "uModelMatrix": Uniform("mat4", _m("model")),
            "uModelNormalMatrix": Uniform("mat4", _m("model_normal")),
            "uViewMatrix": Uniform("mat4", _m("view")),
            "uModelViewMatrix": Uniform("mat4", _m("model_view")),
            "uProjectionMatrix": Uniform("mat4", _m("projection")),
        },
        # The framework feeds these; without them nothing (or nothing right) is drawn.
        required=frozenset({"aVertexPosition", "uModelViewMatrix", "uProjectionMatrix"}),
    ),
    "bauble.frag": Interface(
        uniforms={
            "uCameraPos": Uniform("vec4"),  # declared, never set by the course's framework: (0, 0, 0, 0)
            # ex11.js sets `cameraPos` on the bauble program: a shader that declares it reads this.
            "cameraPos": Uniform("vec4", _page_camera_pos),
            "uViewSkyboxMatrix": Uniform("mat4", _m("skybox_view")),
        },
        samplers={
            "uSamplerTexture": Sampler("sampler2D", 0, "base_color"),
            "uSamplerNormalMap": Sampler("sampler2D", 1, "normal_map"),
            "uSamplerEnvMap": Sampler("samplerCube", 2, "cubemap"),
        },
        varyings={
            "world_normal": "vec4",
            "world_pos": "vec4",
            "world_light": "vec4",
            "world_tang": "vec4",
            "world_bitang": "vec4",
            "color": "vec4",
            "texCoord": "vec2",
        },
        # a fragment shader may drop what its tasks do not use
    ),
    "skybox.vert": Interface(
        attributes={"aPosition": Attribute("vec4", "strip", "2f")},
        required=frozenset({"aPosition"}),
    ),
    "skybox.frag": Interface(
        uniforms={"uProjectionViewInvMatrix": Uniform("mat4", _m("skybox_projection_view_inv"))},
        samplers={"uSamplerSkybox": Sampler("samplerCube", 0, "cubemap")},
        required=frozenset({"uProjectionViewInvMatrix", "uSamplerSkybox"}),
        declared_unused=frozenset({"uProjectionMatrix", "uModelSkyboxMatrix", "uViewMatrix"}),
    ),
}

# --- the tasks (EXERCISE.md, "What students hand in") ---------------------------------------------

_FLOATS = r"\bfloat\s+(?:ambient|diffuse|specular)\s*=[^;]*;"  # the template's statements that bound
_PHONG_CALL = r"\bvec2\s+\w+\s*=\s*computeDiffuseSpecIntens\b"  # the regions, outside them
_ALPHA = r"\bvColor\s*(?:\[\s*3\s*\]|\.a|\.w)\s*=[^;]*;"
_FRAG = r"\bgl_FragColor\s*="

TASKS: tuple[Task, ...] = (
    Task(
        1,
        "Task 1: Phong",
        "1a",
        "computeDiffuseSpecIntens",
        "function",
        test="phong",
        topic="lighting",
        tag="task1",
        fallback=Fallback(),
    ),
    Task(
        2,
        "Task 2: Texture",
        "2b",
        "txtColor",
        "variable",
        topic="texture",
        tag="task2",
        coded_texture=True,
        fallback=Fallback(after=_FLOATS, before=_PHONG_CALL),
        test="texture",
    ),
    Task(
        3,
        "Task 3: Normal mapping",
        "3a",
        "normal",
        "variable",
        topic="normal mapping",
        tag="task3",
        fallback=Fallback(after=_FLOATS, before=_PHONG_CALL),
        test="normalmap",
    ),
    Task(
        4,
        "Task 4: Reflection",
        "4a",
        "colReflected",
        "variable",
        topic="reflection",
        tag="task4",
        later_only_hint="Your reflection is right at t = 0 but not once the skybox turns: rotate it by "
        "uViewSkyboxMatrix.",
        fallback=Fallback(after=_ALPHA, before=_FRAG, after_required=True),
        test="reflection",
    ),
)

JAVASCRIPT = JSTask(
    "Task 3: Tangents (JavaScript)",
    3,
    "3a",
    "task3-js",
    main_files=("ex11.js", "ex10.js", "sol11.js", "sol10.js"),
    after="Task 3: Normal mapping",
    page_modules=(
        ("/shaders/vertexShader.js", "bauble.vert"),
        ("/shaders/fragmentShader.js", "template.frag"),
        ("/shaders/skyboxVertexShader.js", "skybox.vert"),
        ("/shaders/skyboxFragmentShader.js", "skybox.frag"),
    ),
    fragment_module="/shaders/fragmentShader.js",
    solution=(
        "    tang[0] = M_inv[0] * a[0] + M_inv[1] * b[0];\n"
        "    tang[1] = M_inv[0] * a[1] + M_inv[1] * b[1];\n"
        "    tang[2] = M_inv[0] * a[2] + M_inv[1] * b[2];\n"
        "    bitang[0] = M_inv[2] * a[0] + M_inv[3] * b[0];\n"
        "    bitang[1] = M_inv[2] * a[1] + M_inv[3] * b[1];\n"
        "    bitang[2] = M_inv[2] * a[2] + M_inv[3] * b[2];\n"
        "    vec3.normalize(tang, tang);\n"
        "    vec3.normalize(bitang, bitang);\n"
    ),
)

LIGHTING = Exercise(
    name="lighting and shading",
    interfaces=INTERFACES,
    shader_sets={
        "solution": ShaderSet("bauble.vert", "solution.frag", "solution"),
        # the template's JavaScript weights face normals by acos(a.b); the solution's does not
        "template": ShaderSet("bauble.vert", "template.frag", "template"),
    },
    skybox=("skybox.vert", "skybox.frag"),
    tasks=TASKS,
    rubric=Path(__file__).with_name("lighting_rubric.toml"),
    layout=Layout(
        mesh="decorations.obj",
        base_color="textures/bauble_BaseColor.png",
        normal_map="textures/bauble__normal.png",
        cubemap="cubemaps/christmas_polyhaven",
        fragment_shader="shaders/fragmentShader.js",
    ),
    javascript=JAVASCRIPT,
    mistakes=MISTAKES,
)
"""The course's exercise; the default of every scene and rubric."""
