"""gl-matrix 2.8.1, the course page's matrix library: found where npm put it, checked by its hash,
and fetched with npm into vc10's cache where it is missing.

The browser page and the JavaScript task (``vc10.grading.checks.jsrun``) both load this one file, so
that every matrix and vector is the Float32Array the course's page would have.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import TextIO

GL_MATRIX_SHA256 = "fb4f71b2df9dd73212e35780bd10c25ce7f4307f7ddc4e1c4b8d212812098fc4"
"""sha256 of ``gl-matrix@2.8.1/dist/gl-matrix-min.js`` (the file the course page loads)."""
GL_MATRIX_HINT = (
    "install it with npm: `npm ci` in vc10's source tree, or "
    "`npm install --prefix ~/.cache/vc10/js gl-matrix@2.8.1 jsdom@31.3.0 @ungap/structured-clone@1.4.0 "
    "esbuild@0.28.2`, "
    "or point VC10_GL_MATRIX at "
    "gl-matrix-min.js"
)
NO_NPM_HINT = (
    "vc10 installs it by itself on first use where npm is on the PATH; npm is not: install npm "
    "(`apt-get install npm`, or `bash scripts/install-system-deps.sh` in vc10's source tree) and run "
    "again, or point VC10_GL_MATRIX at gl-matrix 2.8.1's dist/gl-matrix-min.js"
)
_REL = Path("node_modules/gl-matrix/dist/gl-matrix-min.js")
JS_PACKAGES = ("gl-matrix@2.8.1", "jsdom@31.3.0", "@ungap/structured-clone@1.4.0", "esbuild@0.28.2")
"""What vc10 installs into its cache where npm has not put them (the versions of package.json,
which ``npm ci`` installs in the source tree): gl-matrix, and the page's browser globals that the
tangent test's Node child loads beside it (without them it falls back to mini-racer), and esbuild, which
bundles jsdom for a faster start (``vc10.grading.sandbox.jsdombundle``; without it, npm's jsdom)."""
PAGE_GLOBALS = ("jsdom", "@ungap/structured-clone")


def has_page_globals(folder: Path) -> bool:
    """``folder`` (a ``node_modules``) holds the packages the page's Node child needs, readable."""
    return all(os.access(folder / name / "package.json", os.R_OK) for name in PAGE_GLOBALS)


def cache_prefix() -> Path:
    """Where vc10's own npm install of gl-matrix lives (``npm install --prefix`` this)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "vc10" / "js"


def _verified(path: Path) -> bool:
    try:
        return path.is_file() and hashlib.sha256(path.read_bytes()).hexdigest() == GL_MATRIX_SHA256
    except OSError:
        return False


def gl_matrix_path() -> Path | None:
    """gl-matrix 2.8.1's ``gl-matrix-min.js`` from its npm package, wherever npm put it."""
    candidates = [Path(os.environ["VC10_GL_MATRIX"])] if os.environ.get("VC10_GL_MATRIX") else []
    candidates += [Path(__file__).resolve().parents[2] / _REL, cache_prefix() / _REL, Path.cwd() / _REL]
    for path in candidates:
        if _verified(path):
            return path
    return None


def ensure_gl_matrix(log: TextIO | None = sys.stderr, timeout_s: float = 300.0) -> tuple[Path | None, str]:
    """gl-matrix 2.8.1, installed with npm into vc10's cache where it is not found.

    Returns the path, or None and the reason with its fix. The install says so on ``log``; it
    happens once (later runs find the cached copy), and the file is checked by its sha256 like
    any other copy."""
    found = gl_matrix_path()
    if found is not None and (found != cache_prefix() / _REL or has_page_globals(cache_prefix() / "node_modules")):
        return found, ""
    npm = shutil.which("npm")
    if npm is None:
        if found is not None:
            return found, ""  # gl-matrix without the page's globals: the tangent test says NO_NODE
        return None, f"gl-matrix 2.8.1 was not found and cannot be fetched: {NO_NPM_HINT}"
    prefix = cache_prefix()
    if log is not None:
        what = "gl-matrix 2.8.1 not found" if found is None else "jsdom, the page's browser globals, not found"
        print(
            f"vc10: {what}; installing it with npm into {prefix} (once): {' '.join(JS_PACKAGES)}",
            file=log,
            flush=True,
        )
    path, why = _npm_install(npm, prefix, timeout_s)
    if why and found is not None:
        return found, ""  # the globals could not be fetched: grade as before, on gl-matrix alone
    return path, why


def _npm_install(npm: str, prefix: Path, timeout_s: float) -> tuple[Path | None, str]:
    """:data:`JS_PACKAGES` installed into ``prefix``: gl-matrix's path, or None and why not."""
    # no package's install script runs: none of these needs one (esbuild's only swaps its JavaScript
    # launcher for the binary, and vc10 calls esbuild's JavaScript API), and none needs a shell
    cmd = [npm, "install", "--prefix", str(prefix), "--ignore-scripts", "--no-audit", "--no-fund", "--no-save"]
    cmd.append("--loglevel=error")
    failed = f"gl-matrix 2.8.1: `npm install --prefix {prefix} {' '.join(JS_PACKAGES)}` failed"
    try:
        prefix.mkdir(parents=True, exist_ok=True)
        done = subprocess.run(
            [*cmd, *JS_PACKAGES], capture_output=True, text=True, timeout=timeout_s, stdin=subprocess.DEVNULL
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return None, f"{failed} ({exc}); {GL_MATRIX_HINT}"
    path = prefix / _REL
    if done.returncode != 0:
        tail = (done.stderr or done.stdout).strip().splitlines()[-3:]
        return None, f"{failed} (exit {done.returncode}: {' '.join(tail)}); {GL_MATRIX_HINT}"
    if not _verified(path):
        return None, f"gl-matrix 2.8.1: npm installed {path}, but its sha256 is not gl-matrix 2.8.1's; {GL_MATRIX_HINT}"
    return path, ""
