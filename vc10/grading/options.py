"""What a run grades against and how: the command line's options, as one frozen object.

``vc10 grade`` and ``vc10 grade-batch`` build it once (:mod:`vc10.grading.commands`); it travels
through the batch to each grade and, as :meth:`GradingOptions.request`, into the sandboxed
child's request, where the child loads what it names.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class GradingOptions:
    """``exercise``: the exercise's spec (None: the course's); ``assets``: the course's folder
    (None: vc10's own scene); ``rubric``: a rubric TOML (None: the exercise's own);
    ``quality``: a preset of the grading renders; ``user``: the sandbox's account; ``cache``:
    vc10's disk cache; ``webgl``: the judge of what the page compiles, over the rubric's."""

    exercise: str | None = None
    assets: Path | None = None
    rubric: Path | None = None
    quality: str | None = None
    user: str | None = None
    cache: bool = True
    webgl: str | None = None

    def request(self, cache_root: Path | None) -> dict[str, Any]:
        """The child's share of the request (paths made absolute: it runs in its scratch folder)."""
        return {
            "assets": str(self.assets.resolve()) if self.assets else None,
            "rubric": str(self.rubric.resolve()) if self.rubric else None,
            "quality": self.quality,
            "cache": str(cache_root) if cache_root else None,
            "exercise": _absolute_spec(self.exercise),
        }


def _absolute_spec(spec: str | None) -> str | None:
    """``file.py:NAME`` with the file made absolute: the child runs in its scratch folder."""
    if spec and ".py:" in spec:
        file, _, name = spec.rpartition(":")
        return f"{Path(file).resolve()}:{name}"
    return spec
