"""The words of a grade's set-up (``vc10.grading.workbench``): what is drawn for each task and why,
what the grader is doing while the student's code runs, and a reference shader it cannot use; and
of a grade that stopped (``vc10.grading.sandbox``): past its time or memory, killed, or stopped."""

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


# --- a grade that stopped (vc10.grading.sandbox): whose it is, in words ---------------------------


def graders_fault(what_happened: str, fix: str) -> str:
    """The words of a stop that is vc10's, never the student's (one wording for every kind)."""
    return f"{what_happened}: vc10's own work, not the student's; {fix} and grade this submission again"


def timed_out_students(limit_s: float, what: str, ran_s: float) -> str:
    return (
        f"grading stopped after the {limit_s:g} s limit while {what} ({ran_s:.0f} s of it): "
        "your code is too slow to run (a very long loop?)"
    )


def timed_out_graders(limit_s: float, what: str) -> str:
    return graders_fault(
        f"grading stopped after the {limit_s:g} s limit while {what}",
        "the machine is too slow or too busy for the limit (softpipe? too many --jobs?): raise timeout_s in the rubric",
    )


def out_of_memory_students(limit: str, what: str) -> str:
    return f"your code made the grade run out of {limit} while {what}"


def out_of_memory_graders(limit: str, what: str) -> str:
    return graders_fault(f"grading ran out of {limit} while {what}", "raise memory_mb in the rubric")


def over_memory_students(grew_mb: float, what: str, student_mb: int, used: str) -> str:
    """The student's code grew the grade past its share of the memory limit (``used``: :func:`memory_used`)."""
    return (
        f"your code made the grade use {grew_mb:.0f} MB more memory while {what}, "
        f"past the {student_mb} MB a student's code is given ({used})"
    )


def over_memory_graders(what: str, used: str) -> str:
    return graders_fault(f"grading ran out of memory while {what} ({used})", "raise memory_mb in the rubric")


def memory_used(usage: str, limit_mb: int) -> str:
    return f"the grade's processes used {usage} of their {limit_mb} MB limit"


def killed_from_outside(how: str) -> str:
    return (
        f"the grading process was {how} (the system's out-of-memory killer, with too many "
        "--jobs for this machine's memory? an administrator?); grade this submission again"
    )


def killed_by(signal_name: str) -> str:
    return f"the grading process was killed by {signal_name} while compiling or rendering this shader"


def python_failed(last_line: str) -> str:
    return f"the grading process failed ({last_line}); this is vc10's fault, not the student's"


def exited_with(code: int) -> str:
    return f"the grading process exited with code {code}"


def stopped(signal_name: str) -> str:
    return f"grading was stopped ({signal_name}) before it finished; run it again to grade this submission"
