"""Pages people read (the student's report, the class overview): Jinja2 templates, always
autoescaped, so that a student's or a file's name is text on the page, never markup."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any


def render(templates: Path, name: str, **values: Any) -> str:
    """Template ``name`` of the folder ``templates``, filled with ``values``."""
    return _environment(templates).get_template(name).render(**values)


@functools.lru_cache(maxsize=16)
def _environment(templates: Path) -> Any:
    """One Jinja2 environment per folder, so that a template is compiled once per process, not
    once per page (a batch wrote a report per hand-in and compiled its template each time: 0.17 s
    of the parent's CPU a hand-in). Jinja2 reloads a template whose file changed."""
    import jinja2  # only where a page is written: `vc10 grade` without --report never imports it

    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(templates), autoescape=True, trim_blocks=True, lstrip_blocks=True
    )
