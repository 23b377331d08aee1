"""gl-matrix 2.8.1, the course page's matrix library: found where npm put it, checked by its hash.

The browser page and the JavaScript task (``vc10.grading.jstask``) both load this one file, so
that every matrix and vector is the Float32Array the course's page would have.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

GL_MATRIX_SHA256 = "fb4f71b2df9dd73212e35780bd10c25ce7f4307f7ddc4e1c4b8d212812098fc4"
"""sha256 of ``gl-matrix@2.8.1/dist/gl-matrix-min.js`` (the file the course page loads)."""
GL_MATRIX_HINT = (
    "install it with npm: `npm ci` in vc10's source tree, or "
    "`npm install --prefix ~/.cache/vc10/js gl-matrix@2.8.1`, or point VC10_GL_MATRIX at "
    "gl-matrix-min.js"
)


def gl_matrix_path() -> Path | None:
    """gl-matrix 2.8.1's ``gl-matrix-min.js`` from its npm package, wherever npm put it."""
    rel = Path("node_modules/gl-matrix/dist/gl-matrix-min.js")
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "vc10" / "js"
    candidates = [Path(os.environ["VC10_GL_MATRIX"])] if os.environ.get("VC10_GL_MATRIX") else []
    candidates += [Path(__file__).resolve().parents[2] / rel, cache / rel, Path.cwd() / rel]
    for path in candidates:
        if path.is_file() and hashlib.sha256(path.read_bytes()).hexdigest() == GL_MATRIX_SHA256:
            return path
    return None
