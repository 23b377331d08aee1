"""The default tolerance passes other rasterizers and fails deliberately wrong renders.

The same measurement as scripts/tolerance_study.py (which prints the margins, docs/tolerances.md),
kept in CI so that a change of tolerance, assets or renderer cannot silently break it.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from vc10.compare import references
from vc10.compare.metrics import compare
from vc10.compare.tolerance import DEFAULT_TOLERANCE
from vc10.study.variants import WRONG

STORE = references.store_dir()
WORKER = (
    "import sys, numpy as np, vc10\n"
    "from vc10.compare import references\n"
    "ctx = vc10.create_context(); r = vc10.Renderer(ctx)\n"
    "frames = {n: references.render_case(r, c) for n, c in references.CASES.items()}\n"
    "frames['_renderer'] = np.array(vc10.context_info(ctx).renderer)\n"
    "np.savez_compressed(sys.argv[1], **frames)\n"
)


@pytest.mark.parametrize(
    "env", [{"GALLIUM_DRIVER": "softpipe"}, {"LP_NUM_THREADS": "1"}], ids=["softpipe", "llvmpipe-1-thread"]
)
@pytest.mark.gl
def test_other_rasterizers_pass(tmp_path, env):
    out = tmp_path / "frames.npz"
    r = subprocess.run(
        [sys.executable, "-c", WORKER, str(out)], env={**os.environ, **env}, capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stderr
    frames = np.load(out)
    if "GALLIUM_DRIVER" in env:
        assert str(frames["_renderer"]) == "softpipe"
    for name in references.CASES:
        expected, _ = references.load_reference(STORE, name)
        c = compare(expected, frames[name], DEFAULT_TOLERANCE)
        assert c.passed, f"{name} under {env}: {c.summary()}"


@pytest.mark.parametrize("variant", sorted(WRONG))
def test_wrong_renders_fail(renderer, tmp_path, variant):
    checked = 0
    for name, case in references.CASES.items():
        try:
            scene = WRONG[variant](case.scene(), tmp_path / name)
        except ValueError:
            continue  # the edit does not apply to this shader (the template has no exponent)
        expected, _ = references.load_reference(STORE, name)
        frame = renderer.render(scene, case.time, case.options)
        if np.array_equal(frame, expected):
            continue  # this case's shader does not use what the variant changed
        c = compare(expected, frame, DEFAULT_TOLERANCE)
        assert not c.passed, f"{variant} passed on {name}: {c.summary()}"
        checked += 1
    assert checked >= 2  # every wrong render is visible in at least both solution cases
