"""pytest plugin: ``frame_regression`` compares a frame with a named reference image.

Registered through the ``pytest11`` entry point, so any project that installs vc10 has it::

    def test_my_shader(frame_regression):
        frame = renderer.render(scene, 6.3)
        frame_regression.check(frame, "my-shader-t6.3")

- A missing reference is written and the test **fails**, naming the path (check it, commit it).
- ``--vc10-regen`` rewrites missing or failing references, and the test still fails.
- On failure, expected/obtained/diff/heat/side-by-side PNGs go to ``--vc10-artifacts DIR``
  (default ``vc10-results/``); a pass removes the stale artifacts of the same case.
- ini options (``[tool.pytest.ini_options]`` or ``pytest.ini``): ``vc10_references`` (folder,
  default ``tests/references``), ``vc10_artifacts``, ``vc10_regen`` (bool), ``vc10_tolerance``
  (``default``, ``browser`` or ``key=value,...``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from .artifacts import clear_artifacts, write_artifacts
from .compare import Comparison, Tolerance, compare
from .images import load_rgba, save_npy, save_png


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("vc10", "vc10 frame regression")
    group.addoption("--vc10-regen", action="store_true", default=None,
                    help="rewrite missing or failing reference frames (the tests still fail)")
    group.addoption("--vc10-artifacts", default=None, metavar="DIR",
                    help="folder for failure artifacts (default: vc10-results)")
    parser.addini("vc10_references", "folder of reference frames, relative to the rootdir",
                  default="tests/references")
    parser.addini("vc10_artifacts", "folder for failure artifacts, relative to the rootdir",
                  default="vc10-results")
    parser.addini("vc10_regen", "rewrite missing or failing references", type="bool", default=False)
    parser.addini("vc10_tolerance", "default, browser, or key=value,... (see vc10.compare.Tolerance)",
                  default="default")


class FrameRegression:
    """Compares frames of one test with references in the configured folder."""

    def __init__(self, references: Path, artifacts: Path, regen: bool, tolerance: Tolerance,
                 default_name: str) -> None:
        self.references = references
        self.artifacts = artifacts
        self.regen = regen
        self.tolerance = tolerance
        self.default_name = default_name
        self.last: Comparison | None = None

    def path(self, name: str, frame: np.ndarray) -> Path:
        return self.references / (f"{name}.png" if frame.dtype == np.uint8 else f"{name}.npy")

    def _write(self, path: Path, frame: np.ndarray) -> None:
        (save_png if path.suffix == ".png" else save_npy)(path, frame)

    def check(self, frame: np.ndarray, name: str | None = None, tolerance: Tolerance | None = None,
              mask: np.ndarray | None = None) -> Comparison | None:
        name = name or self.default_name
        path = self.path(name, frame)
        if not path.exists():
            self._write(path, frame)
            pytest.fail(f"reference {path} was missing and has been written: check it and commit it",
                        pytrace=False)
        expected = load_rgba(path) if path.suffix == ".png" else np.load(path)
        self.last = result = compare(expected, frame, tolerance or self.tolerance, mask=mask)
        if result.passed:
            clear_artifacts(self.artifacts, name)
            return result
        written = write_artifacts(self.artifacts, name, expected, frame)
        message = f"{name}: {result.summary()}\nartifacts: {written.get('side', written['obtained'])}"
        if self.regen:
            self._write(path, frame)
            message += f"\nreference {path} rewritten (--vc10-regen): check it and commit it"
        pytest.fail(message, pytrace=False)
        return None


def _option(config: pytest.Config, flag: str, ini: str):
    value = config.getoption(flag)
    return config.getini(ini) if value is None else value


@pytest.fixture
def frame_regression(request: pytest.FixtureRequest) -> FrameRegression:
    config = request.config
    root = Path(config.rootpath)
    references = root / config.getini("vc10_references")
    artifacts = root / _option(config, "--vc10-artifacts", "vc10_artifacts")
    regen = bool(_option(config, "--vc10-regen", "vc10_regen"))
    try:
        tolerance = Tolerance.parse(config.getini("vc10_tolerance"))
    except ValueError as exc:
        raise pytest.UsageError(f"vc10_tolerance: {exc}") from None
    name = re.sub(r"[^A-Za-z0-9_.-]+", "-", request.node.name).strip("-")
    return FrameRegression(references, artifacts, regen, tolerance, name)
