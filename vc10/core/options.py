"""The names a render or a grading run can be asked for (plain data: the CLI parses them
without loading the renderer)."""

from __future__ import annotations

from typing import Literal

AA_MODES: tuple[str, ...] = ("none", "msaa2", "msaa4", "ssaa2", "ssaa3")
Format = Literal["rgba8", "rgba32f"]
FORMATS: tuple[str, ...] = ("rgba8", "rgba32f")
QUALITIES: tuple[str, ...] = ("fast", "default", "exact")
