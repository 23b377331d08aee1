"""The pytest plugin, exercised inside pytester: missing references, regen, artifacts, ini."""

from __future__ import annotations

import numpy as np
from PIL import Image

TEST_FILE = """
import numpy as np

def frame(value):
    f = np.full((16, 16, 4), 255, np.uint8)
    f[4:12, 4:12, :3] = value
    return f

def test_case(frame_regression):
    frame_regression.check(frame(VALUE), "case")
"""


def _run(pytester, *args, value=100):
    pytester.makepyfile(test_frames=TEST_FILE.replace("VALUE", str(value)))
    return pytester.runpytest_inprocess(*args)


def test_missing_reference_is_written_and_fails(pytester):
    result = _run(pytester)
    result.assert_outcomes(failed=1)
    ref = pytester.path / "tests" / "references" / "test_frames" / "case.png"
    result.stdout.fnmatch_lines([f"*reference {ref} was missing and has been written*"])
    assert ref.is_file()
    _run(pytester).assert_outcomes(passed=1)  # now it is there: the same frame passes


def test_failure_writes_artifacts_and_a_pass_removes_them(pytester):
    _run(pytester)
    result = _run(pytester, value=200)
    result.assert_outcomes(failed=1)
    results = pytester.path / "vc10-results"
    kinds = sorted(p.name for p in results.iterdir())
    assert kinds == [f"case-{k}.png" for k in ("diff", "expected", "heat", "obtained", "side")]
    assert np.asarray(Image.open(results / "case-obtained.png"))[8, 8, 0] == 200
    _run(pytester).assert_outcomes(passed=1)
    assert not list(results.iterdir())


def test_regen_rewrites_and_still_fails(pytester):
    _run(pytester)
    result = _run(pytester, "--vc10-regen", value=200)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*rewritten (--vc10-regen)*"])
    _run(pytester, value=200).assert_outcomes(passed=1)


def test_ini_options(pytester):
    pytester.makeini(
        "[pytest]\nvc10_references = refs\nvc10_artifacts = out\n"
        "vc10_tolerance = threshold=60,max_rms=99,max_mean_shift=99,max_local_shift=99\n"
    )
    _run(pytester)
    assert (pytester.path / "refs" / "test_frames" / "case.png").is_file()
    # 100 -> 150 is within the loosened ini tolerance (threshold 60), so it passes.
    _run(pytester, value=150).assert_outcomes(passed=1)
    _run(pytester, "--vc10-artifacts", "elsewhere", value=250).assert_outcomes(failed=1)
    assert (pytester.path / "elsewhere" / "case-side.png").is_file()
    assert not (pytester.path / "out").exists()


def test_bad_ini_tolerance_is_a_usage_error(pytester):
    pytester.makeini("[pytest]\nvc10_tolerance = threshold=banana\n")
    result = _run(pytester)
    assert result.ret != 0
    result.stdout.fnmatch_lines(["*vc10_tolerance*not a number*"])


def test_references_are_kept_per_module_and_basename_overrides(pytester):
    pytester.makepyfile(
        test_a=TEST_FILE.replace("VALUE", "100").replace('"case"', "basename='shared'"),
        test_b=TEST_FILE.replace("VALUE", "200").replace('"case"', "basename='shared'"),
    )
    pytester.runpytest_inprocess().assert_outcomes(failed=2)  # both written, in their own folders
    refs = pytester.path / "tests" / "references"
    a, b = (np.asarray(Image.open(refs / m / "shared.png"))[8, 8, 0] for m in ("test_a", "test_b"))
    assert (a, b) == (100, 200)
    pytester.runpytest_inprocess().assert_outcomes(passed=2)  # no collision between the modules


def test_flat_references_of_the_older_layout_are_still_read(pytester):
    _run(pytester)
    ref = pytester.path / "tests" / "references"
    (ref / "test_frames" / "case.png").rename(ref / "case.png")
    _run(pytester).assert_outcomes(passed=1)


def test_regen_all_rewrites_and_passes(pytester):
    _run(pytester)
    _run(pytester, "--vc10-regen-all", value=200).assert_outcomes(passed=1)
    _run(pytester, value=200).assert_outcomes(passed=1)


def test_terminal_summary_names_the_renderer(pytester):
    _run(pytester)
    result = _run(pytester)
    result.stdout.fnmatch_lines(["vc10 * frame_regression: *"])


def test_importing_the_plugin_loads_no_numpy():
    import subprocess
    import sys

    code = "import sys, vc10.compare.pytest_plugin; print('numpy' in sys.modules, 'moderngl' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_frame_regression_under_xdist_workers(pytester):
    # Two workers write references at once (one each, and the same name from two modules), then
    # a second run passes on all of them: the writes are atomic and keyed apart.
    body = TEST_FILE.replace("VALUE", "100").replace('"case"', "basename='same'")
    pytester.makepyfile(test_x=body, test_y=body, test_z=TEST_FILE.replace("VALUE", "50"))
    first = pytester.runpytest_subprocess("-n", "2", "-p", "no:cacheprovider")
    first.assert_outcomes(failed=3)
    refs = pytester.path / "tests" / "references"
    assert sorted(p.relative_to(refs).as_posix() for p in refs.rglob("*.png")) == [
        "test_x/same.png",
        "test_y/same.png",
        "test_z/case.png",
    ]
    assert not list(refs.rglob(".*.tmp"))
    pytester.runpytest_subprocess("-n", "2", "-p", "no:cacheprovider").assert_outcomes(passed=3)
