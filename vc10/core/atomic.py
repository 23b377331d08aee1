"""Writing a file so that no reader ever sees half of it: the one helper every writer uses.

The bytes go to a temporary file beside the target (named for this process and thread, so racing
writers, pytest-xdist workers or grade-batch children, never share one), which is then renamed
over the target; the temporary file never outlives a failure.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO


def write_atomic(path: str | Path, content: bytes | str | Callable[[BinaryIO], object]) -> Path:
    """Write ``content`` (bytes, text as UTF-8, or a function that writes to the open file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            if isinstance(content, str):  # a file-system name that is not UTF-8 written as its bytes
                fh.write(content.encode("utf-8", errors="surrogateescape"))
            elif isinstance(content, bytes):
                fh.write(content)
            else:
                content(fh)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
