"""A second exercise, defined here and nowhere in vc10: another uniform, another task.

It proves that the exercise's contract lives in data (``vc10.exercise``): the renderer sets the
new uniform from the exercise's own rule, and the grader finds, splices and grades the new task,
with no change to vc10's modules.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vc10.core.scene import default_scene
from vc10.core.shaders import load_shader
from vc10.errors import InputError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.load import load_exercise
from vc10.exercise.model import Exercise
from vc10.grading.grader import Grader
from vc10.grading.rubric import load_rubric

pytestmark = pytest.mark.gl


MODULE = '''"""A second exercise: another uniform (uTint, from the time), another task (TASK 1a)."""
from dataclasses import replace
from pathlib import Path

from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise, Fallback, ShaderSet, Task, Uniform

HERE = Path(__file__).parent


def tint(frame):
    return (0.25, 0.5, frame.t / 10.0, 1.0)


_frag = LIGHTING.interfaces["bauble.frag"]
TINT = Exercise(
    name="tint",
    interfaces={**LIGHTING.interfaces,
                "bauble.frag": replace(_frag, uniforms={**_frag.uniforms, "uTint": Uniform("vec4", tint)})},
    shader_sets={"solution": ShaderSet("bauble.vert", "tint_solution.frag"),
                 "template": ShaderSet("bauble.vert", "tint_template.frag")},
    skybox=LIGHTING.skybox,
    tasks=(Task(1, "Task 1: Tint", "1a", "tinted", "variable", topic="tint",
                fallback=Fallback(after=r"\\bvec4\\s+base\\s*=[^;]*;", before=r"\\bgl_FragColor\\s*=")),),
    rubric=HERE / "tint_rubric.toml",
    shader_dirs=(HERE,),
)
'''


FRAGMENT = """precision mediump float;
uniform vec4 uTint;
varying vec4 color;
void main() {
    vec4 base = vec4(0.0, 0.0, 0.0, 1.0);
    // ======== TASK 1a) ========
%s
    // ======== END TASK 1a) ========
    gl_FragColor = vec4(base.rgb + tinted.rgb, 1.0);
}
"""
SOLUTION = "    vec4 tinted = uTint;"
TEMPLATE = "    vec4 tinted = vec4(1.0);"


@pytest.fixture
def tint(tmp_path: Path) -> Exercise:
    """The exercise, written as course staff would: a module of their own, with its shaders and
    rubric beside it, loaded as ``--exercise tint.py:TINT`` loads it."""
    folder = tmp_path / "week12"
    folder.mkdir()
    (folder / "tint.py").write_text(MODULE, encoding="utf-8")
    (folder / "tint_solution.frag").write_text(FRAGMENT % SOLUTION, encoding="utf-8")
    (folder / "tint_template.frag").write_text(FRAGMENT % TEMPLATE, encoding="utf-8")
    (folder / "tint_rubric.toml").write_text(
        'reference = "tint_solution.frag"\ntemplate = "tint_template.frag"\ntimes = [0.0, 5.0]\n'
        'size = [160, 120]\n[weights]\n"Task 1: Tint" = 100\n',
        encoding="utf-8",
    )
    return load_exercise(f"{folder / 'tint.py'}:TINT")


def test_the_new_uniform_is_set_by_the_exercise_rule(renderer, tint):
    scene = default_scene(exercise=tint, size=(160, 120), skybox=False)
    for t in (0.0, 5.0):
        frame = renderer.render(scene, t)
        mask = renderer.coverage(scene, t)
        assert mask.mean() > 0.05  # the baubles are there
        expected = np.round(np.array([0.25, 0.5, t / 10.0]) * 255)  # hand-derived: the uniform's value
        got = frame[mask][:, :3].astype(float)
        assert np.abs(got - expected).max() <= 1, (t, np.unique(got, axis=0)[:4])
        assert (frame[~mask][:, :3] == 0).all()  # the clear colour where no bauble is
    # The course's exercise has no uTint: on the same renderer the same shader reads 0 there (a
    # program of its own: a uniform would keep the value it was last given), and vc10 says so.
    plain = renderer.render(scene.with_(exercise=LIGHTING), 0.0)
    assert (plain[mask][:, :3] == 0).all()
    assert any("uTint" in w and "not set" in w for w in renderer.warnings)


def _student(tmp_path: Path, region: str, outside: str = "") -> Path:
    text = (FRAGMENT % region).replace("    gl_FragColor", outside + "    gl_FragColor")
    path = tmp_path / "student" / "shaders" / "fragmentShader.js"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("export default /*glsl*/`\n" + text + "`;\n", encoding="utf-8")
    return path


def _grade(ctx, tint: Exercise, tmp_path: Path, path: Path):
    rubric = load_rubric(exercise=tint)
    assert rubric.weights == {"Task 1: Tint": 100.0}
    assert rubric.tolerance == load_rubric().tolerance  # the general settings come from the course's TOML
    work = tmp_path / "work"
    work.mkdir(exist_ok=True)
    grader = Grader(ctx, default_scene(exercise=tint), rubric, work)
    try:
        return grader.grade(load_shader(path))
    finally:
        grader.bench.renderer.release()


def test_the_new_task_is_graded(ctx, tint, tmp_path):
    right = _grade(ctx, tint, tmp_path, _student(tmp_path, "    vec4 tinted = vec4(uTint.rgb, 1.0); // mine"))
    assert [t.name for t in right.tasks] == ["Task 1: Tint"]
    (task,) = right.tasks
    assert task.passed and task.max_score == 100.0, task.summary
    assert "found by its markers" in task.region and "your file" in task.method

    wrong = _grade(ctx, tint, tmp_path, _student(tmp_path, "    vec4 tinted = uTint.gbra;"))
    (task,) = wrong.tasks
    assert not task.passed and task.summary.startswith("Your tint differs from the course solution"), task.summary


def test_the_new_task_is_found_without_its_markers(ctx, tint, tmp_path):
    path = _student(tmp_path, "    vec4 tinted = uTint;")
    path.write_text(path.read_text(encoding="utf-8").replace("// ======== END TASK 1a) ========", ""), encoding="utf-8")
    result = _grade(ctx, tint, tmp_path, path)
    (task,) = result.tasks
    assert task.passed, task.summary
    assert "declaration of `tinted`" in task.region, task.region


OWN_TEST = '''"""The tint exercise's own test: the baubles' colour at t = 5, read off the student's render."""
import numpy as np

