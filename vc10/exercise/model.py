"""What an exercise is, as plain frozen data: no GL, no numpy, no file reading.

An :class:`Exercise` says everything the renderer and the grader need to know about one week of
the course: the shader interface of each program (attributes and where their data comes from,
uniforms and how each is computed, samplers and the texture they are bound to, varyings), the
shaders vc10 ships for it, the folder layout of its assets and of a student's hand-in, its tasks
(labels, markers, the one name that crosses each region's border, how each is graded), the
JavaScript task, and the known mistakes with the hint each one earns. ``vc10.exercise.lighting``
is the course's lighting-and-shading exercise; a test defines a second one from these classes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any, Literal

UniformValue = Callable[[Any], Any]
"""``frame -> value``: ``frame`` is a :class:`vc10.core.scene.FrameMatrices` (its matrices, the
light and the time ``t``); a matrix is returned as a 4x4 array (uploaded column-major), a vector or
float as numbers."""


@dataclass(frozen=True)
class Uniform:
    """A uniform the framework sets every frame; ``value=None``: declared, but left unset (it reads 0)."""

    type: str
    value: UniformValue | None = None


@dataclass(frozen=True)
class Sampler:
    """A sampler, the texture unit the framework binds, and which of the scene's textures it is."""

    type: Literal["sampler2D", "samplerCube"]
    unit: int
    texture: Literal["base_color", "normal_map", "cubemap"]


@dataclass(frozen=True)
class Attribute:
    """A vertex attribute and the array of :class:`vc10.core.mesh.MeshData` that feeds it."""

    type: str
    source: str  # MeshData field: positions, colors, normals, tangents, bitangents, uvs
    format: str  # moderngl buffer format


@dataclass(frozen=True)
class Interface:
    """One shader's contract: names and types, and which of them a shader must declare.

    ``declared_unused`` are uniforms the course's own shader declares and never uses, and the
    framework never sets: declaring them earns no warning."""

    attributes: dict[str, Attribute] = field(default_factory=dict)
    uniforms: dict[str, Uniform] = field(default_factory=dict)
    samplers: dict[str, Sampler] = field(default_factory=dict)
    varyings: dict[str, str] = field(default_factory=dict)
    required: frozenset[str] = frozenset()
    declared_unused: frozenset[str] = frozenset()

    def declared(self) -> dict[str, dict[str, str]]:
        """``qualifier -> {name: type}``, as a shader declares them."""
        out: dict[str, dict[str, str]] = {}
        if self.attributes:
            out["attribute"] = {n: a.type for n, a in self.attributes.items()}
        uniforms = {n: u.type for n, u in self.uniforms.items()} | {n: s.type for n, s in self.samplers.items()}
        if uniforms:
            out["uniform"] = uniforms
        if self.varyings:
            out["varying"] = dict(self.varyings)
        return out


@dataclass(frozen=True)
class ShaderSet:
    """Shaders vc10 ships (file names under ``shaders/``) and the vertex-normal rule that goes with them."""

    vertex: str
    fragment: str
    normals: Literal["solution", "template", "robust"] = "solution"


@dataclass(frozen=True)
class Fallback:
    """Where a task's region sits in the template when its markers are damaged.

    A ``function`` region is the definition of ``Task.defines`` before ``main``. A ``variable``
    region lies inside ``main``, after the last statement matching ``after`` and before the first
    matching ``before`` (regular expressions over the code, comments blanked), and must declare
    ``Task.defines``. Two tasks with the same bounds share the slot: the first ends with its last
    use of its name before the second's declaration."""

    after: str = ""
    before: str = ""
    after_required: bool = False  # without a statement matching ``after`` the region is not found
    # (otherwise it starts at the top of main)


@dataclass(frozen=True)
class Task:
    """One task of the fragment shader, as the course's template lays it out."""

    number: int
    name: str  # the test's name in results.json
    label: str  # the course's marker label (TASK 2b)
    defines: str  # the one name that crosses the region's border
    kind: Literal["function", "variable"]
    # The test that grades it: a module of ``vc10.grading.checks`` by its short name ("phong",
    # "texture", ...; "rendered": renders against the solution's, explained by the known mistakes),
    # or an exercise's own test module by its dotted path (``grade(bench, regions, task)``).
    test: str = "rendered"
    topic: str = ""  # "Your {topic} matches the course solution"
    tag: str = ""  # results.json tag
    coded_texture: bool = False  # also graded with a texture coded by (u, v)
    later_only_hint: str = ""  # the summary when it is right at t = 0 only
    fallback: Fallback | None = None


