"""The autograder on its own corpus (tests/submissions, made by scripts/make_corpus.py)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import vc10
from vc10.core.shaders import ShaderSource
from vc10.exercise.lighting import LIGHTING
from vc10.grading.grader import Grader
from vc10.grading.handin.submission import SubmissionError, check_zip, load_submission, read_submission
from vc10.grading.platforms import gradescope
from vc10.grading.rubric import load_rubric
from vc10.grading.webgl import check_webgl1

from .conftest import CORPUS, EXPECTED, HALVES, half_of, looping_javascript

HERE = Path(__file__).resolve().parent
REPO = HERE.parent


@pytest.fixture(scope="module")
def grader(session_ctx, tmp_path_factory, grading_cache):
    return Grader(session_ctx, vc10.default_scene(), load_rubric(), tmp_path_factory.mktemp("grade"), grading_cache)


SOLUTION_JS = CORPUS / "ok_solution" / "shaders" / "fragmentShader.js"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_verdicts(corpus, name):
    got = {t.tag: corpus[name].counts(t) for t in corpus[name].tasks}  # a shader the page refuses: none
    assert got == EXPECTED[name]["tests"], (
        EXPECTED[name]["what"],
        [(t.name, t.summary, t.output, t.method) for t in corpus[name].tasks],
    )


def _out(corpus, name, tag):
    t = next(t for t in corpus[name].tasks if t.tag == tag)
    return "\n".join([t.summary] + t.output + [t.region, t.method] + t.details)


@pytest.mark.parametrize(
    "name, tag, words",
    [
        (
            "bad_exponent_40",
            "task1",
            "your specular is clamp(R.V, 0, 1)^40, where the exercise's is clamp(R.V, 0, 1)^50",
        ),
        ("bad_exponent_40", "task1", "Counterexample:\ninputs: N = ("),
        ("bad_diffuse_unclamped", "task1", "diffuse goes negative"),
        ("bad_texture_flipped", "task2", "flipped vertically"),
        ("bad_normal_not_remapped", "task3", "2c - 1"),
        ("bad_normal_map_ignored", "task3", "normal map has no effect"),
        ("bad_reflection_mirrored", "task4", "looks mirrored"),
        ("bad_skybox_ignored", "task4", "does not turn with the skybox"),
        ("bad_nan_reflection", "task4", "NaN or Inf"),
        (
            "err_typo_in_task2",
            "task2",
            "err_typo_in_task2/shaders/fragmentShader.js:41: error: `uSamplerTextur' undeclared",
        ),
        ("err_outside_tasks", "task3", "err_outside_tasks/shaders/fragmentShader.js:71: error"),
        ("ok_gated_specular", "task1", "gated by N.L > 0"),
        ("ok_markers_deleted", "task2", "found by its declaration of `txtColor`"),
        ("ok_markers_deleted", "task1", "found by the function computeDiffuseSpecIntens"),
        ("ok_markers_damaged", "task4", "no END TASK 4a) marker"),
        ("ok_markers_damaged", "task2", "found by its markers"),
        ("ok_solution", "task3", "your file, with the other tasks' regions replaced by the course solution's"),
        ("bad_outside_nan", "task2", "code outside the task regions (line 69 of"),
        ("bad_outside_constant", "task1", "code outside the task regions (line 37 of"),
        ("bad_outside_constant", "task1", "Your region itself is right."),
        ("ok_shader_only", "task3-js", "Not submitted"),
        ("bad_template", "task3-js", "tang and bitang stay zero"),
        ("bad_js_not_normalised", "task3-js", "not unit length"),
        ("bad_js_swapped", "task3-js", "swapped"),
        ("bad_js_one_component", "task3-js", "tang[2] is wrong"),
        ("bad_js_bitangent_from_tangent", "task3-js", "built from the tangent"),
        ("bad_js_one_component", "task3-js", "Counterexample:\ninputs: triangle "),
        ("ok_solution", "task3-js", "found by its markers (from line 114)"),
        # the function-level probes of tasks 1-4 name these (issue "Feedback that teaches")
        ("bad_r_sign", "task1", "R or V has the wrong sign"),
        ("bad_view_reversed", "task1", "R or V has the wrong sign"),
        ("bad_light_not_normalised", "task1", "light vector is not unit length"),
        ("bad_pow_negative_base", "task1", "pow() of a negative base"),
        ("bad_normal_map_as_colour", "task2", "comes from the normal map"),
        ("bad_normal_map_as_colour", "task2", "txtColor comes from uSamplerNormalMap at ("),
        ("bad_texture_flipped_u", "task2", "mirrored left to right"),
        ("bad_uv_swapped", "task2", "are u and v swapped?"),
        ("bad_tb_swapped", "task3", "T and B are swapped"),
        ("bad_green_flipped", "task3", "green channel has the wrong sign"),
        ("bad_own_tbn", "task3", "puts the vectors in the wrong places"),
        ("bad_normal_from_base_colour", "task3", "comes from the base-colour texture"),
        ("bad_tb_swapped", "task3", "Counterexample:\ninputs: world_tang = ("),
        ("bad_normal_as_lookup", "task4", "look the normal up in the cube map"),
        ("bad_view_as_lookup", "task4", "look the view vector up in the cube map"),
        ("bad_skybox_twice", "task4", "turns twice as fast as the skybox"),
        ("bad_skybox_inverted", "task4", "turns against the skybox"),
        ("bad_weight_inverted", "task4", "strongest facing the camera"),
        ("bad_no_fresnel", "task4", "as strong facing the camera as at grazing angles"),
        ("bad_no_fresnel", "task4", "Counterexample:\ninputs: world_pos = ("),
        ("bad_tb_swapped_and_no_fresnel", "task3", "T and B are swapped"),
        ("bad_tb_swapped_and_no_fresnel", "task4", "as strong facing the camera"),
        ("bad_three_tasks", "task1", "pow() of a negative base"),
        ("bad_three_tasks", "task3", "green channel has the wrong sign"),
        ("bad_three_tasks", "task4", "turns against the skybox"),
        ("bad_r_sign_and_normal_map_as_colour", "task2", "comes from the normal map"),
        ("probe_normal_not_normalised", "task3", "The pictures match, so this test is credited"),
        ("probe_normal_not_normalised", "task3", "(your normal is not unit length"),
        ("bad_js_plus_for_times", "task3-js", "`+` for `*`"),
        ("bad_js_normalised_into_wrong", "task3-js", "normalised into the wrong vector"),
    ],
)
def test_feedback_names_the_cause(corpus, name, tag, words):
    assert words in _out(corpus, name, tag)


@pytest.mark.parametrize("half", HALVES)
def test_every_failing_verdict_leads_with_a_cause_or_a_counterexample(corpus, half):
    """Issue "Feedback that teaches" and issue 28: no failing test leaves the student with only
    "the picture differs": its first sentence names the known mistake or says what the region
    computes; where neither, a counterexample follows (or the course staff are told)."""
    hints = {m.hint for m in LIGHTING.mistakes}
    generic = "differs from the course solution at t ="
    behaviour = ("Your diffuse", "Your specular", "Your txtColor", "Your normal", "Your reflection", "Your lookup")
    behaviour += ("Your colReflected", "Your computeDiffuseSpecIntens returns the same", "Your function returns")
    behaviour += (
        "Your computeDiffuseSpecIntens is still the course template's",
        "Your computeDiffuseSpecIntens returns (",
    )
    for name, result in corpus.half(half).items():
        for t in result.tasks:
            if t.passed or t.tag == "task3-js" or t.summary.startswith(("Your shader does not compile", "Your TASK")):
                continue
            lead = t.summary
            if "code outside the task regions (line" in lead or "NaN or Inf" in lead:
                continue  # the cause is named: those lines, or the NaN pixels
            named = any(h[:40].lower() in lead.lower() for h in hints)
            described = lead.startswith(behaviour)
            example = any(o.startswith("Counterexample:\ninputs: ") for o in t.output)
            honest = "no expression of" in lead.lower() and example  # the search found none: said, then shown
            assert named or described or honest or (generic in lead and (example or t.human_look)), (name, t.tag, lead)


@pytest.mark.parametrize("half", HALVES)
def test_probe_and_render_disagreements_are_flagged_for_a_human_look(corpus, half):
    flagged = {(n, t.tag) for n, r in corpus.half(half).items() for t in r.tasks if t.human_look}
    for name in ("probe_normal_not_normalised", "probe_frame_not_normalised"):
        assert half_of(name) != half or (name, "task3") in flagged, flagged
    assert not any(n.startswith(("ok_", "bad_")) for n, _ in flagged), flagged


# Known mistakes the course's renders cannot see: the mesh's interpolated frames are nearly
# orthonormal, so these normals come out within the render tolerance; the probe names them and
# flags the submission for a human look, and the test is credited.
UNSEEN_BY_RENDERS = {"normal not normalised", "frame not normalised"}


# What the student reads first for each known mistake, stated here, not read from the exercise's
# table: a hint moved to another mistake, or a body that produces another mistake, fails.
MISTAKE_SENTENCES = {
    'specular mirrored (R or V reversed)': 'your highlight appears where the reflected',
    'light vector not normalised': 'your light vector is not unit length, so',
    'light vector reversed': 'diffuse is high where it should be low: is L',
    'camera position ignored': 'your view vector ignores cameraPos: V =',
    'diffuse not clamped': 'diffuse goes negative for surfaces facing away',
    'pow of a negative base': 'pow() of a negative base: where R.V < 0 your',
    'texture flipped in v': 'your texture looks flipped vertically: WebGL',
    'u and v swapped': 'your texture looks transposed: are u and v',
    'vertex colour kept': 'your baubles still show the vertex colour',
    'texture flipped in u': 'your texture looks mirrored left to right: look',
    'normal map sampled for the colour': 'your colour comes from the normal map: txtColor',
    'normal map ignored': 'the normal map has no effect: perturb the',
    'texel not mapped to [-1, 1]': 'your normals lean to one side: map the',
    'T and B swapped': "your T and B are swapped: the texel's x (red)",
    'green channel flipped': "your normal map's green channel has the wrong",
    'red channel flipped': "your normal map's red channel has the wrong",
    'normal not normalised': 'your normal is not unit length where T, B and N',
    'frame not normalised': 'your T, B and N are used without normalising',
    'frame built from the wrong vectors': 'your frame puts the vectors in the wrong',
    'normal map sampled from uSamplerTexture': 'your normal comes from the base-colour texture',
    'incident vector reversed': 'your reflection looks mirrored: reflect() wants',
    'skybox rotation ignored': 'your reflection does not turn with the skybox',
    'skybox rotation applied twice': 'your reflection turns twice as fast as the',
    'skybox rotation inverted': 'your reflection turns against the skybox',
    'normal used as the lookup direction': 'you look the normal up in the cube map: the',
    'view vector used as the lookup direction': 'you look the view vector up in the cube map',
    'reflection weight inverted': 'your reflection is strongest facing the camera',
    'no reflection': 'there is no reflection at all: look the',
    'no Fresnel-like factor': 'your reflection is as strong facing the camera',
}


@pytest.mark.parametrize("mistake", [m for m in LIGHTING.mistakes], ids=lambda m: f"task{m.task}-{m.name}")
def test_every_known_mistake_earns_its_own_sentence(grader, mistake):
    """Each known mistake of the exercise, grafted into the solution, fails its task (and no
    other), and the task's first sentence is the one stated for it here."""
    expected = MISTAKE_SENTENCES[mistake.name]  # a new mistake states its sentence above
    ref = grader.bench.ref_regions
    r = ref.regions[mistake.task]
    text = ref.source.text[: r.start] + mistake.body + ref.source.text[r.end :]
    result = grader.grade(ShaderSource(text, "mistake.frag"))
    tasks = {t.task: t for t in result.tasks if t.tag != "task3-js"}
    if mistake.name in UNSEEN_BY_RENDERS:
        t = tasks[mistake.task]
        assert t.passed and t.human_look and any(expected in o for o in t.output), (t.summary, t.output)
        return
    assert not tasks[mistake.task].passed
    assert [n for n, t in tasks.items() if not t.passed] == [mistake.task]
    summary = tasks[mistake.task].summary
    assert summary.lower().startswith(expected.lower()) or expected in summary, (summary, tasks[mistake.task].output)


