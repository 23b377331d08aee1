"""The words of a grade's set-up (``vc10.grading.workbench``): what is drawn for each task and why,
what the grader is doing while the student's code runs, and a reference shader it cannot use."""

from __future__ import annotations

from pathlib import Path

# What a task's render subject is: the student's own file with the solution's other regions, else
# their region in the course's structure, else their whole shader; each as (a short name, its
# whole sentence).
SUBJECT_OWN_FILE = ("your file", "your file, with the other tasks' regions replaced by the course solution's")
SUBJECT_WHOLE_SHADER = ("your whole shader", "your whole shader, so other tasks' mistakes may show here too")


def subject_in_template(label: str) -> tuple[str, str]:
    words = f"your TASK {label}) region inside the course's template structure"
    return words, words


def subject_failed(name: str, diagnostic: object) -> str:
    """A subject that did not compile, by its short name and its first diagnostic."""
    return f"{name} did not compile: {diagnostic}"


def subject_chosen(how: str, why: list[str]) -> str:
    """The subject drawn, with why the ones before it were not."""
    return how + (f" ({'; '.join(why)})" if why else "")


def region_was(description: str) -> str:
    return f"its region was {description}"


COMPILING = "compiling your shader"


def drawing(t: float) -> str:
    return f"drawing your shader at t = {t:g}"


def reference_unmarked(reference: Path, missing: list[str]) -> str:
    """The rubric's reference shader lacks a task's markers (a set-up problem, the TA's)."""
    return (
        f"{reference}: the reference shader needs the course's markers for "
        f"every task; missing or damaged: {', '.join(missing)}"
    )