@dataclass(frozen=True)
class JSTask:
    """A task in the exercise's JavaScript, run as the page runs it (``vc10.grading.checks.jsrun``)."""

    name: str
    number: int  # the task it is half of
    label: str  # the marker label in the JavaScript file
    tag: str
    main_files: tuple[str, ...]  # the exercise's main JavaScript file, by the names it goes by
    after: str  # the test comes after this one in results.json
    solution: str = ""  # the course solution's region: the page it runs in is the reference
    # what the main file imports, for a hand-in without its own: URL path -> vc10's shader file of
    # the same text (``vc10/_shaders``); ``fragment_module``'s text is the hand-in's own GLSL
    page_modules: tuple[tuple[str, str], ...] = ()
    fragment_module: str = ""
    test: str = "tangents"  # its test module, as ``Task.test`` (``begin(bench, sub, js)``, ``grade(bench, pending)``)


@dataclass(frozen=True)
class Mistake:
    """A typical wrong answer: the region that produces it and what to tell the student."""

    task: int
    name: str
    body: str
    hint: str


@dataclass(frozen=True)
class Layout:
    """File names: the course's asset folder, and a student's hand-in."""

    mesh: str
    base_color: str
    normal_map: str
    cubemap: str
    fragment_shader: str  # inside a submission folder

    def missing(self, folder: Path) -> list[str]:
        """What an asset folder in this layout lacks (the mesh, the two textures, the cube map's folder)."""
        files = [n for n in (self.mesh, self.base_color, self.normal_map) if not (folder / n).is_file()]
        return files + ([self.cubemap] if not (folder / self.cubemap).is_dir() else [])


@dataclass(frozen=True, eq=False)
class Exercise:
    """One week of the course, as data (see the module docstring). Compared and hashed by
    identity, so a :class:`~vc10.core.scene.Scene` that holds one stays hashable."""

    name: str
    interfaces: dict[str, Interface]  # role -> contract: bauble.vert, bauble.frag, skybox.vert, skybox.frag
    shader_sets: dict[str, ShaderSet]  # "solution", "template", ...
    skybox: tuple[str, str]  # the skybox pass's vertex and fragment shader files
    tasks: tuple[Task, ...]
    rubric: Path  # the default rubric (TOML): weights, times, tolerances
    layout: Layout | None = None
    javascript: JSTask | None = None
    mistakes: tuple[Mistake, ...] = ()
    shader_dirs: tuple[Path, ...] = ()  # where shader_sets' files live, before vc10's own shaders/

    @property
    def fragment_shader_file(self) -> PurePosixPath:
        """Where a hand-in keeps the fragment shader (the course's ``shaders/fragmentShader.js``)."""
        return PurePosixPath(self.layout.fragment_shader if self.layout else "fragmentShader.js")

    mesh_pass = "bauble"
    """The pass that draws the mesh (its shaders' roles ``bauble.vert`` and ``bauble.frag``),
    whose fragment shader a student hands in."""
    skybox_pass = "skybox"
    """The pass that draws the cube map behind it."""

    @staticmethod
    def roles(pass_: str) -> tuple[str, str]:
        """The roles (keys of ``interfaces``) of a pass's vertex and fragment shader."""
        return f"{pass_}.vert", f"{pass_}.frag"

    @property
    def vertex_role(self) -> str:
        """The role of the mesh pass's vertex shader (the course's, never a student's)."""
        return self.roles(self.mesh_pass)[0]

    @property
    def fragment_role(self) -> str:
        """The role of the shader a student hands in: the mesh pass's fragment shader, whose
        regions are graded."""
        return self.roles(self.mesh_pass)[1]

    @property
    def fragment_interface(self) -> Interface:
        """The contract of the shader a student hands in: its varyings, uniforms and samplers."""
        return self.interfaces[self.fragment_role]

    def task(self, number: int) -> Task:
        for t in self.tasks:
            if t.number == number:
                return t
        raise KeyError(f"{self.name} has no task {number}")

    @property
    def test_names(self) -> tuple[str, ...]:
        """Every test of results.json, in the order a student reads them."""
        names = [t.name for t in self.tasks]
        if self.javascript is not None:
            names.insert(names.index(self.javascript.after) + 1, self.javascript.name)
        return tuple(names)

    @property
    def test_tags(self) -> dict[str, str]:
        tags = {t.name: t.tag or f"task{t.number}" for t in self.tasks}
        if self.javascript is not None:
            tags[self.javascript.name] = self.javascript.tag
        return tags

    def attributes(self) -> dict[str, Attribute]:
        """Every vertex attribute of the mesh pass."""
        return dict(self.interfaces[self.vertex_role].attributes)

    def uniforms(self, pass_: str) -> dict[str, Uniform]:
        """The uniforms of a pass (``bauble`` or ``skybox``: vertex and fragment shader together)."""
        out: dict[str, Uniform] = {}
        for role in self.roles(pass_):
            out.update(self.interfaces[role].uniforms)
        return out

    def samplers(self, pass_: str) -> dict[str, Sampler]:
        out: dict[str, Sampler] = {}
        for role in self.roles(pass_):
            out.update(self.interfaces[role].samplers)
        return out