from vc10.grading.workbench import Workbench

EXPECTED = np.round(np.array([0.25, 0.5, 0.5]) * 255)  # uTint at t = 5, derived by hand


def grade(bench: Workbench, regions, task):
    tr = bench.task_result(task, regions)
    with bench.compile_errors_in(tr, task):
        source, how = bench.subject(regions, task.number)
        tr.method = "the tint at t = 5, " + how
        lit = np.abs(bench.reference_frame(5.0)[..., :3].astype(int) - EXPECTED).max(axis=-1) <= 1
        got = bench.frame(source, 5.0, "real")[lit][:, :3].astype(int)
        tr.passed = bool(lit.any()) and bool((np.abs(got - EXPECTED) <= 1).all())
        tr.summary = "own test: the tint is right" if tr.passed else f"own test: the tint is {got.mean(axis=0).round()}"
    return tr
'''


def test_an_exercise_brings_a_test_of_its_own(ctx, tint, tmp_path, monkeypatch):
    """``Task.test`` names any module by its dotted path: the grader calls its ``grade`` on the
    workbench, and vc10's own render test is not run for that task."""
    from dataclasses import replace

    (tmp_path / "tint_checks").mkdir()
    (tmp_path / "tint_checks" / "__init__.py").write_text("", encoding="utf-8")
    (tmp_path / "tint_checks" / "own.py").write_text(OWN_TEST, encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    own = replace(tint, tasks=(replace(tint.tasks[0], test="tint_checks.own"),))
    (task,) = _grade(ctx, own, tmp_path, _student(tmp_path, "    vec4 tinted = vec4(uTint.rgb, 1.0);")).tasks
    assert task.passed and task.summary == "own test: the tint is right", task.summary
    assert task.method.startswith("the tint at t = 5, your file")
    (task,) = _grade(ctx, own, tmp_path, _student(tmp_path, "    vec4 tinted = uTint.gbra;")).tasks
    assert not task.passed and task.summary.startswith("own test: the tint is"), task.summary


def test_code_outside_the_new_task_costs_it(ctx, tint, tmp_path):
    result = _grade(ctx, tint, tmp_path, _student(tmp_path, SOLUTION, outside="    base = vec4(0.5);\n"))
    (task,) = result.tasks
    assert not task.passed and "outside the task regions" in task.summary, task.summary


def _vc10(*args: object, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "vc10.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
        check=False,
    )


def test_the_commands_take_the_exercise_by_name(tint, tmp_path):
    spec = f"{tint.rubric.parent / 'tint.py'}:TINT"
    r = _vc10(
        "render",
        "--exercise",
        spec,
        "--size",
        "160x120",
        "--time",
        "5",
        "--aa",
        "none",
        "--coverage",
        "--out",
        "f.png",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    from vc10.core.images import load_rgba

    frame, mask = load_rgba(tmp_path / "f.png"), load_rgba(tmp_path / "f_baubles.png")[..., 0] > 0
    assert mask.mean() > 0.05
    assert (np.abs(frame[mask][:, :3].astype(int) - [64, 128, 128]) <= 1).all()  # uTint at t = 5
    # A scene file names it too (a file relative to the TOML), and the command line overrides it.
    from vc10.core.resources import asset_path

    assets = "".join(
        f'{k} = "{asset_path(v).as_posix()}"\n'
        for k, v in (
            ("mesh", "baubles.obj"),
            ("base_color", "textures/base_color.png"),
            ("normal_map", "textures/normal.png"),
            ("cubemap", "cubemap"),
        )
    )
    (tmp_path / "tint.toml").write_text(f'exercise = "week12/tint.py:TINT"\nsize = [160, 120]\n{assets}', "utf-8")
    r = _vc10("render", "--scene", "tint.toml", "--time", "5", "--aa", "none", "--out", "s.png", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (np.abs(load_rgba(tmp_path / "s.png")[mask][:, :3].astype(int) - [64, 128, 128]) <= 1).all()
    r = _vc10("render", "--scene", "tint.toml", "--exercise", "lighting", "--out", "l.png", cwd=tmp_path)
    assert r.returncode == 0 and "uTint" in r.stderr + r.stdout, r.stderr  # the course's: uTint is not set

    right = _student(tmp_path / "a", SOLUTION)
    r = _vc10("grade", right.parents[1], "--exercise", spec, "--out", "a.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "a.json").read_text())
    assert [(t["name"], t["score"], t["tags"]) for t in res["tests"]] == [("Task 1: Tint", 100.0, ["task1"])]

    wrong = _student(tmp_path / "subs" / "b", "    vec4 tinted = uTint.gbra;")
    r = _vc10("grade-batch", tmp_path / "subs", "--exercise", spec, "--out", "batch", "--jobs", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "batch" / "b" / "results.json").read_text())
    assert res["score"] == 0 and res["tests"][0]["status"] == "failed", res["output"]
    assert wrong.is_file()


def test_a_broken_exercise_name_is_bad_input_with_results(tmp_path):
    for spec, said in (
        ("nosuch", "module:NAME"),
        ("vc10.exercise.lighting:NOPE", "no Exercise named NOPE"),
        (f"{tmp_path / 'missing.py'}:X", "does not exist"),
    ):
        with pytest.raises(InputError, match=said):
            load_exercise(spec)
    sub = _student(tmp_path, SOLUTION)
    r = _vc10("grade", sub.parents[1], "--exercise", "vc10.exercise.lighting:NOPE", "--out", "r.json", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    res = json.loads((tmp_path / "r.json").read_text())
    assert "no Exercise named NOPE" in res["output"] and res["tests"] == []
    assert res["extra_data"]["status"] == "setup" and res["extra_data"]["graders_fault"] is True  # not the student's
