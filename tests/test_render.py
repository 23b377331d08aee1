"""Rendering with a real EGL context, checked against expectations derived independently:
the GL cube-map face table, float64 Phong by hand, the course's browser frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vc10
from vc10.compare.metrics import pixel_stats
from vc10.core.images import load_cubemap, load_rgba
from vc10.core.render import RenderOptions, box_downsample
from vc10.core.resources import asset_path, shader_path
from vc10.core.scene import Camera, Light, default_scene
from vc10.study import extremes as X

from .conftest import flat_png, write_obj

# --- texture orientation -------------------------------------------------------------------


def _sample(ctx, sampler, tex, values):
    """textureCube / texture2D at each value, as RGBA8 (vc10.study.extremes' level-0 sampling)."""
    fn = X.sample_cube if sampler == "cube" else X.sample_2d
    return np.round(fn(ctx, tex, np.array(values, float)) * 255).astype(np.uint8)


def _direction(face: str, s: float, t: float) -> tuple[float, float, float]:
    """Inverse of the GL/WebGL cube-map face table (OpenGL 4.5, table 8.19); t = 0 is row 0."""
    sc, tc = 2 * s - 1, 2 * t - 1
    return {
        "px": (1, -tc, -sc),
        "nx": (-1, -tc, sc),
        "py": (sc, 1, tc),
        "ny": (sc, -1, -tc),
        "pz": (sc, -tc, 1),
        "nz": (-sc, -tc, -1),
    }[face]


def test_cubemap_faces_and_orientation(ctx, fresh_renderer):
    folder = asset_path("cubemap")
    cube = fresh_renderer.cache.cubemap(folder)
    faces = load_cubemap(folder).faces
    names = ["px", "nx", "py", "ny", "pz", "nz"]
    # Looking straight along each axis gives that face (its centre carries the white label, so
    # check a flat spot beside it), and the top-left texel of the PNG is the corner where s, t = 0.
    spots = [(0.8, 0.3), (0.06, 0.06)]
    dirs = [_direction(f, s, t) for f in names for s, t in spots]
    got = _sample(ctx, "cube", cube, dirs).reshape(6, len(spots), 4)
    for k, (face, img) in enumerate(zip(names, faces)):
        n = img.shape[0]
        for j, (s, t) in enumerate(spots):
            expected = img[int(t * n), int(s * n)]
            assert np.abs(got[k, j].astype(int) - expected.astype(int)).max() <= 2, (face, s, t)
        assert got[k, 1, :3].tolist() == [255, 255, 255], face  # the marker
    # Seen along each axis (a little off it, beside the label at the face's centre) the colour is
    # the generator's analytic 0.5 + 0.4 * direction: +X reddish, -X cyan, +Y green, ...
    dirs = []
    for axis in range(3):
        for sign in (1, -1):
            d = np.zeros(3)
            d[axis] = sign
            d[(axis + 1) % 3] = 0.45
            dirs.append(d / np.linalg.norm(d))
    got = _sample(ctx, "cube", cube, dirs)
    expected = np.round((0.5 + 0.4 * np.array(dirs)) * 255)
    assert np.abs(got[:, :3] - expected).max() <= 2


def test_texture_v0_samples_the_top_row_of_the_png(ctx, fresh_renderer, tmp_path):
    img = np.zeros((4, 4, 4), np.uint8)
    img[..., 3] = 255
    img[0, :, 0] = 255  # top row red
    img[3, :, 2] = 255  # bottom row blue
    from PIL import Image

    Image.fromarray(img, "RGBA").save(tmp_path / "rows.png")
    tex = fresh_renderer.cache.texture2d(tmp_path / "rows.png")
    got = _sample(ctx, "2d", tex, [(0.5, 0.0), (0.5, 1.0), (0.5, -3.0)])
    assert got[0].tolist() == [255, 0, 0, 255]  # v = 0: top of the PNG
    assert got[1].tolist() == [0, 0, 255, 255]  # v = 1: bottom
    assert got[2].tolist() == [255, 0, 0, 255]  # clamp to edge


# --- shading by hand -----------------------------------------------------------------------

W, H = 160, 120
CAM = Camera(translation=(0.0, 0.0, -10.0), tilt=0.0, yaw=0.0, spin=0.0)
LIGHT = (1.0, 0.5, 5.0)
BASE = (200, 100, 50, 255)
NORMAL = (128, 128, 255, 255)
ENV = (60, 90, 120, 255)


@pytest.fixture
def quad_scene(tmp_path):
    mesh = write_obj(
        tmp_path / "quad.obj",
        [(-3, -3, 0), (3, -3, 0), (3, 3, 0), (-3, 3, 0)],
        [(0, 0), (1, 0), (1, 1), (0, 1)],
        [[(0, 0), (1, 1), (2, 2)], [(0, 0), (2, 2), (3, 3)]],
    )
    (tmp_path / "env").mkdir()
    for face in ("px", "nx", "py", "ny", "pz", "nz"):
        flat_png(tmp_path / "env" / f"{face}.png", ENV)
    return default_scene(
        mesh=mesh,
        base_color=flat_png(tmp_path / "base.png", BASE),
        normal_map=flat_png(tmp_path / "nrm.png", NORMAL),
        cubemap=tmp_path / "env",
        size=(W, H),
        camera=CAM,
        light=Light(position=LIGHT),
        skybox=False,
    )


def expected_quad(solution: bool) -> tuple[np.ndarray, np.ndarray]:
    """float64 colour of every pixel centre and a mask of pixels well inside the quad."""
    tan = math.tan(math.radians(45) / 2)
    px, py = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    dx = (px / W * 2 - 1) * tan * W / H
    dy = (1 - py / H * 2) * tan
    p = np.stack([dx * 10, dy * 10, np.full_like(dx, -10.0)], -1)  # eye space, camera at 0
    inside = (np.abs(p[..., 0]) < 2.8) & (np.abs(p[..., 1]) < 2.8)
    if not solution:  # template: vertex colour (green band) * (1 * 0.9 + 0 + 0.3), alpha 1
        return np.broadcast_to([0.3, 1.2, 0.3, 1.0], p.shape[:2] + (4,)), inside
    c = 2 * (128 / 255) - 1
    n = np.array([c, c, 1.0]) / math.sqrt(2 * c * c + 1)  # T = x, B = y, N = z here
    light = np.array(LIGHT) + np.array([0, 0, -10.0])
    L = light - p
    L /= np.linalg.norm(L, axis=-1, keepdims=True)
    V = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    ndl = L @ n
    R = 2 * ndl[..., None] * n - L
    diffuse = np.clip(ndl, 0, 1)
    spec = np.clip(np.einsum("...i,...i", R, V), 0, 1) ** 50
    base = np.array(BASE[:3]) / 255
    col = base * (diffuse * 0.9 + spec * 0.5 + 0.3)[..., None]
    k = 1 - np.clip(V @ n, 0, 1)
    col = col + 0.8 * (np.array(ENV[:3]) / 255) * k[..., None]
    alpha = 1 + 0.8 * k
    return np.concatenate([col, alpha[..., None]], -1), inside


def test_phong_quad_matches_float64_by_hand(renderer, quad_scene):
    frame = renderer.render(quad_scene, 0.0, RenderOptions(format="rgba32f"))
    expected, inside = expected_quad(solution=True)
    err = np.abs(frame[inside][:, :3] - expected[inside][:, :3])
    assert err.max() < 1 / 255, err.max()
    spec_peak = expected[inside][:, :3].max()
    assert spec_peak > 0.9  # the highlight is in the picture, not just diffuse
    # The RGBA8 frame is the same picture, clamped and rounded.
    frame8 = renderer.render(quad_scene, 0.0)
    exp8 = np.clip(expected[inside][:, :3], 0, 1) * 255
    assert np.abs(frame8[inside][:, :3] - exp8).max() <= 1.0


def test_template_gives_vertex_colour_and_no_highlight(renderer, quad_scene):
    tpl = quad_scene.with_(fragment_shader=shader_path("template.frag"))
    frame = renderer.render(tpl, 0.0, RenderOptions(format="rgba32f"))
    expected, inside = expected_quad(solution=False)
    # 1.2 x (0.25, 1, 0.25): unclamped in float, so the green channel reads 1.2
    np.testing.assert_allclose(frame[inside], expected[inside], atol=1e-6)
    sol = renderer.render(quad_scene, 0.0, RenderOptions(format="rgba32f"))
    assert np.abs(sol[inside] - frame[inside]).max() > 0.3
    frame8 = renderer.render(tpl, 0.0)
    # 0.3 * 255 = 76.5 sits on a rounding tie, which GL leaves to the implementation.
    rgb = frame8[inside][:, :3]
    assert set(np.unique(rgb[:, [0, 2]])) <= {76, 77} and (rgb[:, 1] == 255).all()


def test_a_shader_reads_the_uniforms_the_course_page_sets(renderer, quad_scene, tmp_path):
    """ex11.js sets `cameraPos` to (viewMatrix[3], viewMatrix[7], viewMatrix[11], 1) on the bauble
    program (the column-major array's last row: 0, 0, 0 for a view without projection), and
    leaves the template's `uCameraPos` unset (0): a fragment shader that declares either reads that."""
    frag = tmp_path / "uniforms.frag"
    frag.write_text(
        "precision highp float;\nuniform vec4 cameraPos;\nuniform vec4 uCameraPos;\n"
        "void main() { gl_FragColor = vec4(cameraPos.w, abs(cameraPos.x) + abs(cameraPos.y) + abs(cameraPos.z),"
        " uCameraPos.w + 0.5, 1.0); }\n"
    )
    frame = renderer.render(quad_scene.with_(fragment_shader=frag), 0.0, RenderOptions(format="rgba32f"))
    _, inside = expected_quad(solution=True)
    np.testing.assert_array_equal(frame[inside][:, :3], np.tile([1.0, 0.0, 0.5], (int(inside.sum()), 1)))


def test_background_is_opaque_black_without_skybox(renderer, quad_scene):
    frame = renderer.render(quad_scene, 0.0)
    assert frame[0, 0].tolist() == [0, 0, 0, 255]


# --- what gets built -----------------------------------------------------------------------


def test_template_without_skybox_builds_no_texture_no_cubemap_no_tangents(fresh_renderer):
    scene = default_scene("template", skybox=False, size=(64, 48))
    fresh_renderer.render(scene, 0.0)
    c = fresh_renderer.cache.created
    assert c["program"] == 1 and c["texture2d"] == 0 and c["cubemap"] == 0
    assert c["tangent_frames"] == 0 and c["mipmaps"] == 0
    # indices, positions and colours only: the template's Phong ignores the normal, so the
    # compiler drops aVertexNormal too, and nothing uses tangents or texture coordinates.
    assert c["buffer"] == 1 + 2


def test_solution_builds_what_it_uses_once(fresh_renderer):
    scene = default_scene("solution", size=(64, 48))
    fresh_renderer.render(scene, 0.0)
    first = dict(fresh_renderer.cache.created)
    assert first["program"] == 2 and first["texture2d"] == 2 and first["cubemap"] == 1
    assert first["mipmaps"] == 1  # the cube map's only: 2D mipmaps are never sampled
    assert first["tangent_frames"] == 1
    for t in (1.0, 2.0, 6.3):
        fresh_renderer.render(scene, t)
    assert dict(fresh_renderer.cache.created) == first  # nothing rebuilt across frames
    fresh_renderer.render(scene, 0.0, RenderOptions(trilinear=True))
    assert fresh_renderer.cache.created["mipmaps"] == 3  # trilinear asks for 2D mipmaps


def test_new_resources_mid_session_do_not_give_a_stale_frame(ctx, fresh_renderer):
    a = default_scene("solution", size=(64, 48))
    b = default_scene("template", size=(64, 48))
    fresh_renderer.render(a, 0.0)
    got = fresh_renderer.render(b, 0.0)
    other = vc10.Renderer(ctx)
    try:
        np.testing.assert_array_equal(got, other.render(b, 0.0))
    finally:
        other.release()


# --- antialiasing and formats ---------------------------------------------------------------


def test_antialiasing_modes(renderer):
    scene = default_scene(size=(240, 180))
    none = renderer.render(scene, 1.0)
    results = {aa: renderer.render(scene, 1.0, RenderOptions(aa=aa)) for aa in ("msaa2", "msaa4", "ssaa2", "ssaa3")}
    for aa, frame in results.items():
        assert frame.shape == none.shape and frame.dtype == np.uint8
        diff = np.abs(frame.astype(int) - none.astype(int)).max(axis=2)
        # AA changes silhouettes and fine texture, not the picture.
        assert 0.001 < (diff > 8).mean() < 0.1, aa
    s = pixel_stats(results["msaa4"], results["ssaa3"])
    assert s.rms < 6, s


def test_msaa_is_clamped_to_max_samples_with_a_warning(renderer):
    wanted = int(renderer.ctx.max_samples) * 2
    with pytest.warns(UserWarning, match="this driver allows"):
        assert renderer.samples_for(f"msaa{wanted}") in (0, renderer.ctx.max_samples)


def test_box_downsample():
    f = np.arange(16, dtype=np.uint8).reshape(2, 2, 4).repeat(2, 0).repeat(2, 1)
    np.testing.assert_array_equal(box_downsample(f, 2), np.arange(16, dtype=np.uint8).reshape(2, 2, 4))
    g = np.array([[[0, 0, 0, 0], [1, 1, 1, 1]]], np.uint8).repeat(2, 0)
    assert box_downsample(g, 2).tolist() == [[[1, 1, 1, 1]]]  # 0.5 rounds up
    rng = np.random.default_rng(1)
    for k in (2, 3):
        f = rng.integers(0, 256, (6 * k, 4 * k, 4), dtype=np.uint8)  # alpha varies too
        exact = (f.reshape(6, k, 4, k, 4).sum(axis=(1, 3)) + k * k // 2) // (k * k)
        got = box_downsample(f, k).astype(int)
        assert np.abs(got - exact).max() <= (0 if k == 2 else 1)
        fl = f.astype(np.float32) / 255
        np.testing.assert_allclose(box_downsample(fl, k), fl.reshape(6, k, 4, k, 4).mean(axis=(1, 3)), atol=1e-6)


def test_float_format_matches_rgba8_where_not_clamped(renderer):
    scene = default_scene(size=(120, 90))
    f8 = renderer.render(scene, 6.3)
    f32 = renderer.render(scene, 6.3, RenderOptions(format="rgba32f"))
    assert f32.dtype == np.float32 and np.isfinite(f32).all()
    assert f32.max() > 1.0  # reflection + highlight exceed 1 before the canvas clamps
    q = np.clip(f32, 0, 1) * 255
    assert np.abs(q - f8).max() <= 1.0


def test_to_rgba8_is_the_drivers_own_conversion(ctx, renderer):
    """The grader renders in float and converts (one render: pixels and NaN count). The driver's
    RGBA8 framebuffer is the independent check: the same values drawn into both formats, a
    gradient through every 1/2^20 step of [0, 1] (where a float64 rule misses 23 of 4M), NaN
    and +-Inf, and the default scene at the grading size, with and without its sky."""
    import moderngl

    from vc10.core.images import nonfinite_pixels, to_rgba8

    vs = "#version 150\nin vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }"
    fs = (
        "#version 150\nout vec4 o; uniform float z;\n"
        "void main() { float x = (gl_FragCoord.x - 0.5 + (gl_FragCoord.y - 0.5) * 1024.0) / 1048576.0;\n"
        "  o = gl_FragCoord.y < 1.0 && gl_FragCoord.x < 4.0 ? vec4(z / z, 1.0 / z, -1.0 / z, -z / z)"
        " : vec4(x, x * 0.37, 1.0 - x, 1.7 * x - 0.3); }"
    )
    frames = {}
    with ctx:
        prog = ctx.program(vertex_shader=vs, fragment_shader=fs)
        prog["z"].value = 0.0
        vbo = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4").tobytes())
        vao = ctx.vertex_array(prog, [(vbo, "2f", "p")])
        for dtype in ("f1", "f4"):
            rb = ctx.renderbuffer((1024, 1024), 4, dtype=dtype)
            fb = ctx.framebuffer(color_attachments=[rb])
            fb.use()
            fb.clear()
            vao.render(moderngl.TRIANGLE_STRIP)
            frames[dtype] = np.frombuffer(
                fb.read(components=4, dtype=dtype), np.uint8 if dtype == "f1" else np.float32
            ).reshape(1024, 1024, 4)
            ctx.detect_framebuffer(0).use()  # not the one released next (moderngl binds it again)
            for obj in (fb, rb):
                obj.release()
        for obj in (vao, vbo, prog):
            obj.release()
    assert np.isnan(frames["f4"][0, 0, 0]) and np.isinf(frames["f4"][0, 0, 1])
    assert nonfinite_pixels(frames["f4"]) == 4
    np.testing.assert_array_equal(to_rgba8(frames["f4"]), frames["f1"])
    for scene, t in ((default_scene(size=(480, 360), skybox=False), 0.0), (default_scene(size=(480, 360)), 6.3)):
        f32 = renderer.render(scene, t, RenderOptions(format="rgba32f"))
        np.testing.assert_array_equal(to_rgba8(f32), renderer.render(scene, t))


# --- the course's scene and the browser's frames ----------------------------------------------

BROWSER = [(s, aa, t) for s in ("solution", "template") for aa in (0, 1) for t in (0.0, 6.3)]


@pytest.mark.parametrize("shaders, aa, t", BROWSER, ids=[f"{s}-aa{a}-t{t:g}" for s, a, t in BROWSER])
def test_course_scene_reproduces_the_browser(renderer, exercise, shaders, aa, t):
    scene = vc10.course_scene(exercise, shaders=shaders)
    frame = renderer.render(scene, t, RenderOptions(aa="msaa4" if aa else "none"))
    browser = load_rgba(exercise / "browser" / f"{shaders}_aa{aa}_t{t:g}.png")
    stats = pixel_stats(frame, browser)
    # The goal of the brief: >= 99.5 % of pixels within 8/255 and RMS <= 1.5 (0-255).
    # Measured on llvmpipe: 99.60-99.99 %, RMS 0.46-1.42 (docs/accuracy.md).
    assert stats.within8 >= 0.995 and stats.rms <= 1.5, stats


def test_course_scene_baubles_are_where_the_mesh_puts_them(renderer, exercise):
    scene = vc10.course_scene(exercise)
    full = renderer.render(scene, 6.3)
    sky = renderer.render(scene.with_(baubles=False), 6.3)
    assert full.std() > 20  # not blank
    covered = np.abs(full.astype(int) - sky.astype(int)).max(axis=2) > 0
    # Three spheres of radius 7 at ~60 units: each covers roughly pi*(7*f/60*450)^2 pixels;
    # together with caps and rings about 14 % of the 1200x900 canvas (the browser frame agrees).
    assert 0.10 < covered.mean() < 0.20
    browser = load_rgba(exercise / "browser" / "solution_aa0_t6.3.png")
    sky_only = vc10.course_scene(exercise).with_(baubles=False)
    browser_cov = np.abs(browser.astype(int) - renderer.render(sky_only, 6.3).astype(int)).max(axis=2) > 8
    assert (covered == browser_cov).mean() > 0.99


def test_coverage_mask_is_where_baubles_are(renderer):
    scene = default_scene(size=(240, 180))
    mask = renderer.coverage(scene, 6.3)
    full = renderer.render(scene, 6.3)
    sky = renderer.render(scene.with_(baubles=False), 6.3)
    differs = np.abs(full.astype(int) - sky.astype(int)).max(-1) > 0
    assert mask.dtype == bool and 0.05 < mask.mean() < 0.3
    assert (mask == differs).mean() > 0.999  # only where a bauble happens to match the sky
    assert not differs[~mask].any()


FRAGCOORD_AND_DISCARD = """precision highp float;
void main() {
  if (mod(gl_FragCoord.x + gl_FragCoord.y, 7.0) < 1.0) discard;
  gl_FragColor = vec4(gl_FragCoord.xy / 1200.0, 0.5, 1.0);
}
"""


def _footprint_cases(tmp_path, scene):
    odd = tmp_path / "fragcoord.frag"
    odd.write_text(FRAGCOORD_AND_DISCARD)
    return [scene, scene.with_(fragment_shader=odd)]


def _check_footprint(renderer, scene, t):
    """The footprint holds every pixel the whole render writes, and a render in that window alone
    is the whole render's there; the frame put together from it (``framed``) is the whole RGBA8 frame."""
    from vc10.core.images import to_rgba8
    from vc10.core.render import CLEAR, framed

    opts = RenderOptions(format="rgba32f")
    whole = renderer.render(scene, t, opts)
    box = renderer.footprint(scene, t)
    assert box is not None
    x, y, w, h = box
    window = renderer.render(scene, t, opts, window=box)
    assert window.shape == (h, w, 4)
    assert np.array_equal(window, whole[y : y + h, x : x + w], equal_nan=True)
    outside = np.ones(whole.shape[:2], bool)
    outside[y : y + h, x : x + w] = False
    assert (whole[outside] == np.array(CLEAR, np.float32)).all()
    assert np.array_equal(framed(to_rgba8(window), scene.size, box), to_rgba8(whole))
    covered = renderer.coverage(scene.with_(skybox=False), t)  # depth < 1: an independent witness
    rows, cols = np.flatnonzero(covered.any(axis=1)), np.flatnonzero(covered.any(axis=0))
    assert x <= cols[0] and cols[-1] < x + w and y <= rows[0] and rows[-1] < y + h
    assert w * h < 0.9 * scene.size[0] * scene.size[1]  # a box, not the whole frame: it saves work


@pytest.mark.parametrize("t", [0.0, 6.3])
def test_a_render_in_its_footprint_is_the_whole_render(renderer, tmp_path, t):
    for scene in _footprint_cases(tmp_path, default_scene(size=(240, 180), skybox=False)):
        _check_footprint(renderer, scene, t)


@pytest.mark.parametrize("size", [(480, 360), (1200, 900)])
def test_a_course_render_in_its_footprint_is_the_whole_render(renderer, exercise, tmp_path, size):
    for scene in _footprint_cases(tmp_path, vc10.course_scene(exercise).with_(size=size, skybox=False)):
        for t in (0.0, 3.0, 6.3):
            _check_footprint(renderer, scene, t)


def test_a_window_is_refused_with_antialiasing(renderer):
    with pytest.raises(vc10.SceneError, match="without antialiasing"):
        renderer.render(default_scene(size=(64, 48)), 0.0, RenderOptions(aa="msaa4"), window=(0, 0, 8, 8))


def test_scene_file(tmp_path, renderer):
    from vc10.core.scene import load_scene

    (tmp_path / "scene.toml").write_text(
        f'name = "mine"\nmesh = "{asset_path("baubles.obj")}"\nshaders = "template"\nskybox = false\n'
        'size = [160, 120]\n[camera]\nfovy_deg = 60.0\n[light]\nposition = [0.0, 0.0, 50.0]\n'
    )
    scene = load_scene(tmp_path / "scene.toml")
    assert scene.name == "mine" and scene.size == (160, 120) and scene.camera.fovy_deg == 60.0
    assert scene.normals == "template" and scene.light.position == (0.0, 0.0, 50.0)
    assert renderer.render(scene, 0.0).shape == (120, 160, 4)
    (tmp_path / "bad.toml").write_text('mesh = "x.obj"\ncolour = "red"\n')
    with pytest.raises(vc10.SceneError, match="unknown keys"):
        load_scene(tmp_path / "bad.toml")
    with pytest.raises(vc10.SceneError, match="no such scene file"):
        load_scene(tmp_path / "none.toml")


def test_scenes_with_their_exercise_stay_hashable_and_comparable():
    from vc10.exercise.lighting import LIGHTING

    a, b = default_scene(), default_scene()
    assert a == b and hash(a) == hash(b) and a.exercise is LIGHTING
    assert {a: 1}[b] == 1


def test_a_frames_matrices_are_made_once_and_cannot_be_changed(renderer, quad_scene):
    """The renderer keeps a frame's matrices per camera, light, size and time (a grade draws a
    dozen programs at the same times): the same time gives the same ones, read-only, so no draw
    can change another's; another time, size or -0.0 gives its own."""
    import dataclasses

    from vc10.core.scene import frame_matrices

    scene = quad_scene.with_(size=(64, 48), camera=dataclasses.replace(quad_scene.camera, spin=0.5))
    first = renderer._matrices(scene, 3.0)
    assert renderer._matrices(scene, 3.0) is first
    with pytest.raises(ValueError, match="read-only"):
        first.view[0, 0] = 2.0
    fresh = frame_matrices(scene.camera, scene.light, scene.size, 3.0)
    assert all(np.array_equal(getattr(first, k), getattr(fresh, k)) for k in ("projection", "view", "skybox_view"))
    assert not np.array_equal(renderer._matrices(scene, 1.0).view, first.view)
    assert not np.array_equal(renderer._matrices(scene.with_(size=(48, 48)), 3.0).projection, first.projection)
    assert str(renderer._matrices(scene, -0.0).t) == "-0.0" and str(renderer._matrices(scene, 0.0).t) == "0.0"
