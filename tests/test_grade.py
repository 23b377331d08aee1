"""The autograder on its own corpus (tests/submissions, made by scripts/make_corpus.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import vc10
from vc10 import gradescope
from vc10.grade import Grader, load_rubric
from vc10.shaders import ShaderSource
from vc10.submission import SubmissionError, check_zip, load_submission
from vc10.tasks import TASKS
from vc10.webgl import check_webgl1

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "submissions"
EXPECTED = json.loads((CORPUS / "expected.json").read_text())
REPO = HERE.parent


@pytest.fixture(scope="module")
def grader(session_ctx, tmp_path_factory):
    return Grader(session_ctx, vc10.default_scene(), load_rubric(), tmp_path_factory.mktemp("grade"))


@pytest.fixture(scope="module")
def graded(grader, tmp_path_factory):
    work = tmp_path_factory.mktemp("subs")
    return {name: grader.grade(load_submission(CORPUS / f"{name}.js", work)) for name in EXPECTED}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_verdicts(graded, name):
    got = {str(t.task): t.passed for t in graded[name].tasks}
    assert got == EXPECTED[name]["tasks"], (EXPECTED[name]["what"], [t.output for t in graded[name].tasks])


def _out(graded, name, task):
    t = graded[name].tasks[task - 1]
    return "\n".join(t.output + [t.method])


@pytest.mark.parametrize("name, task, words", [
    ("bad_exponent_40", 1, "behaves like (R.V)^40"),
    ("bad_exponent_40", 1, "Counterexample: for N=("),
    ("bad_diffuse_unclamped", 1, "diffuse goes negative"),
    ("bad_texture_flipped", 2, "flipped vertically"),
    ("bad_normal_not_remapped", 3, "2c - 1"),
    ("bad_normal_map_ignored", 3, "normal map has no effect"),
    ("bad_reflection_mirrored", 4, "looks mirrored"),
    ("bad_skybox_ignored", 4, "does not turn with the skybox"),
    ("bad_nan_reflection", 4, "NaN or Inf"),
    ("err_typo_in_task2", 2, "err_typo_in_task2.js:38: error: `uSamplerTextur' undeclared"),
    ("err_outside_tasks", 3, "err_outside_tasks.js:63: error"),
    ("ok_no_markers", 2, "your whole shader"),
    ("ok_gated_specular", 1, "gated by N.L > 0"),
])
def test_feedback_names_the_cause(graded, name, task, words):
    assert words in _out(graded, name, task)


def test_nan_is_reported_for_the_whole_shader(graded):
    assert any("NaN or Inf" in n for n in graded["bad_nan_reflection"].notes)


def test_two_broken_tasks_leave_the_others_alone(grader, tmp_path):
    text = load_submission(CORPUS / "ok_solution.js", tmp_path).text
    text = text.replace("), 50.0);", "), 40.0);").replace(
        "texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y))")
    r = grader.grade(ShaderSource(text, "two.js"))
    assert [t.passed for t in r.tasks] == [False, False, True, True]


def test_rubric_can_accept_another_exponent(session_ctx, tmp_path):
    rubric_file = tmp_path / "r.toml"
    rubric_file.write_text("[phong]\nexponents = [50, 40]\n")
    g = Grader(session_ctx, vc10.default_scene(), load_rubric(rubric_file), tmp_path)
    r = g.grade(load_submission(CORPUS / "bad_exponent_40.js", tmp_path))
    assert r.tasks[0].passed and "exponent 40" in r.tasks[0].output[0]


def test_rubric_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[weights]\n\"Task 9: Magic\" = 3\n")
    with pytest.raises(Exception, match="unknown tasks"):
        load_rubric(bad)


# --- the command, the sandbox, Gradescope's format -----------------------------------------------

def grade_cli(*args, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "vc10.cli", "grade", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, env={**os.environ, **(env or {})})


def _valid(path: Path) -> dict:
    data = json.loads(path.read_text())
    assert gradescope.validate(data) == []
    assert [t["name"] for t in data["tests"]] == list(TASKS.values())
    return data


def test_grade_cli_writes_results_and_report(tmp_path):
    r = grade_cli(CORPUS / "bad_texture_flipped.js", "--out", tmp_path / "results.json", "--report", tmp_path / "r.html")
    assert r.returncode == 0, r.stderr
    data = _valid(tmp_path / "results.json")
    assert data["score"] == 75 and data["tests"][1]["status"] == "failed"
    assert "data:image/png;base64," in (tmp_path / "r.html").read_text()


def test_gradescope_validation_catches_mistakes():
    good = gradescope.results([gradescope.test_entry("Task 1: Phong", 1, 1, True, "ok")], "", 1.0)
    assert gradescope.validate(good) == []
    assert "missing top-level 'execution_time'" in gradescope.validate({k: v for k, v in good.items() if k != "execution_time"})
    bad = json.loads(json.dumps(good))
    bad["tests"][0]["status"] = "ok"
    bad["tests"][0]["score"] = "1"
    assert len(gradescope.validate(bad)) == 2


def test_heavy_loop_times_out_with_valid_results(tmp_path):
    # A loop of texture lookups (arithmetic-only loops are cut short by llvmpipe's loop limit and
    # its optimiser) inside TASK 4: every grading render of it takes tens of seconds.
    src = load_submission(CORPUS / "ok_solution.js", tmp_path).text.replace(
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;",
        "    vec4 acc = vec4(0.0);\n    for (int i = 0; i < 20000; i++) {\n"
        "        acc += textureCube(uSamplerEnvMap, r + vec3(acc.x, float(i) * 0.001, 0.0));\n    }\n"
        "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k + acc * 1e-9;")
    sub = tmp_path / "heavy.js"
    sub.write_text(f"export default /*glsl*/`{src}`;\n")
    rubric = tmp_path / "fast.toml"
    rubric.write_text("timeout_s = 6\n")
    r = grade_cli(sub, "--rubric", rubric, "--out", tmp_path / "results.json", timeout=120)
    assert r.returncode == 0
    data = _valid(tmp_path / "results.json")
    assert data["score"] == 0 and "6 s limit" in data["output"]


def test_bad_input_exit_2_and_still_results(tmp_path):
    r = grade_cli(tmp_path / "nothing.js", "--out", tmp_path / "results.json")
    assert r.returncode == 2
    assert "no such file" in _valid(tmp_path / "results.json")["output"]


def _zip(path: Path, members: dict[str, bytes], link: str | None = None) -> Path:
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
        if link:
            info = zipfile.ZipInfo(link)
            info.external_attr = (0o120777 << 16)
            zf.writestr(info, "/etc/passwd")
    return path


def test_zip_in_course_layout(tmp_path):
    js = (CORPUS / "ok_solution.js").read_bytes()
    z = _zip(tmp_path / "sub.zip", {"exercise/shaders/fragmentShader.js": js, "exercise/index.html": b"<html>"})
    r = grade_cli(z, "--out", tmp_path / "results.json")
    assert r.returncode == 0, r.stderr
    assert _valid(tmp_path / "results.json")["score"] == 100


@pytest.mark.parametrize("members, link, problem", [
    ({"../evil.js": b"x"}, None, "climbs out"),
    ({"/abs/fragmentShader.js": b"x"}, None, "absolute path"),
    ({"shaders/fragmentShader.js": b"x"}, "shaders/link", "symbolic link"),
    ({"big.bin": b"0" * (9 * 1024 * 1024)}, None, "more than"),
])
def test_unsafe_zips_are_rejected_before_extracting(tmp_path, members, link, problem):
    z = _zip(tmp_path / "bad.zip", members, link)
    with pytest.raises(SubmissionError, match=problem):
        check_zip(z)
    with pytest.raises(SubmissionError):
        load_submission(z, tmp_path / "scratch")
    assert not (tmp_path / "scratch").exists()  # nothing was extracted
    (tmp_path / "junk.zip").write_bytes(b"PK not really")
    with pytest.raises(SubmissionError, match="not a readable zip"):
        check_zip(tmp_path / "junk.zip")


def test_folder_submission(tmp_path):
    (tmp_path / "shaders").mkdir()
    (tmp_path / "shaders" / "fragmentShader.js").write_bytes((CORPUS / "ok_solution.js").read_bytes())
    assert "computeDiffuseSpecIntens" in load_submission(tmp_path, tmp_path / "s").text
    (tmp_path / "empty").mkdir()
    with pytest.raises(SubmissionError, match="no shaders/fragmentShader.js"):
        load_submission(tmp_path / "empty", tmp_path / "s")


def test_grade_batch_resumable_and_isolated(tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    for name in ("ok_solution", "bad_exponent_40", "err_outside_tasks"):
        (subs / f"{name}.js").write_bytes((CORPUS / f"{name}.js").read_bytes())
    (subs / "broken.zip").write_bytes(b"not a zip")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "vc10.cli", "grade-batch", str(subs), "--out", str(out), "--jobs", "2"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = {row["submission"]: row for row in json.loads((out / "summary.json").read_text())["submissions"]}
    assert rows["ok_solution"]["score"] == 100 and rows["bad_exponent_40"]["score"] == 75
    assert rows["err_outside_tasks"]["score"] == 0 and rows["broken"]["exit"] == 2
    for name in rows:
        _valid(out / name / "results.json")
    assert (out / "summary.csv").read_text().startswith("submission,score,exit")
    assert not list(out.rglob(".*.tmp"))
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert json.loads((out / "summary.json").read_text())["submissions"][0]["exit"].startswith("skipped")
    r = subprocess.run(cmd + ["--force"], capture_output=True, text=True, timeout=600)
    assert all(not str(row["exit"]).startswith("skipped")
               for row in json.loads((out / "summary.json").read_text())["submissions"])


def test_gradescope_run_autograder_locally(tmp_path):
    root = tmp_path / "autograder"
    (root / "submission" / "shaders").mkdir(parents=True)
    (root / "submission" / "shaders" / "fragmentShader.js").write_bytes((CORPUS / "bad_skybox_ignored.js").read_bytes())
    vc10_cmd = tmp_path / "vc10"
    vc10_cmd.write_text(f"#!/bin/sh\nexec {sys.executable} -m vc10.cli \"$@\"\n")
    vc10_cmd.chmod(0o755)
    r = subprocess.run(["bash", str(REPO / "scripts" / "gradescope" / "run_autograder")], capture_output=True,
                       text=True, timeout=300, env={**os.environ, "AUTOGRADER_ROOT": str(root), "VC10": str(vc10_cmd)})
    assert r.returncode == 0, r.stderr
    data = _valid(root / "results" / "results.json")
    assert data["score"] == 75 and (root / "results" / "report.html").is_file()


# --- WebGL 1 validity ---------------------------------------------------------------------------

@pytest.mark.parametrize("snippet, finding", [
    ("#version 300 es\nprecision highp float;\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", "#version 300 es"),
    ("precision highp float;\nuniform sampler2D s;\nvoid main() { gl_FragColor = texture(s, vec2(0.0)); }\n", "texture() is GLSL ES 3.00"),
    ("precision highp float;\nvoid main() { float x = 0.0; while (x < 1.0) { x += 0.1; } gl_FragColor = vec4(x); }\n", "`while` loops"),
    ("precision highp float;\nuniform float n;\nvoid main() { float x = 0.0; for (int i = 0; i < int(n); i++) { x += 1.0; } gl_FragColor = vec4(x); }\n", "i < constant"),
])
def test_webgl1_findings(snippet, finding):
    rep = check_webgl1(ShaderSource(snippet, "s.frag"), glslang=False)
    assert any(finding in f for f in rep.findings), rep.findings
    assert rep.checks and "skipped" in rep.checks[-1]


def test_webgl1_clean_solution_and_comments_ignored():
    text = load_submission(CORPUS / "ok_solution.js", Path("/tmp")).text + "\n// while (true) texture(x)\n"
    rep = check_webgl1(ShaderSource(text, "f.js"))
    assert [f for f in rep.findings if "glslang" not in f] == []


# --- another rasterizer ---------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ok_solution", "bad_exponent_40", "bad_texture_flipped", "bad_skybox_ignored"])
def test_verdicts_hold_under_softpipe(tmp_path, name):
    r = grade_cli(CORPUS / f"{name}.js", "--out", tmp_path / "results.json", env={"GALLIUM_DRIVER": "softpipe"})
    assert r.returncode == 0, r.stderr
    data = _valid(tmp_path / "results.json")
    got = {t["tags"][0][-1]: t["status"] == "passed" for t in data["tests"]}
    assert got == EXPECTED[name]["tasks"], data["output"]


def test_rubric_can_fail_what_a_browser_rejects(tmp_path):
    src = load_submission(CORPUS / "ok_solution.js", tmp_path).text.replace(
        "    gl_FragColor = vColor + 0.8 * colReflected;",
        "    float w = 0.0;\n    while (w < 1.0) { w += 0.5; }\n    gl_FragColor = vColor + 0.8 * colReflected * w;")
    sub = tmp_path / "while.js"
    sub.write_text(f"export default /*glsl*/`{src}`;\n")
    warn = grade_cli(sub, "--out", tmp_path / "warn.json")
    assert warn.returncode == 0
    data = _valid(tmp_path / "warn.json")
    assert data["score"] == 100 and "`while` loops are not allowed" in data["output"]
    (tmp_path / "strict.toml").write_text('webgl = "fail"\n')
    grade_cli(sub, "--rubric", tmp_path / "strict.toml", "--out", tmp_path / "fail.json")
    data = _valid(tmp_path / "fail.json")
    assert data["score"] == 0 and "WebGL 1 would reject" in data["tests"][0]["output"]
