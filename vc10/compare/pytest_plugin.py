"""pytest plugin: ``frame_regression`` compares a frame with a named reference image.

Registered through the ``pytest11`` entry point, so any project that installs vc10 has it::

    def test_my_shader(frame_regression):
        frame = renderer.render(scene, 6.3)
        frame_regression.check(frame, "my-shader-t6.3")

- References are kept per test module, as pytest-regressions' ``datadir`` does:
  ``<vc10_references>/<module>/<name>.png`` (``name`` defaults to the test's name, ``basename=``
  of :meth:`FrameRegression.check` overrides it); a reference of the older flat layout
  (``<vc10_references>/<name>.png``) is still read where the per-module one is absent.
- A missing reference is written and the test **fails**, naming the path (check it, commit it).
- ``--vc10-regen`` rewrites missing or failing references, and the test still fails;
  ``--vc10-regen-all`` rewrites every reference a test checks, and the test passes (for a
  deliberate change of every picture: review the diff of the reference folder).
- The terminal summary names the GL renderer and its version when a frame was checked (as
  pytest-mpl prints its versions). Importing the plugin loads neither numpy nor moderngl.
- On failure, expected/obtained/diff/heat/side-by-side PNGs go to ``--vc10-artifacts DIR``
  (default ``vc10-results/``); a pass removes the stale artifacts of the same case.
- ini options (``[tool.pytest.ini_options]`` or ``pytest.ini``): ``vc10_references`` (folder,
  default ``tests/references``), ``vc10_artifacts``, ``vc10_regen`` (bool), ``vc10_tolerance``
  (``default``, ``browser`` or ``key=value,...``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:  # imported when a frame is checked: a pytest run that uses no frame loads none of it
    import numpy as np

    from vc10.compare.general import Comparison
    from vc10.compare.tolerance import Tolerance

_USED = pytest.StashKey[bool]()


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("vc10", "vc10 frame regression")
    group.addoption(
        "--vc10-regen",
        action="store_true",
        default=None,
        help="rewrite missing or failing reference frames (the tests still fail)",
    )
    group.addoption(
        "--vc10-regen-all",
        action="store_true",
        default=False,
        help="rewrite every reference frame a test checks, and pass",
    )
    group.addoption(
        "--vc10-artifacts", default=None, metavar="DIR", help="folder for failure artifacts (default: vc10-results)"
    )
    parser.addini("vc10_references", "folder of reference frames, relative to the rootdir", default="tests/references")
    parser.addini("vc10_artifacts", "folder for failure artifacts, relative to the rootdir", default="vc10-results")
    parser.addini("vc10_regen", "rewrite missing or failing references", type="bool", default=False)
    parser.addini(
        "vc10_tolerance", "default, browser, or key=value,... (see vc10.compare.metrics.Tolerance)", default="default"
    )


class FrameRegression:
    """Compares frames of one test with references in the configured folder."""

    def __init__(
        self,
        references: Path,
        artifacts: Path,
        regen: bool,
        tolerance: Tolerance,
        default_name: str,
        module: str = "",
        regen_all: bool = False,
    ) -> None:
        self.references = references
        self.artifacts = artifacts
        self.regen = regen
        self.regen_all = regen_all
        self.tolerance = tolerance
        self.default_name = default_name
        self.module = module
        self.last: Comparison | None = None

    def path(self, name: str, frame: np.ndarray) -> Path:
        """Where ``name``'s reference is: per module, or the older flat layout if only that exists."""
        file = f"{name}.png" if frame.dtype.kind == "u" else f"{name}.npy"
        keyed = self.references / self.module / file if self.module else self.references / file
        flat = self.references / file
        return flat if self.module and not keyed.exists() and flat.exists() else keyed

    def _write(self, path: Path, frame: np.ndarray) -> None:
        from vc10.core.images import save_npy, save_png

        (save_png if path.suffix == ".png" else save_npy)(path, frame)

    def check(
        self,
        frame: np.ndarray,
        name: str | None = None,
        tolerance: Tolerance | None = None,
        mask: np.ndarray | None = None,
        basename: str | None = None,
    ) -> Comparison | None:
        import numpy as np

        from vc10.compare.artifacts import clear_artifacts, write_artifacts
        from vc10.compare.metrics import compare
        from vc10.core.images import load_rgba

        name = basename or name or self.default_name
        path = self.path(name, frame)
        if self.regen_all:
            self._write(path, frame)
            return None
        if not path.exists():
            self._write(path, frame)
            pytest.fail(f"reference {path} was missing and has been written: check it and commit it", pytrace=False)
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


def _option(config: pytest.Config, flag: str, ini: str) -> Any:
    value = config.getoption(flag)
    return config.getini(ini) if value is None else value


@pytest.fixture
def frame_regression(request: pytest.FixtureRequest) -> FrameRegression:
    config = request.config
    root = Path(config.rootpath)
    references = root / config.getini("vc10_references")
    artifacts = root / _option(config, "--vc10-artifacts", "vc10_artifacts")
    regen = bool(_option(config, "--vc10-regen", "vc10_regen"))
    from vc10.compare.tolerance import Tolerance

    try:
        tolerance = Tolerance.parse(config.getini("vc10_tolerance"))
    except ValueError as exc:
        raise pytest.UsageError(f"vc10_tolerance: {exc}") from None
    name = re.sub(r"[^A-Za-z0-9_.-]+", "-", request.node.name).strip("-")
    module = Path(str(request.node.path)).stem if getattr(request.node, "path", None) else ""
    config.stash[_USED] = True
    return FrameRegression(
        references, artifacts, regen, tolerance, name, module, regen_all=bool(config.getoption("--vc10-regen-all"))
    )


def pytest_terminal_summary(terminalreporter: Any, exitstatus: int, config: pytest.Config) -> None:
    """The renderer that drew the checked frames, as pytest-mpl reports its versions."""
    if not config.stash.get(_USED, False):
        return
    from vc10 import __version__

    try:
        from vc10.core.context import context_info, create_context

        ctx = create_context()
        try:
            info = context_info(ctx)
        finally:
            ctx.release()
        where = f"{info.renderer}, {info.version}"
    except Exception as exc:  # no EGL here: say so rather than fail the run at its end
        where = f"no GL context ({exc})"
    terminalreporter.write_line(f"vc10 {__version__} frame_regression: {where}")
