"""Hostile or unusual hand-ins that used to get through (issue "the hostile inputs that still
get through"): each case here failed on the code before its fix."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from vc10.core.shaders import ShaderSource, load_shader
from vc10.grading.handin.submission import read_submission

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "submissions"
SOLUTION_JS = CORPUS / "ok_solution" / "shaders" / "fragmentShader.js"


@pytest.fixture(scope="module")
def grader(session_ctx, tmp_path_factory):
    import vc10
    from vc10.grading.grader import Grader
    from vc10.grading.rubric import load_rubric

    return Grader(session_ctx, vc10.default_scene(), load_rubric(), tmp_path_factory.mktemp("g"))


def _folder(tmp_path: Path, name: str = "ok_solution") -> Path:
    folder = tmp_path / "student"
    shutil.copytree(CORPUS / name, folder)
    return folder


def test_a_huge_main_javascript_file_costs_only_the_tangent_test(grader, tmp_path):
    folder = _folder(tmp_path)
    with (folder / "ex11.js").open("a") as f:
        f.write(("// padding " * 100 + "\n") * 5000)  # 5.5 MB of comments after a correct file
    result = grader.grade(read_submission(folder, tmp_path))
    js = next(t for t in result.tasks if t.tag == "task3-js")
    assert not js.passed and "more than the 4 MiB" in js.summary and js.summary.startswith("student/ex11.js:")
    assert all(t.passed for t in result.tasks if t.tag != "task3-js")


@pytest.mark.gl
def test_no_scratch_path_reaches_the_student(tmp_path):
    bad = tmp_path / "student.zip"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("exercise/ex11.js", "// no shader here\n")
    out = tmp_path / "r.json"
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(bad), "--out", str(out), "--webgl", "rules"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    text = json.loads(out.read_text())["output"]
    assert "student.zip" in text and "vc10-grade-" not in text and "/tmp" not in text, text
    with zipfile.ZipFile(bad, "w") as zf:  # one that cannot be extracted: named so too
        zf.writestr("x" * 300 + "/shaders/fragmentShader.js", "export default `void main() {}`;\n")
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(bad), "--out", str(out), "--webgl", "rules"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    text = json.loads(out.read_text())["output"]
    assert r.returncode == 2 and "student.zip: cannot be extracted (File name too long)" in text, text
    assert str(tmp_path) not in text


@pytest.mark.gl
def test_an_outside_line_is_named_relative_to_the_submission(tmp_path):
    folder = _folder(tmp_path, "bad_outside_constant")
    out = tmp_path / "r.json"
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(folder.resolve()), "--out", str(out), "--webgl", "rules"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    text = json.dumps(json.loads(out.read_text()))
    assert "student/shaders/fragmentShader.js" in text and str(tmp_path) not in text


def test_a_region_that_writes_nan_is_told_so_not_that_it_writes_nothing(grader, tmp_path):
    folder = _folder(tmp_path)
    js = folder / "ex11.js"
    js.write_text(
        js.read_text().replace(
            "    vec3.normalize(tang, tang);\n",
            "    tang[0] = NaN; tang[1] = NaN; tang[2] = NaN; bitang[0] = NaN; bitang[1] = NaN; bitang[2] = NaN;\n",
            1,
        )
    )
    t = next(t for t in grader.grade(read_submission(folder, tmp_path)).tasks if t.tag == "task3-js")
    assert not t.passed and "stay zero" not in t.summary and "NaN" in t.summary, t.summary


def test_an_outside_line_that_does_not_compile_is_not_said_to_change_nothing(grader):
    text = load_shader(SOLUTION_JS).text.replace("    float ambient=0.3;", "    float ambient=0.3 + undeclaredThing;")
    notes = " ".join(grader.grade(ShaderSource(text, "f.js")).notes)
    assert "does not change the picture" not in notes and "could not be checked" in notes, notes


def test_swapped_markers_are_read_by_the_templates_statements(grader):
    sol = load_shader(SOLUTION_JS)
    begin, end = "    // ======== TASK 2b) ========", "    // ======== END TASK 2b) ========"
    text = sol.text.replace(begin, "@@").replace(end, begin).replace("@@", end)
    text = text.replace("), 50.0);", "), 40.0);")  # another task's mistake must not fail task 2
    result = grader.grade(ShaderSource(text, "f.js", sol.first_line))
    by = {t.tag: t for t in result.tasks}
    assert by["task2"].region.startswith("found by its declaration of `txtColor`"), by["task2"].region
    assert by["task2"].passed and "the other tasks' regions replaced" in by["task2"].method, by["task2"].method
    assert not by["task1"].passed


@pytest.mark.gl
def test_a_large_valid_shader_is_refused_quickly_and_the_same_whatever_the_caches(tmp_path):
    """16,000 one-line helpers (under the 1 MiB shader cap): the outside-code comparison was
    quadratic (about 50 s) and the verdict depended on Mesa's cache (a compile that died under the
    memory limit when cold). Now: a clear limit, before the driver, the same with and without caches."""

    sol = SOLUTION_JS.read_text()
    helpers = "".join(f"  float h{i}(float x) {{ return x * {i}.0; }}\n" for i in range(16_000))
    big = tmp_path / "fragmentShader.js"
    big.write_text(sol.replace("  void main(void) {", helpers + "  void main(void) {", 1))
    assert big.stat().st_size < 1024 * 1024  # under the shader cap: a valid hand-in
    results = []
    for cache in ("--no-cache", None):
        out = tmp_path / f"r{len(results)}.json"
        cmd = [sys.executable, "-m", "vc10.cli", "grade", str(big), "--out", str(out)] + ([cache] if cache else [])
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        res = json.loads(out.read_text())
        results.append([t["score"] for t in res["tests"]])
        assert "more than 100,000 tokens" in res["output"] + json.dumps(res["tests"]), res["output"][:500]
    assert results[0] == results[1]


def test_two_copies_in_one_hand_in_are_chosen_by_the_rule_and_named(tmp_path):
    import os

    hand_in = tmp_path / "hand-in"
    shutil.copytree(CORPUS / "bad_texture_flipped", hand_in / "v1")
    shutil.copytree(CORPUS / "ok_solution", hand_in / "v2")
    old = 1_700_000_000
    for p in (hand_in / "v1").rglob("*"):
        os.utime(p, (old, old))  # v1 is the older attempt
    sub = read_submission(hand_in, tmp_path)
    assert sub.fragment.label == "hand-in/v2/shaders/fragmentShader.js" and sub.javascript_label == "hand-in/v2/ex11.js"
    assert sub.notes and "graded v2/" in sub.notes[0] and "ignored: v1/" in sub.notes[0]
    # zipped, the members' own times decide the same way
    z = tmp_path / "hand-in.zip"
    with zipfile.ZipFile(z, "w") as zf:
        for p in sorted(hand_in.rglob("*")):
            if p.is_file():
                zf.write(p, p.relative_to(hand_in).as_posix())
    sub = read_submission(z, tmp_path / "z")
    assert sub.fragment.label == "hand-in.zip/v2/shaders/fragmentShader.js" and "ignored: v1/" in sub.notes[0]


def test_an_old_main_javascript_file_beside_the_final_folder_is_not_the_one_graded(tmp_path):
    hand_in = tmp_path / "hand-in"
    shutil.copytree(CORPUS / "ok_solution", hand_in / "final")
    shutil.copy(CORPUS / "bad_js_swapped" / "ex11.js", hand_in / "ex11.js")  # an old attempt at the top
    sub = read_submission(hand_in, tmp_path)
    assert sub.javascript_label == "hand-in/final/ex11.js"


def _v8_children() -> list[int]:
    """Live V8 children of this process (the tangent test's, a module's evaluation)."""
    import os

    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmd = (stat.parent / "cmdline").read_bytes()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == os.getpid() and fields[0] != "Z" and b"MiniRacer" in cmd:
            found.append(int(stat.parent.name))
    return found


def test_the_v8_child_ends_when_the_mesh_cannot_be_written(grader, tmp_path, monkeypatch):
    """A full disk where the tangent test writes the mesh for V8: the grade fails (the grader's
    disk, said by the child), and the V8 child it had started ends with it; it was left waiting
    on its input (an orphan once the grading child exits, holding its scratch folder busy)."""
    import errno

    from vc10.grading.checks import tangents as tangent_test

    def full(_grader):
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "mesh.js"))

    monkeypatch.setattr(tangent_test, "mesh_script", full)
    before = set(_v8_children())
    with pytest.raises(OSError, match="No space left"):
        grader.grade(read_submission(CORPUS / "ok_solution", tmp_path))
    assert set(_v8_children()) - before == set()
