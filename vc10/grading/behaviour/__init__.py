"""What a student's region computes, read off a probe's cases: one module per task, each with a
``describe`` that returns a :class:`Behaviour` only where its description explains at least
:data:`MIN_SHARE` of the cases (else None, and the counterexample speaks). The words are
``vc10.grading.feedback``'s; the cases and the outputs are the probes' (``vc10.grading.checks``).

A catalogue mistake (the exercise's, by name) is the probe's to name; a behaviour is what is left
when none is, so feedback for a mistake nobody listed still says what the code does: a named shape
first, else the smallest expression of the task's own quantities that fits (``search``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vc10.grading.feedback import number

MIN_SHARE = 0.95  # a description must explain this share of the cases to be said


@dataclass(frozen=True)
class Behaviour:
    """One plain sentence of what the region does, one of what to change, and the share of the
    probe's cases the description explains; ``kind``: which description it is (its parameters in
    ``params``), what the class overview groups students by (:class:`vc10.grading.outcome.Cause`)."""

    does: str
    change: str
    share: float
    formulas: tuple[tuple[str, str, str], ...] = ()  # (what, the formula found, the exercise's), for the report
    predicted: np.ndarray | None = None  # Task 1: the found specular on the probe's cases, for the report's plot
    kind: str = ""
    params: dict[str, str] = field(default_factory=dict)


def linear(coefficients: list[float], names: list[str], offset: float = 0.0) -> str:
    """``a u + b v + c`` in words: ``2u``, ``1 - v``, ``0.5u + 0.25``; terms with a zero
    coefficient left out."""
    parts: list[tuple[float, str]] = [
        (round(float(k), 2), n) for k, n in zip(coefficients, names) if round(float(k), 2) != 0
    ]
    if round(float(offset), 2) != 0:
        parts.append((round(float(offset), 2), ""))
    if not parts:
        return "0"
    out = ""
    for i, (k, n) in enumerate(parts):
        mag = abs(k)
        term = n if (mag == 1 and n) else (f"{mag:g}{n}" if n else f"{mag:g}")
        if i == 0:
            out = ("-" if k < 0 else "") + term
        else:
            out += (" - " if k < 0 else " + ") + term
    # a leading constant reads better first: "1 - v", not "-v + 1"
    if len(parts) == 2 and parts[1][1] == "" and parts[0][0] < 0 < parts[1][0]:
        k, n = parts[0]
        out = f"{number(parts[1][0])} - {n if abs(k) == 1 else f'{abs(k):g}{n}'}"
    return out
