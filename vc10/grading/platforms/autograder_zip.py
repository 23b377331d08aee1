"""``vc10 gradescope build``: the zip Gradescope accepts as an autograder, in one command.

It holds ``setup.sh`` and ``run_autograder`` (vc10's own, ``scripts/gradescope``), a wheel of the
vc10 that runs the command (built from its source tree, or repacked from the installed files), the
exercise's assets (only the files its layout names: the mesh, the two textures, the cube map), the
course page's template shader (``warm-up/``, where the assets hold the page), and the rubric and the
exercise module where given. ``setup.sh`` installs it all and fills vc10's and Mesa's caches and
the browser's verdicts (on the solution and the template) while the image is built, so the first
student's grade is as fast as the hundredth.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import zipfile
from importlib import metadata
from pathlib import Path
from typing import TextIO

from vc10.core.atomic import write_atomic
from vc10.core.resources import gradescope_file
from vc10.errors import InputError
from vc10.exercise.load import load_exercise


def build_wheel(dest: Path, log: TextIO | None = sys.stderr) -> Path:
    """A wheel of the running vc10: ``pip wheel`` of its source tree where it has one, else its
    installed files repacked with their own RECORD (the bytes pip installed, unchanged)."""
    import vc10

    src = Path(vc10.__file__).resolve().parents[1]
    project = src / "pyproject.toml"
    if project.is_file() and 'name = "vc10"' in project.read_text(encoding="utf-8"):
        if log is not None:
            print(f"vc10: building a wheel of {src}", file=log, flush=True)
        done = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dest), str(src)],
            capture_output=True,
            text=True,
        )
        wheels = sorted(dest.glob("vc10-*.whl"))
        if done.returncode != 0 or not wheels:
            raise InputError(f"{src}: `pip wheel` failed: {(done.stderr or done.stdout).strip()[-400:]}")
        return wheels[-1]
    dist = metadata.distribution("vc10")
    files = [f for f in (dist.files or []) if "__pycache__" not in f.parts and not str(f).endswith(".pth")]
    if not any(str(f).endswith("dist-info/WHEEL") for f in files):
        raise InputError("the installed vc10 is no wheel install and has no source tree: run from a vc10 checkout")
    path = dest / f"vc10-{dist.version}-py3-none-any.whl"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for f in files:
            located = Path(str(f.locate()))
            if located.is_file():
                zf.write(located, str(f))
    return path


def build(
    out: Path,
    assets: Path,
    rubric: Path | None = None,
    exercise: str | None = None,
    log: TextIO | None = sys.stderr,
) -> Path:
    """Write the autograder zip to ``out`` (atomically) and return it."""
    defined = load_exercise(exercise)
    layout = defined.layout
    if layout is None:
        raise InputError(f"the exercise {defined.name!r} names no asset layout to pack")
    missing = layout.missing(assets)
    if missing:
        raise InputError(f"{assets}: not the exercise's asset folder (missing {', '.join(missing)})")
    if rubric is not None and not rubric.is_file():
        raise InputError(f"{rubric}: no such rubric file")
    env = ""
    module: Path | None = None
    if exercise:
        file, _, name = exercise.rpartition(":")
        if not file.endswith(".py"):
            raise InputError(
                f"--exercise {exercise}: give the staff's module as file.py:NAME, so that it travels in the zip"
            )
        module = Path(file)
        env = f'VC10_EXERCISE="$(dirname "${{BASH_SOURCE[0]}}")/exercise_module/{module.name}:{name}"\n'
    with tempfile.TemporaryDirectory(prefix="vc10-autograder-") as tmp:
        wheel = build_wheel(Path(tmp), log)
        zpath = Path(tmp) / "autograder.zip"
        with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as zf:
            for name in ("setup.sh", "run_autograder"):
                info = zipfile.ZipInfo(name)
                info.external_attr = 0o100755 << 16
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, gradescope_file(name).read_bytes())
            zf.write(wheel, f"wheels/{wheel.name}")
            for name in (layout.mesh, layout.base_color, layout.normal_map):
                zf.write(assets / name, f"exercise/{name}")
            for face in sorted((assets / layout.cubemap).iterdir()):
                if face.is_file() and not face.is_symlink():
                    zf.write(face, f"exercise/{layout.cubemap}/{face.name}")
            template = assets / "page" / layout.fragment_shader  # what students start from
            if template.is_file():  # setup.sh grades it once: the browser's verdict on it kept
                zf.write(template, f"warm-up/{Path(layout.fragment_shader).name}")
            if rubric is not None:
                zf.write(rubric, "rubric.toml")
            if module is not None:  # the staff's module with its folder (its shaders, its rubric)
                for f in sorted(module.parent.rglob("*")):
                    if f.is_file() and not f.is_symlink() and "__pycache__" not in f.parts:
                        zf.write(f, f"exercise_module/{f.relative_to(module.parent).as_posix()}")
                zf.writestr("vc10.env", env)
        write_atomic(out, zpath.read_bytes())
    return out
