"""Pages people read (the student's report, the class overview): Jinja2 templates, always
autoescaped, so that a student's or a file's name is text on the page, never markup."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def render(templates: Path, name: str, **values: Any) -> str:
    """Template ``name`` of the folder ``templates``, filled with ``values``."""
    import jinja2  # only where a page is written: `vc10 grade` without --report never imports it

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(templates), autoescape=True, trim_blocks=True, lstrip_blocks=True
    )
    return env.get_template(name).render(**values)
