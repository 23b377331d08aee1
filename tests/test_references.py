"""The shipped references: complete, fresh, and checked against independent expectations."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vc10.cli import main
from vc10.compare import references
from vc10.core.images import load_rgba

STORE = references.store_dir()


def test_every_reference_has_a_case_and_every_case_a_reference():
    stored = references.stored_names(STORE)
    assert stored == set(references.CASES), stored ^ set(references.CASES)
    for name in references.CASES:
        assert (STORE / f"{name}.png").is_file() and (STORE / f"{name}.json").is_file(), name


def test_metadata_records_what_made_the_reference():
    for name, case in references.CASES.items():
        meta = json.loads((STORE / f"{name}.json").read_text())
        assert meta["case"] == name and meta["time"] == case.time
        assert meta["size"] == [1200, 900] and meta["antialiasing"] == case.options.aa
        assert meta["sha256"] == references.sha256_file(STORE / f"{name}.png")
        assert {"mesh", "vertex_shader", "fragment_shader", "cubemap_px"} <= set(meta["inputs"])
        assert meta["renderer"] and "tolerance" in meta and meta["vc10_version"]


def test_refs_check_passes(renderer):
    results = references.check(renderer)
    assert all(r.ok for r in results), references.table(results)


def test_stale_and_missing_are_reported_not_compared(renderer, tmp_path):
    for name in ("default-template-t0", "default-template-t6.3"):
        for ext in ("png", "json"):
            (tmp_path / f"{name}.{ext}").write_bytes((STORE / f"{name}.{ext}").read_bytes())
    meta = json.loads((tmp_path / "default-template-t0.json").read_text())
    meta["inputs"]["fragment_shader"]["sha256"] = "0" * 64
    (tmp_path / "default-template-t0.json").write_text(json.dumps(meta))
    results = {r.name: r for r in references.check(renderer, folder=tmp_path)}
    assert results["default-template-t0"].status == "stale"
    assert "fragment_shader" in results["default-template-t0"].detail
    assert results["default-template-t6.3"].status == "pass"
    assert results["default-solution-t0"].status == "missing"
    assert "vc10 refs update default-solution-t0" in results["default-solution-t0"].detail


@pytest.mark.gl
def test_refs_cli_exit_codes(capsys):
    assert main(["refs", "check", "default-template-t0"]) == 0
    assert "1 passed, 0 failed" in capsys.readouterr().out
    assert main(["refs", "check", "no-such-case"]) == 2


# --- independent expectations -----------------------------------------------------------------


def _sky_directions(t: float, w: int = 1200, h: int = 900) -> np.ndarray:
    """float64, by hand: unproject each pixel centre through the course's skybox matrix."""
    f = 1 / math.tan(math.radians(45) / 2)
    near, far = 0.1, 100.0
    P = np.array(
        [
            [f / (w / h), 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
            [0, 0, -1, 0],
        ]
    )
    a = -t / 2
    Ry = np.array([[math.cos(a), 0, math.sin(a), 0], [0, 1, 0, 0], [-math.sin(a), 0, math.cos(a), 0], [0, 0, 0, 1]])
    T = np.eye(4)
    T[:3, 3] = (0, -25, -60)
    M = P @ T @ Ry
    M[3, :3] = 0  # elements 3, 7, 11 in column-major order: the bottom row's x, y, z
    inv = np.linalg.inv(M)
    x = (np.arange(w) + 0.5) / w * 2 - 1
    y = 1 - (np.arange(h) + 0.5) / h * 2
    X, Y = np.meshgrid(x, y)
    v = np.stack([X, Y, np.zeros_like(X), np.ones_like(X)], -1) @ inv.T
    d = v[..., :3] / v[..., 3:]
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def _cube_lookup(faces: list[np.ndarray], d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear level-0 lookup by the GL face table; second value: texels away from face edges."""
    ax = np.abs(d)
    major = ax.argmax(-1)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    face = np.where(
        major == 0, np.where(x > 0, 0, 1), np.where(major == 1, np.where(y > 0, 2, 3), np.where(z > 0, 4, 5))
    )
    sc = np.choose(face, [-z, z, x, x, x, -x])
    tc = np.choose(face, [-y, -y, z, -z, -y, -y])
    ma = np.choose(face, [ax[..., 0], ax[..., 0], ax[..., 1], ax[..., 1], ax[..., 2], ax[..., 2]])
    n = faces[0].shape[0]
    s = (sc / ma + 1) / 2 * n - 0.5
    t = (tc / ma + 1) / 2 * n - 0.5
    inner = (s > 0.5) & (s < n - 1.5) & (t > 0.5) & (t < n - 1.5)
    s0, t0 = np.clip(np.floor(s).astype(int), 0, n - 2), np.clip(np.floor(t).astype(int), 0, n - 2)
    fs, ft = (s - s0)[..., None], (t - t0)[..., None]
    stack = np.stack([f[..., :3].astype(np.float64) for f in faces])
    c00, c10 = stack[face, t0, s0], stack[face, t0, s0 + 1]
    c01, c11 = stack[face, t0 + 1, s0], stack[face, t0 + 1, s0 + 1]
    col = (c00 * (1 - fs) + c10 * fs) * (1 - ft) + (c01 * (1 - fs) + c11 * fs) * ft
    return col, inner


@pytest.mark.parametrize("name", sorted(references.CASES))
def test_reference_sky_matches_a_float64_cube_lookup(name):
    from vc10.core.images import load_cubemap

    case = references.CASES[name]
    ref = load_rgba(STORE / f"{name}.png").astype(np.float64)
    faces = list(load_cubemap(case.scene().cubemap).faces)
    expected, inner = _cube_lookup(faces, _sky_directions(case.time))
    err = np.abs(ref[..., :3] - expected).max(-1)
    sky = err <= 2.0
    # The sky covers most of the frame; the rest is baubles, and face-edge texels are left out
    # (seamless filtering blends neighbouring faces there).
    assert sky[inner].mean() > 0.8, sky[inner].mean()
    if "template" in name:
        # Every non-sky pixel is a vertex colour times 1.2, clamped: (1, .25, .25) -> (255, 76.5, 76.5).
        rest = ref[inner & ~sky][:, :3]
        lo, hi = np.sort(rest, axis=1)[:, 0], np.sort(rest, axis=1)[:, 2]
        assert np.isin(hi, [255]).all() and np.isin(lo, [76, 77]).all()


@pytest.mark.parametrize("name", sorted(n for n in references.CASES if n.startswith("default-solution")))
def test_reference_baubles_match_the_float64_ray_caster(name):
    # The default scene's baubles are the analytic spheres of vc10.study.analytic (plus a cap and a ring
    # each, which the ray caster leaves out): on the spheres' inner pixels (3 px in from their
    # silhouettes) the shipped solution reference must agree with vc10.study.raycast's float64 render
    # of the course solution's shading. Measured: median 1/255, 92-97 % within 8/255, 98.4-99.5 %
    # within 24/255, mean signed difference under 0.4; a texture flipped in v gives 16-27 %,
    # median 30-79. (A specular exponent of 40 is too small a change here: the probe catches it.)
    from vc10.core.images import load_cubemap
    from vc10.core.resources import asset_path
    from vc10.study import raycast as reference

    case = references.CASES[name]
    base, nrm = load_rgba(asset_path("textures/base_color.png")), load_rgba(asset_path("textures/normal.png"))
    cube = load_cubemap(asset_path("cubemap")).faces
    spheres = reference.render(reference.AnalyticScene(base, nrm, cube), case.time)
    sky = reference.render(reference.AnalyticScene(base, nrm, cube, spheres=()), case.time)
    inner = np.abs(spheres[..., :3] - sky[..., :3]).max(-1) > 1e-9
    for _ in range(3):
        inner &= np.roll(inner, 1, 0) & np.roll(inner, -1, 0) & np.roll(inner, 1, 1) & np.roll(inner, -1, 1)
    expected = np.round(np.clip(spheres[..., :3], 0, 1) * 255)
    signed = (load_rgba(STORE / f"{name}.png")[..., :3].astype(np.float64) - expected)[inner]
    worst = np.abs(signed).max(-1)
    assert inner.sum() > 100_000
    assert np.median(worst) <= 2 and (worst <= 8).mean() >= 0.90 and (worst <= 24).mean() >= 0.98
    assert np.abs(signed.mean(axis=0)).max() <= 1.0