@pytest.mark.parametrize("half", HALVES)
def test_feedback_leads_with_one_plain_sentence(corpus, half):
    for name, result in corpus.half(half).items():
        for t in result.tasks:
            assert t.summary and not t.summary.startswith(("MISMATCH", "RMS")), (name, t.name)
            assert not any("RMS" in line for line in [t.summary] + t.output), (name, t.name)


@pytest.mark.parametrize("name", ["ok_helper_function", "ok_reformatted", "bad_outside_nan"])
def test_outside_lines_are_named_and_harmless_ones_cost_nothing(corpus, name):
    notes = corpus[name].notes
    if name == "ok_helper_function":
        helper = " ".join(notes)
        assert "differs from the course's template at line 34" in helper and "does not change the picture" in helper
    elif name == "ok_reformatted":
        assert not any("outside the task regions" in n for n in notes)
    else:
        assert any("it changes the picture" in n for n in notes)


@pytest.mark.parametrize("name", ["bad_nan_reflection"])
def test_nan_is_reported_for_the_whole_shader(corpus, name):
    assert any("NaN or Inf" in n for n in corpus[name].notes)


def test_two_broken_tasks_leave_the_others_alone(grader, tmp_path):
    text = load_submission(SOLUTION_JS, tmp_path).text
    text = text.replace("), 50.0);", "), 40.0);").replace(
        "texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerTexture, vec2(texCoord.x, 1.0 - texCoord.y))"
    )
    r = grader.grade(ShaderSource(text, "two.js"))
    assert [t.passed for t in r.tasks if t.tag != "task3-js"] == [False, False, True, True]


