"""The same grade on any machine (issue 34): llvmpipe's thread count and softpipe change no
verdict, a grade's memory is what it uses, and a memory stop is the student's only where their
own code made the driver (or V8) allocate past its share: nothing vc10 allocates makes a 0.

The whole matrix (the corpus at 1, 2, 8, 16 threads and on softpipe) is scripts/grade_matrix.py;
here a subset, against the corpus' hand-written verdicts (tests/submissions/expected.json)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "submissions"
EXPECTED = json.loads((CORPUS / "expected.json").read_text())
# The course solution and hand-ins failing one rendered task each, as in the report.
SUBSET = ("ok_solution", "bad_green_flipped", "bad_texture_flipped", "bad_reflection_mirrored")
# On softpipe (it draws about 5x slower than llvmpipe) the solution and a hand-in failing each
# task once, in one batch: the rules judge, as what the page compiles does not depend on Mesa's
# driver (this was also tests/test_grade.py's four `vc10 grade` runs on softpipe, one process each).
SOFTPIPE = ("ok_solution", "bad_exponent_40", "bad_texture_flipped", "bad_green_flipped", "bad_skybox_ignored")
TAGS = {
    "Task 1: Phong": "task1",
    "Task 2: Texture": "task2",
    "Task 3: Normal mapping": "task3",
    "Task 3: Tangents (JavaScript)": "task3-js",
    "Task 4: Reflection": "task4",
}


def _vc10(args: list[str], env: dict[str, str] | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "vc10.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


def _batch(tmp_path: Path, names: tuple[str, ...], threads: int, env: dict[str, str], assets: Path) -> dict:
    subs = tmp_path / "subs"
    if not subs.is_dir():
        subs.mkdir()
        for n in names:
            shutil.copytree(CORPUS / n, subs / n)
    out = tmp_path / f"out-{threads}-{env.get('GALLIUM_DRIVER', 'llvmpipe')}"
    rubric = tmp_path / f"threads-{threads}.toml"
    # softpipe draws about 5x slower than llvmpipe: its time limit is not what is tested here
    rubric.write_text(f'llvmpipe_threads = {threads}\nwebgl = "rules"\ntimeout_s = 600\n')
    done = _vc10(["grade-batch", str(subs), "--out", str(out), "--rubric", str(rubric), "--assets", str(assets)], env)
    assert done.returncode == 0, done.stderr
    return {n: json.loads((out / n / "results.json").read_text()) for n in names}


@pytest.mark.gl
@pytest.mark.parametrize(
    "threads, env",
    [
        (8, {"LP_NUM_THREADS": "8"}),  # an 8-core machine, and llvmpipe really at 8 threads
        (16, {"LP_NUM_THREADS": "16"}),
        (2, {"LP_NUM_THREADS": "16", "GALLIUM_DRIVER": "softpipe"}),
    ],
    ids=["llvmpipe-8", "llvmpipe-16", "softpipe"],
)
def test_verdicts_are_the_corpus_own_at_any_thread_count_and_on_softpipe(tmp_path, exercise, threads, env):
    names = SUBSET if env.get("GALLIUM_DRIVER") != "softpipe" else SOFTPIPE
    results = _batch(tmp_path, names, threads, env, exercise)
    for name, res in results.items():
        extra = res["extra_data"]
        assert extra["status"] == "graded", (name, res["output"][:300])
        got = {TAGS[t["name"]]: t["status"] == "passed" for t in res["tests"]}
        assert got == EXPECTED[name]["tests"], (name, EXPECTED[name]["what"], res["output"][:400])
        mem = extra["memory"]
        # correct work leaves a student's code its whole share (256 MB) below the limit: the
        # harness at its peak (CI, 8 threads, the student's and the reference's Node children
        # side by side, a loaded machine: 548 MB) never takes what the share is promised
        assert mem["llvmpipe_threads"] == threads and mem["peak_mb"] + 256 <= mem["limit_mb"], mem
        # what really ran: llvmpipe's rasterizer threads in the grading process, whatever LP_NUM_THREADS said
        assert mem["llvmpipe_threads_seen"] == (0 if env.get("GALLIUM_DRIVER") == "softpipe" else threads), mem
        # vc10's own allocations inside a phase of the student's code (render targets made at a
        # first draw) stay far below the share a student's code is owed: they cannot make a 0
        assert 0 <= mem["student_phase_growth_mb"] < 256 / 2, mem
        assert extra["renderer"].startswith(env.get("GALLIUM_DRIVER", "llvmpipe")), extra["renderer"]


BOMB = """    float big[200000];
    for (int i = 0; i < 200000; i++) big[i] = float(i) * texCoord.x;
    float acc = 0.0;
    for (int i = 0; i < 200000; i++) acc += big[i];
    vec4 txtColor = texture2D(uSamplerTexture, texCoord);
    if (acc < -1.0) txtColor = vec4(1.0, 0.0, 0.0, 1.0);"""
"""A Task 2 region whose array llvmpipe allocates and LLVM chews on: hundreds of MB, growing for
seconds, in the draw of the student's own shader (measured: 226 MB more in 20 s)."""


