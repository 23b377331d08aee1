"""Naming an exercise on the command line: ``--exercise lighting`` (the course's, the default),
``--exercise package.module:NAME`` or ``--exercise path/to/week12.py:NAME``.

The module is course staff's own code (trusted, like a rubric), imported in the grader's parent
and again in its sandboxed child, which receives the same text; students' code never names one.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path

from vc10.errors import InputError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise

BUILTIN: dict[str, Exercise] = {"lighting": LIGHTING}


def load_exercise(spec: str | None) -> Exercise:
    """The exercise ``spec`` names (None: the course's lighting exercise)."""
    if spec is None or spec in BUILTIN:
        return BUILTIN[spec or "lighting"]
    where, sep, name = spec.rpartition(":")
    if not sep or not where or not name.isidentifier():
        raise InputError(
            f"--exercise {spec!r}: name a module and the Exercise in it, as module:NAME or "
            f"file.py:NAME (or one of {', '.join(BUILTIN)})"
        )
    try:
        if where.endswith(".py"):
            path = Path(where).resolve()
            if not path.is_file():
                raise InputError(f"--exercise {spec!r}: {path} does not exist")
            module_name = f"vc10_exercise_{path.stem}"
            found = importlib.util.spec_from_file_location(module_name, path)
            if found is None or found.loader is None:
                raise InputError(f"--exercise {spec!r}: {path} cannot be imported")
            module = importlib.util.module_from_spec(found)
            sys.modules[module_name] = module
            found.loader.exec_module(module)
        else:
            module = importlib.import_module(where)
    except InputError:
        raise
    except Exception as exc:  # the staff's module is broken: say where
        raise InputError(f"--exercise {spec!r}: importing {where} failed: {type(exc).__name__}: {exc}") from None
    exercise = getattr(module, name, None)
    if not isinstance(exercise, Exercise):
        raise InputError(
            f"--exercise {spec!r}: {where} has no Exercise named {name} "
            f"(found {type(exercise).__name__ if exercise is not None else 'nothing'})"
        )
    return exercise
