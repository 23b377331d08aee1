"""Gradescope's ``results.json``: building, validating, writing atomically.

Field names and types follow Gradescope's autograder specification: top level ``score``,
``execution_time``, ``output``, ``output_format``, ``visibility``, ``tests``; each test ``name``,
``score``, ``max_score``, ``status`` ("passed" | "failed"), ``output``, ``output_format``,
``visibility``, ``tags``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vc10.core.atomic import write_atomic

OUTPUT_FORMATS = ("text", "html", "simple_format", "md", "ansi")
VISIBILITIES = ("hidden", "after_due_date", "after_published", "visible")

TOP: dict[str, type | tuple[type, ...]] = {
    "score": (int, float),
    "execution_time": (int, float),
    "output": str,
    "output_format": str,
    "visibility": str,
    "tests": list,
}
TEST: dict[str, type | tuple[type, ...]] = {
    "name": str,
    "score": (int, float),
    "max_score": (int, float),
    "status": str,
    "output": str,
    "output_format": str,
    "visibility": str,
    "tags": list,
}


def validate(results: dict[str, Any]) -> list[str]:
    """Problems with a results dict ([] when it is valid)."""
    problems = []
    for key, typ in TOP.items():
        if key not in results:
            problems.append(f"missing top-level {key!r}")
        elif not isinstance(results[key], typ) or isinstance(results[key], bool):
            problems.append(f"top-level {key!r} has type {type(results[key]).__name__}")
    if results.get("output_format") not in OUTPUT_FORMATS:
        problems.append(f"output_format {results.get('output_format')!r} not in {OUTPUT_FORMATS}")
    if results.get("visibility") not in VISIBILITIES:
        problems.append(f"visibility {results.get('visibility')!r} not in {VISIBILITIES}")
    for i, test in enumerate(results.get("tests", [])):
        for key, typ in TEST.items():
            if key not in test:
                problems.append(f"tests[{i}] missing {key!r}")
            elif not isinstance(test[key], typ) or isinstance(test[key], bool):
                problems.append(f"tests[{i}].{key} has type {type(test[key]).__name__}")
        if test.get("status") not in ("passed", "failed"):
            problems.append(f"tests[{i}].status {test.get('status')!r}")
        if test.get("output_format") not in OUTPUT_FORMATS:
            problems.append(f"tests[{i}].output_format {test.get('output_format')!r}")
        if not all(isinstance(t, str) for t in test.get("tags", [])):
            problems.append(f"tests[{i}].tags must be strings")
        if test.get("visibility") not in VISIBILITIES:
            problems.append(f"tests[{i}].visibility {test.get('visibility')!r} not in {VISIBILITIES}")
        if "extra_data" in test and not isinstance(test["extra_data"], dict):
            problems.append(f"tests[{i}].extra_data must be an object")
    if "extra_data" in results and not isinstance(results["extra_data"], dict):
        problems.append("top-level 'extra_data' must be an object")
    return problems


def test_entry(
    name: str,
    score: float,
    max_score: float,
    passed: bool,
    output: str,
    tags: list[str] | None = None,
    visibility: str = "visible",
) -> dict[str, Any]:
    return {
        "name": name,
        "score": float(score),
        "max_score": float(max_score),
        "status": "passed" if passed else "failed",
        "output": output,
        "output_format": "text",
        "visibility": visibility,
        "tags": list(tags or []),
    }


def results(
    tests: list[dict[str, Any]], output: str, execution_time: float, visibility: str = "visible"
) -> dict[str, Any]:
    return {
        "score": float(sum(t["score"] for t in tests)),
        "execution_time": float(round(execution_time, 3)),
        "output": output,
        "output_format": "text",
        "visibility": visibility,
        "tests": tests,
    }


def write_json_atomic(path: Path, data: dict[str, Any]) -> Path:
    """Write via a temporary file and rename: a reader never sees half a file."""
    return write_atomic(path, json.dumps(data, indent=2) + "\n")
