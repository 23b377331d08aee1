"""The command line, run as a user runs it (a new process), and the installed wheel."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vc10.cli import main, output_paths
from vc10.core.images import load_rgba

REPO = Path(__file__).resolve().parents[1]


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "vc10.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=120
    )


@pytest.mark.gl
def test_render_default_scene(tmp_path):
    out = tmp_path / "frame.png"
    r = run("render", "--size", "240x180", "--out", str(out))
    assert r.returncode == 0, r.stderr
    frame = load_rgba(out)
    assert frame.shape == (180, 240, 4) and frame.std() > 10


@pytest.mark.gl
def test_render_several_times_and_float(tmp_path):
    assert (
        main(
            ["render", "--size", "80x60", "--time", "0", "6.3", "--format", "rgba32f", "--out", str(tmp_path / "f.png")]
        )
        == 0
    )
    for t in ("0", "6.3"):
        assert (tmp_path / f"f_t{t}.png").is_file()
        arr = np.load(tmp_path / f"f_t{t}.npy")
        assert arr.shape == (60, 80, 4) and arr.dtype == np.float32


def test_output_paths():
    assert output_paths(Path("a/x.png"), [1.0]) == [Path("a/x.png")]
    assert output_paths(Path("x.png"), [0.0, 6.3]) == [Path("x_t0.png"), Path("x_t6.3.png")]


@pytest.mark.gl
def test_bad_input_exit_2_and_keeps_existing_output(tmp_path):
    out = tmp_path / "frame.png"
    out.write_bytes(b"precious")
    bad = tmp_path / "fragmentShader.js"
    bad.write_text("export default /*glsl*/`\nprecision highp float;\nvoid main() { oops }\n`;\n")
    r = run("render", "--fragment", str(bad), "--out", str(out), "--size", "64x48")
    assert r.returncode == 2
    assert f"{bad}:3: error" in r.stderr
    assert out.read_bytes() == b"precious"
    r = run("render", "--assets", str(tmp_path / "nowhere"))
    assert r.returncode == 2 and "not an exercise folder" in r.stderr
    r = run("render", "--size", "12by3")
    assert r.returncode == 2 and "size must look like" in r.stderr


@pytest.mark.gl
def test_info():
    r = run("info")
    assert r.returncode == 0
    assert "renderer" in r.stdout and "GL_MAX_SAMPLES" in r.stdout and "GLSL ES 1.00  accepted" in r.stdout


@pytest.mark.gl
def test_course_assets_render(tmp_path, exercise):
    r = run("render", "--assets", str(exercise), "--time", "6.3", "--out", str(tmp_path / "c.png"))
    assert r.returncode == 0, r.stderr
    assert load_rgba(tmp_path / "c.png").shape == (900, 1200, 4)


@pytest.mark.gl
@pytest.mark.skipif(os.environ.get("VC10_SKIP_WHEEL") == "1", reason="VC10_SKIP_WHEEL=1")
def test_wheel_renders_without_the_source_tree(tmp_path):
    wheels = tmp_path / "wheels"
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(REPO)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    # This interpreter (a virtual environment's or not) has vc10's dependencies; the wheel goes
    # first on its path, and the source tree is not the working directory.
    py = sys.executable
    wheel = next(wheels.glob("vc10-*.whl"))
    # Install with the venv's own site-packages first on the path, from outside the repository.
    r = subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(tmp_path / "site"), str(wheel)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site")}
    r = subprocess.run(
        [py, "-c", "import vc10, sys; print(vc10.__file__)"], capture_output=True, text=True, cwd=tmp_path, env=env
    )
    assert str(tmp_path / "site") in r.stdout, (r.stdout, r.stderr)
    r = subprocess.run(
        [py, "-m", "vc10.cli", "render", "--size", "120x90", "--out", "w.png"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert load_rgba(tmp_path / "w.png").std() > 10


# --- vc10 compare ---------------------------------------------------------------------------


def _pair(tmp_path, change=None):
    from vc10.core.images import save_png

    a = np.full((30, 40, 4), 255, np.uint8)
    a[..., :3] = 90
    b = a.copy()
    if change is not None:
        change(b)
    return save_png(tmp_path / "a.png", a), save_png(tmp_path / "b.png", b)


def test_compare_exit_codes(tmp_path, capsys):
    a, b = _pair(tmp_path)
    assert main(["compare", str(a), str(b)]) == 0
    a, b = _pair(tmp_path, lambda f: f.__setitem__((slice(0, 10), slice(0, 10), 0), 250))
    assert main(["compare", str(a), str(b)]) == 1
    assert main(["compare", str(a), str(tmp_path / "missing.png")]) == 2
    assert "no such image file" in capsys.readouterr().err
    (tmp_path / "broken.png").write_bytes(b"\x89PNG broken")
    assert main(["compare", str(a), str(tmp_path / "broken.png")]) == 2
    from vc10.core.images import save_png

    small = save_png(tmp_path / "small.png", np.zeros((3, 3, 4), np.uint8))
    assert main(["compare", str(a), str(small)]) == 2
    assert "size mismatch: expected 40x30, obtained 3x3" in capsys.readouterr().out
    assert main(["compare", str(a), str(b), "--tolerance", "threshold=oops"]) == 2


def test_compare_json_mask_and_artifacts(tmp_path, capsys):
    import json

    from vc10.core.images import save_png

    a, b = _pair(tmp_path, lambda f: f.__setitem__((slice(0, 10), slice(0, 10), 0), 250))
    assert main(["compare", str(a), str(b), "--json", "--artifacts", str(tmp_path / "art")]) == 1
    record = json.loads(capsys.readouterr().out)
    assert record["passed"] is False and record["max_abs"][0] == 160
    assert (tmp_path / "art" / "b-side.png").is_file()
    mask = np.full((30, 40, 4), 255, np.uint8)
    mask[:12, :12, :3] = 0  # black: not compared
    m = save_png(tmp_path / "mask.png", mask)
    assert main(["compare", str(a), str(b), "--mask", str(m), "--artifacts", str(tmp_path / "art")]) == 0
    assert not (tmp_path / "art" / "b-side.png").exists()  # the pass removed the stale artifacts


def test_missing_egl_driver_exit_3_and_says_what_to_install(tmp_path):
    # No EGL vendor library: what a machine without Mesa's EGL looks like to glvnd.
    env = {**os.environ, "__EGL_VENDOR_LIBRARY_FILENAMES": str(tmp_path / "none.json")}
    for args in (["info"], ["render", "--out", str(tmp_path / "f.png")]):
        r = subprocess.run(
            [sys.executable, "-m", "vc10.cli", *args], capture_output=True, text=True, env=env, timeout=120
        )
        assert r.returncode == 3, r.stderr
        assert "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" in r.stderr
    assert not (tmp_path / "f.png").exists()
