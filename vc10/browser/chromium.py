"""The browser as an oracle: draw a vc10 scene through WebGL 1 in headless Chromium.

vc10's own small page (``vc10/browser/render.js``, written from EXERCISE.md) draws the scene the
way the course's framework does: gl-matrix 2.8.1's functions for every matrix (from its npm
package, as :mod:`vc10.browser.glmatrix` finds it), the mesh arrays vc10 built (passed, not re-derived),
the course's texture set-up, draw order and antialiasing switch; the shaders go in unchanged.
Playwright drives Debian's Chromium (``executable_path``; no browser download) with ANGLE on
SwiftShader, as the course's frames in ``../shared/exercise/browser`` were made. The inputs are
fetched as binary bodies from a server on the loopback interface (:mod:`vc10.browser.loopback`),
and the frame's ``readPixels`` is posted back to it.

Without Chromium or Playwright the backend raises :class:`BrowserUnavailable` (exit 3 on the
command line) with the install hint.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vc10.core.scene import Scene
from vc10.errors import GLFailure

CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--enable-webgl"]
INSTALL_HINT = (
    "install Debian's Chromium and Playwright for Python: apt-get install chromium; "
    "pip install playwright (no `playwright install`: vc10 uses /usr/bin/chromium)"
)
ATTRIBUTES = {
    "aVertexPosition": ("positions", 3),
    "aVertexColor": ("colors", 4),
    "aVertexNormal": ("normals", 3),
    "aVertexTangent": ("tangents", 3),
    "aVertexBitangent": ("bitangents", 3),
    "aTextureCoord": ("uvs", 2),
}


class BrowserUnavailable(GLFailure):
    """No Chromium or no Playwright here (the message says how to install them)."""


def chromium_path() -> str | None:
    """``VC10_CHROMIUM`` (the autograder's Playwright-installed build), else Chromium on the PATH."""
    import os

    named = os.environ.get("VC10_CHROMIUM", "")
    if named and os.access(named, os.X_OK):
        return named
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def launch(what: str, executable: str | None = None, env: dict[str, Any] | None = None) -> tuple[Any, Any, bytes]:
    """Playwright, a headless Chromium on SwiftShader, and gl-matrix 2.8.1's bytes, or
    :class:`BrowserUnavailable` saying which is missing for ``what``."""
    exe = executable or chromium_path()
    if exe is None:
        raise BrowserUnavailable(f"{what} needs Chromium: {INSTALL_HINT}")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise BrowserUnavailable(f"{what} needs Playwright: {INSTALL_HINT}") from None
    from vc10.browser.glmatrix import GL_MATRIX_HINT, gl_matrix_path

    gl_matrix = gl_matrix_path()
    if gl_matrix is None:
        raise BrowserUnavailable(f"{what} needs gl-matrix 2.8.1: {GL_MATRIX_HINT}")
    pw = sync_playwright().start()
    try:
        browser = pw.chromium.launch(executable_path=exe, headless=True, args=CHROMIUM_ARGS, env=env)
    except Exception as exc:
        pw.stop()
        raise BrowserUnavailable(f"Chromium ({exe}) did not start: {exc}") from None
    return pw, browser, gl_matrix.read_bytes()


@dataclass(frozen=True)
class BrowserInfo:
    renderer: str
    user_agent: str


class BrowserRenderer:
    """One headless Chromium, one page per frame (a fresh WebGL context each time)."""

    def __init__(self, executable: str | None = None) -> None:
        from vc10.browser.loopback import Loopback

        try:  # the frames' inputs and pixels: not through Playwright's pipe
            self._loopback = Loopback()
        except OSError as exc:  # no loopback interface (a network namespace without lo)
            raise BrowserUnavailable(
                f"the chromium backend serves its frames on 127.0.0.1, which failed: {exc}"
            ) from None
        try:
            self._pw, self._browser, gl_matrix = launch("the chromium backend", executable)
        except BaseException:
            self._loopback.close()
            raise
        self._gl_matrix = gl_matrix.decode("utf-8")
        self._page_js = (Path(__file__).with_name("render.js")).read_text(encoding="utf-8")
        self.info: BrowserInfo | None = None

    def close(self) -> None:
        try:
            self._browser.close()
            self._pw.stop()
        finally:
            self._loopback.close()

    def __enter__(self) -> BrowserRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def render(self, scene: Scene, t: float, antialias: bool = False) -> np.ndarray:
        """(H, W, 4) uint8, origin top-left, as the course's page shows ``scene`` at ``t``."""
        spec, files = payload(scene, t, antialias)
        w, h = scene.size
        page = self._browser.new_page(viewport={"width": w, "height": h})
        url = self._loopback.frame(files, w * h * 4)
        try:
            try:
                page.goto(url)
                page.add_script_tag(content=self._gl_matrix)
                page.add_script_tag(content=self._page_js)
                out = page.evaluate("spec => vc10Render(spec)", spec)
            except Exception as exc:
                raise GLFailure(f"the browser could not draw {scene.name}: {exc}") from None
        finally:
            pixels = self._loopback.take(url)  # the frame's files no longer served, whatever happened
            page.close()
        self.info = BrowserInfo(out["renderer"], out["version"])
        if pixels is None:  # the page posts them before it returns: not reached
            raise GLFailure(f"the browser drew {scene.name} but its pixels did not come back")
        frame = np.frombuffer(pixels, np.uint8).reshape(h, w, 4)
        return np.ascontiguousarray(frame[::-1])  # readPixels is bottom-up


def payload(scene: Scene, t: float, antialias: bool) -> tuple[dict[str, Any], dict[str, bytes]]:
    """The page's spec and the binary files it fetches: vc10's own arrays, decoded images."""
    from vc10.core.images import load_cubemap, load_rgba
    from vc10.core.mesh import build_mesh, read_obj
    from vc10.core.shaders import load_shader

    files: dict[str, bytes] = {}
    spec: dict[str, Any] = {
        "width": scene.size[0],
        "height": scene.size[1],
        "antialias": antialias,
        "t": float(t),
        "camera": {
            "fovy_deg": scene.camera.fovy_deg,
            "near": scene.camera.near,
            "far": scene.camera.far,
            "translation": list(scene.camera.translation),
            "tilt": scene.camera.tilt,
            "yaw": scene.camera.yaw,
            "spin": scene.camera.spin,
        },
        "light": list(scene.light.position),
        "baubles": scene.baubles,
        "skybox": scene.skybox,
        "base_color": None,
        "normal_map": None,
        "cube": None,
    }
    shaders = {
        "vertex": scene.vertex_shader,
        "fragment": scene.fragment_shader,
        "skybox_vertex": scene.skybox_vertex_shader,
        "skybox_fragment": scene.skybox_fragment_shader,
    }
    spec["shaders"] = {k: (load_shader(p).text if p else None) for k, p in shaders.items()}
    if scene.baubles:
        mesh = build_mesh(read_obj(scene.mesh), mode=scene.normals)
        attrs = {}
        for name, (field, size) in ATTRIBUTES.items():
            arr = getattr(mesh, field)
            if arr is not None:
                files[f"{field}.bin"] = np.ascontiguousarray(arr, np.float32).tobytes()
                attrs[name] = [f"{field}.bin", size]
        if mesh.indices.dtype != np.uint16:
            raise GLFailure(f"{scene.mesh}: {mesh.vertex_count} vertices need 32-bit indices, which WebGL 1 lacks")
        files["indices.bin"] = mesh.indices.astype(np.uint16).tobytes()
        spec["mesh"] = {"attributes": attrs, "indices": "indices.bin"}
        for key, path in (("base_color", scene.base_color), ("normal_map", scene.normal_map)):
            if path is not None:
                rgba = load_rgba(path)
                files[f"{key}.bin"] = rgba.tobytes()
                spec[key] = {"file": f"{key}.bin", "w": rgba.shape[1], "h": rgba.shape[0]}
    if scene.cubemap is not None:
        faces = load_cubemap(scene.cubemap).faces
        names = []
        for i, face in enumerate(faces):
            files[f"face{i}.bin"] = face.tobytes()
            names.append(f"face{i}.bin")
        spec["cube"] = {"files": names, "n": faces[0].shape[0]}
    return spec, files
