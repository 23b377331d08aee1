"""The words of results.json's overall output and the whole shader's notes: the files graded, a
grade that did not run, what the page and Mesa said of the whole file."""

from __future__ import annotations


def graded(source: str, javascript: str) -> str:
    """The output's first line: the files graded."""
    return f"Graded {source}" + (f" and {javascript}." if javascript else ".")


def graded_for(student: str) -> str:
    """The line above it where the platform names the student."""
    return f"Graded for {student}."


def not_graded(message: str) -> str:
    return f"Not graded: {message}"


def vc10_failed(error: str) -> str:
    """vc10's own bug on this submission (``error``: the exception, named)."""
    return f"vc10 failed on this submission ({error}); this is vc10's fault, not the student's: please report it"


def graders_fault_tasks(names: list[str]) -> str:
    """Why a graded submission is flagged for the staff: tests the grader could not run."""
    return f"not graded by the grader's fault: {', '.join(names)}"


DOES_NOT_COMPILE = "Your shader does not compile:"
WOULD_HANG = "A browser would hang on:"
BROWSER_READS_OTHERWISE = "The browser compiles, but may not read as vc10's renderer does:"


def judged_by(judge: str, checks: list[str]) -> str:
    return f"What the course page compiles was judged by {judge or 'vc10'}: " + "; ".join(checks)


def lines(ranges: str) -> str:
    """``line 12`` or ``lines 12-14, 20`` ("" for none)."""
    return ("line " if "," not in ranges and "-" not in ranges else "lines ") + ranges if ranges else ""


def nan_note(t: float, worst: int, size: int, labels: list[str]) -> str:
    """NaN or Inf in the student's renders at ``t``: at ``worst`` pixels of ``size``; ``labels``:
    the tasks whose renders hold them ([]: every task's)."""
    where = f" (in the render of your TASK {', '.join(label + ')' for label in labels)} code)" if labels else ""
    return (
        f"at t = {t:g} your shader writes NaN or Inf at {worst} pixels "
        f"({100 * worst / size:.2f} % of the frame){where}; a browser shows them as "
        "black or undefined colours. Typical causes: normalize() of a zero vector, "
        "pow() of a negative base, division by zero."
    )
