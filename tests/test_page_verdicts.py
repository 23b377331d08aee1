"""The browser's verdicts kept on disk: asked once per exact shader pair and browser build.

The grade that finds a verdict starts no browser: counted here by a wrapper that Chromium is
launched through (``VC10_CHROMIUM``), the way the autograder names its browser.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vc10.browser.verdicts import FIELDS, FOLDER, VerdictCache, browser_build, hand_in_digest
from vc10.core.diskcache import default_root

HERE = Path(__file__).resolve().parent
SOLUTION_JS = HERE / "submissions" / "ok_solution" / "shaders" / "fragmentShader.js"
SAID = {
    "vertex_ok": True,
    "vertex_log": "",
    "fragment_ok": False,
    "fragment_log": "ERROR: 0:3: 'while' : This type of loop is not allowed\n",
    "linked": False,
    "link_log": "",
    "judge": "Chromium 1.2.3's WebGL compiler",
}


def test_a_verdict_is_found_only_by_the_same_pair_the_same_browser_and_script(tmp_path):
    cache = VerdictCache(tmp_path, "chromium:1", "script")
    cache.put("v", "f", SAID)
    assert cache.get("v", "f") == SAID
    assert cache.get("v", "f ") is None  # one byte more: a pair the browser has not judged
    assert cache.get("f", "v") is None
    assert VerdictCache(tmp_path, "chromium:2", "script").get("v", "f") is None  # another build
    assert VerdictCache(tmp_path, "chromium:1", "script 2").get("v", "f") is None  # another question
    assert (cache.hits, cache.misses) == (1, 2)


def test_a_damaged_entry_is_a_miss_and_an_unwritable_cache_no_failure(tmp_path):
    cache = VerdictCache(tmp_path, "b", "s")
    cache.put("v", "f", SAID)
    (entry,) = (tmp_path / "page-compile").glob("*.json")
    entry.write_text(entry.read_text()[:-5])
    assert cache.get("v", "f") is None
    entry.write_text(json.dumps({**json.loads(json.dumps({"key": entry.stem, **SAID})), "linked": "no"}))
    assert cache.get("v", "f") is None
    blocked = tmp_path / "file"
    blocked.write_text("")
    VerdictCache(blocked, "b", "s").put("v", "f", SAID)  # under a file: nothing written, nothing raised
    assert set(FIELDS) == set(SAID)


def test_a_hint_names_the_pair_a_hand_in_asked_for(tmp_path):
    sub = tmp_path / "hand-in"
    (sub / "shaders").mkdir(parents=True)
    (sub / "shaders" / "fragmentShader.js").write_text("export default `x`;\n")
    digest = hand_in_digest(sub)
    cache = VerdictCache(tmp_path / "cache", "b", "s")
    assert digest is not None and cache.hint(digest) is None
    cache.note_hint(digest, "v", "f")
    assert cache.hint(digest) == cache.key("v", "f")
    (sub / "shaders" / "fragmentShader.js").write_text("export default `y`;\n")
    assert hand_in_digest(sub) != digest
    (sub / "big.bin").write_bytes(b"\0" * 100)
    assert hand_in_digest(sub, limit=50) is None  # too large to hash: its grade starts the browser


def test_the_build_is_the_executables_files(tmp_path):
    exe = tmp_path / "chromium"
    exe.write_text("#!/bin/sh\n")
    first = browser_build(str(exe))
    exe.unlink()
    exe.write_text("#!/bin/sh\n# upgraded\n")
    assert browser_build(str(exe)) != first


def _grade(sub: Path, out: Path, env: dict[str, str], *extra: str) -> dict:
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade", str(sub), "--out", str(out), *extra],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    data.pop("execution_time", None)
    return data


def _counting(tmp_path: Path, chromium: str) -> tuple[dict[str, str], Path]:
    """An environment whose Chromium is a wrapper that counts its launches in the returned file,
    and whose disk cache holds no verdict of the browser's: this worker's (warmed by
    :func:`tests.conftest.grade_seconds`: the decoded assets, Mesa's shaders, jsdom's bundle)
    copied without its ``page-compile`` folder, so that a grade here costs what a warm one does
    and every pair it asks of the browser is new."""
    launches = tmp_path / "launches"
    wrapper = tmp_path / "chromium"
    wrapper.write_text(f'#!/bin/sh\necho launched >> "{launches}"\nexec "{chromium}" "$@"\n')
    wrapper.chmod(0o755)
    warm = default_root()
    assert warm is not None
    shutil.copytree(warm, tmp_path / "cache", ignore=lambda folder, names: [n for n in names if n == FOLDER])
    assert not (tmp_path / "cache" / FOLDER).exists()
    return {**os.environ, "VC10_CHROMIUM": str(wrapper), "VC10_CACHE_DIR": str(tmp_path / "cache")}, launches


@pytest.mark.gl
def test_the_command_lines_webgl_overrides_the_rubrics_judge(tmp_path, chromium, grade_seconds):
    """``--webgl rules`` grades without a browser and says the rules judged; ``--webgl page``
    over a rubric of ``webgl = "rules"`` asks the browser."""
    env, launches = _counting(tmp_path, chromium)
    rubric = tmp_path / "rules.toml"
    rubric.write_text('webgl = "rules"\n')
    rules = _grade(SOLUTION_JS, tmp_path / "rules.json", env, "--webgl", "rules")
    assert rules["extra_data"]["webgl_judge"] == "vc10's own WebGL 1 rules" and not launches.exists()
    page = _grade(SOLUTION_JS, tmp_path / "page.json", env, "--webgl", "page", "--rubric", str(rubric))
    assert page["extra_data"]["webgl_judge"].startswith("Chromium") and len(launches.read_text().splitlines()) == 1
    assert rules["score"] == page["score"] == 90  # no JavaScript handed in


@pytest.mark.gl
def test_a_regrade_of_the_same_files_starts_no_browser(tmp_path, chromium, grade_seconds):
    """Graded twice, a hand-in the page refuses and one it compiles: Chromium is launched once
    for each, never for its second grade, and the second results.json is the first's; a changed
    comment is a new pair (the page compiles what was written), asked again."""
    env, launches = _counting(tmp_path, chromium)
    text = SOLUTION_JS.read_text(encoding="utf-8")
    refused = text.replace(
        "    gl_FragColor = vColor", "    float w = 0.0;\n    while (w < 1.0) { w += 0.5; }\n    gl_FragColor = vColor"
    )
    assert refused != text
    count = lambda: len(launches.read_text().splitlines()) if launches.exists() else 0  # noqa: E731
    for k, body in enumerate([refused, text]):
        sub = tmp_path / f"hand-in-{k}" / "fragmentShader.js"
        sub.parent.mkdir()
        sub.write_text(body, encoding="utf-8")
        before = count()
        first = _grade(sub, tmp_path / f"{k}-first.json", env)
        assert count() == before + 1
        assert first["extra_data"]["webgl_judge"].startswith("Chromium"), first["extra_data"]
        assert (first["score"] == 0) == (body is refused), first["output"]
        again = _grade(sub, tmp_path / f"{k}-again.json", env)
        assert count() == before + 1, "the second grade of the same files launched the browser"
        for res in (first, again):  # a grade's measured peak memory differs from run to run
            res["extra_data"].pop("memory", None)
        assert again == first
    sub.write_text(text.replace("void main", "// mine\nvoid main", 1), encoding="utf-8")
    _grade(sub, tmp_path / "edited.json", env)
    assert count() == 3
