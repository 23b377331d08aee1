"""A batch's grading child imports nothing after its fork, and starts no Node to learn its
version: every module a grade needs is in ``FORK_SERVER_MODULES``, which the fork server imports
once for the class (``vc10.grading.sandbox.process``), ``forkwarm`` last.

A module imported after the fork is imported again by every child (Pillow and its plugins were:
about 30 ms of CPU a hand-in). The grade here is the child's own work (``child_main`` on a
request, with the report's frames and the overview's thumbnails), in a process that has imported
``FORK_SERVER_MODULES`` and nothing else of vc10's, as the fork server has, on a warm disk cache (a
class's hand-ins after its first: the same hand-in graded once before, in a process of its own;
what a cold cache's first grade imports to build its entries is paid once per machine).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from vc10.browser.glmatrix import gl_matrix_path
from vc10.grading.options import GradingOptions
from vc10.grading.outcome import RESULT_FILE

pytestmark = pytest.mark.gl  # each test grades, on a GL context of the child's own

SUBMISSIONS = Path(__file__).parent / "submissions"

_AFTER_THE_FORK = r"""
import importlib, json, subprocess, sys
from pathlib import Path
from vc10.grading.sandbox.process import FORK_SERVER_MODULES
for name in FORK_SERVER_MODULES:
    importlib.import_module(name)
asked, run = [], subprocess.run
def counted(args, *more, **kw):  # Node asked for its version (jsdombundle.node_versions)
    if isinstance(args, (list, tuple)) and "process.versions.v8" in " ".join(map(str, args)):
        asked.append(args)
    return run(args, *more, **kw)
subprocess.run = counted
before = set(sys.modules)
from vc10.grading.child import child_main
child_main(Path(sys.argv[1]))
imported = sorted(set(sys.modules) - before)
print(json.dumps({"imported": imported, "version checks": len(asked)}))
"""


def _after_the_fork(submission: Path, work: Path, assets: Path | None, cache: Path) -> dict:
    work.mkdir(parents=True, exist_ok=True)
    request = {
        "submission": str(submission),
        **GradingOptions(assets=assets).request(cache),
        "gl_matrix": str(gl_matrix_path()),
        "report": True,
        "thumbnail": True,
    }
    (work / "request.json").write_text(json.dumps(request), encoding="utf-8")
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}  # as the fork server's
    ran = subprocess.run(
        [sys.executable, "-c", _AFTER_THE_FORK, str(work / "request.json")],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert ran.returncode == 0, ran.stderr[-3000:]
    result = json.loads((work / RESULT_FILE).read_text(encoding="utf-8"))
    assert result["status"] == "graded", result
    assert set(result["thumbnails"]) == {"student.png", "solution.png"}, result["thumbnails"]
    return json.loads(ran.stdout.strip().splitlines()[-1])


def _warm_grade(submission: Path, tmp_path: Path, assets: Path | None, cache: Path) -> dict:
    _after_the_fork(submission, tmp_path / "cold", assets, cache)  # the cache's entries made
    return _after_the_fork(submission, tmp_path / "warm", assets, cache)


def test_a_forked_grade_imports_nothing_and_asks_node_nothing(tmp_path, grading_cache):
    """vc10's own scene; a hand-in failing three shader tasks (the feedback's searches, the
    report's crops and whole frames)."""
    found = _warm_grade(SUBMISSIONS / "bad_three_tasks", tmp_path, None, grading_cache.root)
    assert found == {"imported": [], "version checks": 0}


def test_a_forked_grade_on_the_course_assets_imports_nothing_and_asks_node_nothing(exercise, tmp_path, grading_cache):
    """The course's mesh, textures and cube map; a hand-in failing the tangents (the page's Node,
    its reference run)."""
    found = _warm_grade(SUBMISSIONS / "bad_js_swapped", tmp_path, exercise, grading_cache.root)
    assert found == {"imported": [], "version checks": 0}