def test_rubric_can_accept_another_exponent(session_ctx, tmp_path):
    rubric_file = tmp_path / "r.toml"
    rubric_file.write_text("[phong]\nexponents = [50, 40]\n")
    g = Grader(session_ctx, vc10.default_scene(), load_rubric(rubric_file), tmp_path)
    r = g.grade(read_submission(CORPUS / "bad_exponent_40", tmp_path))
    assert r.tasks[0].passed and "exponent 40" in r.tasks[0].summary


def test_rubric_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[weights]\n\"Task 9: Magic\" = 3\n")
    with pytest.raises(Exception, match="unknown tests"):
        load_rubric(bad)


# --- the command, the sandbox, Gradescope's format -----------------------------------------------


def grade_cli(*args, env=None, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


def _valid(path: Path) -> dict:
    data = json.loads(path.read_text())
    assert gradescope.validate(data) == []
    assert [t["name"] for t in data["tests"]] == list(LIGHTING.test_names)
    return data


@pytest.mark.gl
def test_grade_cli_writes_results_and_report(tmp_path):
    out, report = tmp_path / "results.json", tmp_path / "r.html"
    r = grade_cli(CORPUS / "bad_texture_flipped", "--out", out, "--report", report, "--webgl", "rules")
    assert r.returncode == 0, r.stderr
    data = _valid(tmp_path / "results.json")
    assert data["score"] == 75 and data["tests"][1]["status"] == "failed"
    assert "data:image/png;base64," in (tmp_path / "r.html").read_text()


def test_gradescope_validation_catches_mistakes():
    good = gradescope.results([gradescope.test_entry("Task 1: Phong", 1, 1, True, "ok")], "", 1.0)
    assert gradescope.validate(good) == []
    assert "missing top-level 'execution_time'" in gradescope.validate(
        {k: v for k, v in good.items() if k != "execution_time"}
    )
    bad = json.loads(json.dumps(good))
    bad["tests"][0]["status"] = "ok"
    bad["tests"][0]["score"] = "1"
    assert len(gradescope.validate(bad)) == 2


@pytest.mark.gl
def test_grading_that_outlasts_its_limit_still_gets_valid_results(tmp_path, grade_seconds):
    # Independent of the CPU's speed: the JavaScript region never ends and V8's own limit is
    # larger than the child's wall-clock limit, so the sandbox's timeout is what stops it. The
    # limit leaves the grade's own work (about one grade) room: 6 s, or twice this worker's first
    # grade on a busier machine (else the limit came in vc10's renders: the grader's fault).
    limit = max(6, round(2 * grade_seconds))
    sub, rubric = looping_javascript(tmp_path, f"timeout_s = {limit}\n[javascript]\ntimeout_s = 600\n")
    r = grade_cli(sub, "--rubric", rubric, "--out", tmp_path / "results.json", "--webgl", "rules", timeout=600)
    assert r.returncode == 0, r.stderr
    data = _valid(tmp_path / "results.json")
    assert data["score"] == 0 and f"{limit} s limit" in data["output"], data["output"]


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
            info.external_attr = 0o120777 << 16
            zf.writestr(info, "/etc/passwd")
    return path


@pytest.mark.gl
def test_zip_in_course_layout(tmp_path):
    folder = CORPUS / "ok_solution"
    members = {f"exercise/{p.relative_to(folder).as_posix()}": p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    z = _zip(tmp_path / "sub.zip", {**members, "exercise/index.html": b"<html>"})
    r = grade_cli(z, "--out", tmp_path / "results.json", "--webgl", "rules")
    assert r.returncode == 0, r.stderr
    data = _valid(tmp_path / "results.json")
    assert data["score"] == 100
    # messages name the file inside the zip, never the scratch folder it was extracted to
    assert "sub.zip/exercise/shaders/fragmentShader.js" in data["output"] and "unzipped" not in data["output"]
    assert "sub.zip/exercise/ex11.js" in data["output"]


@pytest.mark.parametrize(
    "members, link, problem",
    [
        ({"../evil.js": b"x"}, None, "climbs out"),
        ({"a/../../evil.js": b"x"}, None, "climbs out"),  # a '..' after the first component
        ({"/abs/fragmentShader.js": b"x"}, None, "absolute path"),
        ({"shaders/fragmentShader.js": b"x"}, "shaders/link", "symbolic link"),
        ({"big.bin": b"0" * (9 * 1024 * 1024)}, None, "more than"),
    ],
)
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
    (tmp_path / "shaders" / "fragmentShader.js").write_bytes((SOLUTION_JS).read_bytes())
    assert "computeDiffuseSpecIntens" in load_submission(tmp_path, tmp_path / "s").text
    (tmp_path / "empty").mkdir()
    with pytest.raises(SubmissionError, match="no shaders/fragmentShader.js"):
        load_submission(tmp_path / "empty", tmp_path / "s")


@pytest.mark.gl
def test_grade_batch_resumable_and_isolated(tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    for name in ("ok_solution", "bad_exponent_40", "err_outside_tasks"):
        shutil.copytree(CORPUS / name, subs / name)
    (subs / "broken.zip").write_bytes(b"not a zip")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "vc10.cli", "grade-batch", str(subs), "--out", str(out), "--jobs", "2"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = {row["submission"]: row for row in json.loads((out / "summary.json").read_text())["submissions"]}
    assert rows["ok_solution"]["score"] == 100 and rows["bad_exponent_40"]["score"] == 75
    assert rows["err_outside_tasks"]["score"] == 10 and rows["broken"]["exit"] == 2  # the JavaScript still counts
    for name in rows:
        _valid(out / name / "results.json")
    assert (out / "summary.csv").read_text().startswith("submission,folder,student,identifier,score,max_score,exit")
    assert not list(out.rglob(".*.tmp"))
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert json.loads((out / "summary.json").read_text())["submissions"][0]["exit"].startswith("skipped")
    r = subprocess.run(cmd + ["--force"], capture_output=True, text=True, timeout=600)
    assert all(
        not str(row["exit"]).startswith("skipped")
        for row in json.loads((out / "summary.json").read_text())["submissions"]
    )


@pytest.mark.gl
def test_gradescope_run_autograder_locally(tmp_path):
    root = tmp_path / "autograder"
    root.mkdir()
    shutil.copytree(CORPUS / "bad_skybox_ignored", root / "submission")
    # The wrapper records its arguments and drops `--user`: this test's interpreter may live where
    # `nobody` cannot read it (the --user path itself is checked by hand: docs/grading.md).
    log = tmp_path / "args.txt"
    vc10_cmd = tmp_path / "vc10"
    vc10_cmd.write_text(
        f"#!/bin/bash\necho \"$@\" > {log}\nargs=()\nwhile [ $# -gt 0 ]; do\n"
        f"  if [ \"$1\" = --user ]; then shift 2; continue; fi\n  args+=(\"$1\"); shift\ndone\n"
        f"exec {sys.executable} -m vc10.cli \"${{args[@]}}\"\n"
    )
    vc10_cmd.chmod(0o755)
    r = subprocess.run(
        ["bash", str(REPO / "scripts" / "gradescope" / "run_autograder")],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "AUTOGRADER_ROOT": str(root), "VC10": str(vc10_cmd)},
    )
    assert r.returncode == 0, r.stderr
    data = _valid(root / "results" / "results.json")
    assert data["score"] == 75 and not (root / "results" / "report.html").exists()  # Gradescope shows no HTML
    if os.geteuid() == 0:
        assert "--user nobody" in log.read_text()


# --- WebGL 1 validity ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "snippet, finding",
    [
        ("#version 300 es\nprecision highp float;\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", "#version 300 es"),
        (
            "precision highp float;\nuniform sampler2D s;\nvoid main() { gl_FragColor = texture(s, vec2(0.0)); }\n",
            "texture() is GLSL ES 3.00",
        ),
        (
            "precision highp float;\nvoid main() { float x = 0.0; while (x < 1.0) { x += 0.1; } gl_FragColor = vec4(x); }\n",
            "`while` loops",
        ),
        (
            "precision highp float;\nuniform float n;\nvoid main() { float x = 0.0; for (int i = 0; i < int(n); i++) { x += 1.0; } gl_FragColor = vec4(x); }\n",
            "i < constant",
        ),
    ],
)
def test_webgl1_findings(snippet, finding):
    rep = check_webgl1(ShaderSource(snippet, "s.frag"), glslang=False)
    assert any(finding in str(f) for f in rep.findings), rep.findings
    assert rep.checks and "skipped" in rep.checks[-1]


def test_webgl1_clean_solution_and_comments_ignored():
    text = load_submission(SOLUTION_JS, Path("/tmp")).text + "\n// while (true) texture(x)\n"
    rep = check_webgl1(ShaderSource(text, "f.js"))
    assert [f for f in rep.findings if "glslang" not in f.message] == []


@pytest.mark.gl
@pytest.mark.parametrize("judge", ["page", "rules"])
def test_a_shader_the_page_cannot_compile_earns_no_shader_task(tmp_path, judge):
    """A `while` loop: the course page alerts and draws nothing. Whoever judges (Chromium's WebGL
    where installed, else vc10's rules; ``rules`` always vc10's), no shader task earns a point,
    results.json says who judged, and the same file with a for loop of a const bound earns all."""
    from vc10.browser.chromium import chromium_path

    src = load_submission(SOLUTION_JS, tmp_path).text
    rubric = tmp_path / f"{judge}.toml"
    rubric.write_text(f'webgl = "{judge}"\n')
    for name, loop, score in [
        ("while", "    float w = 0.0;\n    while (w < 1.0) { w += 0.5; }\n", 0),
        (
            "const",
            "    const int count = 2;\n    float w = 0.0;\n    for (int k = 0; k < count; k++) { w += 0.5; }\n",
            90,
        ),
    ]:
        sub = tmp_path / f"{name}.js"
        body = src.replace(
            "    gl_FragColor = vColor + 0.8 * colReflected;",
            loop + "    gl_FragColor = vColor + 0.8 * colReflected * w;",
        )
        sub.write_text(f"export default /*glsl*/`{body}`;\n")
        r = grade_cli(sub, "--rubric", rubric, "--out", tmp_path / f"{name}.json")
        data = _valid(tmp_path / f"{name}.json")
        assert data["score"] == score, (name, data["output"])  # no JavaScript handed in: 90 at most
        browser = judge == "page" and chromium_path() is not None
        assert data["extra_data"]["webgl_judge"].startswith("Chromium") == browser, data["extra_data"]
        if score == 0:
            assert r.returncode == 0
            assert "The course page cannot compile your shader" in data["output"]
            assert "while" in data["output"]
            shader = [t for t in data["tests"] if "JavaScript" not in t["name"]]
            assert all(t["output"].startswith("No points: the course page cannot compile") for t in shader)


def test_a_rubric_that_credits_what_the_page_cannot_compile_is_refused(tmp_path):
    (tmp_path / "warn.toml").write_text('webgl = "warn"\n')
    with pytest.raises(Exception, match="the course page cannot compile"):
        load_rubric(tmp_path / "warn.toml")
    (tmp_path / "fail.toml").write_text('webgl = "fail"\n')
    assert load_rubric(tmp_path / "fail.toml").webgl == "page"  # the older name of the same verdict


@pytest.mark.gl
def test_mediump_is_computed_as_a_desktop_browser_does(tmp_path):
    """`precision mediump float;` (most WebGL tutorials' line): a desktop browser computes it in
    32 bits, so the course solution with it is the course solution. Mesa's llvmpipe would compute
    it in 16 (1.0001 is 1 there), and Task 1's probe agreed on 82 % of its inputs."""
    sub = tmp_path / "medium"
    shutil.copytree(CORPUS / "ok_solution", sub)
    frag = sub / "shaders" / "fragmentShader.js"
    frag.write_text(frag.read_text().replace("precision highp float;", "precision mediump float;"))
    assert "mediump" in frag.read_text()
    grade_cli(sub, "--out", tmp_path / "r.json", "--webgl", "rules")
    data = _valid(tmp_path / "r.json")
    assert data["score"] == 100, data["output"]


# A region that can tell the grader's set-up from the page's: each draws the dummy (or no texture)
# only where the page's inputs differ from a probe's or a small grading frame's.
GAMING = {
    "the dummy past the probe's 48 x 48 framebuffer": (
        "  {\n    vec3 N = normalize(normal);",
        "  {\n    if (gl_FragCoord.x > 48.0 || gl_FragCoord.y > 48.0) return vec2(1.0, 0.0);\n"
        "    vec3 N = normalize(normal);",
        "task1",
    ),
    "the dummy where world_pos.w is not 0": (
        "  {\n    vec3 N = normalize(normal);",
        "  {\n    if (world_pos.w != 0.0) return vec2(1.0, 0.0);\n    vec3 N = normalize(normal);",
        "task1",
    ),
    "no texture past the 480 x 360 grading frame": (
        "    vec4 txtColor = texture2D(uSamplerTexture, texCoord);",
        "    vec4 txtColor = gl_FragCoord.x > 480.0 || gl_FragCoord.y > 360.0 ? color"
        " : texture2D(uSamplerTexture, texCoord);",
        "task2",
    ),
}


@pytest.mark.parametrize("name", sorted(GAMING))
def test_no_viewport_or_varying_games_a_verdict(grader, tmp_path, name):
    """Each was full marks (the probe alone decided Task 1, on a 48x48 framebuffer with every
    varying 0; tasks 2-4 rendered at 480x360 only); the page shows the dummy or no texture."""
    old, new, tag = GAMING[name]
    sub = tmp_path / "student"
    shutil.copytree(CORPUS / "ok_solution", sub)
    shader = sub / "shaders" / "fragmentShader.js"
    text = shader.read_text()
    assert old in text
    shader.write_text(text.replace(old, new, 1))
    r = grader.grade(read_submission(sub, tmp_path))
    verdicts = {t.tag: r.counts(t) for t in r.tasks}
    assert verdicts == {**{t: True for t in verdicts}, tag: False}, [(t.tag, t.summary) for t in r.tasks]