@pytest.mark.gl
def test_a_shader_that_makes_the_driver_allocate_past_its_share_is_the_students(tmp_path):
    folder = _bomb(tmp_path)
    rubric = tmp_path / "small.toml"
    # room for vc10's harness and the tangent test's Node child (about 360 MB together at the first draw)
    rubric.write_text('webgl = "rules"\nmemory_mb = 520\nstudent_memory_mb = 64\n')
    out = tmp_path / "r.json"
    done = _vc10(["grade", str(folder), "--rubric", str(rubric), "--out", str(out)])
    res = json.loads(out.read_text())
    extra = res["extra_data"]
    assert done.returncode == 0 and extra["status"] == "memory", res["output"][:500]
    assert "graders_fault" not in extra and res["score"] == 0
    assert res["output"].startswith("Not graded: your code made the grade use "), res["output"]
    assert "MB more memory while drawing your shader at t = " in res["output"]
    assert "past the 64 MB a student's code is given" in res["output"] and "of their 520 MB limit" in res["output"]
    assert extra["memory"]["peak_mb"] >= 520


@pytest.mark.gl
def test_javascript_past_its_heap_limit_is_the_students_and_the_shader_tests_keep_their_points(tmp_path):
    """V8's own heap limit (objects, not ArrayBuffers: tests/test_jsmodule.py has those), under
    the default limits: the page run stops, the tangent test is 0 and says why, the grade goes on."""
    folder = tmp_path / "student"
    shutil.copytree(CORPUS / "ok_solution", folder)
    js = folder / "ex11.js"
    js.write_text(
        js.read_text().replace(
            "    vec3.normalize(tang, tang);\n",
            "    vec3.normalize(tang, tang);\n    if (i === 0) { var keep = []; "
            "while (true) { keep.push(new Array(100000).fill(keep.length + 0.5)); } }\n",
            1,
        )
    )
    out = tmp_path / "r.json"
    done = _vc10(["grade", str(folder), "--out", str(out), "--webgl", "rules"])  # the page's verdict is not tested
    assert done.returncode == 0, done.stderr
    res = json.loads(out.read_text())
    assert res["extra_data"]["status"] == "graded" and "graders_fault" not in res["extra_data"]
    tests = {t["name"]: t for t in res["tests"]}
    js_test = tests["Task 3: Tangents (JavaScript)"]
    assert js_test["score"] == 0 and "MB of JavaScript memory" in js_test["output"], js_test["output"]
    assert sum(t["score"] for n, t in tests.items() if n != "Task 3: Tangents (JavaScript)") == 90


@pytest.mark.gl
@pytest.mark.parametrize("name", ["ok_solution", "bad_green_flipped"])
def test_memory_vc10_itself_holds_never_makes_a_students_0(tmp_path, name):
    """A limit below what vc10's own harness holds (its imports, context, scene and reference
    renders need more than 120 MB): correct work and a mistake alike are not graded, the grader's
    fault (exit 3, graded again by the next batch), never a 0 of the student's."""
    rubric = tmp_path / "tiny.toml"
    rubric.write_text('webgl = "rules"\nmemory_mb = 120\nstudent_memory_mb = 60\n')
    out = tmp_path / "r.json"
    done = _vc10(["grade", str(CORPUS / name), "--rubric", str(rubric), "--out", str(out)])
    res = json.loads(out.read_text())
    extra = res["extra_data"]
    assert done.returncode == 3 and extra["status"] == "infrastructure" and extra["graders_fault"], res["output"]
    assert "vc10's own work, not the student's" in res["output"] and "raise memory_mb" in res["output"]
    assert "of their 120 MB limit" in res["output"] and "the grading process" in res["output"]


def _bomb(tmp_path: Path) -> Path:
    folder = tmp_path / "bomb"
    shutil.copytree(CORPUS / "ok_solution", folder)
    frag = folder / "shaders" / "fragmentShader.js"
    text = frag.read_text()
    assert "    vec4 txtColor = texture2D(uSamplerTexture, texCoord);" in text
    frag.write_text(text.replace("    vec4 txtColor = texture2D(uSamplerTexture, texCoord);", BOMB, 1))
    return folder


@pytest.mark.gl
def test_a_shader_too_slow_to_draw_is_the_students_and_a_machine_too_slow_for_vc10_is_not(tmp_path):
    """The time limit, by the same phases: spent drawing the student's shader (for more than a
    third of it), their 0; spent before any code of theirs ran (a limit shorter than vc10's
    start), the grader's fault."""
    slow = tmp_path / "slow.toml"
    slow.write_text('webgl = "rules"\ntimeout_s = 20\nmemory_mb = 4000\nstudent_memory_mb = 2000\n')
    done = _vc10(["grade", str(_bomb(tmp_path)), "--rubric", str(slow), "--out", str(tmp_path / "r.json")])
    res = json.loads((tmp_path / "r.json").read_text())
    assert done.returncode == 0 and res["extra_data"]["status"] == "timeout", res["output"]
    assert "graders_fault" not in res["extra_data"]
    assert "after the 20 s limit while drawing your shader at t = " in res["output"], res["output"]
    assert "s of it): your code is too slow to run" in res["output"]

    short = tmp_path / "short.toml"
    short.write_text('webgl = "rules"\ntimeout_s = 0.3\n')
    done = _vc10(["grade", str(CORPUS / "ok_solution"), "--rubric", str(short), "--out", str(tmp_path / "s.json")])
    res = json.loads((tmp_path / "s.json").read_text())
    assert done.returncode == 3 and res["extra_data"]["status"] == "infrastructure", res["output"]
    assert res["extra_data"]["graders_fault"] and "vc10's own work, not the student's" in res["output"]
    assert "raise timeout_s" in res["output"]
