"""`vc10 gradescope build`: the zip, installed as Gradescope installs it, grades a submission at once
with warm caches (setup.sh filled them while the image was built)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent


def _cache_entries(cache: Path) -> set[str]:
    """vc10's own disk-cache entries (Mesa's folder keeps an index it may touch on reads; a
    ``js-upload`` entry is the tangent test's reference for one main JavaScript file around its
    region, added by the first hand-in with that file: no asset; nor is the browser's verdict on
    a hand-in's own shader, ``page-compile``)."""
    skip = {"mesa", "page-compile"}
    return {
        str(p.relative_to(cache))
        for p in cache.rglob("*")
        if p.is_file() and not skip & set(p.relative_to(cache).parts) and "js-upload-" not in p.name
    }


@pytest.mark.gl
@pytest.mark.skipif(os.environ.get("VC10_SKIP_WHEEL") == "1", reason="VC10_SKIP_WHEEL=1")
def test_the_autograder_zip_installs_and_grades_its_first_submission_with_warm_caches(tmp_path, exercise):
    zpath = tmp_path / "autograder.zip"
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "gradescope", "build", "--assets", str(exercise), "--out", str(zpath)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    names = zipfile.ZipFile(zpath).namelist()
    assert {"setup.sh", "run_autograder", "exercise/decorations.obj"} <= set(names)
    assert any(n.startswith("wheels/vc10-") and n.endswith(".whl") for n in names)
    assert not any(n.startswith(("exercise/page", "exercise/browser")) for n in names)
    assert "warm-up/fragmentShader.js" in names  # the course page's template, graded by setup.sh
    # Gradescope's layout: the zip's contents in /autograder/source, setup.sh run there once.
    root, prefix = tmp_path / "autograder", tmp_path / "opt-vc10"
    (root / "source").mkdir(parents=True)
    with zipfile.ZipFile(zpath) as zf:
        zf.extractall(root / "source")
    env = {
        **{
            k: v
            for k, v in os.environ.items()
            if k not in ("VC10_CACHE_DIR", "VC10_GL_MATRIX", "VIRTUAL_ENV", "PYTHONPATH")
        },
        "VC10_PREFIX": str(prefix),
        "VC10_SKIP_APT": "1",  # this machine has the system packages; Gradescope's image gets them from apt
        "VC10_SANDBOX_USER": "",
        "AUTOGRADER_ROOT": str(root),
        "HOME": str(tmp_path),
    }
    start = time.monotonic()
    r = subprocess.run(["bash", "setup.sh"], cwd=root / "source", env=env, capture_output=True, text=True, timeout=1200)
    setup_s = time.monotonic() - start
    assert r.returncode == 0, (r.stdout[-2000:], r.stderr[-2000:])
    cache = prefix / "cache"
    filled = _cache_entries(cache)
    assert filled, "setup.sh filled no cache"
    shutil.copytree(HERE / "submissions" / "bad_skybox_ignored", root / "submission")
    (root / "submission_metadata.json").write_text(json.dumps({"id": 1, "users": [{"name": "Ada Lovelace", "id": 7}]}))
    times = []
    for _ in range(2):
        start = time.monotonic()
        r = subprocess.run(
            ["bash", str(root / "source" / "run_autograder")], env=env, capture_output=True, text=True, timeout=600
        )
        times.append(time.monotonic() - start)
        assert r.returncode == 0, (r.stdout, r.stderr)
        if len(times) == 1:
            assert _cache_entries(cache) == filled  # the first student found every asset decoded
    res = json.loads((root / "results" / "results.json").read_text())
    status = {t["name"]: t["status"] for t in res["tests"]}
    assert res["score"] == 75 and status["Task 4: Reflection"] == "failed", res["output"]
    assert status["Task 3: Tangents (JavaScript)"] == "passed"
    assert res["output"].startswith("Graded for Ada Lovelace.")
    print(f"setup.sh {setup_s:.1f} s; first grade {times[0]:.2f} s, second {times[1]:.2f} s")
